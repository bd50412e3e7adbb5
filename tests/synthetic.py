"""Synthetic runs written with the real RunWriter, for tests with known answers."""
import numpy as np

from comparison import schema
from comparison.runio import RunWriter
from comparison.scene import load_scene

COLS = schema.load().output["history_columns"]

SCENE = '''name = "synthetic"
thickness = 0.01
gravity = [0.0, -9.81]
duration = {duration}
output_interval = {interval}
snapshot_times = [0.0]

[material]
density = 1000.0
friction = 0.2
compressive_strength = 5.0e6
tensile_strength = 0.5e6

[box]
width = 0.04

[piston]
y0 = 0.02
control = "velocity"
velocity = 0.5

[grains]
x = [0.01, 0.03]
y = [0.005, 0.005]
radius = [0.005, 0.005]

[fragmentation]
mass = "{mass}"

[rev]
band = [0.25, 0.75]
'''


def scene_file(tmp_path, duration=0.01, interval=1e-4, mass="area", name="synthetic.toml"):
    p = tmp_path / name
    p.write_text(SCENE.format(duration=duration, interval=interval, mass=mass))
    return p


def make_run(out, scene_path, t, piston_stress, rev_syy=None, breaks=(), engine="synth",
             status="ok", velocity=0.5, y0=0.02, extra=None, failed_steps=None,
             snapshot=None, mass0=None, loss_per_break=None):
    """A run folder at `out`: history rows at times t with the given curves.

    breaks: [(time, radius), ...]; mass drops by loss_per_break * parent mass at each
    (default: the pattern's area rule). extra: {column: values}.
    """
    scene = load_scene(scene_path)
    t = np.asarray(t, float)
    ps = np.asarray(piston_stress, float) * np.ones_like(t)
    rs = -ps if rev_syy is None else np.asarray(rev_syy, float) * np.ones_like(t)
    width, thick, rho = scene["box.width"], scene["thickness"], scene["material.density"]
    radii = scene.grains["radius"]
    m0 = mass0 if mass0 is not None else float(np.sum(rho * np.pi * radii ** 2 * thick))
    frac = 1 - sum(r * r for r, _, _ in schema.load().pattern("apollonian12"))
    if loss_per_break is None:
        loss_per_break = frac if scene["fragmentation.mass"] == "area" else 0.0
    extra = extra or {}
    with RunWriter(out, engine, f"{engine} 1.0", scene, extra_columns=list(extra)) as w:
        for k, tk in enumerate(t):
            done = [b for b in breaks if b[0] <= tk]
            mass = m0 - sum(loss_per_break * rho * np.pi * r * r * thick for _, r in done)
            py = y0 - velocity * tk
            w.history([float(tk), py, float(ps[k] * width * thick), float(ps[k]), 1.0, 0.0, 0.0,
                       0.0, float(rs[k]), 0.0, 2 + 11 * len(done), 1, len(done), float(mass),
                       0.0] + [float(extra[c][k]) for c in extra])
        for n, (tb, r) in enumerate(breaks):
            w.breakage(float(tb), n, 0.01, 0.005, float(r), 0, 0.0, -5e6, 0.0,
                       range(100 + 12 * n, 112 + 12 * n))
        if snapshot is not None:
            grains, contacts = snapshot
            w.snapshot(0.0, 0.0, grains, contacts)
        w.finish(status, dt=1e-5, steps=int(round(t[-1] / 1e-5)) if len(t) else 0,
                 simulated_time=float(t[-1]) if len(t) else 0.0,
                 failed_steps=failed_steps or {"not_converged": 0}, parameters={"dt": 1e-5},
                 message="")
    return out

