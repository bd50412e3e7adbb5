"""YADE 2023.02a (Debian) with stock contact laws, imported as a module: no network listeners."""
import os
import subprocess

from ..paths import PYTHON, REPO, YADE_PY
from .base import Engine, set_args

RUNNER = REPO / "yade_scripts" / "run_scene.py"


class YadeEngine(Engine):
    name = "yade"
    description = "YADE 2023.02a, stock contact laws, Python breakage hook"

    def env(self):
        env = dict(os.environ)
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
