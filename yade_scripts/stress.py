"""Grain stress as README.md defines it, and the REV average, vectorised with numpy.

For a disc p of radius r, mass m, inertia I = m r^2/2, thickness T (README, eq. 4):

    V_p sigma_p = sum_c b_c (x) f_c - (m r^2/4) [[0, alpha], [-alpha, 0]] + (m r^2/4) omega^2 1

with (b (x) f)_ij = b_i f_j, b the branch vector centre -> contact point, f the force on
the grain, V_p = pi r^2 T, alpha = sum_c (b_c x f_c) / I and omega the angular velocity.
In YADE the contact point is the one of the step's contact geometry and the centre the
one at the end of the step (the same convention as YADE's bodyStressTensors, so the
breakage hook's fast path and this module agree to round-off).

Contacts enter as "ends": a grain-grain contact has two ends (one per grain, the force on
that grain), a grain-wall contact one. Every function works on whole arrays: no Python
loop over grains or contacts.
"""
import math

import numpy as np


def contact_ends(row1, row2, cp, f2):
    """Ends of contacts between bodies with grain rows row1, row2 (-1: a wall).

    cp (m, 2) contact points, f2 (m, 2) the force on body 2 (YADE's convention: body 1
    gets -f2). Returns (rows, points, forces) of the grain ends only.
    """
    row1, row2 = np.asarray(row1, dtype=np.int64), np.asarray(row2, dtype=np.int64)
    cp, f2 = np.asarray(cp, dtype=float).reshape(-1, 2), np.asarray(f2, dtype=float).reshape(-1, 2)
    k1, k2 = row1 >= 0, row2 >= 0
    rows = np.concatenate([row1[k1], row2[k2]])
    points = np.concatenate([cp[k1], cp[k2]])
    forces = np.concatenate([-f2[k1], f2[k2]])
    return rows, points, forces


def branch_sums(n, rows, points, forces, pos):
    """M (n, 2, 2) = sum over each grain's contact ends of b (x) f, b = point - centre."""
    rows = np.asarray(rows, dtype=np.int64)
    M = np.zeros((n, 2, 2))
    if len(rows) == 0:
        return M
    b = np.asarray(points, dtype=float) - np.asarray(pos, dtype=float)[rows]
    f = np.asarray(forces, dtype=float)
    for i in range(2):
        for j in range(2):
            M[:, i, j] = np.bincount(rows, weights=b[:, i] * f[:, j], minlength=n)
    return M


def grain_stress(M, radius, mass, omega, thickness):
    """(sxx, syy, sxy, asym) from the branch sums M: README's eq. 4 with the alpha and
    omega^2 terms. asym = sigma_xy - sigma_yx after the alpha term (round-off only)."""
    r = np.asarray(radius, dtype=float)
    m = np.asarray(mass, dtype=float)
    w = np.asarray(omega, dtype=float)
    V = math.pi * r * r * thickness
    inertia = 0.5 * m * r * r
    torque = M[:, 0, 1] - M[:, 1, 0]                     # sum of b x f (z component)
    alpha = np.divide(torque, inertia, out=np.zeros_like(torque), where=inertia > 0)
    q = 0.25 * m * r * r
    sxx = (M[:, 0, 0] + q * w * w) / V
    syy = (M[:, 1, 1] + q * w * w) / V
    sxy = (M[:, 0, 1] - q * alpha) / V
    syx = (M[:, 1, 0] + q * alpha) / V
    return sxx, syy, sxy, sxy - syx


def stress_from_contacts(pos, radius, mass, omega, thickness, rows, points, forces):
    """Per-grain (sxx, syy, sxy) straight from contact ends (the definition)."""
    M = branch_sums(len(radius), rows, points, forces, pos)
    sxx, syy, sxy, _ = grain_stress(M, radius, mass, omega, thickness)
    return sxx, syy, sxy


def stress_from_lw(a, d, offsum, radius, mass, omega, thickness):
    """The same stress from YADE's bodyStressTensors() entries (sum f (x) b / (4/3 pi r^3)):
    a = [0,0], d = [1,1], offsum = [0,1] + [1,0]. The alpha term removes exactly the
    antisymmetric part, so sigma = (4 r / 3 T) sym(LW) + m omega^2 / (4 pi T) 1."""
    r = np.asarray(radius, dtype=float)
    c = 4.0 * r / (3.0 * thickness)
    q = np.asarray(mass, dtype=float) * np.asarray(omega, dtype=float) ** 2 / (4 * math.pi * thickness)
    return c * np.asarray(a) + q, c * np.asarray(d) + q, 0.5 * c * np.asarray(offsum)


def atan2(y, x):
    """np.arctan2 through the C library's atan2 (math.atan2), element by element. numpy
    built with AVX-512 dispatch (Debian's 1.24) computes sin, cos and arctan2 of float64
    with its own SIMD code on an AVX-512 processor, which rounds differently from the C
    library numpy uses elsewhere: a last-bit change of a fragment's angle changes the
    whole trajectory (oedometer80's stored YADE curve failed on a Xeon with AVX-512 and
    passed with NPY_DISABLE_CPU_FEATURES=AVX512_SKX)."""
    y, x = np.broadcast_arrays(np.asarray(y, dtype=float), np.asarray(x, dtype=float))
    return np.array([math.atan2(a, b) for a, b in zip(y.ravel(), x.ravel())],
                    dtype=float).reshape(y.shape)


def principal(sxx, syy, sxy):
    """(s1, s2, phi1): s1 >= s2 and phi1 = atan2(2 sxy, sxx - syy)/2 wrapped to (-pi/2, pi/2],
    the direction of s1 (README's convention)."""
    sxx, syy, sxy = (np.asarray(v, dtype=float) for v in (sxx, syy, sxy))
    mean = 0.5 * (sxx + syy)
    rad = np.hypot(0.5 * (sxx - syy), sxy)
    phi1 = 0.5 * atan2(2.0 * sxy + 0.0, sxx - syy)   # + 0.0 turns -0.0 into +0.0
    phi1 = np.where(phi1 <= -0.5 * math.pi, phi1 + math.pi, phi1)
    return mean + rad, mean - rad, phi1


def s2_angle(phi1):
    """Angle of the s2 (most compressive) direction, in (-pi/2, pi/2]."""
    phi1 = np.asarray(phi1, dtype=float)
    return np.where(phi1 > 0, phi1 - 0.5 * math.pi, phi1 + 0.5 * math.pi)


def rev_band(lo, hi, y_top, y_floor=0.0):
    """(y_lo, y_hi) of the REV band: fractions lo, hi of the height floor..top."""
    h = y_top - y_floor
    return y_floor + lo * h, y_floor + hi * h


def rev_stress(y, radius, sxx, syy, sxy, thickness, width, y_lo, y_hi):
    """README's eq. 5: (1/V) sum over grains whose centre lies in [y_lo, y_hi] of V_p sigma_p,
    V = width (y_hi - y_lo) thickness. None when the band holds no grain."""
    y = np.asarray(y, dtype=float)
    inside = (y >= y_lo) & (y <= y_hi)
    if not inside.any() or y_hi <= y_lo:
        return None
    r = np.asarray(radius, dtype=float)[inside]
    vp = math.pi * r * r * thickness
    V = width * (y_hi - y_lo) * thickness
    return tuple(float(np.sum(vp * np.asarray(s, dtype=float)[inside]) / V)
                 for s in (sxx, syy, sxy))
