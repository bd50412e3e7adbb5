"""Stability where methods fail.

- YADE: dt_safety from 0.1 to 3 of the critical step (yade_scripts' dt_c), per stock law,
  on oedometer32 over `plan.stab_velocity_duration` (the jam after the piston touches
  is where energy grows first) and on the pressure twin's window, and for the default law
  over the whole study (`plan.stab_whole_duration`: the compressed, fragmented packing's
  stiffest modes go unstable at a lower dt_safety, late): stable or blown up as the
  engine's detector says (run.json status `unstable` and its message: energy bound,
  velocity correlation, NaN/Inf, a grain out of the box), and the error against the
  truth where stable.
- Reference, gamma (x 1/W_nn) from 0.1 to 1.5: on the pressure twin's window at the
  finest work-precision dt (not-converged steps, sweeps per step, error), and on a local
  problem dumped from it (`dem2d local-solve --gamma`, 1 and 3 local iterations): the
  residual reached in a fixed number of sweeps jumps where one step stops contracting,
  2/lambda_max(W_aa) = 0.667/W_nn for discs.
- Reference, the iteration cap (max_iterations) on the same window: error and
  not-converged steps.
- Reference, dt from 1e-6 to 1e-3 s on the pressure twin over 9.5 ms (past the default
  dt's first breakage at 8.73 ms): largest penetration (run.json stats) and error.
"""
import math

from . import error, localsolve, truth
from .config import OUTPUT_INTERVAL, SCENES
from .context import slug
from .timing import Point

GAMMA_DT = 3.125e-7          # the finest dt of the full work-precision grid
LOCAL_SWEEPS = 3000          # sweeps of the local-solve gamma sweep
LOCAL_STEP = 50              # the dumped step (t = 0.5 ms at dt 1e-5: the ramp, before the impact)
GAMMA_FINE = (0.62, 0.64, 0.66, 0.667, 0.67, 0.68, 0.7, 0.75)


def _err(ctx, key, p):
    t = truth.load(ctx, key)
    return error.safe_against(t, p.out) if p.complete else error.Error(note=p.status)


def yade_dt_safety(ctx):
    rows = []
    p = ctx.plan
    cases = [("velocity", law, p.stab_velocity_duration, p.stab_dt_safety) for law in p.stab_laws] + \
            [("pressure", p.stab_laws[0], SCENES["pressure"].duration, p.stab_dt_safety)]
    if p.stab_whole_dt_safety:
        # the whole study: a slow blow-up of the compressed packing's stiffest modes shows
        # only late (yade_scripts/stability.py, the velocity correlation)
        cases.append(("velocity", p.stab_laws[0], p.stab_whole_duration, p.stab_whole_dt_safety))
    for key, law, dur, grid in cases:
        w = SCENES[key]
        base = ctx.runs_dir("stability", "yade", key)
        pts = []
        for s in grid:
            sets = [f"duration={dur!r}", "snapshot_times=[]", f"output_interval={OUTPUT_INTERVAL!r}",
                    f"engine.yade.law={law}", f"engine.yade.dt_safety={s!r}"]
            pts.append(Point("yade", w.path, sets, base / slug({"law": law, "s": s, "T": dur}),
                             {"scene": key, "law": law, "dt_safety": s, "duration": dur}))
        pts = ctx.runner.run(pts, repeats=1, label=f"stability yade {key} {law}")
        for pt in pts:
            e = _err(ctx, key, pt)
            r = {**pt.record(), **e.row(), "blown_up": pt.status == "unstable"}
            if r["blown_up"]:
                for k in ("err_l2", "err_break_d", "err_break_t", "error"):
                    r[k] = math.nan
            rows.append(r)
    thresholds = []
    for key, law, dur, _ in cases:
        rs = sorted([r for r in rows if r["scene"] == key and r["law"] == law
                     and r["duration"] == dur],
                    key=lambda r: r["dt_safety"])
        bad = [r["dt_safety"] for r in rs if r["blown_up"]]
        first_bad = min(bad) if bad else None
        good = [r["dt_safety"] for r in rs if not r["blown_up"] and r["status"] in ("ok", "not_converged")
                and (first_bad is None or r["dt_safety"] < first_bad)]
        thresholds.append({"scene": key, "law": law, "duration_s": dur,
                           "last_stable": max(good) if good else None,
                           "first_unstable": first_bad,
                           "unstable_above": sorted(bad),
                           "message": next((r["message"] for r in rs if r["blown_up"]), "")})
    return rows, thresholds


def reference_gamma(ctx):
    p = ctx.plan
    w = SCENES["pressure"]
    base = ctx.runs_dir("stability", "gamma")
    pts = []
    for L in p.stab_gamma_local:
        for g in p.stab_gamma:
            sets = w.sets([f"engine.reference.dt={GAMMA_DT!r}", f"engine.reference.gamma={g!r}",
                           f"engine.reference.local_iterations={L}"])
            pts.append(Point("reference", w.path, sets, base / slug({"L": L, "g": g}),
                             {"scene": "pressure", "gamma": g, "local_iterations": L,
                              "dt_set": GAMMA_DT}))
    pts = ctx.runner.run(pts, repeats=1, label="stability gamma (scene)")
    rows = []
    for pt in pts:
        e = _err(ctx, "pressure", pt)
        st = pt.meta.get("stats", {})
        steps = pt.meta.get("steps") or 1
        rows.append({**pt.record(), **e.row(),
                     "sweeps_per_step": st.get("gauss_seidel_iterations", math.nan) / steps,
                     "not_converged_fraction": pt.failed_steps() / steps if pt.meta else math.nan})
    # the local problem
    probs = localsolve.dump(w.path, w.sets(), [LOCAL_STEP], ctx.runs_dir("stability", "gamma_local"))
    prob = probs[LOCAL_STEP]
    local = []
    gammas = sorted(set(p.stab_gamma) | (set(GAMMA_FINE) if p.mode == "full" else set()))
    for L in sorted(set(p.stab_gamma_local) | {1}):
        for g in gammas:
            r = localsolve.solve(prob, tolerance=1e-12, max_iterations=LOCAL_SWEEPS, gamma=g,
                                 local_iterations=L)
            local.append({"problem": str(prob), "gamma": g, "local_iterations": L,
                          "sweeps": r.get("sweeps"), "seconds": r.get("seconds"),
                          "residual": r.get("residual"), "diverged": r["diverged"],
                          "contacts": r.get("contacts")})
    thr = {}
    for L in sorted({r["local_iterations"] for r in local}):
        rs = sorted([r for r in local if r["local_iterations"] == L], key=lambda r: r["gamma"])
        best = min(r["residual"] for r in rs if r["residual"] == r["residual"])
        # diverging: the residual stays orders above the best one reached
        bad = [r["gamma"] for r in rs if not (r["residual"] <= 1e3 * best)]
        good = [r["gamma"] for r in rs if r["residual"] <= 1e3 * best and (not bad or r["gamma"] < min(bad))]
        thr[L] = {"last_converging": max(good) if good else None,
                  "first_diverging": min(bad) if bad else None, "best_residual": best}
    return rows, local, thr


def reference_cap(ctx):
    w = SCENES["pressure"]
    base = ctx.runs_dir("stability", "cap")
    pts = []
    for c in ctx.plan.stab_caps:
        sets = w.sets([f"engine.reference.dt={GAMMA_DT!r}", f"engine.reference.max_iterations={c}"])
        pts.append(Point("reference", w.path, sets, base / slug({"cap": c}),
                         {"scene": "pressure", "max_iterations": c, "dt_set": GAMMA_DT}))
    pts = ctx.runner.run(pts, repeats=1, label="stability cap")
    rows = []
    for pt in pts:
        e = _err(ctx, "pressure", pt)
        steps = pt.meta.get("steps") or 1
        rows.append({**pt.record(), **e.row(),
                     "not_converged_fraction": pt.failed_steps() / steps if pt.meta else math.nan})
    return rows


def reference_dt(ctx):
    w = SCENES["pressure"]
    dur = ctx.plan.stab_dt_duration
    base = ctx.runs_dir("stability", "dt")
    pts = []
    for dt in ctx.plan.stab_dt:
        sets = [f"duration={dur!r}", "snapshot_times=[]", f"output_interval={OUTPUT_INTERVAL!r}",
                f"engine.reference.dt={dt!r}"]
        pts.append(Point("reference", w.path, sets, base / slug({"dt": dt}),
                         {"scene": "pressure", "dt_set": dt, "duration": dur}))
    pts = ctx.runner.run(pts, repeats=1, label="stability dt")
    rows = []
    for pt in pts:
        e = _err(ctx, "pressure", pt)
        rows.append({**pt.record(), **e.row()})
    return rows


def run(ctx):
    res = {}
    rows, thr = yade_dt_safety(ctx)
    res["yade"] = {"rows": rows, "thresholds": thr, "csv": str(ctx.csv(rows, "stability_yade_dt_safety"))}
    ctx.csv(thr, "stability_yade_thresholds")
    rows, local, gthr = reference_gamma(ctx)
    res["gamma"] = {"rows": rows, "local": local, "thresholds": gthr,
                    "csv": str(ctx.csv(rows, "stability_reference_gamma")),
                    "local_csv": str(ctx.csv(local, "stability_reference_gamma_local"))}
    rows = reference_cap(ctx)
    res["cap"] = {"rows": rows, "csv": str(ctx.csv(rows, "stability_reference_cap"))}
    rows = reference_dt(ctx)
    res["dt"] = {"rows": rows, "csv": str(ctx.csv(rows, "stability_reference_dt"))}
    for t in thr:
        ctx.log(f"stability yade {t['scene']} {t['law']}: last stable {t['last_stable']}, "
                f"first unstable {t['first_unstable']}")
    for L, t in gthr.items():
        ctx.log(f"stability gamma (local-solve, {L} local it.): converges up to "
                f"{t['last_converging']}, diverges from {t['first_diverging']}")
    return res
