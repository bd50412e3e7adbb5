"""Power-law fit y = c x^s by least squares on log10 (scaling exponents)."""
import math

import numpy as np


def power_law(x, y):
    """(slope s, prefactor c, r2, n) of log10 y = log10 c + s log10 x over finite positive
    points; slope nan with fewer than two points."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    x, y = x[ok], y[ok]
    if len(x) < 2 or np.ptp(np.log10(x)) == 0:
        return math.nan, math.nan, math.nan, int(len(x))
    lx, ly = np.log10(x), np.log10(y)
    s, b = np.polyfit(lx, ly, 1)
    pred = b + s * lx
    ss = float(np.sum((ly - ly.mean()) ** 2))
    r2 = 1.0 - float(np.sum((ly - pred) ** 2)) / ss if ss > 0 else 1.0
    return float(s), float(10 ** b), r2, int(len(x))
