"""Semismooth Newton (dem2d local-solve --newton) against Siconos 4.4 on two oedometer32
steps that Gauss-Seidel leaves unconverged in the stepper at the default tolerance 1e-5
(steps 3 and 13 under the press, its first loading: Newton needs 79 and 179 iterations,
55 and 57 contacts; 3 000 sweeps do not reach 1e-5 there): both answers pass the shared
residual and agree on the piston's total normal impulse (reactions are not unique in a
hyperstatic packing: never compared raw). Siconos: fc2d_lexicolemke (a pivoting method:
exact up to round-off on these sizes). The W-form certificate finds no ray: the normal
problem of both steps is feasible. The third stage, Lemke on the LCP form
(`local-solve --lemke`), solves both from r = 0 to round-off, as Siconos's does."""
import json
import subprocess

import numpy as np
import pandas as pd
import pytest
import siconos.numerics as sn  # python3-siconos is a test dependency (make deps)

from comparison.bench import fc2d
from comparison.paths import DEM2D
from conftest import REPO

TOL = 1e-6
STEPS = (3, 13)


@pytest.fixture(scope="module")
def dumps(tmp_path_factory):
    d = tmp_path_factory.mktemp("newton_dumps")
    run = subprocess.run([str(DEM2D), "run", str(REPO / "scenes/oedometer32.toml"),
                          "--out", str(d / "run"), "--set", "duration=0.00014",
                          "--set", "snapshot_times=[]",
                          "--dump-problem", ",".join(map(str, STEPS)), str(d)],
                         capture_output=True, text=True)
    assert run.returncode in (0, 3), run.stderr          # 3: steps not converged (the jam)
    return d


def siconos(prob, solver, tol):
    P = sn.FrictionContactProblem(2, prob.dense(), prob.q, prob.mu)
    sid = {"lemke": sn.SICONOS_FRICTION_2D_LEMKE, "nsgs": sn.SICONOS_FRICTION_2D_NSGS}[solver]
    so = sn.SolverOptions(sid)
    so.dparam[sn.SICONOS_DPARAM_TOL] = tol
    so.iparam[sn.SICONOS_IPARAM_MAX_ITER] = 200000
    r, u = np.zeros(2 * prob.contacts), np.zeros(2 * prob.contacts)
    fn = {"lemke": sn.fc2d_lexicolemke, "nsgs": sn.fc2d_nsgs_dense}[solver]
    assert fn(P, r, u, so) == 0, solver
    return r


@pytest.mark.parametrize("step", STEPS)
def test_newton_and_siconos_agree_on_a_stalled_oedometer_step(dumps, step, tmp_path):
    dump = dumps / f"step{step}.fc2d.dat"
    pairs = json.loads((dumps / f"step{step}.fc2d.dat.json").read_text())["pairs"]
    prob = fc2d.read(dump)
    piston = np.array([j == -4 for _, j in pairs])
    assert piston.any()

    # Gauss-Seidel as the stepper runs it (Anderson 3), capped, then Newton.
    ours = subprocess.run([str(DEM2D), "local-solve", str(dump), "--tolerance", str(TOL),
                           "--max-iterations", "200", "--anderson", "3", "--newton",
                           "--certificate", "--out", str(tmp_path / "r.csv")],
                          capture_output=True, text=True)
    assert ours.returncode == 0 and "converged" in ours.stdout, ours.stdout + ours.stderr
    line = ours.stdout.splitlines()[0]
    assert int(line.split(" contacts, ")[1].split()[0]) == 200      # GS did not converge
    assert int(line.split(" sweeps, ")[1].split()[0]) > 0            # Newton did
    assert "no certificate" in ours.stdout
    rr = pd.read_csv(tmp_path / "r.csv")
    r_ours = np.column_stack([rr["rn"], rr["rt"]]).ravel()
    assert fc2d.residual(prob, r_ours) <= TOL
    assert fc2d.dem2d_residual(prob, r_ours) <= TOL     # no penetrating self-stress either
    p_ours = r_ours[0::2][piston].sum()

    for solver in ("lemke",):
        r_sic = siconos(prob, solver, TOL * 1e-2)
        assert fc2d.residual(prob, r_sic) < 10 * TOL, solver
        p_sic = r_sic[0::2][piston].sum()
        assert abs(p_ours - p_sic) <= 1e-4 * abs(p_sic), (solver, p_ours, p_sic)


@pytest.mark.parametrize("step", STEPS)
def test_lemke_alone_solves_a_stalled_oedometer_step_as_siconos_does(dumps, step, tmp_path):
    """The third stage (pivoting.hpp) from r = 0, no sweeps and no Newton: exact to
    round-off, and the same piston impulse as Siconos's fc2d_lexicolemke."""
    dump = dumps / f"step{step}.fc2d.dat"
    pairs = json.loads((dumps / f"step{step}.fc2d.dat.json").read_text())["pairs"]
    prob = fc2d.read(dump)
    piston = np.array([j == -4 for _, j in pairs])
    ours = subprocess.run([str(DEM2D), "local-solve", str(dump), "--tolerance", "1e-9",
                           "--max-iterations", "0", "--lemke", "--out", str(tmp_path / "r.csv")],
                          capture_output=True, text=True)
    assert ours.returncode == 0 and "converged" in ours.stdout, ours.stdout + ours.stderr
    assert " pivots, " in ours.stdout
    rr = pd.read_csv(tmp_path / "r.csv")
    r_ours = np.column_stack([rr["rn"], rr["rt"]]).ravel()
    assert fc2d.residual(prob, r_ours) <= 1e-9
    assert fc2d.dem2d_residual(prob, r_ours) <= 1e-9
    r_sic = siconos(prob, "lemke", 1e-9)
    p_ours, p_sic = r_ours[0::2][piston].sum(), r_sic[0::2][piston].sum()
    assert abs(p_ours - p_sic) <= 1e-8 * abs(p_sic), (p_ours, p_sic)
