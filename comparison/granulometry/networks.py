"""Strong and weak networks, and the fabric anisotropy of each.

Over the grain-grain contacts of a snapshot, strong: fn > <fn>, weak: the others.
- fraction: the share of contacts in each;
- stress shares: the networks' stress tensors σ^k = (1/A) Σ_{c∈k} f_c ⊗ l_c (l the branch
  vector centre to centre, f the force on j); `p_share_strong` = p^s / p with p = −tr σ / 2
  (compression positive), `q_share_strong` = q^s / q with q = (σ1 − σ2) / 2 of each tensor;
  these shares do not depend on the area A;
- fabric: E(θ) = (1 + a cos 2(θ − θ_a)) / 2π of the contact normals' orientations θ (mod π).
  The least-squares fit of that form on a histogram with uniform bins is the first Fourier
  mode, i.e. the fabric tensor F = <n ⊗ n>: a = 2 √((F_xx − F_yy)² + 4 F_xy²),
  θ_a = ½ atan2(2 F_xy, F_xx − F_yy) (the major principal direction, in (−π/2, π/2]).
  `theta_a` is reported as the angle from the vertical load axis, in degrees, in [0, 90].
"""
import math

import numpy as np

from .snapshot import branch_vectors


def fabric(nx, ny):
    """(a, θ_a in rad) of unit normals."""
    nx, ny = np.asarray(nx, float), np.asarray(ny, float)
    if not len(nx):
        return math.nan, math.nan
    fxx, fyy, fxy = np.mean(nx * nx), np.mean(ny * ny), np.mean(nx * ny)
    a = 2.0 * math.hypot(fxx - fyy, 2.0 * fxy)
    return a, 0.5 * math.atan2(2.0 * fxy, fxx - fyy)


def angle_to_vertical(theta):
    """Acute angle (degrees) between the direction θ (rad, from x) and the y axis."""
    return math.degrees(math.acos(min(1.0, abs(math.sin(theta))))) if math.isfinite(theta) \
        else math.nan


def _pq(s):
    if not np.isfinite(s).all():
        return math.nan, math.nan
    sym = 0.5 * (s + s.T)
    p = -0.5 * np.trace(sym)
    q = 0.5 * math.hypot(sym[0, 0] - sym[1, 1], 2.0 * sym[0, 1])
    return p, q


def tensor(fx, fy, lx, ly):
    return np.array([[np.sum(fx * lx), np.sum(fx * ly)], [np.sum(fy * lx), np.sum(fy * ly)]])


def stats(fn, ft, nx, ny, lx, ly):
    """Networks of contacts given their forces, normals and branch vectors."""
    fn, ft, nx, ny, lx, ly = (np.asarray(v, float) for v in (fn, ft, nx, ny, lx, ly))
    out = {}
    if not len(fn):
        return {k: math.nan for k in ("strong_fraction", "p_share_strong", "q_share_strong",
                                      "a_all", "a_strong", "a_weak", "theta_a_all",
                                      "theta_a_strong", "theta_a_weak")}
    # f is the force on j (fn n + ft t, t = (−ny, nx)) and l runs from i to j, so
    # Σ f ⊗ l is compression-positive; −Σ f ⊗ l / A is the Cauchy stress (tension positive).
    fx = fn * nx - ft * ny
    fy = fn * ny + ft * nx
    strong = fn > fn.mean()
    tot = tensor(fx, fy, lx, ly)
    st = tensor(fx[strong], fy[strong], lx[strong], ly[strong])
    p, q = _pq(-tot)
    ps, qs = _pq(-st)
    out["strong_fraction"] = float(strong.mean())
    out["p_share_strong"] = ps / p if p else math.nan
    out["q_share_strong"] = qs / q if q else math.nan
    for name, m in (("all", np.ones(len(fn), bool)), ("strong", strong), ("weak", ~strong)):
        a, th = fabric(nx[m], ny[m])
        out[f"a_{name}"] = a
        out[f"theta_a_{name}"] = angle_to_vertical(th)
    return out


def of_snap(snap):
    c = snap.contacts
    lx, ly = branch_vectors(snap)
    gg = ((c["i"] >= 0) & (c["j"] >= 0)).to_numpy()
    return stats(c["fn"].to_numpy(float)[gg], c["ft"].to_numpy(float)[gg],
                 c["nx"].to_numpy(float)[gg], c["ny"].to_numpy(float)[gg], lx[gg], ly[gg])


ORIENT_BINS = np.linspace(0.0, math.pi, 19)


def orientation_histogram(snap, strong=None):
    """2π E(θ) on [0, π) (1 for an isotropic fabric, 1 + a cos 2(θ − θ_a) for the fit's form);
    strong=True/False: only the strong/weak network."""
    c = snap.grain_contacts
    th = np.mod(np.arctan2(c["ny"].to_numpy(float), c["nx"].to_numpy(float)), math.pi)
    if strong is not None:
        m = c["fn"].to_numpy(float) > c["fn"].mean()
        th = th[m] if strong else th[~m]
    if not len(th):
        return np.full(len(ORIENT_BINS) - 1, np.nan)
    h, _ = np.histogram(th, bins=ORIENT_BINS)
    return h / (len(th) * np.diff(ORIENT_BINS)) * math.pi
