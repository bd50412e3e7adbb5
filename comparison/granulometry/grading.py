"""Grading curves, the fractal dimension of the sizes, and Hardin's breakage index in 2D.

- Grading curve F(d): the area fraction of the grains (π r², the 2D "mass") whose
  diameter is at most d, at a snapshot (area of the grains present then).
- Fractal dimension: N(> d) ∝ d^−D, fitted by maximum likelihood as a power law of pdf
  ∝ d^−D−1 truncated to the fit range [d_lo, d_hi], reported with D. `D`: every grain,
  from the smallest to the largest diameter present (the grading's own exponent: the
  powerlaw family gives its D back at t = 0; a narrow grading gives a meaningless
  number, often negative); `D_frag`: the fragments only (generation ≥ 1), from the
  smallest to the largest fragment (undefined with fewer than 5 fragments or one size).
- Relative breakage index (Hardin 1985, in 2D): with the area-fraction curves F0 (initial)
  and F (now) against log10 d, the potential B_p = ∫_{d_c}^{∞} (1 − F0) dlog d, the total
  breakage B_t = ∫_{d_c}^{∞} (F − F0) dlog d and B_r = B_t / B_p ∈ [0, 1]. Hardin's cutoff
  is the silt size (0.074 mm); here d_c is the smallest fragment the comminution can
  make: the a/11 fragment of a grain at the limit, d_c = 2 min_radius / 11 (any grain
  finer than d_c counts as fully broken).
"""
import math

import numpy as np
from scipy.optimize import minimize_scalar


def curve(d, at=None):
    """(d sorted, F(d)) or F evaluated at the diameters `at`."""
    d = np.sort(np.asarray(d, float))
    a = np.cumsum(d ** 2)
    F = a / a[-1]
    if at is None:
        return d, F
    idx = np.searchsorted(d, np.asarray(at, float), side="right")
    return np.where(idx > 0, F[np.maximum(idx - 1, 0)], 0.0)


def _nll(D, logd, lo, hi):
    # pdf on [lo, hi]: D d^(−D−1) / (lo^−D − hi^−D)
    if abs(D) < 1e-9:
        norm = math.log(hi / lo)
        return logd.sum() + len(logd) * math.log(norm)
    norm = (lo ** -D - hi ** -D) / D
    if norm <= 0:
        return math.inf
    return (D + 1) * logd.sum() + len(logd) * math.log(norm)


def fractal_dimension(d, lo=None, hi=None):
    """(D, d_lo, d_hi, n) of N(> d) ∝ d^−D over [d_lo, d_hi]."""
    d = np.asarray(d, float)
    lo = float(d.min()) if lo is None else lo
    hi = float(d.max()) if hi is None else hi
    s = d[(d >= lo) & (d <= hi)]
    if len(s) < 5 or hi <= lo * (1 + 1e-9):
        return math.nan, lo, hi, len(s)
    r = minimize_scalar(_nll, bounds=(-5.0, 10.0), args=(np.log(s), lo, hi), method="bounded",
                        options={"xatol": 1e-6})
    return float(r.x), lo, hi, len(s)


def hardin(d0, d, d_cut, n=400):
    """(B_r, B_t, B_p) of the current diameters d against the initial d0."""
    d0, d = np.asarray(d0, float), np.asarray(d, float)
    top = max(d0.max(), d.max())
    if not (d_cut > 0) or d_cut >= top:
        return math.nan, math.nan, math.nan
    grid = np.logspace(math.log10(d_cut), math.log10(top), n)
    lg = np.log10(grid)
    F0, F = curve(d0, grid), curve(d, grid)
    Bp = np.trapz(1.0 - F0, lg)
    Bt = np.trapz(np.clip(F - F0, 0.0, None), lg)
    return (Bt / Bp if Bp > 0 else math.nan), Bt, Bp


def d_cut(min_radius):
    return 2.0 * min_radius / 11.0


def of_snap(snap, initial, min_radius):
    d = 2.0 * snap.grains["radius"].to_numpy(float)
    d0 = 2.0 * initial.grains["radius"].to_numpy(float)
    D, lo, hi, n = fractal_dimension(d)
    frag = d[snap.grains["generation"].to_numpy(int) >= 1]
    Df, flo, fhi, fn = fractal_dimension(frag) if len(frag) >= 5 else (math.nan,) * 3 + (len(frag),)
    br, bt, bp = hardin(d0, d, d_cut(min_radius) if min_radius > 0 else 0.5 * d.min())
    return {"D": D, "D_fit_lo": lo, "D_fit_hi": hi, "D_fit_n": n, "D_frag": Df,
            "D_frag_lo": flo, "D_frag_hi": fhi, "D_frag_n": fn, "hardin_Br": br,
            "hardin_Bt": bt, "hardin_Bp": bp, "grains": len(d),
            "d50": float(np.interp(0.5, curve(d)[1], curve(d)[0]))}
