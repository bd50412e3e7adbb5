"""YADE runs of the press drive (piston.control = "press") and of material.wall_friction.

Press: a disc between the floor and a press piston (spring k, mass M, crosshead speed v):
the quasi-static force is k_s v t, 1/k_s = 1/k + 1/kn_piston + 1/kn_floor (kn = E r, the
two contacts in series with the spring); a piston with nothing under it moves with the
crosshead, y0 - v t, and feels no force. Wall friction: a disc on a floor tilted by 40
degrees slides with a = g (sin - mu_w cos) when tan 40 > 3 mu_w and rolls with
a = (2/3) g sin otherwise, mu_w the grain-wall friction, for each stock law.
"""
import math
import subprocess

import numpy as np
import pytest

from comparison.engines.yade import YadeEngine
from comparison.runio import read_run

ENGINE = YadeEngine()
E, R, T, RHO = 1e10, 0.005, 0.01, 1000.0

PRESS = '''name = "press_disc"
thickness = 0.01
gravity = [0.0, -9.81]
duration = {duration}
output_interval = 1.0e-4

[material]
density = 1000.0
friction = 0.2

[box]
width = 0.02

[piston]
y0 = {y0}
control = "press"
velocity = 0.01
mass = 0.01
stiffness = 1.0e5

[grains]
x = [0.01]
y = [0.005]
radius = [0.005]
'''

SLIDE = '''name = "slide"
thickness = 0.01
gravity = [6.305746451024951, -7.514895986997175]   # 9.81 (sin 40, -cos 40)
duration = 0.05
output_interval = 1.0e-3
snapshot_times = [0.05]

[material]
density = 1000.0
friction = 0.2
{wall}

[box]
width = 0.1

[grains]
x = [0.02]
y = [0.005]
radius = [0.005]
'''


def run(tmp_path, name, text, *sets):
    why = ENGINE.unavailable()
    if why:
        pytest.fail(f"the yade engine must be available: {why}")
    scene = tmp_path / f"{name}.toml"
    scene.write_text(text)
    out = tmp_path / name
    p = subprocess.run(ENGINE.command(scene, out, list(sets)), env=ENGINE.env(),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    return read_run(out)


def test_press_force_rises_as_the_series_stiffness_times_the_crosshead_travel(tmp_path):
    r = run(tmp_path, "press", PRESS.format(duration=0.02, y0=0.01))
    h = r.history
    k, v = 1e5, 0.01
    ks = 1.0 / (1.0 / k + 2.0 / (E * R))
    late = h[h.time >= 0.005]
    tau = 1e-4                     # stress_window's default: the reported force lags tau / 2
    assert np.abs(late.piston_force - ks * v * (late.time - tau / 2)).max() <= 0.01 * ks * v * 0.005
    # the disc carries it to the floor (plus its weight); the piston sits F/kn_series lower
    m = RHO * math.pi * R * R * T
    last = h.iloc[-1]
    assert last.floor_force == pytest.approx(last.piston_force + m * 9.81, rel=1e-3)
    assert 0.01 - last.piston_y == pytest.approx(2 * ks * v * last.time / (E * R), rel=0.02)
    p = r.meta["parameters"]
    assert r.status == "ok" and p["press_stiffness"] == k and p["piston_mass"] == 0.01
    assert h.kinetic_energy.max() < 1e-3                 # no blow-up


def test_a_free_press_piston_oscillates_about_the_crosshead(tmp_path):
    # It starts at rest, the crosshead at -v: z = y - y_c = (v/w) sin(w t), w = sqrt(k/M)
    # (its weight is carried by the press), sampled 20 times a period.
    r = run(tmp_path, "free", PRESS.format(duration=0.01, y0=0.05))
    h = r.history
    z = np.abs(h.piston_y - (0.05 - 0.01 * h.time))
    amp = 0.01 / math.sqrt(1e5 / 0.01)
    assert z.max() <= amp * (1 + 1e-3) and z.max() >= 0.95 * amp, (z.max(), amp)
    assert (h.piston_force == 0).all()


def test_critical_step_holds_the_press_oscillator():
    from yade_scripts import laws
    law = laws.Law("cundall-strack", E, 0.3, 1.0, 0.2, RHO, 5e6)
    m = RHO * math.pi * R * R * T
    soft, _ = law.critical_step([R], [m], T, 0.01, 1.0)
    stiff, parts = law.critical_step([R], [m], T, 1e-4, 1e12)
    assert parts["press spring"] == pytest.approx(2 * math.sqrt(1e-4 / 1e12))
    assert min(parts, key=parts.get) == "piston normal"     # spring and contact on M
    assert parts["piston normal"] < parts["press spring"] and stiff < soft
    # k -> 0: the piston normal mode is the two-body contact oscillator
    _, p0 = law.critical_step([R], [m], T, 0.01, 1e-9)
    me = m * 0.01 / (m + 0.01)
    assert p0["piston normal"] == pytest.approx(2 / math.sqrt(E * R / me), rel=1e-6)


@pytest.mark.parametrize("law", ["viscoelastic", "cundall-strack", "mindlin"])
@pytest.mark.parametrize("mu_w", [None, 0.05, 0.5])
def test_wall_friction_sets_the_slide_on_a_tilted_floor(tmp_path, law, mu_w):
    wall = "" if mu_w is None else f"wall_friction = {mu_w}"
    r = run(tmp_path, f"slide_{law}_{mu_w}", SLIDE.format(wall=wall), f"engine.yade.law={law}")
    grains, _ = r.snapshots[0.05]
    g, th, t = 9.81, math.radians(40.0), 0.05
    mu = 0.2 if mu_w is None else mu_w
    a = float(grains.vx.iloc[0]) / t
    # Hertz-Mindlin's damped normal force (Tsuji, en) still rings a little on the floor:
    # the friction torque, mu N r, follows it (1.02 % at mu_w 0.05, en 0.05)
    tol = 0.02 if law == "mindlin" else 0.01
    if math.tan(th) > 3 * mu:                                # slides
        assert a == pytest.approx(g * (math.sin(th) - mu * math.cos(th)), rel=tol)
        alpha = -float(grains.omega.iloc[0]) / t
        assert alpha == pytest.approx(2 * mu * g * math.cos(th) / R, rel=tol)
    else:                                                    # rolls
        assert a == pytest.approx(2.0 / 3.0 * g * math.sin(th), rel=0.01)
    assert r.meta["parameters"]["wall_friction"] == mu


@pytest.mark.parametrize("law", ["viscoelastic", "cundall-strack", "mindlin"])
def test_wall_friction_with_grain_grain_contacts(tmp_path, law):
    # Two grains stacked on the floor: a grain-grain and a grain-wall pair. The frictAngle
    # MatchMaker once named only the grain-wall pair, and YADE aborted on the first
    # grain-grain contact ("no match for (0,0)").
    text = PRESS.format(duration=0.002, y0=0.03).replace(
        "x = [0.01]\ny = [0.005]\nradius = [0.005]", "x = [0.01, 0.01]\ny = [0.005, 0.015]\n"
        "radius = [0.005, 0.005]").replace("friction = 0.2", "friction = 0.2\nwall_friction = 0.4")
    r = run(tmp_path, f"two_{law}", text, f"engine.yade.law={law}")
    assert r.status == "ok" and len(r.history) == 21 and r.history.contacts.max() == 2
