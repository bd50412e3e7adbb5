"""SIGINT, SIGTERM and SIGHUP during a run raise an exception (KeyboardInterrupt for
SIGINT, Interrupted otherwise) so that the run writer leaves DIR.partial with run.json
status "interrupted"; the engine then exits with 128 + the signal number."""
import contextlib
import signal

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Interrupted(BaseException):
    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise(signum, frame):
    raise Interrupted(signum)


def install():
    # SIGINT as well: Python keeps an ignored SIGINT ignored (a background job of a
    # non-interactive shell inherits SIG_IGN), and the run would go on to exit 0 where
    # dem2d, which installs its handlers unconditionally, stops.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, _raise)


def signal_of(exc):
    """The signal number an exception stands for, or None."""
    if isinstance(exc, Interrupted):
        return exc.signum
    if isinstance(exc, KeyboardInterrupt):
        return int(signal.SIGINT)
    return None


@contextlib.contextmanager
def deferred():
    """Holds the signals that arrive inside and raises the first on leaving. For YADE's
    import: an exception raised in a handler there unwinds through boost::python, which
    calls std::terminate (measured: SIGINT 1.5-2 s into a run aborted it, exit 134)."""
    got = []
    old = {s: signal.signal(s, lambda n, f: got.append(n)) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    if got:
        raise KeyboardInterrupt() if got[0] == signal.SIGINT else Interrupted(got[0])
