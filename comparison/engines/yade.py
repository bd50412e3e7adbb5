"""YADE 2023.02a (Debian) with stock contact laws, imported as a module: no network listeners."""
import os
import subprocess

from ..paths import PYTHON, REPO, YADE_PY
from .base import Engine, set_args

RUNNER = REPO / "yade_scripts" / "run_scene.py"


class YadeEngine(Engine):
    name = "yade"
    description = "YADE 2023.02a, stock contact laws, Python breakage hook"
    color = "#d1495b"
    regression_tolerance = (1e-6, 1e3, (
        "YADE single-threaded (threads = 1, OMP_NUM_THREADS=1) is bit-identical run to run, "
        "so the curves are reproducible; rel 1e-6 (abs floors 1e3 x the reference's) allows "
        "for a rebuilt numpy/libm (SIMD sums in the Python stress and breakage hook) on the "
        "soft-contact forces, whose fast elastic oscillation amplifies round-off; counts are "
        "exact."))

    def accuracy(self, scene):
        return 1e-2, ("soft contacts (kn = E r): overlaps and elastic transients give an "
                      "error of about 1 % at the default stiffness")

    def unstable_advice(self, knob):
        return f"lower engine.yade.dt_safety (now {knob('dt_safety')}) or the stiffness"

    def env(self):
        env = super().env()
        # Module mode opens no console/XMLRPC ports; one thread keeps runs bit-reproducible.
        env["PYTHONPATH"] = os.pathsep.join([YADE_PY, str(REPO)])
        env.setdefault("OMP_NUM_THREADS", "1")
        return env

    def unavailable(self):
        if not os.path.isdir(os.path.join(YADE_PY, "yade")):
            return f"YADE is not installed ({YADE_PY}/yade missing: apt-get install yade)"
        if not RUNNER.is_file():
            return f"{RUNNER} is missing"
        return None

    def version(self):
        p = subprocess.run([PYTHON, str(RUNNER), "--version"], env=self.env(),
                           capture_output=True, text=True, check=True)
        return p.stdout.strip()

    def fingerprint(self):
        # the scripts and the run output writer they import; YADE's own version
        code = list((REPO / "yade_scripts").glob("*.py")) + \
            list((REPO / "comparison" / "runio").glob("*.py"))
        return "yade " + self._files_sha(code) + " " + self._yade_version()

    def _yade_version(self):
        return _version_cached(self)

    def command(self, scene, out, sets=()):
        return [PYTHON, str(RUNNER), str(scene), "--out", str(out), *set_args(sets)]


def _version_cached(eng, _cache={}):
    if "v" not in _cache:
        _cache["v"] = eng.version()
    return _cache["v"]
