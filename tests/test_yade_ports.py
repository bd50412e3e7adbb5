"""The YADE runner opens no listening socket (a `yade` executable run opens two).

listening_ports(pid) reads the LISTEN entries of /proc/<pid>/net/tcp{,6} (the process's
network namespace) and keeps those whose socket inode is one of the process's open file
descriptors. Two positive controls show the detector does see listeners: a plain Python
listener, and the `yade` executable itself (console + XMLRPC server), when installed.
"""
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from comparison.engines.yade import YadeEngine

REPO = Path(__file__).resolve().parent.parent
COLUMN = REPO / "scenes" / "verification" / "column.toml"


def listening_ports(pid):
    """{(local address hex, port)} of TCP sockets in LISTEN state owned by process pid."""
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except FileNotFoundError:
        return set()
    inodes = set()
    for fd in fds:
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[len("socket:["):-1])
    found = set()
    for table in ("tcp", "tcp6"):
        try:
            lines = Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:                 # 0A = TCP_LISTEN
                addr, port = f[1].split(":")
                found.add((addr, int(port, 16)))
    return found


def watch(proc, until_exit=True, settle=None, timeout=120):
    """Polls a process's listeners until it exits; returns (listeners, polls, polls_after)."""
    seen, polls, after = set(), 0, 0
    t0 = time.time()
    while proc.poll() is None and time.time() - t0 < timeout:
        seen |= listening_ports(proc.pid)
        polls += 1
        if settle is not None and settle():
            after += 1
        if not until_exit and seen:
            break
        time.sleep(0.02)
    return seen, polls, after


def test_detector_sees_a_python_listener():
    code = ("import socket, time; s = socket.socket(); s.bind(('127.0.0.1', 0)); s.listen(); "
            "print(s.getsockname()[1], flush=True); time.sleep(30)")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        port = int(p.stdout.readline())
        assert (port in {pt for _, pt in listening_ports(p.pid)})
    finally:
        p.kill()
        p.wait()


@pytest.mark.skipif(shutil.which("yade") is None, reason="no yade executable")
def test_detector_sees_the_yade_executables_listeners(tmp_path):
    script = tmp_path / "sleep.py"
    script.write_text("import time\ntime.sleep(20)\n")
    p = subprocess.Popen(["yade", "-n", "-x", str(script)], stdin=subprocess.DEVNULL,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         env={**os.environ, "OMP_NUM_THREADS": "1"})
    try:
        seen, _, _ = watch(p, until_exit=False, timeout=60)
        assert seen, "the yade executable is expected to listen (console/XMLRPC)"
    finally:
        p.kill()
        p.wait()


def test_runner_opens_no_listening_port(tmp_path):
    eng = YadeEngine()
    assert eng.unavailable() is None, eng.unavailable()
    out = tmp_path / "column"
    partial = tmp_path / "column.partial"
    cmd = eng.command(COLUMN, out, ["duration=0.03", "output_interval=0.005", "snapshot_times=[]"])
    p = subprocess.Popen(cmd, env=eng.env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True)
    seen, polls, after = watch(p, settle=partial.exists)
    err = p.stderr.read()
    assert p.wait() == 0, err[-2000:]
    assert after >= 5, f"only {after} polls while YADE was running ({polls} in all)"
    assert seen == set(), f"the runner listened on {sorted(seen)}"
