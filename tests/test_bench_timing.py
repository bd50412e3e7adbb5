"""comparison/bench/timing.py: one process, its exit code, output and peak memory."""
import sys

from comparison.bench import timing


def test_run_process_reports_exit_code_output_and_memory():
    code = "import sys; b = bytearray(60 * 2**20); print('hi'); sys.exit(3)"
    rc, wall, rss_kb, out, err = timing.run_process([sys.executable, "-c", code], timeout=60)
    assert rc == 3 and out.strip() == "hi" and wall > 0
    assert rss_kb > 60 * 1024            # VmHWM saw the 60 MB buffer


def test_run_process_kills_on_timeout():
    rc, wall, _, _, _ = timing.run_process([sys.executable, "-c", "import time; time.sleep(30)"],
                                           timeout=0.5)
    assert rc == -9 and wall < 10


def test_point_median_and_status(tmp_path):
    p = timing.Point("reference", tmp_path / "s.toml", [], tmp_path / "out")
    assert p.status == "not run"
    p.attempts = [timing.Attempt(0, w, w + 1, 1, "x") for w in (3.0, 1.0, 2.0)]
    assert p.wall == 2.0 and p.proc_wall == 3.0 and p.deterministic
    p.attempts.append(timing.Attempt(0, 9.0, 9.0, 1, "y"))
    assert not p.deterministic
    p.meta = {}
    assert p.status == "failed"
