"""reference_solver/build/dem2d: rigid discs, Moreau-Jean, Gauss-Seidel with the bipotential."""
import os
import subprocess

from ..paths import DEM2D
from .base import Engine, set_args


class ReferenceEngine(Engine):
    name = "reference"
    description = "dem2d (this repository): non-smooth contact dynamics, bipotential Gauss-Seidel"
    color = "#1f4e9c"
    regression_tolerance = (1e-9, 1.0, (
        "dem2d is deterministic (one thread, fixed contact order; two runs are byte-identical): "
        "any change beyond round-off is a change of the code or the scene. rel 1e-9 only "
        "leaves room for a different but valid floating-point contraction by the compiler; "
        "counts are exact."))

    def accuracy(self, scene):
        from .. import schema as sch
        tol = scene.get("engine.reference.tolerance") if scene is not None else None
        tol = tol if tol is not None else sch.load().keys["engine.reference.tolerance"].default
        return tol, (f"rigid contacts: exact up to the Gauss-Seidel tolerance "
                     f"(engine.reference.tolerance = {tol:g})")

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
