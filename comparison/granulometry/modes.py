"""Fragmentation modes: which grains break, how, and under what load.

One row per breakage of breakage.csv:
- size: the broken grain's diameter, and d / d50 of the initial packing;
- generation (0: an initial grain);
- position: x / width and y / piston height at the time of the break;
- coordination: the grain's contacts (carrying a normal force) in the last snapshot at or
  before the break in which it is present (run output v1 keeps contacts only at
  snapshots; NaN when no snapshot has it);
- e1_to_load_deg: the acute angle between the break's e1 (the least compressive
  direction, along which the two a/2 fragments lie) and the load axis y; breakage.csv
  gives the s2 direction, e1 is perpendicular to it;
- stress: the piston stress (history) at the break, and the running maximum of the
  piston stress up to it (the count against stress uses that).
"""
import math

import numpy as np
import pandas as pd


def breaks(rd):
    b = rd.run.breakage.sort_values(["time", "id"]).reset_index(drop=True)
    h = rd.run.history
    t_hist = h["time"].to_numpy(float)
    ps = h["piston_stress"].to_numpy(float)
    ps_max = np.fmax.accumulate(np.where(np.isfinite(ps), ps, -np.inf))
    py = h["piston_y"].to_numpy(float)
    d50 = float(np.median(2 * rd.initial.grains["radius"])) if rd.initial else math.nan
    rows = []
    for _, r in b.iterrows():
        t = float(r["time"])
        k = int(np.clip(np.searchsorted(t_hist, t - 1e-12), 0, len(h) - 1))
        phi1 = float(r["angle"]) + 0.5 * math.pi        # e1 ⟂ s2
        rows.append({
            "time": t, "id": int(r["id"]), "generation": int(r["generation"]),
            "diameter": 2 * float(r["radius"]), "d_over_d50": 2 * float(r["radius"]) / d50,
            "x_rel": float(r["x"]) / rd.width,
            "y_rel": float(r["y"]) / py[k] if np.isfinite(py[k]) and py[k] > 0 else math.nan,
            "coordination": coordination(rd, int(r["id"]), t),
            "e1_to_load_deg": math.degrees(math.acos(min(1.0, abs(math.sin(phi1))))),
            "piston_stress": float(ps[k]), "piston_stress_max": float(ps_max[k]),
        })
    return pd.DataFrame(rows, columns=["time", "id", "generation", "diameter", "d_over_d50",
                                       "x_rel", "y_rel", "coordination", "e1_to_load_deg",
                                       "piston_stress", "piston_stress_max"])


def coordination(rd, gid, t):
    best = math.nan
    for s in rd.snaps:
        if s.time > t + 1e-12:
            break
        if (s.grains["id"] == gid).any():
            c = s.contacts
            best = int(((c["i"] == gid) | (c["j"] == gid)).sum())
    return best


def mean_coordination(snap):
    """Mean number of contacts per grain (walls included) at a snapshot."""
    c = snap.contacts
    n = len(snap.grains)
    return (2 * int(((c["i"] >= 0) & (c["j"] >= 0)).sum()) + int((c["j"] < 0).sum())) / n \
        if n else math.nan


def summary(rd, b=None):
    b = breaks(rd) if b is None else b
    z0 = mean_coordination(rd.initial) if rd.initial else math.nan
    d0 = 2 * rd.initial.grains["radius"].to_numpy(float) if rd.initial else np.zeros(0)
    if not len(b):
        return {"breakages": 0, "mean_break_d_over_d50": math.nan, "mean_break_coordination":
                math.nan, "initial_mean_coordination": z0, "mean_e1_to_load_deg": math.nan,
                "mean_break_y_rel": math.nan, "gen0_fraction": math.nan,
                "initial_grains_broken_fraction": 0.0}
    g0 = b[b["generation"] == 0]
    return {"breakages": len(b),
            "mean_break_d_over_d50": float(b["d_over_d50"].mean()),
            "mean_break_coordination": float(b["coordination"].mean()),
            "initial_mean_coordination": z0,
            "mean_e1_to_load_deg": float(b["e1_to_load_deg"].mean()),
            "mean_break_y_rel": float(b["y_rel"].mean()),
            "gen0_fraction": float((b["generation"] == 0).mean()),
            "initial_grains_broken_fraction": len(g0) / len(d0) if len(d0) else math.nan}


def count_vs_stress(b, grid):
    """Cumulative breakages against the running-maximum piston stress, on grid (Pa)."""
    s = np.sort(b["piston_stress_max"].to_numpy(float)) if len(b) else np.zeros(0)
    return np.searchsorted(s, np.asarray(grid, float), side="right")
