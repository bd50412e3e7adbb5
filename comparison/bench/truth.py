"""The truth: the reference solver refined in dt and tolerance until the quantity stops moving.

For each scene window (config.SCENES) the reference runs at dt = 1e-5 / 2^k s
(config.DT_LEVELS) for every tolerance of the plan; the truth is the finest dt at
`plan.truth_tol`. The table shows, per run, its first breakage and its error against
the truth, and, per level, how much the quantity moves when dt is halved (the error of
the level against the next finer one at the same tolerance). The truth has stopped
moving when that change between its two finest levels is below 1 % (the precision the
tables report); the change is kept as the truth's uncertainty and drawn as a floor on
the work-precision charts: smaller errors are not resolved.
"""
import math

from ..runio import read_run
from . import error
from .config import DT_LEVELS, SCENES
from .context import slug
from .timing import Point

STOPPED = 0.01


def _points(ctx, key, w):
    pts = []
    base = ctx.runs_dir("truth", key)
    combos = [(dt, tol) for tol in ctx.plan.truth_tols for dt in DT_LEVELS]
    if ctx.plan.mode == "full":
        combos.append((DT_LEVELS[-1], 1e-6))
    for dt, tol in combos:
        tags = {"scene": key, "dt": dt, "tolerance": tol}
        sets = w.sets([f"engine.reference.dt={dt!r}", f"engine.reference.tolerance={tol!r}"])
        pts.append(Point("reference", w.path, sets, base / slug({"dt": dt, "tol": tol}), tags))
    return pts


def run(ctx):
    res = {"scenes": {}}
    rows = []
    for key, w in SCENES.items():
        pts = ctx.runner.run(_points(ctx, key, w), repeats=1, label=f"truth {key}")
        by = {(p.tags["dt"], p.tags["tolerance"]): p for p in pts}
        tkey = (DT_LEVELS[-1], ctx.plan.truth_tol)
        truth_pt = by[tkey]
        truth = read_run(truth_pt.out, snapshots=False)
        info = error.truth_window(truth)
        for (dt, tol), p in by.items():
            e = error.safe_against(truth, p.out)
            finer = by.get((dt / 2, tol))
            ch = error.safe_against(read_run(finer.out, snapshots=False), p.out) \
                if finer and finer.complete else error.Error()
            run_ = read_run(p.out, snapshots=False) if p.complete else None
            t_b = error.metrics.first_breakage(run_) if run_ is not None else None
            d_b = error.d_first_break(run_) if run_ is not None else None
            rows.append({**p.record(), **e.row(),
                         "t_break_s": t_b, "d_break_m": d_b,
                         "change_to_half_dt": ch.error, "change_l2": ch.l2,
                         "change_break_d": ch.brk_d, "change_break_t": ch.brk_t,
                         "is_truth": (dt, tol) == tkey})
        # stopped moving? the change between the two finest levels at the truth tolerance
        last = by[(DT_LEVELS[-2], ctx.plan.truth_tol)]
        ch = error.safe_against(truth, last.out)
        tol_change = None
        others = [t for t in ctx.plan.truth_tols if t != ctx.plan.truth_tol] + \
            ([1e-6] if ctx.plan.mode == "full" else [])
        tol_changes = {}
        for t in others:
            if (DT_LEVELS[-1], t) in by and by[(DT_LEVELS[-1], t)].complete:
                tol_changes[t] = error.safe_against(truth, by[(DT_LEVELS[-1], t)].out).row()
        if tol_changes:
            tol_change = max((v["error"] for v in tol_changes.values()
                              if v["error"] == v["error"]), default=None)
        uncertainty = max([v for v in (ch.error, tol_change) if v is not None and
                           math.isfinite(v)], default=math.nan)
        res["scenes"][key] = {
            "truth_dir": str(truth_pt.out), "dt": DT_LEVELS[-1], "tolerance": ctx.plan.truth_tol,
            "duration": w.duration, "status": truth_pt.status,
            "failed_steps": truth_pt.failed_steps(), **info,
            "change_last_halving": ch.row(), "change_tolerance": tol_changes,
            "uncertainty": uncertainty,
            "stopped_moving": bool(math.isfinite(uncertainty) and uncertainty < STOPPED),
        }
        ctx.log(f"truth {key}: first breakage {info['t_break_s']} s at d = {info['d_break_m']} m; "
                f"change on the last halving {ch.error:.3g}, tolerance change {tol_change}")
    res["csv"] = str(ctx.csv(rows, "truth"))
    res["rows"] = rows
    return res


def load(ctx, key):
    """The truth run of a scene (run() must have been called in this bench)."""
    return read_run(ctx.results["truth"]["scenes"][key]["truth_dir"], snapshots=False)
