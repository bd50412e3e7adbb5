"""Curves of a run on a common abscissa: time, or piston displacement d = y0 - piston_y.

Two curves are compared only on the overlap of their abscissae, on a uniform grid with as
many points as the denser of the two has there (at least 2), by linear interpolation.
On displacement the abscissa is the running maximum of d (a piston that bounces back
does not fold the curve onto itself); on a plateau the last sample is kept.
"""
from dataclasses import dataclass

import numpy as np

from .runscene import piston_y0


class AlignError(Exception):
    """Two curves that cannot be put on a common grid (no overlap, no data)."""


@dataclass
class Curve:
    x: np.ndarray   # strictly increasing
    y: np.ndarray
    axis: str       # "time" or "displacement"
    label: str = ""

    def __len__(self):
        return len(self.x)


AXES = ("displacement", "time")
UNITS = {"time": "s", "displacement": "m"}


def displacement(run):
    """Piston displacement y0 - piston_y per history row (NaN without a piston)."""
    y0 = piston_y0(run)
    if y0 is None:
        return np.full(len(run.history), np.nan)
    return y0 - run.history["piston_y"].to_numpy(dtype=float)


def abscissa(run, axis):
    if axis == "time":
        return run.history["time"].to_numpy(dtype=float)
    if axis == "displacement":
        return displacement(run)
    raise ValueError(f"unknown axis {axis!r}")


def to_abscissa(run, axis, times):
    """Times (e.g. of breakages) mapped to the axis: displacement interpolated in time."""
    times = np.asarray(times, dtype=float)
    if axis == "time":
        return times
    t = run.history["time"].to_numpy(dtype=float)
    d = np.maximum.accumulate(np.nan_to_num(displacement(run), nan=-np.inf))
    ok = np.isfinite(d)
    if not ok.any():
        return np.full(times.shape, np.nan)
    return np.interp(times, t[ok], d[ok])


def curve(run, column, axis, label=""):
    """The column against the axis, NaN rows dropped, abscissa made strictly increasing."""
    return make_curve(abscissa(run, axis), run.history[column].to_numpy(dtype=float), axis,
                      label or column)


def make_curve(x, y, axis, label=""):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if axis == "displacement" and len(x):
        x = np.maximum.accumulate(x)
    keep = np.r_[np.diff(x) > 0, True] if len(x) else np.zeros(0, bool)
    return Curve(x[keep], y[keep], axis, label)


def common_grid(a, b, upto=None):
    """(grid, ya, yb) on the overlap of a and b (and x <= upto when given)."""
    for c in (a, b):
        if len(c) < 2:
            raise AlignError(f"{c.label or 'a curve'} has {len(c)} usable sample(s) on "
                             f"{c.axis}: nothing to compare")
    lo = max(a.x[0], b.x[0])
    hi = min(a.x[-1], b.x[-1])
    if upto is not None:
        hi = min(hi, upto)
    if not hi > lo:
        raise AlignError(f"no overlap on {a.axis}: {a.label} spans [{a.x[0]:.6g}, "
                         f"{a.x[-1]:.6g}], {b.label} [{b.x[0]:.6g}, {b.x[-1]:.6g}]"
                         + (f", window ends at {upto:.6g}" if upto is not None else ""))
    eps = 1e-9 * (hi - lo)  # samples that sit on an end up to round-off count
    n = max(2, np.count_nonzero((a.x >= lo - eps) & (a.x <= hi + eps)),
            np.count_nonzero((b.x >= lo - eps) & (b.x <= hi + eps)))
    grid = np.linspace(lo, hi, n)
    return grid, np.interp(grid, a.x, a.y), np.interp(grid, b.x, b.y)


def last_sample_before(c, x_break):
    """The largest abscissa of c strictly below x_break (None when there is none)."""
    before = c.x[c.x < x_break]
    return float(before[-1]) if len(before) else None
