"""P(f/<f>): the contact-force distribution and the two fits people compare with.

x = f / <f> over the grain-grain contacts of a snapshot (normal: fn; tangential: |ft|,
normalised by <|ft|>). Fits, by maximum likelihood on the sample (no histogram binning):
- below the mean, a power law P(x) ∝ x^−α on [x_lo, 1] (truncated, normalised on that
  range; α < 0 means P rises with x);
- above it, an exponential tail P(x) ∝ exp(−β x) for x > 1 (then x − 1 is exponential:
  β = 1 / mean(x − 1)).
Radjai et al. (1996) and Løvoll et al. (1999) report α ≈ 0–0.3 and β ≈ 1.4–1.8 in dense 2D
packings. The histogram (density of x on uniform bins) is for the figure. `pooled` fits a
run's snapshots together (after t = 0, each normalised by its own mean).
"""
import math

import numpy as np
from scipy.optimize import minimize_scalar

X_LO = 0.05          # the power law's lower end: smaller forces are mostly closing contacts
BINS = np.linspace(0.0, 6.0, 25)


def normalised(f):
    f = np.abs(np.asarray(f, float))
    f = f[np.isfinite(f)]
    m = f.mean() if len(f) else math.nan
    return f / m if len(f) and m > 0 else np.zeros(0)


def fit_tail(x):
    """(β, n): exponential tail above the mean."""
    t = x[x > 1.0] - 1.0
    if len(t) < 3 or t.mean() <= 0:
        return math.nan, len(t)
    return 1.0 / t.mean(), len(t)


def _powerlaw_nll(alpha, logx, lo):
    e = 1.0 - alpha
    norm = -math.log(lo) if abs(e) < 1e-9 else (1.0 - lo ** e) / e
    return alpha * logx.sum() + len(logx) * math.log(norm)


def fit_power(x, lo=X_LO):
    """(α, n): power law below the mean, on [lo, 1]."""
    s = x[(x >= lo) & (x <= 1.0)]
    if len(s) < 3:
        return math.nan, len(s)
    logx = np.log(s)
    r = minimize_scalar(_powerlaw_nll, bounds=(-10.0, 10.0), args=(logx, lo), method="bounded",
                        options={"xatol": 1e-6})
    return float(r.x), len(s)


def histogram(x, bins=BINS):
    if not len(x):
        return np.full(len(bins) - 1, np.nan)
    h, _ = np.histogram(x, bins=bins)
    return h / (len(x) * np.diff(bins))


def stats(fn, ft):
    """The fitted constants of one snapshot's normal and tangential forces."""
    out = {}
    for name, f in (("n", fn), ("t", ft)):
        x = normalised(f)
        beta, nb = fit_tail(x)
        alpha, na = fit_power(x)
        out.update({f"beta_{name}": beta, f"alpha_{name}": alpha, f"tail_count_{name}": nb,
                    f"below_count_{name}": na, f"contacts_{name}": len(x)})
    return out


def of_snap(snap):
    c = snap.grain_contacts
    return stats(c["fn"].to_numpy(float), c["ft"].to_numpy(float))


def histograms_of_snap(snap):
    c = snap.grain_contacts
    return {"n": histogram(normalised(c["fn"])), "t": histogram(normalised(c["ft"]))}


def pooled(samples, snapshots=None):
    """The fits and the histogram of x pooled over the given snapshots of one run (each
    snapshot normalised by its own mean first, as in `samples`): {component: (stats, hist)}.
    A single snapshot of an 80-grain box has ~100 contacts; pooling a run's loaded
    snapshots gives the fits a few hundred."""
    out = {}
    s = samples if snapshots is None else samples[samples["snapshot"].isin(list(snapshots))]
    for comp in ("n", "t"):
        x = s.loc[s["component"] == comp, "x"].to_numpy(float)
        beta, nb = fit_tail(x)
        alpha, na = fit_power(x)
        out[comp] = ({"beta": beta, "alpha": alpha, "tail_count": nb, "below_count": na,
                      "contacts": len(x)}, histogram(x))
    return out
