"""What a run says about the test beyond the piston stress, from run output v1 alone.

Curves (one value per history row):
- k0_rev = rev_sxx / rev_syy: the REV's lateral stress ratio (K0 of an oedometer).
- k0_wall = sigma_side / sigma_v with sigma_side = (left_force + right_force) / 2 /
  (piston_y * thickness), the mean normal stress on the side walls over the packing's
  height, and sigma_v = piston_stress.
- floor_ratio = floor_force / piston_force: below 1 when the side walls carry part of the
  load by friction (the vault effect, Janssen 1895); the grains' weight adds m g / F_p.
- breakages: how many grains have broken up to the row.
Where the denominator is below 1 % of its largest value in the run the ratio is
undefined (NaN): a ratio of two near-zero window means is noise.

Scalars (`scalars`): each ratio's median over the loaded rows (piston stress at least
10 % of its largest value); the first breakage (time, displacement, the piston stress
just before it, the grain's id, its position as fractions of the box width and of the
packing's height); breakages and grains at the end; the final REV sigma_yy (mean over the
last 10 % of the rows); the largest piston stress.
"""
import math

import numpy as np
import pandas as pd

from . import align
from .runscene import scene_of

LOADED = 0.10       # rows whose piston stress is at least this fraction of its maximum
FLOOR = 0.01        # a ratio's denominator below this fraction of its maximum: NaN
TAIL = 0.10         # the final value: mean over this last fraction of the rows


def _ratio(num, den):
    num, den = np.asarray(num, float), np.asarray(den, float)
    scale = np.nanmax(np.abs(den)) if np.isfinite(den).any() else 0.0
    out = np.full(len(den), np.nan)
    ok = np.isfinite(num) & np.isfinite(den) & (np.abs(den) > FLOOR * scale) & (scale > 0)
    out[ok] = num[ok] / den[ok]
    return out


def thickness(run):
    scene, _ = scene_of(run)
    return float(scene["thickness"]) if scene is not None else float("nan")


def curves(run):
    """DataFrame: time, displacement and the derived curves, one row per history row."""
    h = run.history
    T = thickness(run)
    side = 0.5 * (h["left_force"] + h["right_force"]) / (h["piston_y"] * T)
    t = h["time"].to_numpy(float)
    tb = np.sort(run.breakage["time"].to_numpy(float)) if len(run.breakage) else np.zeros(0)
    return pd.DataFrame({
        "time": t,
        "displacement": align.displacement(run),
        "piston_stress": h["piston_stress"].to_numpy(float),
        "rev_syy": h["rev_syy"].to_numpy(float),
        "k0_rev": _ratio(h["rev_sxx"], h["rev_syy"]),
        "k0_wall": _ratio(side, h["piston_stress"]),
        "floor_ratio": _ratio(h["floor_force"], h["piston_force"]),
        "breakages": np.searchsorted(tb, t + 1e-12, side="right"),
    })


def _median(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(np.median(x)) if len(x) else float("nan")


def scalars(run):
    """The run's headline numbers (see the module docstring); NaN where undefined."""
    c = curves(run)
    ps = c["piston_stress"].to_numpy(float)
    pmax = float(np.nanmax(ps)) if np.isfinite(ps).any() else float("nan")
    loaded = np.isfinite(ps) & (ps >= LOADED * pmax) if pmax > 0 else np.zeros(len(ps), bool)
    tail = max(1, int(math.ceil(TAIL * len(c))))
    out = {
        "k0_rev": _median(c["k0_rev"][loaded]),
        "k0_wall": _median(c["k0_wall"][loaded]),
        "floor_ratio": _median(c["floor_ratio"][loaded]),
        "final_rev_syy": float(np.nanmean(c["rev_syy"].to_numpy(float)[-tail:]))
        if np.isfinite(c["rev_syy"]).any() else float("nan"),
        "max_piston_stress": pmax,
        "breakages": int(len(run.breakage)),
        "grains_end": int(run.history["grains"].iloc[-1]) if len(run.history) else 0,
    }
    out.update(first_break(run, c))
    return out


def cm_index(s1, s2, sigma_t, sigma_c):
    """The Coulomb-Mohr index of principal stresses s1 >= s2 (tension positive): >= 1
    fails (reference_solver/src/core/coulomb_mohr.hpp, piece by piece)."""
    if s2 >= 0:
        return s1 / sigma_t
    if s1 <= 0:
        return -s2 / sigma_c
    return s1 / sigma_t - s2 / sigma_c


def first_break(run, c=None):
    """Time, displacement, piston stress just before, id and place of the first breakage
    (of several on one step, the one with the largest Coulomb-Mohr index)."""
    c = curves(run) if c is None else c
    nan = float("nan")
    if not len(run.breakage):
        return {"first_break_time": nan, "first_break_displacement": nan,
                "first_break_stress": nan, "first_break_id": None, "first_break_ids": "",
                "first_break_x": nan, "first_break_y": nan}
    scene, _ = scene_of(run)
    first = run.breakage[run.breakage["time"] == run.breakage["time"].min()]
    if scene is not None and len(first) > 1:
        # several grains break on one step (an impact): the first is the most
        # overloaded one, not the lowest id
        idx = first.apply(lambda r: cm_index(r["s1"], r["s2"],
                                             float(scene["material.tensile_strength"]),
                                             float(scene["material.compressive_strength"])),
                          axis=1)
        first = first.assign(_idx=idx).sort_values(["_idx", "id"], ascending=[False, True])
    b = first.iloc[0]
    ids = " ".join(str(int(i)) for i in first["id"])
    t = float(b["time"])
    before = c["time"] <= t + 1e-12
    stress = float(np.nanmax(c["piston_stress"][before])) if before.any() else nan
    width = float(scene["box.width"]) if scene is not None else nan
    h = run.history
    k = int(np.searchsorted(h["time"].to_numpy(float), t - 1e-12))
    height = float(h["piston_y"].iloc[min(k, len(h) - 1)]) if "piston_y" in h else nan
    return {"first_break_time": t,
            "first_break_displacement": float(align.to_abscissa(run, "displacement", [t])[0]),
            "first_break_stress": stress, "first_break_id": int(b["id"]),
            "first_break_ids": ids,
            "first_break_x": float(b["x"]) / width, "first_break_y": float(b["y"]) / height}
