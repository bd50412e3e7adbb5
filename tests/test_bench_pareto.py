"""comparison/bench/pareto.py and fit.py: Pareto front, cheapest setting, ratios, slopes."""
import math

import pytest

from comparison.bench import fit, pareto


def test_front_keeps_only_non_dominated_points():
    costs = [1.0, 2.0, 3.0, 1.5, 4.0, 2.5]
    errors = [0.5, 0.1, 0.2, 0.6, 0.01, 0.1]
    assert pareto.front(costs, errors) == [0, 1, 4]


def test_front_ignores_non_finite_points():
    costs = [1.0, math.nan, 2.0, 3.0]
    errors = [0.5, 0.001, math.inf, 0.1]
    assert pareto.front(costs, errors) == [0, 3]


def test_front_ties_keep_the_cheaper():
    assert pareto.front([1.0, 1.0, 2.0], [0.2, 0.1, 0.1]) == [1]


def test_cheapest_and_cost_at_level():
    costs = [1.0, 2.0, 3.0, 0.5]
    errors = [0.05, 0.005, 0.0005, 0.2]
    assert pareto.cheapest(costs, errors, 0.1) == 0
    assert pareto.cheapest(costs, errors, 0.01) == 1
    assert pareto.cheapest(costs, errors, 0.001) == 2
    assert pareto.cheapest(costs, errors, 1e-5) is None
    assert pareto.cost_at(costs, errors, 0.3) == 0.5
    assert math.isnan(pareto.cost_at(costs, errors, 1e-6))


def test_ratio_at_equal_error():
    a = ([1.0, 4.0], [0.1, 0.01])
    b = ([3.0, 20.0], [0.1, 0.01])
    assert pareto.ratio_at_equal_error(a, b, 0.1) == pytest.approx(3.0)
    assert pareto.ratio_at_equal_error(a, b, 0.01) == pytest.approx(5.0)
    assert math.isnan(pareto.ratio_at_equal_error(a, b, 0.001))


def test_levels_between_spans_the_common_range():
    lv = pareto.levels_between([0.5, 0.01], [0.1, 0.001], per_decade=1)
    assert lv[0] == pytest.approx(0.01) and lv[-1] == pytest.approx(0.1)
    assert pareto.levels_between([], [0.1]) == []
    assert pareto.levels_between([1.0], [0.01]) == []


def test_power_law_recovers_the_exponent():
    x = [1e2, 1e3, 1e4, 1e5]
    y = [3e-3 * v ** 1.05 for v in x]
    s, c, r2, n = fit.power_law(x, y)
    assert s == pytest.approx(1.05, abs=1e-12)
    assert c == pytest.approx(3e-3, rel=1e-9)
    assert r2 == pytest.approx(1.0) and n == 4


def test_power_law_skips_bad_points_and_needs_two():
    s, _, _, n = fit.power_law([10, 100, 1000], [1.0, math.nan, 100.0])
    assert s == pytest.approx(1.0) and n == 2
    s, _, _, n = fit.power_law([10, 0], [1.0, 2.0])
    assert math.isnan(s) and n == 1
