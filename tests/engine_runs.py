"""Real engine runs of the stored-curve cases, made once per pytest session and shared.

test_regression compares them with tests/curves/, test_verify checks the verification
scenes among them against their analytic values. On the first request every case of
every engine is run, two side by side (the machine has 2 cores); an unavailable engine
fails the tests that need it, as the foundation's tests do.
"""
import atexit
import shutil
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from comparison import engines, regression

ENGINES = sorted(engines.REGISTRY)
_TMP = Path(tempfile.mkdtemp(prefix="engine_runs_"))
atexit.register(shutil.rmtree, _TMP, True)
_lock = threading.Lock()
_done = {}


def _prerun():
    jobs = [(e, c) for e in ENGINES if engines.REGISTRY[e].unavailable() is None
            for c in regression.CASES]

    def one(job):
        e, c = job
        out = _TMP / e / c.name
        try:
            r = regression.run_case(e, c, out, timeout=600)
            return job, (out, r.returncode, r.stderr)
        except Exception as ex:  # a timeout
            return job, (out, None, str(ex))

    with ThreadPoolExecutor(2) as ex:
        for (e, c), res in ex.map(one, jobs):
            _done[(e, c.name)] = res


def case_run(engine, case_name):
    """The run folder of a case in an engine (fails the test when the engine is missing)."""
    why = engines.REGISTRY[engine].unavailable()
    if why:
        pytest.fail(f"engine {engine} must be available under make test: {why}")
    with _lock:
        if not _done:
            _prerun()
    out, code, err = _done[(engine, case_name)]
    if code not in (0, 3):
        pytest.fail(f"{engine} on {case_name}: exit {code}: {err.strip()[-500:]}")
    return out


def verification_run(engine, scene):
    return case_run(engine, scene)
