"""comparison/bench/fc2d.py: the shared residual, the cone projection, the file format
(round trip through our writer and reader, and, when python3-siconos is installed,
through Siconos's own reader and writer)."""
import numpy as np
import pytest
import scipy.sparse as sp

from comparison.bench import fc2d


def _problem(nc=5, seed=3):
    rng = np.random.default_rng(seed)
    # a Delassus-like SPD matrix with 2x2 blocks coupling neighbours
    G = rng.normal(size=(2 * nc, 3 * nc))
    W = G @ G.T / nc + np.eye(2 * nc)
    W[np.abs(W) < 0.3] = 0.0
    W = 0.5 * (W + W.T)
    q = rng.normal(size=2 * nc)
    mu = rng.uniform(0.1, 0.9, size=nc)
    return fc2d.Problem(sp.csr_matrix(W), q, mu)


def test_projection_regimes():
    pn, pt = fc2d.project_cone([-1.0, 2.0, 1.0], [0.1, 0.5, 3.0], [0.5, 0.5, 0.5])
    assert (pn[0], pt[0]) == (0.0, 0.0)                 # polar cone: separation
    assert (pn[1], pt[1]) == (2.0, 0.5)                 # inside: stick
    assert pn[2] == pytest.approx((1.0 + 0.5 * 3.0) / 1.25)   # onto the boundary: slip
    assert pt[2] == pytest.approx(0.5 * pn[2])


def test_projection_is_idempotent_and_inside():
    rng = np.random.default_rng(0)
    zn, zt = rng.normal(size=200), rng.normal(size=200)
    mu = rng.uniform(0.05, 1.0, 200)
    pn, pt = fc2d.project_cone(zn, zt, mu)
    assert np.all(pn >= 0) and np.all(np.abs(pt) <= mu * pn + 1e-12)
    qn, qt = fc2d.project_cone(pn, pt, mu)
    assert np.allclose(qn, pn) and np.allclose(qt, pt)


def test_residual_zero_at_a_solution_and_positive_elsewhere():
    # one contact, W = I: q_n < 0 (closing) -> sticking solution r = -q when |q_t| small
    p = fc2d.Problem(sp.csr_matrix(np.eye(2)), np.array([-1.0, 0.1]), np.array([0.5]))
    assert fc2d.residual(p, np.array([1.0, -0.1])) == pytest.approx(0.0, abs=1e-15)
    assert fc2d.residual(p, np.zeros(2)) > 0.1
    # opening contact: r = 0 is the solution
    p = fc2d.Problem(sp.csr_matrix(np.eye(2)), np.array([1.0, 0.3]), np.array([0.5]))
    assert fc2d.residual(p, np.zeros(2)) == 0.0
    # slipping: |q_t| large, r on the cone boundary with u = (0, u_t)
    p = fc2d.Problem(sp.csr_matrix(np.eye(2)), np.array([-1.0, 2.0]), np.array([0.5]))
    rn = 1.0
    r = np.array([rn, -0.5 * rn])            # u = (0, 1.5): slides in +t, friction opposes
    assert fc2d.residual(p, r) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("storage", [0, 1])
def test_write_read_round_trip(tmp_path, storage):
    p = _problem()
    f = tmp_path / "p.dat"
    fc2d.write(f, p, storage=storage)
    back = fc2d.read(f)
    assert back.storage == storage
    assert np.array_equal(back.W.toarray(), p.W.toarray())
    assert np.array_equal(back.q, p.q) and np.array_equal(back.mu, p.mu)


def test_reads_csparse_column_print(tmp_path):
    text = ("2\n1\n2\n2\n2\n2\nCSparse Version 3.1.9, May 4, 2016.  Copyright (c) Timothy A. Davis\n"
            "2-by-2, nzmax: 3 nnz: 3, 1-norm: 4\n    col 0 : locations 0 to 1\n      0 : 2\n"
            "      1 : 0.5\n    col 1 : locations 2 to 2\n      1 : 3\n-1 0.2\n0.3\n")
    f = tmp_path / "cs.dat"
    f.write_text(text)
    p = fc2d.read(f)
    assert p.storage == 2
    assert np.array_equal(p.W.toarray(), [[2.0, 0.0], [0.5, 3.0]])
    assert list(p.q) == [-1.0, 0.2] and list(p.mu) == [0.3]


def test_rejects_a_3d_problem(tmp_path):
    f = tmp_path / "p3.dat"
    f.write_text("3\n1\n0\n3\n3\n")
    with pytest.raises(fc2d.FormatError):
        fc2d.read(f)


def test_round_trip_through_siconos(tmp_path):
    import siconos.numerics as sn  # python3-siconos is a test dependency (make deps)
    p = _problem(nc=7)
    ours = tmp_path / "ours.dat"
    fc2d.write(ours, p, storage=1)
    sic = sn.frictionContact_new_from_filename(str(ours))      # Siconos reads our file
    assert sic.numberOfContacts == 7 and sic.M.storageType == 1
    assert np.allclose(sn.SBM_to_dense(sic.M.matrix1), p.W.toarray(), rtol=0, atol=1e-15)
    assert np.allclose(np.array(sic.q), p.q) and np.allclose(np.array(sic.mu), p.mu)
    theirs = tmp_path / "theirs.dat"
    sn.frictionContact_printInFilename(sic, str(theirs))       # we read Siconos's file
    back = fc2d.read(theirs)
    assert np.allclose(back.W.toarray(), p.W.toarray(), rtol=0, atol=1e-15)
    assert np.allclose(back.q, p.q) and np.allclose(back.mu, p.mu)
    # Siconos's NSGS answer satisfies our residual
    P = sn.FrictionContactProblem(2, p.W.toarray(), p.q, p.mu)
    so = sn.SolverOptions(sn.SICONOS_FRICTION_2D_NSGS)
    so.dparam[sn.SICONOS_DPARAM_TOL] = 1e-10
    so.iparam[sn.SICONOS_IPARAM_MAX_ITER] = 100000
    r, u = np.zeros(14), np.zeros(14)
    assert sn.fc2d_nsgs_dense(P, r, u, so) == 0
    assert fc2d.residual(p, r) < 1e-8
