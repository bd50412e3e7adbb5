"""What went wrong in a run, in words a reader can act on."""
import math

import numpy as np

from .. import engines
from ..engines.base import Engine
from ..metrics import failed_step_count
from ..runscene import scene_of


def _span(t):
    t = np.asarray(t, float)
    if not len(t):
        return ""
    return f"t = {1e3 * t.min():.3g} to {1e3 * t.max():.3g} ms" if len(t) > 1 else \
        f"t = {1e3 * t[0]:.3g} ms"


def not_converged_rows(run):
    """Times of history rows flagged converged = 0 (empty when the engine writes no such column)."""
    h = run.history
    if "converged" not in h.columns:
        return np.zeros(0)
    c = h["converged"].to_numpy(dtype=float)
    return h["time"].to_numpy(dtype=float)[np.isfinite(c) & (c < 0.5)]


def unstable_time(run):
    """Time of the last row of an unstable run (where the curve stops), else None."""
    if run.status != "unstable" or run.history.empty:
        return None
    return float(run.history["time"].iloc[-1])


def findings(run):
    """[(level, sentence)], level 'ok' | 'warn' | 'bad'."""
    meta, out = run.meta, []
    scene, note = scene_of(run)
    eng = meta["engine"]
    steps = meta.get("steps") or 0
    failed = failed_step_count(meta)
    control = scene.get("piston.control") if scene is not None else None
    knob = lambda k, d=None: scene.get(f"engine.{eng}.{k}", d) if scene is not None else d
    if run.status == "failed":
        out.append(("bad", f"The run crashed: {meta.get('message') or 'no message'}. "
                           f"Nothing it wrote can be trusted."))
    if failed:
        kinds = meta.get("failed_steps")
        detail = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in kinds.items() if v) \
            if isinstance(kinds, dict) else str(kinds)
        rows = not_converged_rows(run)
        where = f", flagged on {len(rows)} of {len(run.history)} history rows ({_span(rows)})" \
            if len(rows) else ""
        cap, jam = knob("max_iterations"), knob("jam_window")
        stop = []
        if cap:
            stop.append(f"max_iterations = {cap}")
        if jam:
            stop.append(f"jam_window = {jam}")
        sentence = (f"{failed} of {steps} steps did not converge ({detail}{where})"
                    + (f": the solver stopped them at its cap or jam detector "
                       f"({', '.join(stop)})" if stop else "") + ". ")
        if control == "velocity":
            sentence += ("The rigid packing is jammed under the imposed piston velocity: the "
                         "solver stalled far from the rigid answer (where one exists it carries "
                         "much larger forces: the packing nearly locks; `make bench`, The jam), "
                         "so the piston force on those steps depends on where the solver stopped ("
                         + (", ".join(stop) or "its iteration cap") + "), not on the physics. "
                         "Read those parts of the curves as 'jammed', not as values; the "
                         "pressure-driven twin (oedometer32_pressure) is well-posed.")
        else:
            sentence += ("The contact solve did not reach its tolerance: raise "
                         f"engine.{eng}.max_iterations, or check that gamma ≤ 0.5.")
        out.append(("warn", sentence))
    elif len(not_converged_rows(run)):
        rows = not_converged_rows(run)
        out.append(("warn", f"{len(rows)} history rows are flagged converged = 0 "
                            f"({_span(rows)}), although run.json counts no failed step."))
    if run.status == "unstable":
        t = unstable_time(run)
        plug = engines.REGISTRY.get(eng)
        fix = (plug or Engine()).unstable_advice(knob)
        out.append(("bad", f"The run became numerically unstable and stopped at "
                           f"t = {1e3 * t:.3g} ms ({meta.get('message') or 'no message'}). "
                           f"The curve ends there; {fix}."))
    if run.status == "not_converged" and not failed:
        out.append(("warn", f"Status not_converged: {meta.get('message') or 'no message'}."))
    if note:
        out.append(("warn", f"{note}: the parameters shown are the file's, not necessarily "
                            f"the run's."))
    for w in meta.get("warnings") or []:
        out.append(("warn", f"Warning from the run: {w}"))
    sim = meta.get("simulated_time")
    dur = scene.get("duration") if scene is not None else None
    dt = float(meta.get("dt") or 0.0)
    if run.status != "failed" and sim is not None and dur and sim < dur - max(1.5 * dt,
                                                                              1e-9 * dur):
        out.append(("warn", f"The run covers {1e3 * sim:.3g} ms of the scene's "
                            f"{1e3 * dur:.3g} ms."))
    if "iterations" in run.history.columns:
        it = run.history["iterations"].to_numpy(dtype=float)
        it = it[np.isfinite(it)]
        if len(it):
            out.append(("ok" if not failed else "warn",
                        f"Gauss-Seidel iterations per step (at the history rows): median "
                        f"{np.median(it):.0f}, max {it.max():.0f}."))
    if not out or all(level == "ok" for level, _ in out):
        wall = meta.get("wall_seconds")
        out.insert(0, ("ok", f"Ran to the end without a failed step: {steps} steps"
                             + (f", {wall:.3g} s wall" if wall is not None else "") + "."))
    return out


def is_finite(v):
    return isinstance(v, (int, float)) and math.isfinite(v)
