"""`comparison run` shows a tqdm bar on a terminal and plain lines elsewhere (issue 14)."""
import os
import pty
import select
import subprocess
import time

from robust_helpers import PYTHON, REPO, SCENE

SETS = ["--set", "duration=0.01", "--set", "snapshot_times=[]"]
LONGER = ["--set", "duration=0.03", "--set", "snapshot_times=[]"]     # > 1 s: a few ticks


def _cmd(out, sets=SETS):
    return [PYTHON, "-m", "comparison", "run", "--engine", "reference", str(SCENE), "--out",
            str(out), *sets]


def _on_a_terminal(cmd, env, timeout=120):
    """(exit status, everything written) of cmd run with a pseudo-terminal as stdout/stderr."""
    # The slave stays open here until the child has exited and its output is drained:
    # once every slave fd is closed, Linux may answer a read with EIO before the last
    # bytes written reach the master (a run ending right after its last line lost it).
    master, slave = pty.openpty()
    p = subprocess.Popen(cmd, stdout=slave, stderr=slave, cwd=REPO, env=env)
    out = b""
    deadline = time.monotonic() + timeout
    while True:
        done = p.poll() is not None
        ready, _, _ = select.select([master], [], [], 0 if done else 0.05)
        if ready:
            out += os.read(master, 4096)
        elif done:
            break
        elif time.monotonic() > deadline:
            p.kill()
            break
    os.close(slave)
    os.close(master)
    return p.wait(timeout), out.decode(errors="replace")


def test_a_terminal_gets_a_progress_bar(tmp_path):
    code, text = _on_a_terminal(_cmd(tmp_path / "r", LONGER), dict(os.environ, PROGRESS_DELAY="0"))
    assert code == 0
    assert "reference run:" in text and "row/s" in text and "breakages" in text, text
    assert "\r" in text
    assert "reference: exit 0" in text.splitlines()[-1], text


def test_a_log_gets_one_plain_line(tmp_path):
    r = subprocess.run(_cmd(tmp_path / "r"), capture_output=True, text=True, cwd=REPO,
                       env=dict(os.environ, PROGRESS_DELAY="0"), timeout=60)
    assert r.returncode == 0, r.stderr
    assert "\r" not in r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("reference: exit 0, ") and \
        "101 rows" in lines[0], r.stderr


def test_plain_periodic_lines_when_not_a_terminal(tmp_path):
    r = subprocess.run(_cmd(tmp_path / "r", LONGER), capture_output=True, text=True, cwd=REPO,
                       env=dict(os.environ, PROGRESS_PLAIN_EVERY="0", CI=""), timeout=60)
    assert r.returncode == 0
    lines = r.stderr.splitlines()
    assert len(lines) >= 2 and all(" of 0.03 s (" in ln for ln in lines[:-1]), r.stderr


# --- an engine run directly (dem2d run, yade_scripts/run_scene.py) --------------------
import pytest  # noqa: E402

from robust_helpers import ENGINES, argv, env  # noqa: E402

LABEL = {"reference": "dem2d run:", "yade": "yade run:"}


def _direct_env(engine, **extra):
    e = env(engine)
    e.pop("RUN_PROGRESS", None)     # the plug-in turns the engine's own progress off
    e.update(extra)
    return e


@pytest.mark.parametrize("engine", ENGINES)
def test_an_engine_run_directly_draws_its_bar_on_a_terminal(engine, tmp_path):
    code, text = _on_a_terminal(argv(engine, tmp_path / "r", ["duration=0.004", "snapshot_times=[]"]),
                                _direct_env(engine, PROGRESS_DELAY="0"))
    assert code == 0
    assert LABEL[engine] in text and "breakages" in text and "\r" in text, text


@pytest.mark.parametrize("engine", ENGINES)
def test_an_engine_run_directly_prints_plain_lines_in_a_log_and_none_under_ci(engine, tmp_path):
    sets = ["duration=0.002", "snapshot_times=[]"]
    r = subprocess.run(argv(engine, tmp_path / "a", sets), capture_output=True, text=True,
                       cwd=REPO, env=_direct_env(engine, PROGRESS_PLAIN_EVERY="0", CI=""),
                       timeout=120)
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith(LABEL[engine])]
    assert lines and "\r" not in r.stderr and "breakages" in lines[0], r.stderr
    for k, quiet in enumerate((_direct_env(engine, PROGRESS_PLAIN_EVERY="0", CI="true"),
                               env(engine))):
        r = subprocess.run(argv(engine, tmp_path / f"q{k}", sets), capture_output=True,
                           text=True, cwd=REPO, env=quiet, timeout=120)
        assert r.returncode == 0 and LABEL[engine] not in r.stderr, r.stderr
