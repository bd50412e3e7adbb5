"""A write that fails (full disk, file size limit) is never reported as success (issue 14,
defect 2): exit 1, DIR.partial with run.json status "failed", no DIR, in every engine."""
import resource
import signal
import subprocess

import pytest

from robust_helpers import ENGINES, argv, env, lines, status

SETS = ["duration=0.0004", "snapshot_times=[0.0,0.0004]"]


def _limit_file_size(nbytes):
    def pre():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)     # EFBIG instead of a signal
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return pre


@pytest.mark.parametrize("engine", ENGINES)
def test_a_file_that_cannot_be_written_ends_as_failed(engine, tmp_path):
    # 5000 bytes: run.json's 4096-byte placeholder fits, a 32-grain snapshot does not
    out = tmp_path / "r"
    r = subprocess.run(argv(engine, out, SETS), env=env(engine), capture_output=True, text=True,
                       timeout=120, preexec_fn=_limit_file_size(5000))
    assert r.returncode == 1, r.stderr
    assert "File too large" in r.stderr and len(lines(r.stderr)) == 1, r.stderr
    assert not out.exists()
    meta = status(tmp_path / "r.partial")
    assert meta["status"] == "failed" and "File too large" in meta["message"]


@pytest.mark.parametrize("engine", ENGINES)
def test_no_room_even_for_the_headers_leaves_nothing(engine, tmp_path):
    r = subprocess.run(argv(engine, tmp_path / "r", SETS), env=env(engine), capture_output=True,
                       text=True, timeout=120, preexec_fn=_limit_file_size(1000))
    assert r.returncode == 1, r.stderr
    assert "File too large" in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def tiny_tmpfs(tmp_path):
    d = tmp_path / "tiny"
    d.mkdir()
    m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(d)],
                       capture_output=True, text=True)
    if m.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {m.stderr.strip()}")
    yield d
    subprocess.run(["umount", str(d)], check=True)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_full_disk_ends_as_failed(engine, tiny_tmpfs):
    out = tiny_tmpfs / "r"
    r = subprocess.run(argv(engine, out, SETS), env=env(engine), capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 1, r.stderr
    assert "No space left on device" in r.stderr
    assert not out.exists()
    if (tiny_tmpfs / "r.partial").exists():      # else not even the headers fitted
        meta = status(tiny_tmpfs / "r.partial")
        assert meta["status"] == "failed" and "No space left" in meta["message"]
