"""reference_solver/build/dem2d: rigid discs, Moreau-Jean, Gauss-Seidel with the bipotential."""
import os
import subprocess

from ..paths import DEM2D
from .base import Engine, set_args


class ReferenceEngine(Engine):
    name = "reference"
    description = "dem2d (this repository): non-smooth contact dynamics, bipotential Gauss-Seidel"

    def unavailable(self):
        if not os.access(DEM2D, os.X_OK):
            return f"{DEM2D} is not built (make build)"
        return None

    def version(self):
        return subprocess.run([str(DEM2D), "--version"], capture_output=True, text=True,
                              check=True).stdout.strip()

    def fingerprint(self):
        return "dem2d sha256 " + self._files_sha([DEM2D])

    def command(self, scene, out, sets=()):
        return [str(DEM2D), "run", str(scene), "--out", str(out), *set_args(sets)]
