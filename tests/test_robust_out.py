"""--out is never a way to lose files (issue 14, defects 1, 4, 7), in every engine."""
import signal
import subprocess
import time

import pytest

from robust_helpers import (ENGINES, lines, run, start, status, tree, wait_for, wait_for_rows)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_folder_that_is_not_a_run_is_never_replaced(engine, tmp_path):
    mine = tmp_path / "mine"
    (mine / "sub").mkdir(parents=True)
    (mine / "notes.txt").write_text("my notes\n")
    (mine / "sub" / "data.csv").write_text("1,2\n")
    before = tree(mine)
    r = run(engine, mine)
    assert r.returncode == 2, r.stderr
    msg = lines(r.stderr)
    assert len(msg) == 1 and "not a run folder" in msg[0] and str(mine) in msg[0], r.stderr
    assert tree(mine) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


@pytest.mark.parametrize("engine", ENGINES)
def test_a_partial_folder_that_is_not_a_run_is_never_replaced(engine, tmp_path):
    (tmp_path / "r.partial").mkdir()
    (tmp_path / "r.partial" / "thesis.tex").write_text("x")
    r = run(engine, tmp_path / "r")
    assert r.returncode == 2 and "not a run folder" in r.stderr, r.stderr
    assert (tmp_path / "r.partial" / "thesis.tex").read_text() == "x"
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("engine", ENGINES)
def test_out_is_a_file_or_under_a_file(engine, tmp_path):
    f = tmp_path / "f"
    f.write_text("keep")
    for out in (f, f / "r"):
        r = run(engine, out)
        assert r.returncode == 2, r.stderr
        assert len(lines(r.stderr)) == 1 and "--out" in r.stderr, r.stderr
    assert f.read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f"]


def fake_run(d):
    """A complete-looking older run folder (what a previous run left)."""
    (d / "snapshots").mkdir(parents=True)
    (d / "run.json").write_text('{"status": "ok", "started": "old"}\n')
    (d / "history.csv").write_text("time\n")
    (d / "snapshots" / "0.000000.grains.csv").write_text("id\n")


@pytest.mark.parametrize("engine", ENGINES)
def test_a_previous_run_is_replaced_and_no_lock_is_left(engine, tmp_path):
    out = tmp_path / "r"
    fake_run(out)
    fake_run(tmp_path / "r.partial")
    r = run(engine, out)
    assert r.returncode == 0, r.stderr
    assert status(out)["status"] == "ok" and status(out)["started"] != "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


@pytest.mark.parametrize("engine", ENGINES)
def test_a_second_run_into_the_same_folder_is_refused(engine, tmp_path):
    out = tmp_path / "r"
    first = start(engine, out)
    try:
        wait_for_rows(tmp_path / "r.partial")
        before = tree(tmp_path / "r.partial")
        r = run(engine, out)
        assert r.returncode == 2, r.stderr
        assert "another run is writing into it" in r.stderr, r.stderr
        assert first.poll() is None
        after = tree(tmp_path / "r.partial")
        assert set(after) == set(before) and after["run.json"] == before["run.json"]
    finally:
        first.send_signal(signal.SIGINT)
        first.wait(60)
    err = first.stderr.read()
    assert first.returncode == 130, err
    meta = status(tmp_path / "r.partial")
    # (once in CI, 2026-12-21: status "failed" with exit 130; the message says why next time)
    assert meta["status"] == "interrupted", (meta.get("message"), err)
    assert not out.exists()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("engine", ENGINES)
def test_an_interrupted_run_leaves_partial_with_status_interrupted(engine, sig, tmp_path):
    out = tmp_path / "r"
    fake_run(out)                                    # a complete older run
    p = start(engine, out)
    wait_for_rows(tmp_path / "r.partial")
    assert not out.exists(), "a stale complete DIR beside the new DIR.partial"
    p.send_signal(sig)
    p.wait(60)
    assert p.returncode == 128 + sig, p.stderr.read()
    meta = status(tmp_path / "r.partial")
    assert meta["status"] == "interrupted" and signal.Signals(sig).name in meta["message"]
    assert not out.exists() and not (tmp_path / "r.lock").exists()
    assert (tmp_path / "r.partial" / "history.csv").read_text().endswith("\n")


@pytest.mark.parametrize("engine", ENGINES)
def test_a_killed_run_leaves_a_failed_placeholder(engine, tmp_path):
    p = start(engine, tmp_path / "r")
    wait_for(tmp_path / "r.partial" / "history.csv")
    p.kill()
    p.wait(30)
    meta = status(tmp_path / "r.partial")
    assert meta["status"] == "failed" and "did not finish" in meta["message"]
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("engine", ENGINES)
def test_a_run_after_a_killed_one_takes_its_stale_lock(engine, tmp_path):
    (tmp_path / "r.lock").write_text("12345\n")      # what a killed run leaves
    r = run(engine, tmp_path / "r")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def _ignore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # what a background job of a script gets


def _catches_sigint(pid):
    """The process has a SIGINT handler installed (/proc/PID/status, SigCgt)."""
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) & (1 << (signal.SIGINT - 1)))
    return False


@pytest.mark.parametrize("delay", [0.0, 1.0, 2.0, 4.0])
@pytest.mark.parametrize("engine", ENGINES)
def test_sigint_at_any_moment_of_the_start_stops_the_run(engine, delay, tmp_path):
    """Started with SIGINT ignored (inherited, as by `cmd &` in a script), a SIGINT at any
    moment from the engine's first instruction on (its handler installed: delay 0) stops
    the run: 130 within seconds, no lock, and either nothing (before the run claimed DIR)
    or DIR.partial with status interrupted. YADE ran on to exit 0 when SIGINT came in its
    first 2 s, and aborted (134, boost::python and std::terminate) when it came during
    YADE's import. (Before the interpreter reaches run_scene.py's first line, an ignored
    SIGINT is lost: no program can see it.)"""
    out = tmp_path / "r"
    p = start(engine, out, preexec_fn=_ignore_sigint)
    t0 = time.monotonic()
    while not _catches_sigint(p.pid):
        assert p.poll() is None and time.monotonic() - t0 < 30, "no SIGINT handler"
        time.sleep(0.002)
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    t1 = time.monotonic()
    try:
        p.wait(30)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail(f"still running 30 s after SIGINT at {delay} s")
    assert p.returncode == 130, p.stderr.read()
    assert time.monotonic() - t1 < 10
    assert not out.exists() and not (tmp_path / "r.lock").exists()
    if (tmp_path / "r.partial").exists():
        assert status(tmp_path / "r.partial")["status"] == "interrupted"
