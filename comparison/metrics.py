"""Every comparison metric, defined once (README "Comparison metrics" documents them).

`a` is the run the others are measured against (the first argument of `diff`; the
study puts the reference engine there), `b` the other one, both sampled on one grid.
"""
import math

import numpy as np

from . import schema as sch
from .runscene import scene_of


ZERO = ("the first run's curve is identically zero in this window (e.g. the piston has "
        "not touched the packing yet): no relative difference")


class Undefined(Exception):
    """A metric that has no value for these runs; the message says why."""


def rel_l2(a, b):
    """||b - a||_2 / ||a||_2 on the common (uniform) grid: the RMS difference over the RMS of a."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    den = math.sqrt(float(np.sum(a * a)))
    num = math.sqrt(float(np.sum((b - a) ** 2)))
    if den == 0.0:
        raise Undefined(ZERO + (" (the other is too)" if num == 0.0 else ""))
    return num / den


def rel_linf(a, b):
    """max |b - a| / max |a| on the common grid: the worst difference over the peak of a."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    den = float(np.max(np.abs(a)))
    num = float(np.max(np.abs(b - a)))
    if den == 0.0:
        raise Undefined(ZERO + (" (the other is too)" if num == 0.0 else ""))
    return num / den


def breakage_times(run):
    """Times of the breakages, sorted (one per broken grain)."""
    return np.sort(run.breakage["time"].to_numpy(dtype=float))


def first_breakage(run):
    """Time of the first breakage, or None when the run has none."""
    t = breakage_times(run)
    return float(t[0]) if len(t) else None


def count_curve(break_x, grid):
    """N(x): how many breakages happened at abscissa <= x, for each x of the grid."""
    return np.searchsorted(np.sort(np.asarray(break_x, float)), grid, side="right")


def max_count_difference(break_a, break_b, grid):
    """max over the grid of |N_b(x) - N_a(x)|, and the abscissa where it is reached."""
    d = np.abs(count_curve(break_b, grid) - count_curve(break_a, grid))
    k = int(np.argmax(d))
    return int(d[k]), float(grid[k])


def pattern_area_fraction(name="apollonian12"):
    """Sum of the fragments' areas over the parent's (0.866391 for apollonian12)."""
    return sum(r * r for r, _, _ in sch.load().pattern(name))


def mass_balance(run):
    """Mass lost to fragmentation against what the pattern predicts.

    lost = mass(first row) - mass(last row) from history.csv.
    parents = sum over breakage.csv of the broken grains' masses rho*pi*r^2*T.
    expected = (1 - area fraction) * parents with fragmentation.mass = "area"
    (13.36 % per break for apollonian12), 0 with "conserve".
    fraction = lost / parents (NaN without breakage), rel_error = |lost - expected| / expected.
    """
    scene, note = scene_of(run)
    if scene is None:
        raise Undefined(f"cannot read the run's scene ({note})")
    if run.history.empty:
        raise Undefined("empty history")
    m = run.history["mass"].to_numpy(dtype=float)
    lost = float(m[0] - m[-1])
    rho, thick = scene["material.density"], scene["thickness"]
    r = run.breakage["radius"].to_numpy(dtype=float)
    parents = float(np.sum(rho * math.pi * r * r * thick))
    rule = scene.get("fragmentation.mass", "area")
    pattern = scene.get("fragmentation.pattern", "apollonian12")
    per_break = 1.0 - pattern_area_fraction(pattern) if rule == "area" else 0.0
    expected = per_break * parents
    scale = max(abs(expected), float(m[0]) * 1e-12)
    return {"initial": float(m[0]), "lost": lost, "parents": parents, "expected": expected,
            "fraction": lost / parents if parents > 0 else float("nan"),
            "expected_fraction": per_break, "rule": rule,
            "rel_error": abs(lost - expected) / scale if scale > 0 else 0.0,
            "breakages": int(len(r)), "note": note}


def failed_step_count(meta):
    """Total of run.json's failed_steps counts (a dict of kind -> count, or a number)."""
    fs = meta.get("failed_steps") or {}
    if isinstance(fs, dict):
        return int(sum(v for v in fs.values() if isinstance(v, (int, float))))
    return int(fs)
