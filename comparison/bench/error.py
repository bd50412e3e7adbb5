"""The error of a run against the truth, built from the diff stage's metric functions.

All numbers are relative and measured within the truth's window, on the piston
displacement axis d = y0 - piston_y of comparison/align.py:

- ``l2``: rel_L2 (comparison/metrics.py) of piston_stress(d) of the run against the
  truth's, on the common uniform grid of comparison/align.common_grid that ends at the
  truth's last history row before its first breakage, and before its first jammed row
  (a row with converged = 0 while the piston carries force, under a velocity-driven
  piston: Gauss-Seidel stalled there, far from the rigid answer, so the force is
  whatever the iteration cap makes it). The run is measured on the truth's window, so a run that breaks early
  is charged for its post-break curve. Undefined when the truth's piston stress is zero
  over the window (oedometer32: the rigid packing jams and breaks on the step the piston
  touches it, so its pre-jam window carries no piston force).
- ``brk_d``: |d_b(run) - d_b(truth)| / d_b(truth), d_b the piston displacement at the
  first breakage (metrics.first_breakage mapped by align.to_abscissa).
- ``brk_t``: the same on time. Under a velocity-driven piston d = v t, so it equals
  brk_d up to the initial gap; under the pressure ramp time is the load (p = rate * t)
  and the piston hardly moves once the packing is dense, so a displacement error can
  understate a late breakage.

A run with no breakage is charged with its last sample: a lower bound, flagged.
``error`` = the largest defined of the three: what the Pareto fronts and tables use.
"""
import math
from dataclasses import dataclass

import numpy as np

from .. import align, metrics
from ..runscene import scene_of


@dataclass
class Error:
    l2: float = math.nan
    brk_d: float = math.nan
    brk_t: float = math.nan
    error: float = math.nan
    t_break: float = math.nan      # the run's first breakage (s)
    d_break: float = math.nan      # and its piston displacement (m)
    lower_bound: bool = False      # break errors are lower bounds (no breakage in the run)
    note: str = ""

    def row(self):
        return {"err_l2": self.l2, "err_break_d": self.brk_d, "err_break_t": self.brk_t,
                "error": self.error, "t_break_s": self.t_break, "d_break_m": self.d_break,
                "lower_bound": self.lower_bound, "error_note": self.note}


def d_first_break(run):
    """Piston displacement (m) at the run's first breakage, or None without breakage."""
    t = metrics.first_breakage(run)
    if t is None:
        return None
    return float(align.to_abscissa(run, "displacement", [t])[0])


def first_jam_time(run):
    """Time of the first jammed row (converged = 0, piston force > 0, velocity piston)."""
    scene, _ = scene_of(run)
    if scene is None or scene.get("piston.control") != "velocity":
        return None
    h = run.history
    if "converged" not in h.columns:
        return None
    jam = (h["converged"].fillna(1) == 0) & (h["piston_force"].fillna(0) > 0)
    return float(h["time"][jam].iloc[0]) if jam.any() else None


def window_end(truth):
    """The truth's last displacement sample before its first breakage and first jam (m)."""
    c = align.curve(truth, "piston_stress", "displacement")
    ends = []
    db = d_first_break(truth)
    if db is not None:
        ends.append(db)
    tj = first_jam_time(truth)
    if tj is not None:
        ends.append(float(align.to_abscissa(truth, "displacement", [tj])[0]))
    if not ends:
        return float(c.x[-1])
    return align.last_sample_before(c, min(ends))


def against(truth, run):
    """Error of `run` against `truth` (both comparison.runio.Run)."""
    e = Error()
    notes = []
    t_t, t_r = metrics.first_breakage(truth), metrics.first_breakage(run)
    db_t, db_r = d_first_break(truth), d_first_break(run)
    upto = window_end(truth)
    ct = align.curve(truth, "piston_stress", "displacement", "truth")
    cr = align.curve(run, "piston_stress", "displacement", "run")
    try:
        if upto is None:
            raise align.AlignError("the truth breaks before its second row")
        _, yt, yr = align.common_grid(ct, cr, upto)
        e.l2 = metrics.rel_l2(yt, yr)
    except (align.AlignError, metrics.Undefined) as x:
        notes.append(f"L2 undefined: {x}")
    if t_t is not None:
        if t_r is not None:
            e.t_break, e.d_break = t_r, db_r
            e.brk_t = abs(t_r - t_t) / t_t
            e.brk_d = abs(db_r - db_t) / db_t
        elif len(run.history):
            t_end = float(run.history["time"].iloc[-1])
            e.brk_t = max(0.0, t_end - t_t) / t_t
            if len(cr):
                e.brk_d = max(0.0, float(cr.x[-1]) - db_t) / db_t
            e.lower_bound = True
            notes.append(f"no breakage by t = {t_end:.4g} s: break errors are lower bounds")
    defined = [v for v in (e.l2, e.brk_d, e.brk_t) if math.isfinite(v)]
    e.error = max(defined) if defined else math.nan
    e.note = "; ".join(notes)
    return e


def safe_against(truth, run_dir):
    """against() on a run folder; an Error with a note when the run cannot be read."""
    from ..runio import RunFormatError, read_run
    try:
        run = read_run(run_dir, snapshots=False)
    except RunFormatError as x:
        return Error(note=f"no run: {x}")
    if len(run.history) < 2:
        return Error(note="fewer than two history rows")
    try:
        return against(truth, run)
    except (align.AlignError, ValueError) as x:
        return Error(note=str(x))


def truth_window(truth):
    """(t_break, d_break, window end on d, first jam time) of the truth, for the page."""
    return {"t_break_s": metrics.first_breakage(truth), "d_break_m": d_first_break(truth),
            "window_end_d_m": window_end(truth), "t_first_jam_s": first_jam_time(truth),
            "rows_in_window": int(np.sum(align.curve(truth, "piston_stress", "displacement").x
                                         <= (window_end(truth) or 0)))}
