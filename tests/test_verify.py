"""Verification checks: analytic values from the scenes, tolerances per engine, on synthetic runs.

The real engines run on the same scenes in tests/test_regression.py (one run per scene and
engine serves both suites); here the checks are tested on runs that are right, or wrong
by a known amount.
"""
import math

import numpy as np
import pytest

from comparison import schema, verify
from comparison.runio import RunWriter
from comparison.scene import load_scene
from conftest import REPO
from engine_runs import ENGINES, verification_run

VER = REPO / "scenes" / "verification"
NCOL = len(schema.load().output["history_columns"])


def _write(out, scene, engine, t_snap, grains, contacts, hist=None, breaks=(), status="ok"):
    hist = hist if hist is not None else [[0.0] + [0.0] * (NCOL - 1), [t_snap] + [0.0] * (NCOL - 1)]
    with RunWriter(out, engine, f"{engine} 1.0", scene) as w:
        for row in hist:
            w.history(row)
        for b in breaks:
            w.breakage(*b)
        w.snapshot(scene["snapshot_times"][-1], t_snap, grains, contacts)
        w.finish(status, dt=1e-5, steps=1, simulated_time=t_snap, message="",
                 failed_steps={"not_converged": 1} if status != "ok" else {})
    return out


def _grain(gid, x, y, r, vx=0.0, om=0.0, syy=0.0):
    return [gid, -1, 0, x, y, r, vx, 0.0, om, 0.0, syy, 0.0]


def test_expected_values_follow_the_scene_parameters():
    s = load_scene(VER / "disc_break.toml")
    assert verify.expected_break_force(s) == pytest.approx(5e6 * math.pi * 0.005 * 0.01 / 2)
    s2 = load_scene(VER / "disc_break.toml", ["material.compressive_strength=1e6"])
    assert verify.expected_break_force(s2) == pytest.approx(verify.expected_break_force(s) / 5)
    roll = load_scene(VER / "tilted_roll.toml")
    regime, a, alpha = verify.expected_tilted(roll)
    g, th = 9.81, math.radians(20)
    assert regime == "rolls" and a == pytest.approx(2 / 3 * g * math.sin(th), rel=1e-12)
    assert alpha == pytest.approx(-a / 0.005)
    regime, a, alpha = verify.expected_tilted(load_scene(VER / "tilted_slide.toml"))
    th = math.radians(40)
    assert regime == "slides" and a == pytest.approx(g * (math.sin(th) - 0.2 * math.cos(th)))
    assert alpha == pytest.approx(-2 * 0.2 * g * math.cos(th) / 0.005)
    # a higher friction makes the 40 degree disc roll
    regime, *_ = verify.expected_tilted(load_scene(VER / "tilted_slide.toml",
                                                   ["material.friction=0.5"]))
    assert regime == "rolls"


def _column_run(tmp_path, engine, error=0.0):
    s = load_scene(VER / "column.toml")
    order, below, syy = verify.expected_column(s)
    f = 1 + error
    g = [_grain(k, s.grains["x"][k], s.grains["y"][k], s.grains["radius"][k], syy=syy[k] * f)
         for k in range(3)]
    c = [[0, -1, 0.02, 0.0, 0.0, -1.0, below[0] * f, 0.0],
         [0, 1, 0.02, 0.01, 0.0, 1.0, below[1] * f, 0.0],
         [2, 1, 0.02, 0.018, 0.0, -1.0, below[2] * f, 0.0]]  # either order of i, j
    return _write(tmp_path / f"col_{engine}_{error}", s, engine, 0.05, g, c)


def test_column_checks_and_per_engine_tolerance(tmp_path):
    rows = verify.evaluate(_column_run(tmp_path, "reference"), "reference", "column")
    assert len(rows) == 7 and all(r.passed for r in rows)
    assert rows[0].expected == pytest.approx(1000 * math.pi * 0.01 * 9.81 *
                                             (0.005 ** 2 + 0.004 ** 2 + 0.003 ** 2))
    # 0.5 % off: inside YADE's 1 % stiffness error, far outside the reference's
    assert all(r.passed for r in verify.evaluate(_column_run(tmp_path, "yade", 0.005), "yade",
                                                 "column"))
    bad = verify.evaluate(_column_run(tmp_path, "reference", 0.005), "reference", "column")
    assert not any(r.passed for r in bad[:-1]) and bad[-1].passed  # the run itself is ok
    assert bad[0].rel_error == pytest.approx(0.005, rel=1e-9)


def test_tilted_checks_use_the_final_snapshot(tmp_path):
    s = load_scene(VER / "tilted_slide.toml")
    _, a, alpha = verify.expected_tilted(s)
    t = 0.05
    run = _write(tmp_path / "slide", s, "yade", t, [_grain(0, 0.02, 0.005, 0.005, a * t,
                                                          alpha * t * 1.02)], [])
    rows = verify.evaluate(run, "yade", "tilted_slide")
    assert rows[0].passed and rows[0].rel_error < 1e-12
    assert not rows[1].passed and rows[1].rel_error == pytest.approx(0.02)


def _break_run(tmp_path, name, F_factor, n_frag=12, kept=None):
    s = load_scene(VER / "disc_break.toml")
    F = verify.expected_break_force(s)
    area = s["box.width"] * s["thickness"]
    rate = s["piston.pressure_rate"]
    tb = F * F_factor / area / rate + 0.5 * s["stress_window"]   # the window lags the ramp
    m0 = 1000 * math.pi * 0.005 ** 2 * 0.01
    kept = verify.metrics.pattern_area_fraction() if kept is None else kept
    hist = []
    for t in np.arange(0, 0.012 + 1e-12, 1e-4):
        broken = t >= tb
        pf = rate * max(t - 0.5 * s["stress_window"], 0.0) * area if not broken else 0.0
        row = [float(t), 0.01, pf, pf / area, pf, 0.0, 0.0, 0.0, 0.0, 0.0,
               12 if broken else 1, 1, int(broken), m0 * (kept if broken else 1.0), 0.0]
        hist.append(row)
    frags = range(1, 1 + n_frag)
    return _write(tmp_path / name, s, "reference", 0.012, [_grain(0, 0.01, 0.005, 0.005)], [],
                  hist, [(tb, 0, 0.01, 0.005, 0.005, 0, 0.0, -5e6, 0.0, frags)])


def test_disc_break_checks(tmp_path):
    rows = verify.evaluate(_break_run(tmp_path, "good", 1.0), "reference", "disc_break")
    assert [r.passed for r in rows] == [True] * 6, [(r.check, r.rel_error, r.tolerance)
                                                    for r in rows]
    base, _ = verify.base_tolerance("reference", load_scene(VER / "disc_break.toml"))
    assert rows[0].tolerance < base + 2.5e-3  # + two dt of the ramp + the weights
    rows = verify.evaluate(_break_run(tmp_path, "late", 1.01, n_frag=11, kept=0.9), "reference",
                           "disc_break")
    by = {r.check.split(" (")[0]: r for r in rows}
    assert not by["applied force at breakage p(t_break - tau/2) width T"].passed
    assert not by["fragments of the breakage"].passed
    assert not by["mass kept"].passed


def test_a_flagged_run_fails_its_status_row_only(tmp_path):
    s = load_scene(VER / "tilted_roll.toml")
    _, a, alpha = verify.expected_tilted(s)
    run = _write(tmp_path / "roll", s, "reference", 0.05,
                 [_grain(0, 0.02, 0.005, 0.005, a * 0.05, alpha * 0.05)], [],
                 status="not_converged")
    rows = verify.evaluate(run, "reference", "tilted_roll")
    assert [r.passed for r in rows] == [True, True, False]
    assert "status not_converged, 1 failed steps" in rows[-1].note


def test_missing_run_is_a_failing_row(tmp_path):
    rows = verify.evaluate(tmp_path / "nothing", "yade", "column")
    assert len(rows) == 1 and not rows[0].passed and "no such run folder" in rows[0].note


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("scene", sorted(p.stem for p in VER.glob("*.toml")))
def test_engine_passes_verification(engine, scene):
    rows = verify.evaluate(verification_run(engine, scene), engine, scene)
    failed = [f"{r.check}: expected {r.expected:.6g}, got {r.value:.6g} (rel {r.rel_error:.2e} "
              f"> {r.tolerance:.1e}) {r.note}" for r in rows if not r.passed]
    assert not failed, "\n".join(failed)
