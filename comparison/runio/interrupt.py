"""SIGINT, SIGTERM and SIGHUP during a run raise an exception (KeyboardInterrupt for
SIGINT, Interrupted otherwise) so that the run writer leaves DIR.partial with run.json
status "interrupted"; the engine then exits with 128 + the signal number."""
import signal


class Interrupted(BaseException):
    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise(signum, frame):
    raise Interrupted(signum)


def install():
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, _raise)


def signal_of(exc):
    """The signal number an exception stands for, or None."""
    if isinstance(exc, Interrupted):
        return exc.signum
    if isinstance(exc, KeyboardInterrupt):
        return int(signal.SIGINT)
    return None
