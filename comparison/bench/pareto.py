"""Pareto fronts of (cost, error) points and the cheapest setting for an error level.

Pure functions on plain numbers (tests/test_bench_pareto.py). A point is usable when both
its cost and its error are finite and positive-or-zero; lower-bound errors (a run that
did not break in the window) and failed runs are left out by the caller.
"""
import math


def _ok(c, e):
    return c is not None and e is not None and math.isfinite(c) and math.isfinite(e)


def front(costs, errors):
    """Indices of the non-dominated points, by increasing cost (and decreasing error).

    A point is dominated when another is at most as expensive and at most as wrong and
    strictly better in one of the two.
    """
    idx = [k for k in range(len(costs)) if _ok(costs[k], errors[k])]
    idx.sort(key=lambda k: (costs[k], errors[k]))
    out, best = [], math.inf
    for k in idx:
        if errors[k] < best:
            out.append(k)
            best = errors[k]
    return out


def cheapest(costs, errors, level):
    """Index of the cheapest point with error <= level (None when there is none)."""
    idx = [k for k in range(len(costs)) if _ok(costs[k], errors[k]) and errors[k] <= level]
    return min(idx, key=lambda k: (costs[k], errors[k])) if idx else None


def cost_at(costs, errors, level):
    """The least cost that reaches error <= level (the front as a staircase); nan if none."""
    k = cheapest(costs, errors, level)
    return costs[k] if k is not None else math.nan


def ratio_at_equal_error(a, b, level):
    """cost_b / cost_a at the error level (a, b: (costs, errors)); nan unless both reach it."""
    ca, cb = cost_at(*a, level), cost_at(*b, level)
    return cb / ca if math.isfinite(ca) and math.isfinite(cb) and ca > 0 else math.nan


def levels_between(errors_a, errors_b, per_decade=4):
    """Error levels (geometric) that both sets of points reach: from the larger of the two
    smallest errors up to the smaller of the two largest."""
    ea = [e for e in errors_a if e is not None and math.isfinite(e) and e > 0]
    eb = [e for e in errors_b if e is not None and math.isfinite(e) and e > 0]
    if not ea or not eb:
        return []
    lo, hi = max(min(ea), min(eb)), min(max(ea), max(eb))
    if not lo <= hi:
        return []
    n = max(1, int(math.ceil(per_decade * math.log10(hi / lo))))
    return [lo * (hi / lo) ** (k / n) for k in range(n + 1)]
