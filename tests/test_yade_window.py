"""stress_window in YADE: yade_scripts.stress_window (pure numpy) and real runs.

The window mean is sum dt_i x_i / sum dt_i over the newest entries that span
K dt - dt/2, K = max(1, round(tau/dt)): the reference's last K steps (stress_window.hpp) at
a constant dt, about tau whatever YADE's changing dt. Known answers:
tau = 0 is the step's own value, bit for bit; a constant is its own mean whatever the
steps; a pulse of impulse J inside the window reads J/tau; a fragment's window starts
empty. The runs: a disc dropped on the floor (the window mean of the floor force peaks
at the impact's impulse over tau, then reads the weight) and the per-step formula at
stress_window = 0 (tests/test_yade_runs.py::test_snapshot_stress_is_readmes_formula).
"""
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from comparison.engines.yade import YadeEngine
from comparison.runio import read_run
from yade_scripts.stress_window import WIDTH, StressWindow, window_steps

REPO = Path(__file__).resolve().parent.parent


def filled(win, grains, walls):
    """Puts values in the window's step vector: grain terms (WIDTH, n) and 4 wall forces."""
    win.grain_block[...] = grains
    win.wall_block[...] = walls


def test_window_steps_round_like_the_reference():
    assert window_steps(0.0, 1e-6) == 1
    assert window_steps(1e-4, 1e-6) == 100
    assert window_steps(1e-4, 4e-7) == 250
    assert window_steps(2.5e-6, 1e-6) == 3           # halves away from zero (std::lround)
    assert window_steps(1e-7, 1e-6) == 1


def test_tau_zero_is_the_step_value_bit_for_bit():
    rng = np.random.default_rng(3)
    win = StressWindow(0.0, 1.3e-6, 4)
    assert not win.every_step
    for dt in (1.3e-6, 7.1e-7, 3.3e-7):
        g, w = rng.normal(size=(WIDTH, 4)) * 1e6, rng.normal(size=4)
        filled(win, g, w)
        win.push(dt)
        assert np.array_equal(win.grain_means(), g)
        assert [win.wall_means()[k] for k in ("piston", "floor", "left", "right")] == list(w)


def test_a_constant_is_its_own_mean_whatever_the_steps():
    win = StressWindow(1e-4, 1e-6, 3)
    g = np.arange(WIDTH * 3, dtype=float).reshape(WIDTH, 3) * 1e5 - 7e5
    for i in range(1000):
        dt = 1e-6 if i < 300 else 3.7e-7
        if i == 300:
            win.set_step(dt)                        # K 100 -> 270: filled by the new steps
        filled(win, g, [1.0, 2.0, 3.0, 4.0])
        win.push(dt)
        assert win.grain_means() == pytest.approx(g, rel=1e-12)
    assert win.k == 270 and win.count == 270 and win.span() == pytest.approx(270 * dt)
    assert win.wall_means()["right"] == pytest.approx(4.0, rel=1e-12)


def test_an_impulse_reads_its_area_over_tau():
    """A force pulse of impulse J over a few steps, inside the window: mean J / (K dt)."""
    tau, dt, J = 1e-4, 1.3e-6, 0.02
    win = StressWindow(tau, dt, 1)
    K = win.k
    means = []
    for i in range(4 * K):
        f = J / (5 * dt) if 2 * K <= i < 2 * K + 5 else 0.0  # 5 steps of force J/(5 dt)
        filled(win, np.zeros((WIDTH, 1)), [0.0, f, 0.0, 0.0])
        win.push(dt)
        means.append(win.wall_means()["floor"])
    peak = max(means)
    assert peak == pytest.approx(J / (K * dt), rel=1e-12)
    assert peak == pytest.approx(J / tau, rel=0.01)          # K dt = tau to dt/2
    held = [m for m in means if m > 0.999 * peak]
    assert len(held) == K - 4                                # while all 5 steps are inside
    assert means[-1] == 0.0 or abs(means[-1]) < 1e-9 * peak  # and then gone


def test_before_k_steps_the_mean_is_over_those_held():
    win = StressWindow(1e-4, 1e-6, 1)
    for i, v in enumerate((2.0, 4.0, 9.0)):
        filled(win, np.full((WIDTH, 1), v), [0.0] * 4)
        win.push(1e-6)
    assert win.grain_means()[0, 0] == pytest.approx(5.0)


def test_fragments_start_empty_and_parents_leave():
    """Grains 0, 1, 2 live; grain 1 breaks into two: its column goes, two zero columns come."""
    win = StressWindow(10e-6, 1e-6, 3)                        # K = 10
    for _ in range(10):
        filled(win, np.array([[1.0, 2.0, 3.0]] * WIDTH), [0.0] * 4)
        win.push(1e-6)
    win.follow([True, False, True], 2)
    assert win.n == 4
    assert win.grain_means()[0] == pytest.approx([1.0, 3.0, 0.0, 0.0])
    for i in range(5):                                        # the fragments load at 6
        filled(win, np.array([[1.0, 3.0, 6.0, 6.0]] * WIDTH), [0.0] * 4)
        win.push(1e-6)
    # zeros for the 5 steps before their birth, 6 for the 5 after: mean 3
    assert win.grain_means()[0] == pytest.approx([1.0, 3.0, 3.0, 3.0])


def reference_mean(hist, tau, dt_now):
    """The rule written out: the newest entries that span K dt_now - dt_now/2."""
    need = (window_steps(tau, dt_now) - 0.5) * dt_now
    held, span = [], 0.0
    for d, x in reversed(hist):
        if held and span >= need:
            break
        held.append((d, x))
        span += d
    return sum(d * x for d, x in held) / sum(d for d, _ in held)


def test_running_sums_match_a_direct_sum_over_long_random_runs():
    rng = np.random.default_rng(7)
    tau = 2e-5
    win = StressWindow(tau, 1e-6, 5)
    hist = []
    dt = 1e-6
    for i in range(2000):
        if i in (400, 1300, 1600):
            dt *= 0.6 if i < 1600 else 2.5                      # K 20 -> 33 -> 56 -> 22
            win.set_step(dt)
        g = rng.normal(size=(WIDTH, 5)) * 1e6
        filled(win, g, rng.normal(size=4))
        win.push(dt)
        hist.append((dt, g))
        assert np.abs(win.grain_means() - reference_mean(hist, tau, dt)).max() <= 1e-9 * 1e6
        if i >= 20:
            assert tau - dt <= win.span() < tau + 3e-6            # about tau, never short


# ---------------------------------------------------------------- a real run: a drop
DROP = '''name = "drop"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.04
output_interval = 1.0e-5
stress_window = 1.0e-4

[material]
density = 1000.0
friction = 0.2
compressive_strength = 1.0e12     # never breaks: the window is the fragmentation's
tensile_strength = 1.0e11

[box]
width = 0.04

[grains]
x = [0.02]
y = [0.006]                        # 1 mm above the floor: hits at 0.14 m/s after 14 ms
radius = [0.005]

[fragmentation]
enabled = true
'''


def test_the_floor_force_mean_of_an_impact_is_its_impulse_over_tau(tmp_path):
    engine = YadeEngine()
    why = engine.unavailable()
    if why:
        pytest.fail(f"the yade engine must be available: {why}")
    scene = tmp_path / "drop.toml"
    scene.write_text(DROP)
    out = tmp_path / "drop"
    p = subprocess.run(engine.command(scene, out), env=engine.env(), capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    h = read_run(out).history
    m = 1000.0 * math.pi * 0.005 ** 2 * 0.01
    v = np.sqrt(2 * h.kinetic_energy.to_numpy() / m)              # speed of the disc
    k_hit = int(np.argmax(h.floor_force.to_numpy() > 0))           # first row touching
    before, after = k_hit - 1, k_hit + 5                           # contact < 20 us
    J = m * (v[before] + v[after])                                  # the bounce's impulse
    assert v[before] == pytest.approx(math.sqrt(2 * 9.81 * 0.001), rel=0.01)
    assert v[after] < v[before]                                     # en = 0.3: it loses most
    peak = h.floor_force.max()
    # + the weight, and gravity's impulse over the rows between (small)
    assert peak == pytest.approx(J / 1e-4, rel=0.03)
    # a resting disc: a constant load, whose mean is the weight
    assert h.floor_force.iloc[-1] == pytest.approx(m * 9.81, rel=0.01)
    par = read_run(out).meta["parameters"]
    assert par["stress_window"] == 1e-4 and par["window_steps_initial"] > 50
