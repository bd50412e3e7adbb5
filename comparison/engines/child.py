"""Running an engine as a child process that never outlives, nor is killed before, its run.

The child dies with its parent (PR_SET_PDEATHSIG: no orphan renaming a folder after the
caller was stopped). SIGTERM and SIGHUP sent to this process are forwarded to the child
(main thread only); Ctrl-C (SIGINT, which the terminal also sends to the child) and a
timeout send SIGINT and wait up to GRACE seconds for the engine to leave DIR.partial with
run.json status "interrupted" before it is killed.
"""
import signal
import subprocess
import threading
import time

GRACE = 30.0


def die_with_parent():
    try:
        import ctypes
        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG
    except OSError:
        pass


def _stop(p, sig):
    if p.poll() is None:
        p.send_signal(sig)
    try:
        return p.communicate(timeout=GRACE)[1]
    except subprocess.TimeoutExpired:
        p.kill()
        return p.communicate()[1]


def _wait(p, timeout, on_tick, every=0.5):
    """p.communicate(timeout), calling on_tick() every `every` seconds meanwhile."""
    if on_tick is None:
        return p.communicate(timeout=timeout)[1]
    t_end = None if timeout is None else time.monotonic() + timeout
    while True:
        step = every if t_end is None else max(0.0, min(every, t_end - time.monotonic()))
        try:
            return p.communicate(timeout=step)[1]
        except subprocess.TimeoutExpired:
            if t_end is not None and time.monotonic() >= t_end:
                raise subprocess.TimeoutExpired(p.args, timeout) from None
            on_tick()


def run(argv, env, timeout=None, stdout=None, on_tick=None):
    """(returncode, stderr text, note); raises KeyboardInterrupt after the child has ended,
    OSError when it cannot start. note is "" or says why the child was stopped. on_tick
    is called about twice a second while the child runs (progress)."""
    p = subprocess.Popen(argv, env=env, stdout=stdout, stderr=subprocess.PIPE, text=True,
                         preexec_fn=die_with_parent)
    old = {}
    if threading.current_thread() is threading.main_thread():
        for s in (signal.SIGTERM, signal.SIGHUP):
            old[s] = signal.signal(s, lambda sig, frame: p.poll() is None and p.send_signal(sig))
    try:
        try:
            err = _wait(p, timeout, on_tick)
            return p.returncode, err, ""
        except subprocess.TimeoutExpired:
            err = _stop(p, signal.SIGINT)
            return p.returncode, err, f"timeout after {timeout:.0f} s"
        except KeyboardInterrupt:
            err = _stop(p, signal.SIGINT)
            if err:
                print(err, end="", flush=True, file=__import__("sys").stderr)
            raise
    finally:
        for s, h in old.items():
            signal.signal(s, h)
