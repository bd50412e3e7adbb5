"""The one interface every engine plug-in implements: run a scene into a folder, say its version."""
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from . import child


@dataclass
class RunResult:
    engine: str
    out: Path
    returncode: int
    stderr: str
    wall_seconds: float

    @property
    def bad_input(self):
        return self.returncode == 2


class Engine:
    """A plug-in: subclasses set `name` and implement `command`, `version`, `unavailable`."""

    name = ""
    description = ""
    color = "#555555"     # its line on every chart
    # Stored curves (regression.py): (relative tolerance, scale of the absolute floors, why).
    regression_tolerance = (1e-6, 1e3, "engine without a stated determinism: rel 1e-6")

    def accuracy(self, scene):
        """(relative tolerance, why) it can claim on a smooth analytic answer (verify.py);
        `scene` is the loaded scene or None."""
        return 5e-2, "engine without a stated accuracy: 5 %"

    def unstable_advice(self, knob):
        """What the report advises after a blow-up; knob(key) reads the run's parameter."""
        return "lower the time step"

    def unavailable(self):
        """None when the engine can run here, else why not (one line)."""
        raise NotImplementedError

    def version(self):
        raise NotImplementedError

    def command(self, scene, out, sets=()):
        """The argv that runs `scene` into `out` with `--set` overrides."""
        raise NotImplementedError

    def env(self):
        env = dict(os.environ)
        env["RUN_PROGRESS"] = "0"    # an engine's own progress off: the runner draws one
        return env

    def fingerprint(self):
        """A string that changes whenever the engine's code does (the runner re-runs a
        finished folder whose fingerprint differs)."""
        raise NotImplementedError

    @staticmethod
    def _files_sha(paths):
        import hashlib
        h = hashlib.sha256()
        for p in sorted(paths):
            h.update(str(p.name).encode())
            h.update(p.read_bytes())
        return h.hexdigest()

    def run(self, scene, out, sets=(), timeout=None, quiet=False, progress=None):
        """Runs the engine (child.py: signals are forwarded, the engine is never killed
        before it could leave DIR.partial); a timeout ends it like Ctrl-C. progress: a
        progress.RunProgress fed while it runs and closed at the end."""
        t0 = time.perf_counter()
        rc = None
        try:
            rc, err, note = child.run(self.command(Path(scene), Path(out), sets), self.env(),
                                      timeout, subprocess.DEVNULL if quiet else None,
                                      on_tick=progress.tick if progress else None)
        finally:
            if progress:
                progress.close(rc)
        err = (note + "\n" if note else "") + (err or "")
        if not quiet and err:
            print(err, end="", flush=True, file=sys.stderr)
        return RunResult(self.name, Path(out), rc, err, time.perf_counter() - t0)


def set_args(sets):
    return [a for s in sets for a in ("--set", s)]
