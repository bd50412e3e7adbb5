"""The jam part's exact column: Siconos's pivoting solver on dem2d's dumped problems,
judged by dem2d's acceptance residual (comparison/bench/fc2d.dem2d_residual)."""
import math

import numpy as np
import pytest
import scipy.sparse as sp

from comparison.bench import fc2d, jam, localsolve, siconos_peer
from comparison.bench.config import SCENES


def _wall_contact(q_n, r_n):
    """One grain-wall contact, W = diag(1, 3) (a disc: W_tt = 3 W_nn), friction 0.2."""
    prob = fc2d.Problem(sp.csr_matrix(np.diag([1.0, 3.0])), np.array([q_n, 0.0]), np.array([0.2]))
    return prob, np.array([r_n, 0.0])


def test_dem2d_residual_sees_a_closing_contact_under_a_huge_impulse():
    # Closing at 0.5 m/s whatever the impulse: no impulse with u_n >= 0 exists... for a
    # growing self-stress. Siconos's measure divides by ||r|| and reads ~0; dem2d's must not.
    prob, r = _wall_contact(-0.5, 1e17)
    prob.W = sp.csr_matrix(np.zeros((2, 2)))   # the impulse moves nothing (a self-stress)
    assert fc2d.residual(prob, r) < 1e-15
    assert fc2d.dem2d_residual(prob, r) == pytest.approx(1.0)


def test_dem2d_residual_is_zero_at_the_analytic_solution():
    prob, r = _wall_contact(-0.5, 0.5)          # u_n = W_nn r_n + q_n = 0, stick
    assert fc2d.dem2d_residual(prob, r) < 1e-15
    prob, r = _wall_contact(-0.5, 0.4)          # still closing at 0.1 m/s
    assert fc2d.dem2d_residual(prob, r) > 0.1


@pytest.mark.skipif(siconos_peer.available() is not None, reason="python3-siconos missing")
def test_lemke_solves_the_pressure_twin_step_like_converged_gauss_seidel(tmp_path):
    w = SCENES["pressure"]
    path = localsolve.dump(w.path, [f"duration={51 * jam.DT!r}", "snapshot_times=[]"], [50],
                           tmp_path)[50]
    prob, meta = jam._load(path)
    e = jam._exact(prob, meta, "pressure", 50, "pressure twin")
    assert e["note"] == "" and e["solution"], e
    assert e["residual"] < 1e-8
    # Gauss-Seidel on the same problem (plain, 1e5 sweeps; it plateaus near 1e-6 on this
    # settled, hyperstatic packing): the same piston force to what that residual allows
    # (the macroscopic answer is unique where the packing is not hyperstatic against the
    # piston).
    gs = jam._solve(path, meta, prob, 100000, tmp_path / "r.csv")
    assert gs["residual"] < 2e-6
    assert e["piston_force_N"] == pytest.approx(gs["piston_force_N"], rel=1e-4)
    assert math.isfinite(e["piston_un_min_mps"]) and e["piston_un_min_mps"] > -1e-8
