"""The issues' speed targets, on the default study: oedometer32 run whole, by each engine.

Targets (TARGETS): the reference's whole study under 1 s (issue 3), YADE's under 30 s
with the breakage hook under 20 % of the run (issue 4). Each engine runs the scene as
`make run` does, no override, `plan.targets_repeats` times (1 in quick mode;
timing.Runner: the median of the engine's own wall_seconds, and of the hook share).

Beside each verdict, where the time goes. Reference: the Gauss-Seidel work by how each
step's solve ended (run.json stats.solves and timing.solve_seconds_by_ending):
converged, stopped by the jam detector, or at the iteration cap; and its wall time phase
by phase (run.json timing.phases_seconds: setup, detection, solve, integration, stress,
fragmentation, output, other), the Newton stage's share of the solve beside. YADE: steps, the
hook's share of the loop's CPU time (run.json parameters.hook_share) and its seconds.
"""
import statistics

from .config import VELOCITY
from .timing import Point

# (engine, quantity, limit, unit, issue): the quantity must stay below the limit.
TARGETS = (
    ("reference", "wall_s", 1.0, "s", "3"),
    ("yade", "wall_s", 30.0, "s", "4"),
    ("yade", "hook_share", 0.20, "", "4"),
)
ENDINGS = ("converged", "jam_detected", "iteration_cap")
FINISHED = ("ok", "not_converged")     # runs that reached the scene's duration


def _median(vals):
    v = [x for x in vals if x is not None and x == x]
    return statistics.median(v) if v else None


def measured(pt, quantity):
    """The median of a quantity over a point's attempts (None when no run finished)."""
    if pt.status not in FINISHED:
        return None
    if quantity == "wall_s":
        return pt.wall
    return _median([a.meta.get("parameters", {}).get(quantity) for a in pt.attempts])


def verdicts(points):
    """One row per target: measured median, limit, met (None: no finished run)."""
    rows = []
    for eng, q, limit, unit, issue in TARGETS:
        pt = points.get(eng)
        v = measured(pt, q) if pt else None
        rows.append({"engine": eng, "quantity": q, "limit": limit, "unit": unit, "issue": issue,
                     "measured": v, "met": None if v is None else v < limit,
                     "status": pt.status if pt else "not run",
                     "runs": len(pt.attempts) if pt else 0})
    return rows


def solve_breakdown(meta):
    """Rows of the reference's solve work by ending, from one run.json."""
    solves = meta.get("stats", {}).get("solves", {})
    secs = meta.get("timing", {}).get("solve_seconds_by_ending", {})
    total_cs = sum(solves.get(e, {}).get("contact_sweeps", 0) for e in ENDINGS)
    total_s = sum(secs.get(e, 0) for e in ENDINGS)
    rows = []
    for e in ENDINGS:
        d = solves.get(e, {})
        steps = d.get("steps", 0)
        rows.append({"ending": e, "steps": steps, "sweeps": d.get("sweeps", 0),
                     "sweeps_per_step": d.get("sweeps", 0) / steps if steps else None,
                     "contact_sweeps": d.get("contact_sweeps", 0),
                     "contact_sweep_share": d.get("contact_sweeps", 0) / total_cs if total_cs else None,
                     "solve_s": secs.get(e), "solve_share": secs.get(e, 0) / total_s if total_s else None})
    return rows


def phase_breakdown(meta):
    """Rows of the reference's wall time by phase of its steps, from one run.json."""
    tm = meta.get("timing", {})
    ph = tm.get("phases_seconds", {})
    wall = meta.get("wall_seconds")

    def row(phase, v):
        return {"phase": phase, "seconds": v, "share": v / wall if wall else None}

    rows = [row(k, v) for k, v in ph.items()]
    if ph and tm.get("newton_seconds") is not None:   # within solve: its Newton stage
        rows.insert(list(ph).index("solve") + 1, row("solve: Newton stage", tm["newton_seconds"]))
    return rows


def run(ctx):
    base = ctx.runs_dir("targets")
    pts = {e: Point(e, VELOCITY, [], base / e, {"scene": "oedometer32"}) for e in ("reference", "yade")}
    ctx.runner.run(list(pts.values()), repeats=ctx.plan.targets_repeats,
                   label="targets (default oedometer32)")
    rows = verdicts(pts)
    for r in rows:
        ctx.log(f"targets: {r['engine']} {r['quantity']} = {r['measured']} (limit {r['limit']}): "
                f"{'met' if r['met'] else 'missed' if r['met'] is False else 'no result'}")
    ref = pts["reference"].meta
    brk = solve_breakdown(ref) if ref else []
    phases = phase_breakdown(ref) if ref else []
    y = pts["yade"].meta
    yp = y.get("parameters", {}) if y else {}
    yade = {"steps": y.get("steps"), "hook_cpu_s": yp.get("hook_cpu_seconds"),
            "loop_cpu_s": yp.get("loop_cpu_seconds"), "breakage_checks": yp.get("breakage_checks"),
            "status": pts["yade"].status} if y else {}
    return {"rows": rows, "reference_solves": brk, "reference_phases": phases, "yade": yade,
            "reference_steps": ref.get("steps") if ref else None,
            "records": [p.record() for p in pts.values()],
            "csv": str(ctx.csv(rows, "targets")),
            "solves_csv": str(ctx.csv(brk, "targets_reference_solves")),
            "phases_csv": str(ctx.csv(phases, "targets_reference_phases"))}
