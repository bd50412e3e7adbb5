"""`comparison run` never kills its engine before it could leave DIR.partial, nor leaves it
running as an orphan (issue 14, defect 7)."""
import os
import signal
import subprocess
import time

import pytest

from robust_helpers import ENGINES, PYTHON, REPO, SCENE, alive, status, wait_for_rows


def _wrapper(engine, out):
    return subprocess.Popen([PYTHON, "-m", "comparison", "run", "--engine", engine, str(SCENE),
                             "--out", str(out)], cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _engine_pids(out):
    r = subprocess.run(["pgrep", "-f", "--", f"--out {out}$"], capture_output=True, text=True)
    return [int(x) for x in r.stdout.split()]


@pytest.mark.parametrize("engine", ENGINES)
def test_ctrl_c_reaches_the_engine_which_leaves_an_interrupted_partial(engine, tmp_path):
    out = tmp_path / "r"
    w = _wrapper(engine, out)
    wait_for_rows(tmp_path / "r.partial")
    os.killpg(w.pid, signal.SIGINT)             # what a terminal does on Ctrl-C
    w.wait(60)
    assert w.returncode == 130, w.stderr.read()
    assert status(tmp_path / "r.partial")["status"] == "interrupted"
    assert not out.exists() and _engine_pids(out) == []


@pytest.mark.parametrize("engine", ENGINES)
def test_sigterm_to_the_wrapper_stops_the_engine_too(engine, tmp_path):
    out = tmp_path / "r"
    w = _wrapper(engine, out)
    wait_for_rows(tmp_path / "r.partial")
    engine_pids = _engine_pids(out)
    assert engine_pids, "the engine is not running"
    w.send_signal(signal.SIGTERM)               # only the wrapper
    w.wait(60)
    assert w.returncode == 143, w.stderr.read()
    time.sleep(0.5)
    assert not any(alive(p) for p in engine_pids), "the engine outlived the wrapper"
    assert status(tmp_path / "r.partial")["status"] == "interrupted"
    assert not out.exists()
