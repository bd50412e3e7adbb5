"""yade_scripts' numerics without YADE: README's grain stress, principal directions, REV,
Coulomb-Mohr, the fragment placement, the critical step. Each test has a known answer."""
import math

import numpy as np
import pytest

from comparison import schema
from yade_scripts import breakage as bk
from yade_scripts import laws
from yade_scripts import stress as st

T = 0.01


def disc(r=0.005, rho=1000.0):
    m = rho * math.pi * r * r * T
    return r, m


def test_diametral_load_gives_the_brazilian_stress():
    # two opposite forces F at the top and bottom: sigma_yy = -2F/(pi r T), sigma_xx = 0
    r, m = disc()
    F = 392.7
    rows = np.array([0, 0])
    pts = np.array([[0.0, r], [0.0, -r]])
    frc = np.array([[0.0, -F], [0.0, F]])
    sxx, syy, sxy = st.stress_from_contacts(np.zeros((1, 2)), [r], [m], [0.0], T, rows, pts, frc)
    assert syy[0] == pytest.approx(-2 * F / (math.pi * r * T), rel=1e-14)
    assert sxx[0] == pytest.approx(0.0, abs=1e-9)
    assert sxy[0] == pytest.approx(0.0, abs=1e-9)


def test_alpha_term_removes_the_antisymmetric_part_and_omega_adds_pressure():
    rng = np.random.default_rng(1)
    r, m = disc()
    ang = rng.uniform(0, 2 * math.pi, 5)
    pts = r * np.c_[np.cos(ang), np.sin(ang)]
    frc = rng.normal(size=(5, 2)) * 10.0          # not in equilibrium, with torque
    w = 37.0
    M = st.branch_sums(1, np.zeros(5, dtype=int), pts, frc, np.zeros((1, 2)))
    assert abs(M[0, 0, 1] - M[0, 1, 0]) > 1e-3    # a real torque
    sxx, syy, sxy, asym = st.grain_stress(M, [r], [m], [w], T)
    assert abs(asym[0]) <= 1e-12 * abs(sxy[0]) + 1e-9
    V = math.pi * r * r * T
    q = 0.25 * m * r * r * w * w / V
    assert sxx[0] == pytest.approx(M[0, 0, 0] / V + q, rel=1e-13)
    assert syy[0] == pytest.approx(M[0, 1, 1] / V + q, rel=1e-13)
    assert sxy[0] == pytest.approx(0.5 * (M[0, 0, 1] + M[0, 1, 0]) / V, rel=1e-12)
    # the fast path from bodyStressTensors' entries (sum f (x) b / (4/3 pi r^3)) agrees
    lw = M[0].T / (4.0 / 3.0 * math.pi * r ** 3)
    fx, fy, fxy = st.stress_from_lw([lw[0, 0]], [lw[1, 1]], [lw[0, 1] + lw[1, 0]], [r], [m], [w], T)
    assert (fx[0], fy[0], fxy[0]) == pytest.approx((sxx[0], syy[0], sxy[0]), rel=1e-12)


def test_contact_ends_give_each_body_its_force():
    # grain 0 on the floor (wall = -1 row), grain 0 below grain 1
    rows, pts, frc = st.contact_ends([-1, 0], [0, 1], [[0, 0], [0, 1]], [[0, 3.0], [0, 1.0]])
    got = sorted(zip(rows.tolist(), frc[:, 1].tolist()))
    assert got == [(0, -1.0), (0, 3.0), (1, 1.0)]


@pytest.mark.parametrize("sxx,syy,sxy,phi1", [
    (1.0, -1.0, 0.0, 0.0), (-1.0, 1.0, 0.0, math.pi / 2), (0.0, 0.0, 1.0, math.pi / 4),
    (0.0, 0.0, -1.0, -math.pi / 4), (-1.0, 1.0, -0.0, math.pi / 2)])
def test_principal_directions_follow_the_readme(sxx, syy, sxy, phi1):
    s1, s2, p = st.principal([sxx], [syy], [sxy])
    assert s1[0] >= s2[0]
    assert p[0] == pytest.approx(phi1)
    assert -math.pi / 2 < p[0] <= math.pi / 2
    a2 = st.s2_angle(p)[0]
    assert -math.pi / 2 < a2 <= math.pi / 2
    assert abs(math.cos(a2 - p[0])) < 1e-12                   # s2 is normal to s1
    e1 = np.array([math.cos(p[0]), math.sin(p[0])])
    S = np.array([[sxx, sxy], [sxy, syy]])
    assert S @ e1 == pytest.approx(s1[0] * e1, abs=1e-12)


def test_rev_averages_the_grains_whose_centre_is_in_the_band():
    y = np.array([0.1, 0.5, 0.9])
    r = np.array([0.01, 0.02, 0.01])
    s = np.array([1.0, 2.0, 4.0])
    lo, hi = st.rev_band(0.25, 0.75, 1.0)
    got = st.rev_stress(y, r, s, s, s, T, 0.1, lo, hi)
    V = 0.1 * 0.5 * T
    assert got[0] == pytest.approx(math.pi * 0.02 ** 2 * T * 2.0 / V)
    assert st.rev_stress(y, r, s, s, s, T, 0.1, 0.6, 0.7) is None


@pytest.mark.parametrize("s1,s2,fails", [
    (0.5e6, 0.0, True), (0.49e6, 0.1e6, False),           # tension, s2 >= 0
    (0.0, -5e6, True), (-1e6, -4.9e6, False),             # compression, s1 <= 0
    (0.25e6, -2.5e6, True), (0.2e6, -2.5e6, False),       # mixed: s1/st - s2/sc >= 1
])
def test_coulomb_mohr(s1, s2, fails):
    F = bk.failure_index([s1], [s2], 0.5e6, 5e6)[0]
    assert (F >= 1.0) == fails


def test_fragments_follow_the_pattern_and_the_orientation():
    pattern = schema.load().pattern("apollonian12")
    a, phi1 = 0.005, 0.3
    frs = bk.fragments(pattern, 0.01, 0.02, a, phi1)
    assert len(frs) == 12
    e1 = np.array([math.cos(phi1), math.sin(phi1)])
    e2 = np.array([-math.sin(phi1), math.cos(phi1)])
    for (fx, fy, fr, dx, dy), (r, x, y) in zip(frs, pattern):
        assert fr == pytest.approx(r * a)
        assert np.array([fx - 0.01, fy - 0.02]) == pytest.approx(a * (x * e1 + y * e2))
        assert math.hypot(dx, dy) + fr == pytest.approx(a)     # tangent to the parent
    # the two a/2 fragments lie along e1 (the least compressive direction)
    big = [f for f in frs if f[2] == pytest.approx(a / 2)]
    d = np.array([big[0][0] - big[1][0], big[0][1] - big[1][1]])
    assert abs(d @ e2) < 1e-15 and abs(d @ e1) == pytest.approx(a)
    assert sum(r * r for r, _, _ in pattern) == pytest.approx(0.866391, abs=1e-6)


def test_restitution_formula_and_critical_step():
    # YADE solves cn so that a binary impact has restitution en; invert and check
    for en in (0.01, 0.1, 0.3, 0.9):
        z = laws.viscoelastic_zeta(en)
        assert laws.restitution_from_damping(z) == pytest.approx(en, rel=1e-9)
    assert laws.viscoelastic_zeta(0.01) == pytest.approx(4.807, abs=1e-3)   # over-damped
    # undamped oscillator: 2/omega
    assert laws.oscillator_step(4.0, 1.0, 0.0) == pytest.approx(1.0)
    law = laws.Law("cundall-strack", 1e10, 0.3, 1.0, 0.2, 1000.0, 5e6)
    r, m = disc()
    dtc, parts = law.critical_step([r], [m], T)
    assert dtc == pytest.approx(2 / math.sqrt(1e10 * r / (m / 2)))   # equal pair, normal
    assert min(parts, key=parts.get) == "pair normal"
    # the disc step is larger than YADE's PWaveTimeStep for spheres, r sqrt(rho/E)
    assert dtc > 3 * r * math.sqrt(1000.0 / 1e10)


# numpy's AVX-512 float64 sin/cos/arctan2 (Debian's numpy 1.24 dispatches them on such a
# processor) round differently from the C library: the angles that place fragments must
# not depend on the processor, or YADE's trajectories (and its stored curves) do.
_ANGLES = """
import hashlib, sys
import numpy as np
from yade_scripts import stress as st
rng = np.random.default_rng(3)
sxx, syy, sxy = rng.normal(size=(3, 20000)) * 1e6
s1, s2, phi = st.principal(sxx, syy, sxy)
print(hashlib.sha256(np.concatenate([s1, s2, phi]).tobytes()).hexdigest())
"""


def test_principal_directions_do_not_depend_on_numpy_simd_dispatch():
    import os
    import subprocess
    import sys
    from conftest import REPO
    out = {}
    for name, extra in (("dispatch", {}), ("no AVX-512", {"NPY_DISABLE_CPU_FEATURES":
                        "AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL"})):
        env = {**os.environ, "PYTHONPATH": str(REPO), **extra}
        out[name] = subprocess.run([sys.executable, "-c", _ANGLES], env=env, check=True,
                                   capture_output=True, text=True).stdout
    assert out["dispatch"] == out["no AVX-512"]
    # and the same bits as the C library's atan2
    assert st.principal(1.0, 2.0, 0.3)[2] == 0.5 * math.atan2(0.6, -1.0)
