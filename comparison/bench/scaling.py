"""Scaling: cost per step against the number of grains p, both engines.

Packings of 10^2..10^5 grains (packings.py) under a 0.1 MPa pressure piston, no breakage.
Reference: `dem2d bench-step` (fragmentation off, after a warm-up): seconds per step at
a fixed 50 plain Gauss-Seidel sweeps with one bipotential step per contact (the kernel,
`--sweeps 50 --set engine.reference.local_iterations=1 --set
engine.reference.anderson_memory=0`: ns per contact per sweep), and to convergence with
the scene defaults (tolerance 1e-5, cap 3000, 3 local iterations, Anderson memory 3,
frozen shift, Newton) and with the paper's plain sequential Gauss-Seidel (Anderson and
Newton off): the exponent of the converged step per variant;
peak RSS (VmHWM of the process, timing.run_process). YADE: `comparison run --engine yade` for a fixed number of steps of the
default law (viscoelastic, E = 1e10, dt_safety 0.4); seconds per step = the loop's wall
time / steps (run.json, without start-up and scene building), peak RSS of the process.
Every figure is the median of `plan.scale_repeats` runs; exponents are least-squares
slopes of log(s/step) on log(p) (fit.py) over p >= 10^3 (10^2 is dominated by
per-step overheads) and over all sizes.
"""
import json
import math
import statistics

from .. import engines
from ..paths import DEM2D
from . import fit, packings
from .timing import run_process

STEPS = {100: (200, 20), 1000: (50, 5), 10000: (10, 2), 100000: (4, 1)}
CONV_STEPS = {100: (200, 20), 1000: (20, 5), 10000: (4, 2), 100000: (2, 1)}
YADE_STEPS = {100: 2000, 1000: 500, 10000: 100, 100000: 20}


def _bench_step(scene, steps, warmup, sweeps=None, sets=(), timeout=3600):
    argv = [str(DEM2D), "bench-step", str(scene), "--steps", str(steps), "--warmup", str(warmup)]
    if sweeps:
        argv += ["--sweeps", str(sweeps)]
    for s in sets:
        argv += ["--set", s]
    rc, wall, rss, out, err = run_process(argv, timeout=timeout)
    if rc != 0:
        raise RuntimeError(f"bench-step failed ({rc}): {err.strip()[-300:]}")
    d = json.loads(out[out.index("{"):])
    d["process_rss_kb"] = rss
    return d


def _median(ds, key):
    v = [d[key] for d in ds if d.get(key) is not None and d[key] == d[key]]
    return statistics.median(v) if v else math.nan


def reference(ctx, n, scene):
    reps = ctx.plan.scale_repeats
    out = {}
    s, w = STEPS[n]
    plain = ["engine.reference.local_iterations=1", "engine.reference.anderson_memory=0"]
    kern = [_bench_step(scene, s, w, sweeps=50, sets=plain) for _ in range(reps)]
    s, w = CONV_STEPS[n]
    conv = [_bench_step(scene, s, w) for _ in range(reps)]
    # the converged step per variant: the defaults (Gauss-Seidel with Anderson, frozen
    # shift on a plateau, Newton) and the paper's plain Gauss-Seidel (sequential order)
    paper = ["engine.reference.anderson_memory=0", "engine.reference.newton_iterations=0",
             "engine.reference.solve_order=sequential"]
    conv_plain = [_bench_step(scene, s, w, sets=paper) for _ in range(reps)]
    out.update({
        "kernel_s_per_step": _median(kern, "seconds_per_step"),
        "kernel_ns_per_contact_sweep": _median(kern, "gs_ns_per_contact_iteration"),
        "detect_ns_per_grain": _median(kern, "detect_ns_per_grain"),
        "contacts": _median(kern, "mean_contacts"),
        "converged_s_per_step": _median(conv, "seconds_per_step"),
        "converged_ns_per_contact_sweep": _median(conv, "gs_ns_per_contact_iteration"),
        "converged_sweeps_per_step": _median(conv, "mean_iterations"),
        "converged_not_converged_steps": _median(conv, "not_converged_steps"),
        "paper_converged_s_per_step": _median(conv_plain, "seconds_per_step"),
        "paper_converged_sweeps_per_step": _median(conv_plain, "mean_iterations"),
        "paper_not_converged_steps": _median(conv_plain, "not_converged_steps"),
        "peak_rss_mb": max(d["process_rss_kb"] for d in kern + conv + conv_plain) / 1024,
        "bench_step_reported_rss_mb": max(d["peak_rss_kb"] for d in kern + conv) / 1024,
        "runs": reps,
        "kernel_s_per_step_all": [d["seconds_per_step"] for d in kern],
        "converged_s_per_step_all": [d["seconds_per_step"] for d in conv],
    })
    return out


def yade_dt(ctx, scene):
    """YADE's time step on a packing scene (one tiny run)."""
    eng = engines.REGISTRY["yade"]
    out = ctx.runs_dir("scaling", "yade") / "dt_probe"
    from ..freshdir import fresh
    fresh(out)
    run_process(eng.command(scene, out, ["duration=1e-5", "output_interval=1e-5"]), eng.env(), 600)
    return json.loads((out / "run.json").read_text())["dt"]


def yade(ctx, n, scene, dt):
    eng = engines.REGISTRY["yade"]
    steps = YADE_STEPS[n]
    dur = steps * dt
    res = []
    for k in range(ctx.plan.scale_repeats):
        out = ctx.runs_dir("scaling", "yade") / f"pack{n}"
        from ..freshdir import fresh
        fresh(out)
        rc, wall, rss, _, err = run_process(
            eng.command(scene, out, [f"duration={dur!r}", f"output_interval={dur!r}"]), eng.env(),
            ctx.plan.timeout)
        if rc != 0 or not (out / "run.json").is_file():
            return {"yade_status": f"exit {rc}: {err.strip()[-200:]}"}
        m = json.loads((out / "run.json").read_text())
        loop = m["parameters"].get("loop_wall_seconds", m["wall_seconds"])
        res.append({"s": loop / max(1, m["steps"]), "rss": rss, "proc": wall, "steps": m["steps"]})
    return {"yade_s_per_step": statistics.median(r["s"] for r in res),
            "yade_s_per_step_all": [r["s"] for r in res],
            "yade_peak_rss_mb": max(r["rss"] for r in res) / 1024,
            "yade_process_wall_s": statistics.median(r["proc"] for r in res),
            "yade_steps": res[0]["steps"], "yade_status": "ok"}


def run(ctx):
    rows = []
    where = ctx.out / "packings"
    dt = None
    for n in ctx.plan.scale_sizes:
        scene, csv, info = packings.get(n, where, ctx.log)
        row = {"grains": n, "packing_cached": info["cached"],
               "packing_seconds": info.get("seconds")}
        ctx.log(f"scaling {n}: reference bench-step")
        row.update(reference(ctx, n, scene))
        if n in ctx.plan.scale_yade_sizes and not engines.REGISTRY["yade"].unavailable():
            if dt is None:
                dt = yade_dt(ctx, scene)
            ctx.log(f"scaling {n}: yade, {YADE_STEPS[n]} steps of {dt:.3g} s")
            try:
                row.update(yade(ctx, n, scene, dt))
            except Exception as e:  # a timeout at 10^5 must not lose the rest
                row["yade_status"] = f"failed: {e}"
        rows.append(row)
        ctx.csv([{k: v for k, v in r.items() if not k.endswith("_all")} for r in rows], "scaling")
    fits = {}
    for col in ("kernel_s_per_step", "converged_s_per_step", "paper_converged_s_per_step",
                "yade_s_per_step"):
        for name, lo in (("p>=1e3", 1000), ("all", 0)):
            pts = [(r["grains"], r.get(col)) for r in rows if r["grains"] >= lo
                   and r.get(col) is not None]
            if len(pts) >= 2:
                s, c, r2, k = fit.power_law([p for p, _ in pts], [v for _, v in pts])
                fits[f"{col} {name}"] = {"slope": s, "prefactor": c, "r2": r2, "points": k}
    for k, v in fits.items():
        ctx.log(f"scaling fit {k}: exponent {v['slope']:.3f} (r2 {v['r2']:.4f}, {v['points']} sizes)")
    return {"rows": rows, "fits": fits, "yade_dt": dt,
            "csv": str(ctx.csv([{k: v for k, v in r.items() if not k.endswith("_all")}
                                for r in rows], "scaling")),
            "fits_csv": str(ctx.csv([{"series": k, **v} for k, v in fits.items()], "scaling_fits"))}
