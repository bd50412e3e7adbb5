"""Work-precision: error against the truth versus wall time, for both engines.

Points: the reference over dt x tolerance x gamma x Anderson memory (the default and
plain Gauss-Seidel, each its own family), YADE over young x dt_safety for each
stock law, on both scene windows (config.SCENES). Each point: median wall time of
`plan.repeats` runs (timing.py), status, error against the truth (error.py). Tables: the
cheapest setting per engine (and per YADE law) that reaches an error of 10 %, 1 % and
0.1 %, and the speed ratio YADE / reference at equal error (the least cost at which each
engine's points reach the level: the Pareto front read as a staircase).

A point is on a front only when its run completed (status ok or not_converged: the
reference flags the few steps that reach the cap, which the error then measures) with a
finite error that is not a lower bound; unstable runs and runs that did not break in
the window are drawn but kept off the fronts.
"""
import math

from . import error, pareto, truth
from .config import DEFAULT_ANDERSON, SCENES
from .context import slug
from .timing import Point

LEVELS = (0.1, 0.01, 0.001)
USABLE = ("ok", "not_converged")


def _points(ctx, key, w):
    p, pts = ctx.plan, []
    base = ctx.runs_dir("work_precision", key)
    for dt in p.ref_dt:
        for tol in p.ref_tol:
            for g in p.ref_gamma:
                for aa in p.ref_anderson:
                    tags = {"scene": key, "family": ref_family(aa), "dt": dt,
                            "tolerance": tol, "gamma": g, "anderson": aa}
                    sets = w.sets([f"engine.reference.dt={dt!r}",
                                   f"engine.reference.tolerance={tol!r}",
                                   f"engine.reference.gamma={g!r}",
                                   f"engine.reference.anderson_memory={aa!r}"])
                    name = slug({"dt": dt, "tol": tol, "g": g, "aa": aa})
                    pts.append(Point("reference", w.path, sets, base / "reference" / name, tags))
    for law in p.yade_laws:
        for E in p.yade_young:
            for s in p.yade_dt_safety:
                tags = {"scene": key, "family": f"yade {law}", "law": law, "young": E,
                        "dt_safety": s}
                sets = w.sets([f"engine.yade.law={law}", f"engine.yade.young={E!r}",
                               f"engine.yade.dt_safety={s!r}"])
                pts.append(Point("yade", w.path, sets,
                                 base / "yade" / slug({"law": law, "E": E, "s": s}), tags))
    return pts


def ref_family(memory):
    """The default solver (Anderson memory as in the schema) is "reference"."""
    return "reference" if memory == DEFAULT_ANDERSON else f"reference anderson={memory}"


def setting(row):
    if row["engine"] == "reference":
        return (f"dt={row['dt_set']:g} s, tol={row['tolerance']:g}, gamma={row['gamma']:g}, "
                f"anderson={row['anderson']:g}")
    return f"{row['law']}, E={row['young']:g} Pa, dt_safety={row['dt_safety']:g}"


def usable(row):
    return (row["status"] in USABLE and not row["lower_bound"]
            and row["error"] is not None and math.isfinite(row["error"]))


def tables(rows, key):
    """Cheapest settings per engine (and YADE law) per level, and speed ratios."""
    groups = {"reference": [r for r in rows if r["engine"] == "reference"],
              "yade": [r for r in rows if r["engine"] == "yade"]}
    for fam in sorted({r["family"] for r in rows if r["family"] != "reference"}):
        groups[fam] = [r for r in rows if r["family"] == fam]
    cheap = []
    costs = {}
    for g, rs in groups.items():
        rs = [r for r in rs if usable(r)]
        c = [r["wall_s"] for r in rs]
        e = [r["error"] for r in rs]
        costs[g] = (c, e)
        for lv in LEVELS:
            k = pareto.cheapest(c, e, lv)
            cheap.append({"scene": key, "group": g, "level": lv,
                          "setting": setting(rs[k]) if k is not None else "not reached",
                          "wall_s": rs[k]["wall_s"] if k is not None else math.nan,
                          "error": rs[k]["error"] if k is not None else math.nan,
                          "status": rs[k]["status"] if k is not None else "",
                          "best_error": min(e) if e else math.nan})
    ratios = []
    ref, yade = costs["reference"], costs["yade"]
    for lv in list(LEVELS) + pareto.levels_between(ref[1], yade[1]):
        ratios.append({"scene": key, "level": lv,
                       "reference_s": pareto.cost_at(*ref, lv), "yade_s": pareto.cost_at(*yade, lv),
                       "yade_over_reference": pareto.ratio_at_equal_error(ref, yade, lv),
                       "kind": "table level" if lv in LEVELS else "front"})
    return cheap, ratios


def run(ctx):
    res = {"scenes": {}}
    all_rows, all_cheap, all_ratios = [], [], []
    for key, w in SCENES.items():
        truth_run = truth.load(ctx, key)
        pts = ctx.runner.run(_points(ctx, key, w), label=f"work-precision {key}")
        rows = []
        for p in pts:
            e = error.safe_against(truth_run, p.out) if p.complete else error.Error(note=p.status)
            r = {**p.record(), **e.row()}
            r["dt_set"] = p.tags.get("dt")
            r["dt"] = p.meta.get("dt")
            r["setting"] = setting(r)
            rows.append(r)
        cheap, ratios = tables(rows, key)
        for g in ("reference", "yade"):
            rs = [r for r in rows if r["engine"] == g]
            c = [r["wall_s"] if usable(r) else math.nan for r in rs]
            e = [r["error"] if usable(r) else math.nan for r in rs]
            for k in pareto.front(c, e):
                rs[k]["on_front"] = True
        for r in rows:
            r.setdefault("on_front", False)
        res["scenes"][key] = {"cheapest": cheap, "ratios": ratios}
        all_rows += rows
        all_cheap += cheap
        all_ratios += ratios
        ctx.log(f"work-precision {key}: {len(rows)} points")
    res["rows"] = all_rows
    res["csv"] = str(ctx.csv(all_rows, "work_precision"))
    res["cheapest_csv"] = str(ctx.csv(all_cheap, "work_precision_cheapest"))
    res["ratios_csv"] = str(ctx.csv(all_ratios, "work_precision_ratios"))
    return res
