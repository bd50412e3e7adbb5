"""`comparison run` shows a tqdm bar on a terminal and plain lines elsewhere (issue 14)."""
import os
import pty
import subprocess

from robust_helpers import PYTHON, REPO, SCENE

SETS = ["--set", "duration=0.01", "--set", "snapshot_times=[]"]
LONGER = ["--set", "duration=0.03", "--set", "snapshot_times=[]"]     # > 1 s: a few ticks


def _cmd(out, sets=SETS):
    return [PYTHON, "-m", "comparison", "run", "--engine", "reference", str(SCENE), "--out",
            str(out), *sets]


def test_a_terminal_gets_a_progress_bar(tmp_path):
    master, slave = pty.openpty()
    p = subprocess.Popen(_cmd(tmp_path / "r", LONGER), stdout=slave, stderr=slave, cwd=REPO,
                         env=dict(os.environ, PROGRESS_DELAY="0"))
    os.close(slave)
    out = b""
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:
            break
        if not data:
            break
        out += data
    os.close(master)
    assert p.wait(60) == 0
    text = out.decode()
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
