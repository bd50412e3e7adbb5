"""Comparison metrics on synthetic curves with known answers."""
import math

import numpy as np
import pytest

from comparison import align, metrics
from comparison.runio import read_run
from synthetic import make_run, scene_file


def _c(x, y, axis="time", label="c"):
    return align.make_curve(x, y, axis, label)


def _on_grid(fa, fb, xa, xb, upto=None):
    return align.common_grid(_c(xa, fa(xa), label="a"), _c(xb, fb(xb), label="b"), upto)


def test_scaled_curve_gives_the_scale_in_both_norms():
    x = np.linspace(0, 1, 101)
    grid, a, b = _on_grid(lambda t: np.sin(3 * t) + 2, lambda t: 1.1 * (np.sin(3 * t) + 2), x, x)
    assert metrics.rel_l2(a, b) == pytest.approx(0.1, rel=1e-12)
    assert metrics.rel_linf(a, b) == pytest.approx(0.1, rel=1e-12)


def test_shifted_ramp_gives_the_analytic_shift_error():
    # a = t, b = t - tau on [0, T]: |b - a| = tau everywhere, so L_inf = tau/T and
    # L2 = tau / rms(t) -> sqrt(3) tau / T on a fine uniform grid
    T, tau = 1.0, 0.01
    x = np.linspace(0, T, 20001)
    grid, a, b = _on_grid(lambda t: t, lambda t: t - tau, x, x)
    assert metrics.rel_linf(a, b) == pytest.approx(tau / T, rel=1e-9)
    exact = tau / math.sqrt(np.mean(grid ** 2))
    assert metrics.rel_l2(a, b) == pytest.approx(exact, rel=1e-12)
    assert metrics.rel_l2(a, b) == pytest.approx(math.sqrt(3) * tau / T, rel=1e-3)


def test_noise_gives_its_rms_over_the_signal_rms():
    rng = np.random.default_rng(1)
    x = np.linspace(0, 2 * np.pi, 200001)
    a = np.sin(x)
    sigma = 0.01
    b = a + rng.normal(0.0, sigma, x.size)
    assert metrics.rel_l2(a, b) == pytest.approx(sigma * math.sqrt(2), rel=0.01)
    assert metrics.rel_linf(a, b) > 3 * sigma


def test_different_sampling_of_one_linear_curve_gives_zero():
    xa = np.arange(0, 0.04 + 1e-12, 1e-4)
    xb = np.arange(0, 0.04 + 1e-12, 3.7e-4)
    grid, a, b = _on_grid(lambda t: 5e6 * t, lambda t: 5e6 * t, xa, xb)
    assert len(grid) == np.count_nonzero(xa <= xb[-1])   # the denser run sets the grid
    assert metrics.rel_l2(a, b) < 1e-12 and metrics.rel_linf(a, b) < 1e-12


def test_different_sampling_of_a_smooth_curve_is_interpolation_error_only():
    xa = np.linspace(0, 1, 1001)
    xb = np.linspace(0, 1, 97)
    grid, a, b = _on_grid(np.sin, np.sin, xa, xb)
    h = xb[1] - xb[0]
    assert metrics.rel_linf(a, b) <= h * h / 8 / np.max(np.abs(a)) * 1.0001  # linear interp bound
    assert metrics.rel_l2(a, b) > 0


def test_grid_is_the_overlap_only():
    grid, a, b = _on_grid(lambda t: t, lambda t: t, np.linspace(0, 1, 11), np.linspace(0.5, 2, 16))
    assert grid[0] == 0.5 and grid[-1] == 1.0
    grid, _, _ = _on_grid(lambda t: t, lambda t: t, np.linspace(0, 1, 11), np.linspace(0, 1, 11),
                          upto=0.3)
    assert grid[-1] == pytest.approx(0.3)


def test_no_overlap_and_too_few_samples_are_errors():
    with pytest.raises(align.AlignError, match="no overlap"):
        _on_grid(lambda t: t, lambda t: t, np.linspace(0, 1, 5), np.linspace(2, 3, 5))
    with pytest.raises(align.AlignError, match="1 usable sample"):
        _on_grid(lambda t: t, lambda t: t, np.array([0.0]), np.linspace(0, 1, 5))


def test_zero_reference_curve_is_undefined():
    with pytest.raises(metrics.Undefined, match="the other is too"):
        metrics.rel_l2([0, 0], [0, 0])
    with pytest.raises(metrics.Undefined):
        metrics.rel_l2([0, 0], [0, 1])
    with pytest.raises(metrics.Undefined):
        metrics.rel_linf([0, 0], [1, 0])


def test_displacement_abscissa_is_monotone_and_nan_rows_are_dropped():
    c = align.make_curve([0, 1, 2, 1.5, 3, np.nan], [0, 1, 2, 9, 3, 4], "displacement")
    assert list(c.x) == [0, 1, 2, 3] and list(c.y) == [0, 1, 9, 3]  # plateau keeps the last


def test_breakage_counts_against_abscissa():
    grid = np.linspace(0, 1, 11)
    assert list(metrics.count_curve([0.25, 0.5, 0.5], grid)) == [0, 0, 0, 1, 1, 3, 3, 3, 3, 3, 3]
    n, where = metrics.max_count_difference([0.25, 0.5, 0.5], [0.45], grid)
    assert n == 2 and where == pytest.approx(0.5)


def test_pattern_area_fraction_is_the_apollonian_one():
    assert metrics.pattern_area_fraction() == pytest.approx(0.866391, abs=5e-7)


def test_mass_balance_of_a_run_that_follows_the_area_rule(tmp_path):
    sc = scene_file(tmp_path)
    t = np.arange(0, 0.01 + 1e-12, 1e-4)
    run = read_run(make_run(tmp_path / "r", sc, t, 1e5 * t, breaks=[(0.004, 0.005),
                                                                   (0.006, 0.0025)]))
    mb = metrics.mass_balance(run)
    parents = 1000 * math.pi * (0.005 ** 2 + 0.0025 ** 2) * 0.01
    assert mb["parents"] == pytest.approx(parents, rel=1e-12)
    assert mb["fraction"] == pytest.approx(1 - 0.866391, abs=1e-6)
    assert mb["rel_error"] < 1e-9 and mb["breakages"] == 2


def test_mass_balance_sees_a_wrong_loss_and_the_conserve_rule(tmp_path):
    t = np.arange(0, 0.01 + 1e-12, 1e-4)
    run = read_run(make_run(tmp_path / "r", scene_file(tmp_path), t, 1e5 * t,
                            breaks=[(0.004, 0.005)], loss_per_break=0.2))
    assert metrics.mass_balance(run)["rel_error"] == pytest.approx(0.2 / 0.133609 - 1, rel=1e-4)
    sc = scene_file(tmp_path, mass="conserve", name="c.toml")
    run = read_run(make_run(tmp_path / "c", sc, t, 1e5 * t, breaks=[(0.004, 0.005)]))
    mb = metrics.mass_balance(run)
    assert mb["expected"] == 0.0 and mb["lost"] == 0.0 and mb["rel_error"] == 0.0


def test_velocity_runs_align_on_displacement(tmp_path):
    # the same stress-displacement law driven at two speeds: equal on displacement
    sc = scene_file(tmp_path)
    ta = np.arange(0, 0.01 + 1e-12, 1e-4)
    tb = np.arange(0, 0.01 + 1e-12, 2.5e-4)
    ra = read_run(make_run(tmp_path / "a", sc, ta, 1e8 * 0.5 * ta, velocity=0.5))
    rb = read_run(make_run(tmp_path / "b", sc, tb, 1e8 * 0.25 * tb, velocity=0.25))
    grid, a, b = align.common_grid(align.curve(ra, "piston_stress", "displacement"),
                                   align.curve(rb, "piston_stress", "displacement"))
    assert grid[-1] == pytest.approx(0.0025) and metrics.rel_l2(a, b) < 1e-12
    grid, a, b = align.common_grid(align.curve(ra, "piston_stress", "time"),
                                   align.curve(rb, "piston_stress", "time"))
    assert metrics.rel_linf(a, b) == pytest.approx(0.5, rel=1e-9)
