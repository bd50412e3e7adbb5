"""Running an engine on a tiny scene the way a user would (argv, environment, signals)."""
import json
import os
import subprocess
import time
from pathlib import Path

from comparison import engines
from conftest import REPO

ENGINES = sorted(engines.REGISTRY)
SCENE = REPO / "scenes" / "oedometer32.toml"
TINY = ["duration=5e-4", "snapshot_times=[0.0]"]
PYTHON = "/usr/bin/python3"


def argv(engine, out, sets=TINY, scene=SCENE):
    return engines.REGISTRY[engine].command(Path(scene), Path(out), list(sets))


def env(engine):
    return engines.REGISTRY[engine].env()


def run(engine, out, sets=TINY, scene=SCENE, timeout=120, **kw):
    return subprocess.run(argv(engine, out, sets, scene), env=env(engine), capture_output=True,
                          text=True, timeout=timeout, **kw)


def start(engine, out, sets=(), scene=SCENE, **kw):
    """A long run (the whole default scene) started in the background."""
    return subprocess.Popen(argv(engine, out, list(sets), scene), env=env(engine),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **kw)


def wait_for(path, timeout=60.0):
    t0 = time.monotonic()
    while not Path(path).exists():
        assert time.monotonic() - t0 < timeout, f"{path} did not appear"
        time.sleep(0.05)


def wait_for_rows(partial, rows=3, timeout=60.0):
    """Until the run's history has a few rows (the step loop is running)."""
    t0 = time.monotonic()
    h = Path(partial) / "history.csv"
    while True:
        try:
            if h.read_text().count("\n") > rows:
                return
        except OSError:
            pass
        assert time.monotonic() - t0 < timeout, f"{h} has no rows"
        time.sleep(0.05)


def status(d):
    return json.loads((Path(d) / "run.json").read_text())


def lines(text):
    return [ln for ln in (text or "").splitlines() if ln.strip() and "Warning" not in ln
            and "RuntimeWarning" not in ln and not ln.startswith("  ")]


def tree(d):
    """Every file under d with its bytes (to show that nothing was touched)."""
    d = Path(d)
    return {str(p.relative_to(d)): p.read_bytes() if p.is_file() else None
            for p in sorted(d.rglob("*"))}



def alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except ProcessLookupError:
        return False
