"""Semismooth Newton (dem2d local-solve --newton) against Siconos 4.4 on two oedometer32
steps that Gauss-Seidel leaves unconverged in the stepper (2600 and 2920 under the press,
116 and 192 contacts; 3 000 sweeps there): both answers pass the shared residual and agree on the piston's total normal
impulse (reactions are not unique in a hyperstatic packing: never compared raw).
Siconos: fc2d_lexicolemke (a pivoting method: exact up to round-off on these sizes) on
both; its Gauss-Seidel, fc2d_nsgs_dense, does not converge on 2600 in 200 000 sweeps either.
The W-form certificate finds no ray: the normal problem of both steps is feasible."""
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
STEPS = (2600, 2920)


@pytest.fixture(scope="module")
def dumps(tmp_path_factory):
    d = tmp_path_factory.mktemp("newton_dumps")
    run = subprocess.run([str(DEM2D), "run", str(REPO / "scenes/oedometer32.toml"),
                          "--out", str(d / "run"), "--set", "duration=0.0293",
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

    if step == STEPS[0]:
        with pytest.raises(AssertionError):   # Gauss-Seidel circles on this step, Siconos's too
            siconos(prob, "nsgs", TOL * 1e-2)
    for solver in ("lemke",):
        r_sic = siconos(prob, solver, TOL * 1e-2)
        assert fc2d.residual(prob, r_sic) < 10 * TOL, solver
        p_sic = r_sic[0::2][piston].sum()
        assert abs(p_ours - p_sic) <= 1e-4 * abs(p_sic), (solver, p_ours, p_sic)
