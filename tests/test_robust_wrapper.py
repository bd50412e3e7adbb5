"""`comparison run` never kills its engine before it could leave DIR.partial, nor leaves it
running as an orphan (issue 14, defect 7)."""
import os
import signal
import subprocess
import time

import pytest

from robust_helpers import ENGINES, PYTHON, REPO, SCENE, alive, status, wait_for_rows


def _ignore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _wrapper(engine, out, sigint_ignored=False):
    # sigint_ignored: started as `cmd &` from a script is (SIGINT inherited SIG_IGN)
    return subprocess.Popen([PYTHON, "-m", "comparison", "run", "--engine", engine, str(SCENE),
                             "--out", str(out)], cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_ignore_sigint if sigint_ignored else None)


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
def test_sigint_to_a_background_wrapper_alone_stops_it_and_its_engine(engine, tmp_path):
    """`kill -INT PID` to a wrapper started as `cmd &` from a script, which gives it SIGINT
    ignored; Python keeps that, and the wrapper ran on with its engine to the end (the
    comparison CLI installs its SIGINT handler unconditionally now, as dem2d does)."""
    out = tmp_path / "r"
    w = _wrapper(engine, out, sigint_ignored=True)
    wait_for_rows(tmp_path / "r.partial")
    w.send_signal(signal.SIGINT)                # only the wrapper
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
