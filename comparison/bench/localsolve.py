"""`dem2d local-solve` and `dem2d run --dump-problem` from Python."""
import re
import subprocess
from pathlib import Path

import pandas as pd

from ..paths import DEM2D

LINE = re.compile(r": (\d+) contacts, (\d+) Gauss-Seidel sweeps, ([0-9.eE+-]+) s, residual "
                  r"([0-9.eE+-]+|nan|inf|-nan)")


def solve(problem, tolerance=1e-4, max_iterations=10000, gamma=None, local_iterations=None,
          out=None, timeout=600, anderson=None):
    """dict(contacts, sweeps, seconds, residual, converged, diverged, returncode, r, u).
    Plain Gauss-Seidel unless `anderson` (a memory, as engine.reference.anderson_memory)."""
    argv = [str(DEM2D), "local-solve", str(problem), "--tolerance", repr(tolerance),
            "--max-iterations", str(max_iterations)]
    if gamma is not None:
        argv += ["--gamma", repr(gamma)]
    if local_iterations is not None:
        argv += ["--local-iterations", str(local_iterations)]
    if anderson is not None:
        argv += ["--anderson", str(anderson)]
    if out is not None:
        argv += ["--out", str(out)]
    p = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
    m = LINE.search(p.stdout)
    res = {"returncode": p.returncode, "converged": p.returncode == 0,
           "diverged": "DIVERGED" in p.stdout, "message": (p.stdout + p.stderr).strip()[-300:]}
    if m:
        res.update(contacts=int(m[1]), sweeps=int(m[2]), seconds=float(m[3]),
                   residual=float(m[4]))
    if out is not None and Path(out).is_file():
        d = pd.read_csv(out)
        res["r"] = d[["rn", "rt"]].to_numpy().ravel()
        res["u"] = d[["un", "ut"]].to_numpy().ravel()
    return res


def dump(scene, sets, steps, where, timeout=1800):
    """Runs the scene and dumps the local problems of `steps`; returns {step: path}."""
    where = Path(where)
    where.mkdir(parents=True, exist_ok=True)
    out = where / "run"
    from ..freshdir import fresh
    fresh(out)
    argv = [str(DEM2D), "run", str(scene), "--out", str(out)]
    for s in sets:
        argv += ["--set", s]
    argv += ["--dump-problem", ",".join(str(s) for s in steps), str(where)]
    p = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
    found = {s: where / f"step{s}.fc2d.dat" for s in steps if (where / f"step{s}.fc2d.dat").is_file()}
    if not found:
        raise RuntimeError(f"dem2d run --dump-problem wrote nothing (exit {p.returncode}): "
                           f"{p.stderr.strip()[-300:]}")
    return found
