"""`sensitivity`: the assumptions, one at a time, and what each does to the headline.

Every parameter the paper does not give is an assumption (README's table). From the
study scene's defaults, each is moved to the values of PARAMETERS (one at a time, the
others at their defaults) and both engines run where the parameter applies; the headline
outputs are the piston stress before the first breakage, the breakages at the end and
the final REV sigma_yy (quantities.py). A value that needs a different packing (the box
width) gets one from `dem2d pack` with the study's generator and seed, kept in
results/sensitivity/packings/. Quick mode: the first packing, 10 ms, one value a side
where two are listed first; full: every packing of the ensemble, the whole run.

Results: results/sensitivity/sensitivity.csv (one row per run), summary.csv (per
parameter, value and engine: the outputs and their change from the default) and the
README table between `<!-- sensitivity:begin -->` and `<!-- sensitivity:end -->`.
"""
import math
import subprocess
import sys
from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import ensemble, quantities, runner
from .paths import DEM2D, REPO
from .runio import RunFormatError, read_run
from .scene import load_scene

OUT = REPO / "results" / "sensitivity"
SCENE = "scenes/oedometer80.toml"
OUTPUTS = ("first_break_stress", "breakages", "final_rev_syy")


@dataclass
class Param:
    key: str                 # scene key (or a pseudo key, see `sets`)
    what: str                # README's name
    values: tuple            # alternatives to the default
    engines: tuple = ("reference", "yade")
    source: str = "ours"

    def sets(self, v):
        if self.key == "piston.control=velocity":
            return ["piston.control=velocity"]
        if self.key == "fragmentation.rebreak":
            return ["fragmentation.max_generation=1"]
        return [f"{self.key}={v!r}" if not isinstance(v, str) else f"{self.key}={v}"]


PARAMETERS = (
    Param("box.width", "box width", (0.07, 0.11)),
    Param("thickness", "thickness", (0.005, 0.02)),
    Param("duration", "duration", (0.03, 0.05)),
    Param("engine.reference.dt", "time step (reference)", (5e-6, 2e-5), ("reference",)),
    Param("engine.reference.tolerance", "solver tolerance (reference)", (1e-4,), ("reference",)),
    Param("engine.yade.dt_safety", "time step (YADE, fraction of critical)", (0.2, 0.5),
          ("yade",)),
    Param("piston.gap", "piston gap", (2e-4, 1e-3)),
    Param("piston.stiffness", "press stiffness", (3e5, 3e6)),
    Param("piston.mass", "piston mass", (1e-3, 0.1)),
    Param("piston.control=velocity", "kinematic piston (infinitely stiff press)", ("kinematic",)),
    Param("material.wall_friction", "wall friction", (0.0, 0.4)),
    Param("engine.yade.en", "restitution (YADE; reference e = 0)", (0.1, 0.5), ("yade",)),
    Param("material.tensile_strength", "tensile strength", (0.25e6, 1.0e6)),
    Param("fragmentation.mass", "mass rule", ("conserve",)),
    Param("fragmentation.min_radius", "comminution limit", (1e-3, 3e-3)),
    Param("fragmentation.rebreak", "fragments never break again", ("max_generation 1",)),
    Param("stress_window", "stress window", (5e-5, 2e-4)),
)


def _packing(scene, width, seed):
    """A packing of the study's generator in a box of another width (kept, reused)."""
    out = OUT / "packings" / f"w{width:g}_seed{seed}.grains.csv"
    if out.is_file():
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    n = len(scene.grains["radius"])
    r = scene.grains["radius"]
    n_w = int(round(n * width / scene["box.width"]))
    subprocess.run([str(DEM2D), "pack", "--n", str(n_w), "--radius", repr(float(min(r))),
                    "--radius-max", repr(float(max(r))), "--width", repr(width),
                    "--seed", str(seed), "--friction", repr(scene["material.friction"]),
                    "--dt", "1e-5", "--tolerance", "1e-5", "--max-iterations", "2000",
                    "--rest-speed", "1e-5", "--rest-steps", "1000", "--quiet",
                    "--out", str(out)], check=True)
    return out


def tasks(mode="quick", scene_path=SCENE):
    scene = load_scene(REPO / scene_path)
    members = ensemble.members(scene)[:1] if mode == "quick" else ensemble.members(scene)
    common = ["duration=0.01", "snapshot_times=[]"] if mode == "quick" else ["snapshot_times=[]"]
    out = []
    for seed, extra in members:
        tag = f"seed{seed}" if seed is not None else "run"
        for e in ("reference", "yade"):
            out.append(runner.Task(e, scene.path, tuple(extra + common),
                                   OUT / "runs" / tag / "default" / e,
                                   {"seed": seed, "param": "default", "value": "", "engine": e}))
        for p in PARAMETERS:
            values = p.values
            if mode == "quick" and p.key == "duration":
                continue                       # quick runs are cut at 10 ms anyway
            for v in values:
                sets = list(extra) + common + p.sets(v)
                if p.key == "box.width":
                    pk = _packing(scene, v, seed if seed is not None else 1)
                    sets = [s for s in sets if not s.startswith("grains.file=")] + \
                        [f"grains.file={pk}"]
                for e in p.engines:
                    out.append(runner.Task(e, scene.path, tuple(sets),
                                           OUT / "runs" / tag / f"{p.key}={v}" / e,
                                           {"seed": seed, "param": p.key, "value": str(v),
                                            "engine": e}))
    return out


def collect(ts):
    rows = []
    for t in ts:
        row = dict(t.tags)
        try:
            run = read_run(t.out, snapshots=False)
            row.update(status=run.status, message=run.meta.get("message", "")[:200],
                       wall_seconds=run.meta.get("wall_seconds"))
            row.update({k: v for k, v in quantities.scalars(run).items() if k in OUTPUTS})
        except RunFormatError as e:
            row.update(status="failed", message=str(e)[:200])
        rows.append(row)
    return pd.DataFrame(rows)


def summarise(df):
    """Per parameter, value and engine: mean outputs over the seeds and the change from
    the engine's default."""
    out = []
    for (param, value, engine), g in df.groupby(["param", "value", "engine"], sort=False):
        base = df[(df["param"] == "default") & (df["engine"] == engine)]
        row = {"param": param, "value": value, "engine": engine,
               "status": ",".join(sorted(set(g["status"])))}
        for q in OUTPUTS:
            v = g[q].astype(float).mean() if q in g else math.nan
            b = base[q].astype(float).mean() if q in base else math.nan
            row[q] = v
            row[f"{q}_change"] = (v - b) / abs(b) if b and math.isfinite(b) else math.nan
        out.append(row)
    return pd.DataFrame(out)


def _pct(v):
    if not isinstance(v, float) or not math.isfinite(v):
        return "—"
    if abs(v) > 10:                     # e.g. a jammed kinematic piston's force
        return f"> {'+' if v > 0 else '−'}1000 %"
    return f"{100 * v:+.0f} %"


def markdown(summ):
    lines = ["| assumption | value | engine | status | stress at first break | breakages | "
             "final REV σyy |", "|---|---|---|---|---|---|---|"]
    what = {p.key: p.what for p in PARAMETERS}
    for _, r in summ.iterrows():
        if r["param"] == "default":
            continue
        lines.append(f"| {what.get(r['param'], r['param'])} | {r['value']} | {r['engine']} | "
                     f"{r['status']} | {_pct(r['first_break_stress_change'])} | "
                     f"{_pct(r['breakages_change'])} | {_pct(r['final_rev_syy_change'])} |")
    return "\n".join(lines)


def main(mode="quick", jobs=2):
    ts = tasks(mode)
    runner.run(ts, jobs=jobs, desc=f"sensitivity ({mode})")
    df = collect(ts)
    OUT.mkdir(parents=True, exist_ok=True)
    df.to_csv(OUT / "sensitivity.csv", index=False)
    summ = summarise(df)
    summ.to_csv(OUT / "summary.csv", index=False)
    md = markdown(summ)
    print(md)
    from . import readme
    readme.put("sensitivity", md + (
        f"\n\nGenerated by `make sensitivity{' MODE=quick' if mode == 'quick' else ''}`"
        f": changes from the default run of the same engine; data: "
        f"`results/sensitivity/summary.csv`."))
    return 0 if (df["status"] != "failed").all() else 1
