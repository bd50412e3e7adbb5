"""Siconos 4.4, the peer: it reads dem2d's problem dumps, and both solvers' answers pass
one shared residual and agree on the piston's normal impulse (reactions themselves are
not unique in a hyperstatic packing, so they are not compared)."""
import json
import subprocess

import numpy as np
import pandas as pd
import siconos.numerics as sn  # python3-siconos is a test dependency (make deps)

from comparison.bench import fc2d
from comparison.paths import DEM2D
from conftest import REPO

TOL = 1e-6


def test_siconos_and_dem2d_solve_a_dumped_oedometer_step(tmp_path):
    run = subprocess.run([str(DEM2D), "run", str(REPO / "scenes/oedometer32_pressure.toml"),
                          "--out", str(tmp_path / "run"), "--set", "duration=0.0005",
                          "--set", "snapshot_times=[]", "--dump-problem", "50", str(tmp_path)],
                         capture_output=True, text=True)
    assert run.returncode in (0, 3), run.stderr          # 3: the cold first step may not converge
    dump = tmp_path / "step50.fc2d.dat"
    pairs = json.loads((tmp_path / "step50.fc2d.dat.json").read_text())["pairs"]
    prob = fc2d.read(dump)
    assert prob.contacts == len(pairs) > 20

    sic = sn.frictionContact_new_from_filename(str(dump))   # Siconos reads our dump
    assert sic.numberOfContacts == prob.contacts
    assert np.allclose(sn.SBM_to_dense(sic.M.matrix1), prob.dense(), rtol=0, atol=1e-14)
    P = sn.FrictionContactProblem(2, prob.dense(), prob.q, prob.mu)
    # Siconos's exact pivoting solver (its Gauss-Seidel, fc2d_nsgs_dense, plateaus on
    # this settled, hyperstatic packing above 1e-6 in 2e5 sweeps, as plain GS does)
    so = sn.SolverOptions(sn.SICONOS_FRICTION_2D_LEMKE)
    r_sic, u_sic = np.zeros(2 * prob.contacts), np.zeros(2 * prob.contacts)
    assert sn.fc2d_lexicolemke(P, r_sic, u_sic, so) == 0

    assert fc2d.residual(prob, r_sic) < 10 * TOL
    piston = np.array([j == -4 for _, j in pairs])
    assert piston.any()
    p_sic = r_sic[0::2][piston].sum()
    sweeps = {}
    for anderson in ("0", "3"):        # plain Gauss-Seidel, and the stepper's default
        ours = subprocess.run([str(DEM2D), "local-solve", str(dump), "--tolerance", str(TOL),
                               "--max-iterations", "100000", "--anderson", anderson,
                               "--out", str(tmp_path / "r.csv")], capture_output=True, text=True)
        assert ours.returncode == 0 and "converged" in ours.stdout, ours.stdout + ours.stderr
        sweeps[anderson] = int(ours.stdout.split(" contacts, ")[1].split()[0])
        rr = pd.read_csv(tmp_path / "r.csv")
        r_ours = np.column_stack([rr["rn"], rr["rt"]]).ravel()
        assert fc2d.residual(prob, r_ours) < 10 * TOL
        p_ours = r_ours[0::2][piston].sum()
        assert abs(p_ours - p_sic) <= 1e-3 * abs(p_sic), anderson
    assert sweeps["3"] < sweeps["0"]
