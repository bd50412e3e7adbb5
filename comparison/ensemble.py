"""A scene's ensemble of packings: the runs it stands for, and statistics over them.

A scene with `[ensemble] grains = "...{seed}...", seeds = [...]` is run once per seed,
`grains.file` replaced (engines read only grains.file); a scene without one is its own
ensemble of one ("seed" None). Runs live in results/<scene>/seed<k>/<engine>/ (without an
ensemble: results/<scene>/<engine>/).
"""
import math
from pathlib import Path

import numpy as np
import pandas as pd

from . import quantities
from .runio import RunFormatError, read_run

QUANTITIES = ("first_break_time", "first_break_stress", "first_break_y", "breakages",
              "final_rev_syy", "max_piston_stress", "k0_rev", "k0_wall", "floor_ratio")
DESCRIBE = {
    "first_break_time": ("first breakage", "s"),
    "first_break_stress": ("piston stress before the first breakage", "Pa"),
    "first_break_y": ("height of the first broken grain / packing height", ""),
    "breakages": ("breakages at the end", ""),
    "final_rev_syy": ("final REV σyy", "Pa"),
    "max_piston_stress": ("largest piston stress", "Pa"),
    "k0_rev": ("K0 in the REV (σxx/σyy)", ""),
    "k0_wall": ("K0 on the walls (side / piston)", ""),
    "floor_ratio": ("floor / piston force (vault effect)", ""),
}


def members(scene):
    """[(seed or None, overrides)]: one entry per packing of the ensemble."""
    if not scene.has("ensemble"):
        return [(None, [])]
    pat = scene["ensemble.grains"]
    return [(int(s), [f"grains.file={pat.replace('{seed}', str(int(s)))}"])
            for s in scene["ensemble.seeds"]]


def member_dir(res_dir, seed):
    return Path(res_dir) if seed is None else Path(res_dir) / f"seed{seed}"


def collect(scene, res_dir, engines):
    """DataFrame: one row per (seed, engine) run found, with its scalars and status."""
    rows = []
    for seed, _ in members(scene):
        for e in engines:
            d = member_dir(res_dir, seed) / e
            row = {"seed": seed, "engine": e, "run": str(d)}
            try:
                run = read_run(d, snapshots=False)
            except RunFormatError as err:
                row.update(status="missing", message=str(err))
                rows.append(row)
                continue
            row.update(status=run.status, message=run.meta.get("message", ""),
                       wall_seconds=run.meta.get("wall_seconds"))
            row.update(quantities.scalars(run))
            rows.append(row)
    return pd.DataFrame(rows)


def summary(df):
    """Per engine and quantity: mean, standard deviation, min, max and n over the seeds
    (finished runs only); and per quantity the relative difference of each other
    engine's mean from the first engine's."""
    out = []
    ok = df[df["status"].isin(["ok"])] if "status" in df else df
    engines = list(dict.fromkeys(df["engine"])) if len(df) else []
    for q in QUANTITIES:
        if q not in ok:
            continue
        base = None
        for e in engines:
            v = ok.loc[ok["engine"] == e, q].astype(float).to_numpy()
            v = v[np.isfinite(v)]
            mean = float(np.mean(v)) if len(v) else math.nan
            row = {"quantity": q, "engine": e, "n": int(len(v)), "mean": mean,
                   "std": float(np.std(v, ddof=1)) if len(v) > 1 else math.nan,
                   "min": float(np.min(v)) if len(v) else math.nan,
                   "max": float(np.max(v)) if len(v) else math.nan}
            if base is None:
                base = mean
                row["rel_diff"] = 0.0 if math.isfinite(mean) else math.nan
            else:
                row["rel_diff"] = (mean - base) / abs(base) if base and math.isfinite(base) \
                    else math.nan
            out.append(row)
    return pd.DataFrame(out)


def write(scene, res_dir, engines):
    """results/<scene>/ensemble_runs.csv and ensemble_summary.csv; returns both frames."""
    df = collect(scene, res_dir, engines)
    s = summary(df)
    res_dir = Path(res_dir)
    res_dir.mkdir(parents=True, exist_ok=True)
    df.to_csv(res_dir / "ensemble_runs.csv", index=False)
    s.to_csv(res_dir / "ensemble_summary.csv", index=False)
    return df, s
