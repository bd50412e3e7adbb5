"""The granulometry statistics on synthetic inputs with known answers."""
import json
import math

import numpy as np
import pandas as pd
import pytest

from comparison.granulometry import (compaction, contribution, forces, grading, modes,
                                     networks, runstats, vault)


def _sample_forces(rng, n, alpha, beta):
    """x with density ∝ x^−α on (0, 1] and ∝ exp(−β (x − 1)) above, continuous at 1."""
    w_low = 1 / (1 - alpha)
    w_high = 1 / beta
    low = rng.random(n) < w_low / (w_low + w_high)
    u = rng.random(n)
    return np.where(low, u ** (1 / (1 - alpha)), 1 + rng.exponential(1 / beta, n))


def test_exponential_tail_and_power_law_recovered():
    rng = np.random.default_rng(1)
    x = _sample_forces(rng, 40000, alpha=0.2, beta=1.6)
    beta, nb = forces.fit_tail(x)
    alpha, na = forces.fit_power(x, lo=0.05)
    assert beta == pytest.approx(1.6, rel=0.03)
    assert alpha == pytest.approx(0.2, abs=0.03)
    assert nb + na > 0.9 * len(x)


def test_exponential_sample_gives_beta_one_after_normalising():
    # f exponential of any mean: f/<f> is exponential of mean 1, whose tail above 1 is
    # exp(−(x − 1)) (memoryless): β = 1; its density falls below 1 too: α > 0.
    f = np.random.default_rng(2).exponential(37.0, 50000)
    s = forces.stats(f, 0.3 * f)
    assert s["beta_n"] == pytest.approx(1.0, rel=0.03)
    assert s["beta_t"] == pytest.approx(1.0, rel=0.03)
    assert s["alpha_n"] > 0


def test_histogram_is_a_density():
    x = forces.normalised(np.random.default_rng(3).exponential(1.0, 10000))
    h = forces.histogram(x)
    inside = np.mean(x < forces.BINS[-1])
    assert np.sum(h * np.diff(forces.BINS)) == pytest.approx(inside, rel=1e-9)


def _sample_fabric(rng, n, a, theta_a):
    out = []
    while len(out) < n:
        th = rng.uniform(0, math.pi, n)
        keep = rng.random(n) * (1 + a) < 1 + a * np.cos(2 * (th - theta_a))
        out.extend(th[keep])
    return np.array(out[:n])


def test_isotropic_fabric_gives_a_zero():
    th = np.linspace(0, math.pi, 360, endpoint=False)       # a regular fabric
    a, _ = networks.fabric(np.cos(th), np.sin(th))
    assert a == pytest.approx(0.0, abs=1e-12)


def test_known_fabric_recovers_a_and_theta():
    th = _sample_fabric(np.random.default_rng(4), 40000, 0.4, math.radians(100))
    a, ta = networks.fabric(np.cos(th), np.sin(th))
    assert a == pytest.approx(0.4, abs=0.02)
    assert math.degrees(ta) % 180 == pytest.approx(100, abs=2)
    assert networks.angle_to_vertical(ta) == pytest.approx(10, abs=2)


def test_strong_network_fraction_and_stress_shares():
    # two vertical contacts of 3 N, two horizontal of 1 N, branches of 1: <f> = 2,
    # strong = the vertical pair; p share 6/8; q: strong 3, all 2, so 1.5.
    fn = np.array([3.0, 3.0, 1.0, 1.0])
    nx = np.array([0.0, 0.0, 1.0, 1.0])
    ny = np.array([1.0, 1.0, 0.0, 0.0])
    s = networks.stats(fn, np.zeros(4), nx, ny, nx, ny)
    assert s["strong_fraction"] == 0.5
    assert s["p_share_strong"] == pytest.approx(0.75)
    assert s["q_share_strong"] == pytest.approx(1.5)
    assert s["a_strong"] == pytest.approx(2.0) and s["theta_a_strong"] == pytest.approx(0.0)


def test_power_law_grading_gives_d_back():
    rng = np.random.default_rng(5)
    lo, hi, D = 0.004, 0.02, 1.5
    q = rng.random(20000)
    d = (hi ** -D + q * (lo ** -D - hi ** -D)) ** (-1 / D)
    Dfit, flo, fhi, n = grading.fractal_dimension(d)
    assert Dfit == pytest.approx(D, abs=0.05)
    assert n == len(d) and flo == d.min() and fhi == d.max()


def test_family_powerlaw_generator_follows_its_grading():
    from comparison.granulometry.families import FAMILIES
    d = np.concatenate([FAMILIES["powerlaw"].diameters(s, 2000) for s in (1, 2)])
    assert grading.fractal_dimension(d, 0.004, 0.02)[0] == pytest.approx(1.5, abs=0.1)
    bi = FAMILIES["bi"].diameters(1)
    small, large = bi.min(), bi.max()
    assert large / small == pytest.approx(2.0)
    assert np.sum(bi[bi == small] ** 2) == pytest.approx(np.sum(bi[bi == large] ** 2))
    u = FAMILIES["uniform"].diameters(3)
    assert u.max() / u.min() == pytest.approx(3.0, rel=0.05) and len(u) == 80


def test_grading_curve_and_hardin():
    d, F = grading.curve([1.0, 2.0])
    assert F[0] == pytest.approx(0.2) and F[1] == 1.0
    d0 = np.array([0.01, 0.012, 0.008])
    assert grading.hardin(d0, d0, 0.001)[0] == pytest.approx(0.0)
    assert grading.hardin(d0, np.full(50, 0.0009), 0.001)[0] == pytest.approx(1.0)
    half = grading.hardin(np.array([0.01]), np.array([0.01, 0.001 * 1.0000001]), 0.001)[0]
    assert 0 < half < 1


def test_janssen_limits():
    assert vault.janssen_ratio(0.1, 0.05, 0.5, 0.0) == pytest.approx(1.0)
    lam = 0.1 / (2 * 0.5 * 0.4)
    assert vault.janssen_ratio(0.1, lam, 0.5, 0.4) == pytest.approx(math.exp(-1))
    # the weight adds M g λ/(H F_p) (1 − e^−H/λ)
    assert vault.janssen_ratio(0.1, lam, 0.5, 0.4, 2.0, 10.0) == pytest.approx(
        math.exp(-1) + 2.0 * lam / (lam * 10.0) * (1 - math.exp(-1)))


def _grains(rows):
    return pd.DataFrame(rows, columns=["id", "parent", "generation", "x", "y", "radius", "vx",
                                       "vy", "omega", "sxx", "syy", "sxy"])


def test_contribution_shares():
    g = _grains([[0, -1, 0, 0.5, 0.5, 0.1, 0, 0, 0, -1.0, -1.0, 0],
                 [1, -1, 0, 0.5, 0.45, 0.003, 0, 0, 0, 0, 0, 0],
                 [2, 0, 1, 0.2, 0.5, 0.0015, 0, 0, 0, -2e3, -2e3, 0],
                 [3, 0, 1, 0.2, 0.9, 0.0015, 0, 0, 0, -9.0, -9.0, 0]])   # outside the band
    s = contribution.shares(g, (0.25, 0.75), 1.0).set_index(["kind", "group"])["stress_share"]
    w0, w2 = 0.1 ** 2 * 1.0, 0.0015 ** 2 * 2e3
    assert s[("generation", "gen 1")] == pytest.approx(w2 / (w0 + w2))
    assert s[("size", "≥16 mm")] == pytest.approx(w0 / (w0 + w2))
    assert s.xs("size").sum() == pytest.approx(1.0)


def _foreign_run(tmp_path):
    """A run folder written by hand (not by this repository's writer), run output v1."""
    scene = tmp_path / "foreign.toml"
    scene.write_text('''name = "foreign"
thickness = 0.01
duration = 0.002
output_interval = 0.001
snapshot_times = [0.0, 0.002]
[material]
density = 1000.0
friction = 0.5
[box]
width = 0.04
[piston]
y0 = 0.04
control = "velocity"
velocity = 1.0
[grains]
x = [0.01, 0.01, 0.03, 0.03]
y = [0.01, 0.03, 0.01, 0.03]
radius = [0.01, 0.01, 0.01, 0.01]
[rev]
band = [0.25, 0.75]
''')
    run = tmp_path / "foreign_run"
    (run / "snapshots").mkdir(parents=True)
    hist_cols = ["time", "piston_y", "piston_force", "piston_stress", "floor_force",
                 "left_force", "right_force", "rev_sxx", "rev_syy", "rev_sxy", "grains",
                 "contacts", "broken", "mass", "kinetic_energy"]
    m = 4 * 1000 * math.pi * 1e-4 * 0.01
    pd.DataFrame([[0.0, 0.04, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0, 4, 0, 0, m, 0],
                  [0.001, 0.039, 100.0, 100.0 / 4e-4, 80.0, 30, 30, -1, -2, 0, 4, 8, 0, m, 0],
                  [0.002, 0.038, 200.0, 200.0 / 4e-4, 150.0, 60, 60, -2, -4, 0, 4, 8, 1, m, 0]],
                 columns=hist_cols).to_csv(run / "history.csv", index=False)
    pd.DataFrame([[0.0015, 1, 0.01, 0.03, 0.01, 0, -1e6, -6e6, math.pi / 2,
                   "4 5 6 7 8 9 10 11 12 13 14 15"]],
                 columns=["time", "id", "x", "y", "radius", "generation", "s1", "s2", "angle",
                          "fragments"]).to_csv(run / "breakage.csv", index=False)
    g = _grains([[k, -1, 0, x, y, 0.01, 0, 0, 0, -1e5, -2e5, 0]
                 for k, (x, y) in enumerate([(0.01, 0.01), (0.01, 0.03), (0.03, 0.01),
                                             (0.03, 0.03)])])
    # a square lattice: four vertical contacts of 10 N (two grain-grain: strong), two
    # horizontal of 2 N; walls: two floor contacts
    c = pd.DataFrame([[0, 1, 0.01, 0.02, 0.0, 1.0, 10.0, 0.0],
                      [2, 3, 0.03, 0.02, 0.0, 1.0, 10.0, 0.0],
                      [0, 2, 0.02, 0.01, 1.0, 0.0, 2.0, 0.0],
                      [1, 3, 0.02, 0.03, 1.0, 0.0, 2.0, 0.0],
                      [0, -1, 0.01, 0.0, 0.0, -1.0, 12.0, 0.0],
                      [2, -1, 0.03, 0.0, 0.0, -1.0, 12.0, 0.0]],
                     columns=["i", "j", "x", "y", "nx", "ny", "fn", "ft"])
    snaps = []
    for t in (0.0, 0.002):
        name = f"{t:.6f}"
        g.to_csv(run / "snapshots" / f"{name}.grains.csv", index=False)
        c.to_csv(run / "snapshots" / f"{name}.contacts.csv", index=False)
        snaps.append({"requested": t, "time": t, "file": name})
    (run / "run.json").write_text(json.dumps({
        "format": 1, "engine": "other-program", "engine_version": "0.1", "scene": str(scene),
        "scene_sha256": "", "overrides": [], "dt": 1e-3, "steps": 2, "wall_seconds": 0.1,
        "status": "ok", "failed_steps": {}, "warnings": [], "snapshots": snaps}))
    return run


def test_a_foreign_run_folder_gives_its_statistics(tmp_path):
    t = runstats.of_run(_foreign_run(tmp_path))
    s = t["snapshots"].iloc[-1]
    assert s["strong_fraction"] == 0.5
    assert s["p_share_strong"] == pytest.approx(10 * 0.02 * 2 / (10 * 0.02 * 2 + 2 * 0.02 * 2))
    assert s["a_all"] == pytest.approx(0.0) and s["a_strong"] == pytest.approx(2.0)
    assert s["mean_coordination"] == pytest.approx((2 * 4 + 2) / 4)
    # four discs of r = 0.01 in 0.04 x 0.038: the band 0.0095..0.0285 holds the two
    # centres at y = 0.01
    assert s["rev_solid_fraction"] == pytest.approx(2 * math.pi * 1e-4 / (0.04 * 0.5 * 0.038))
    assert s["sample_solid_fraction"] == pytest.approx(4 * math.pi * 1e-4 / (0.04 * 0.038))
    b = t["breaks"].iloc[0]
    # s2 along y (angle π/2): e1 is horizontal, 90° from the load axis
    assert b["coordination"] == 2 and b["e1_to_load_deg"] == pytest.approx(90.0, abs=1e-9)
    assert b["x_rel"] == pytest.approx(0.25)
    cv = t["curves"]
    assert cv["floor_ratio"].iloc[-1] == pytest.approx(0.75)
    k0 = cv["k0_wall"].iloc[-1]
    lam = 0.04 / (2 * k0 * 0.5)
    mg = 4 * 1000 * math.pi * 1e-4 * 0.01 * 9.81
    assert cv["janssen_ratio"].iloc[-1] == pytest.approx(
        math.exp(-0.038 / lam) + mg * lam / (0.038 * 200) * (1 - math.exp(-0.038 / lam)))
    assert t["summary"].iloc[0]["breakages"] == 1
