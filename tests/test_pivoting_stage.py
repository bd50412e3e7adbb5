"""The third stage of the reference's contact solve in a whole run: a step of the study
scene (oedometer80 seed 1 at 5 mm thickness, t = 8.65 ms, 146 contacts) where Gauss-Seidel
and both Newton tries stop at a residual floor above the tolerance 1e-5. With Lemke
(engine.reference.pivot_contacts, default) the run ends ok; with the stage off the same
step is flagged and the run ends not_converged: the stage is what converges it."""
import json
import subprocess

from comparison.paths import DEM2D
from conftest import REPO

CASE = ["--set", "thickness=0.005", "--set", "duration=0.0087", "--set", "snapshot_times=[]"]


def run(tmp_path, name, *extra):
    out = tmp_path / name
    p = subprocess.run([str(DEM2D), "run", str(REPO / "scenes/oedometer80.toml"), "--out",
                        str(out), *CASE, *extra], capture_output=True, text=True, timeout=600)
    return p.returncode, json.loads((out / "run.json").read_text())


def test_lemke_converges_the_step_newton_leaves(tmp_path):
    rc, meta = run(tmp_path, "lemke")
    assert rc == 0 and meta["status"] == "ok", meta["message"]
    piv = meta["stats"]["pivoting"]
    assert piv["steps"] >= 1 and piv["converged"] == piv["steps"], piv
    assert piv["pivots"] > 0
    assert meta["stats"]["newton"]["converged"] < meta["stats"]["newton"]["steps"]

    rc, off = run(tmp_path, "off", "--set", "engine.reference.pivot_contacts=0")
    assert rc == 3 and off["status"] == "not_converged"
    assert off["stats"]["pivoting"] == {"steps": 0, "converged": 0, "pivots": 0}
    assert off["failed_steps"]["not_converged"] >= 1
