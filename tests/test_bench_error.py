"""comparison/bench/error.py: the work-precision error against a truth, on synthetic runs."""
import math

import pandas as pd
import pytest

from comparison.bench import error
from comparison.runio.reader import Run

COLS = ["time", "piston_y", "piston_force", "piston_stress", "floor_force", "left_force",
        "right_force", "rev_sxx", "rev_syy", "rev_sxy", "grains", "contacts", "broken", "mass",
        "kinetic_energy"]


def _run(stress, t_break, y0=0.1, rate=1e-3, n=50, dt=1e-4):
    t = [k * dt for k in range(n)]
    h = pd.DataFrame({c: [0.0] * n for c in COLS})
    h["time"] = t
    h["piston_y"] = [y0 - rate * v for v in t]
    h["piston_stress"] = [stress(v) for v in t]
    b = pd.DataFrame({"time": [t_break] if t_break is not None else [], "id": [0] * (t_break is not None),
                      "x": 0.0, "y": 0.0, "radius": 0.005, "generation": 0, "s1": 0.0, "s2": 0.0,
                      "angle": 0.0, "fragments": ""})
    meta = {"scene": "/nonexistent.toml", "overrides": [], "engine": "x", "status": "ok"}
    return Run(path=None, meta=meta, history=h, breakage=b)


def test_identical_runs_have_zero_error():
    a = _run(lambda t: 1e6 * t, 0.004)
    e = error.against(a, a)
    assert e.l2 == 0 and e.brk_d == 0 and e.brk_t == 0 and e.error == 0 and not e.lower_bound


def test_l2_and_break_errors():
    a = _run(lambda t: 1e6 * t, 0.004)
    b = _run(lambda t: 1.1e6 * t, 0.0044)
    e = error.against(a, b)
    assert e.l2 == pytest.approx(0.1, rel=1e-6)       # 10 % everywhere on the window
    assert e.brk_t == pytest.approx(0.1, rel=1e-9)
    assert e.brk_d == pytest.approx(0.1, rel=1e-9)    # d = rate * t
    assert e.error == pytest.approx(max(e.l2, e.brk_t, e.brk_d))


def test_run_without_breakage_gives_a_lower_bound():
    a = _run(lambda t: 1e6 * t, 0.002)
    b = _run(lambda t: 1e6 * t, None)
    e = error.against(a, b)
    assert e.lower_bound
    assert e.brk_t == pytest.approx((0.0049 - 0.002) / 0.002, rel=1e-9)
    assert e.l2 == 0.0


def test_zero_truth_stress_leaves_l2_undefined():
    a = _run(lambda t: 0.0, 0.003)
    b = _run(lambda t: 5.0, 0.003)
    e = error.against(a, b)
    assert math.isnan(e.l2) and "L2 undefined" in e.note
    assert e.error == 0.0
