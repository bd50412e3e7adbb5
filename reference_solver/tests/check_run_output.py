"""Runs dem2d on the verification scenes and a jam, and reads every run back with the
comparison's reader (comparison/runio/reader.py), which defines run output v1.

Run from the repository root: /usr/bin/python3 reference_solver/tests/check_run_output.py DEM2D"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from comparison.runio import read_run  # noqa: E402

JAM = """name = "jam"
thickness = 0.01
duration = 0.0005
output_interval = 0.0001
snapshot_times = [0.0, 0.0005]
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.02
[piston]
y0 = 0.01
velocity = 0.5
[grains]
x = [0.01]
y = [0.005]
radius = [0.005]
[rev]
band = [0.0, 1.0]
"""


def main():
    dem2d = sys.argv[1]
    fails = 0
    with tempfile.TemporaryDirectory() as tmp:
        jam = Path(tmp) / "jam.toml"
        jam.write_text(JAM)
        cases = [(s, 0) for s in ("column", "tilted_roll", "tilted_slide")]
        cases += [("disc_break", None), (str(jam), 3)]
        for name, want in cases:
            scene = name if name.endswith(".toml") else f"scenes/verification/{name}.toml"
            out = Path(tmp) / Path(scene).stem
            p = subprocess.run([dem2d, "run", scene, "--out", str(out)], capture_output=True,
                               text=True)
            if want is not None and p.returncode != want:
                print(f"{scene}: exit {p.returncode}, expected {want}: {p.stderr}")
                fails += 1
                continue
            run = read_run(out)
            meta = json.loads((out / "run.json").read_text())
            for key in ("grains_file", "grains_sha256", "parameters", "simulated_time",
                        "message", "started", "host"):
                if key not in meta:
                    print(f"{scene}: run.json lacks {key}")
                    fails += 1
            extra = run.extra_columns
            if extra != ["iterations", "residual", "change", "converged", "penetration", "newton"]:
                print(f"{scene}: extra columns {extra}")
                fails += 1
            if (run.status == "ok") != (p.returncode == 0):
                print(f"{scene}: status {run.status} with exit {p.returncode}")
                fails += 1
            if run.status == "ok" and (run.history.converged != 1).any():
                print(f"{scene}: status ok with unconverged rows")
                fails += 1
            print(f"{scene}: {run.status}, {len(run.history)} rows, "
                  f"{len(run.breakage)} breakages, {len(run.snapshots)} snapshots")
        # The jam: proven to have no solution at its first step (status infeasible), that
        # row flagged, the run stopped there.
        run = read_run(Path(tmp) / "jam")
        if run.status != "infeasible" or run.meta["failed_steps"]["infeasible"] != 1 \
                or not (run.history.converged == 0).all() or run.meta["steps"] != 1:
            print(f"jam: expected status infeasible at step 1, got {run.status} after "
                  f"{run.meta['steps']} steps")
            fails += 1
        if run.history.piston_y.isna().any() or not run.history.rev_syy.notna().all():
            print("jam: piston or rev columns empty")
            fails += 1
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
