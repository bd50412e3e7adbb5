"""`diff RUN_A RUN_B`: the metrics table of two runs (printed, CSV and JSON).

RUN_A is the run the other is measured against (relative errors divide by RUN_A's
curve). Metrics are defined in metrics.py and documented in README "Comparison metrics".
"""
import csv
import json
import math
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import align, metrics
from .runio import RunFormatError, read_run

CURVES = ("piston_stress", "rev_syy")
WINDOWS = ("pre-break", "all")


class DiffError(Exception):
    """Two runs that cannot be compared at all (failed, empty, no overlap in time)."""


@dataclass
class Row:
    metric: str
    quantity: str
    axis: str = ""
    window: str = ""
    a: float = float("nan")      # the value for run A, when the metric has one per run
    b: float = float("nan")
    value: float = float("nan")  # the comparison itself (relative error, b - a, ...)
    unit: str = ""
    note: str = ""               # why there is no value, or a caveat

    @property
    def defined(self):
        return not (isinstance(self.value, float) and math.isnan(self.value))


@dataclass
class DiffResult:
    runs: list
    rows: list = field(default_factory=list)

    def to_json(self):
        def clean(v):
            return None if isinstance(v, float) and not math.isfinite(v) else v
        return {"runs": self.runs,
                "rows": [{k: clean(v) for k, v in asdict(r).items()} for r in self.rows]}

    def find(self, metric, quantity="", axis="", window=""):
        for r in self.rows:
            if (r.metric, r.quantity, r.axis, r.window) == (metric, quantity, axis, window):
                return r
        raise KeyError((metric, quantity, axis, window))


def usable(run, label):
    """Raises DiffError unless the run finished with at least two history rows."""
    if run.status == "failed":
        msg = run.meta.get("message") or "no message"
        raise DiffError(f"{label} ({run.path}): status failed ({msg}); nothing to compare")
    if len(run.history) < 2:
        raise DiffError(f"{label} ({run.path}): history.csv has {len(run.history)} row(s); "
                        f"nothing to compare")


def load(path, label):
    try:
        run = read_run(path, snapshots=False)
    except RunFormatError as e:
        raise DiffError(f"{label}: {e}") from None
    partial = run.path.with_name(run.path.name + ".partial")
    if partial.exists():            # a later run into the same folder did not finish
        print(f"diff: warning: {label} ({run.path}) has {partial} beside it: a later run "
              f"did not finish; comparing the older, complete one", file=sys.stderr)
    usable(run, label)
    return run


def run_summary(run, label):
    m = run.meta
    return {"label": label, "path": str(run.path), "engine": m["engine"],
            "engine_version": m["engine_version"], "status": m["status"],
            "failed_steps": metrics.failed_step_count(m), "failed_steps_detail": m["failed_steps"],
            "steps": m.get("steps"), "dt": m.get("dt"), "wall_seconds": m.get("wall_seconds"),
            "simulated_time": m.get("simulated_time"), "rows": int(len(run.history)),
            "breakages": int(len(run.breakage)), "scene": m["scene"],
            "overrides": m.get("overrides", [])}


def _curve_rows(ra, rb, la, lb, windows):
    rows = []
    tb_a, tb_b = metrics.first_breakage(ra), metrics.first_breakage(rb)
    firsts = [t for t in (tb_a, tb_b) if t is not None]
    for axis in align.AXES:
        x_break = None
        if firsts:
            # the window ends at the last sample of either run before the first breakage
            xa = align.to_abscissa(ra, axis, [tb_a])[0] if tb_a is not None else math.inf
            xb = align.to_abscissa(rb, axis, [tb_b])[0] if tb_b is not None else math.inf
            x_break = min(xa, xb)
        for q in CURVES:
            ca = align.curve(ra, q, axis, la)
            cb = align.curve(rb, q, axis, lb)
            for w in windows:
                upto, note, skip = None, "", False
                if w == "pre-break" and x_break is None:
                    note = "no breakage in either run: the window is the whole overlap"
                elif w == "pre-break" and min(len(ca), len(cb)) >= 2:
                    ends = [align.last_sample_before(c, x_break) for c in (ca, cb)]
                    if None in ends:
                        skip, note = True, "the first breakage comes before the second sample"
                    else:
                        upto = min(ends)
                for metric, fn in (("rel_L2", metrics.rel_l2), ("rel_Linf", metrics.rel_linf)):
                    row = Row(metric, q, axis, w, unit="1")
                    if skip:
                        row.note = note
                    else:
                        try:
                            grid, ya, yb = align.common_grid(ca, cb, upto)
                            row.value = fn(ya, yb)
                            row.note = (f"{len(grid)} points on [{grid[0]:.6g}, {grid[-1]:.6g}] "
                                        f"{align.UNITS[axis]}" + (f"; {note}" if note else ""))
                        except (align.AlignError, metrics.Undefined) as e:
                            row.note = _why_no_curve(ra, rb, q, axis, la, lb) or str(e)
                    rows.append(row)
    return rows


def _why_no_curve(ra, rb, q, axis, la, lb):
    for run, label in ((ra, la), (rb, lb)):
        if run.history[q].isna().all():
            return f"{label} has no {q} (" + ("no piston" if q == "piston_stress"
                                             else "no [rev] band or an empty one") + ")"
        if axis == "displacement" and run.history["piston_y"].isna().all():
            return f"{label} has no piston: no displacement axis"
    return ""


def _breakage_rows(ra, rb, la, lb):
    rows = []
    ta, tb = metrics.first_breakage(ra), metrics.first_breakage(rb)
    for axis in align.AXES:
        row = Row("first_break", "breakage", axis, unit=align.UNITS[axis])
        if ta is None or tb is None:
            none = [lbl for lbl, t in ((la, ta), (lb, tb)) if t is None]
            row.note = f"no breakage in {' and '.join(none)}: no shift"
            if ta is not None:
                row.a = float(align.to_abscissa(ra, axis, [ta])[0])
            if tb is not None:
                row.b = float(align.to_abscissa(rb, axis, [tb])[0])
        else:
            row.a = float(align.to_abscissa(ra, axis, [ta])[0])
            row.b = float(align.to_abscissa(rb, axis, [tb])[0])
            row.value = row.b - row.a
            row.note = f"b - a ({lb} minus {la})"
        if axis == "displacement" and ra.history["piston_y"].isna().all():
            row.a = row.b = row.value = float("nan")
            row.note = "no piston: no displacement axis"
        rows.append(row)

    row = Row("breakages", "count", "displacement", "all", a=float(len(ra.breakage)),
              b=float(len(rb.breakage)))
    try:
        da = align.to_abscissa(ra, "displacement", metrics.breakage_times(ra))
        db = align.to_abscissa(rb, "displacement", metrics.breakage_times(rb))
        xa, xb = align.displacement(ra), align.displacement(rb)
        lo = max(np.nanmin(xa), np.nanmin(xb))
        hi = min(np.nanmax(xa), np.nanmax(xb))
        if not hi > lo:
            raise align.AlignError("no overlap on displacement")
        grid = np.linspace(lo, hi, max(len(xa), len(xb)))
        row.value, where = metrics.max_count_difference(da, db, grid)
        row.note = f"max |N_b(d) - N_a(d)| over the overlap, reached at d = {where:.6g} m"
    except (align.AlignError, ValueError) as e:
        row.note = "no piston: no displacement axis" if ra.history["piston_y"].isna().all() \
            else str(e)
    rows.append(row)

    row = Row("mass_lost_fraction", "mass", unit="1")
    fr, notes, expected = [], [], None
    for run, label in ((ra, la), (rb, lb)):
        try:
            mb = metrics.mass_balance(run)
            fr.append(mb["fraction"])
            expected = mb["expected_fraction"]
            if mb["note"]:
                notes.append(f"{label}: {mb['note']}")
        except metrics.Undefined as e:
            fr.append(float("nan"))
            notes.append(f"{label}: {e}")
    row.a, row.b = fr
    if all(math.isfinite(f) for f in fr):
        row.value = row.b - row.a
    if len(ra.breakage) == 0 and len(rb.breakage) == 0:
        notes.append("no breakage in either run")
    if expected is not None:
        notes.append(f"lost mass / broken parents' mass, b - a; the pattern predicts "
                     f"{100 * expected:.2f} %")
    row.note = "; ".join(notes)
    rows.append(row)

    row = Row("mass_balance_error", "mass", unit="1")
    errs = []
    for run, label in ((ra, la), (rb, lb)):
        try:
            errs.append(metrics.mass_balance(run)["rel_error"] if len(run.breakage) else 0.0)
        except metrics.Undefined:
            errs.append(float("nan"))
    row.a, row.b = errs
    row.value = max(errs) if all(math.isfinite(e) for e in errs) else float("nan")
    row.note = "|lost - expected| / expected per run (0 without breakage); value: the worse"
    rows.append(row)
    return rows


def _labels(ra, rb):
    la, lb = ra.meta["engine"], rb.meta["engine"]
    if la == lb:
        la, lb = f"{la}:{ra.path.name}", f"{lb}:{rb.path.name}"
        if la == lb:
            la, lb = f"A:{ra.path}", f"B:{rb.path}"
    return la, lb


def compute(ra, rb, windows=WINDOWS, labels=None):
    """The DiffResult of two read runs; raises DiffError when they cannot be compared."""
    la, lb = labels or _labels(ra, rb)
    usable(ra, la)
    usable(rb, lb)
    ta, tb = align.curve(ra, "time", "time"), align.curve(rb, "time", "time")
    if not min(ta.x[-1], tb.x[-1]) > max(ta.x[0], tb.x[0]):
        raise DiffError(f"the runs do not overlap in time: {la} covers [{ta.x[0]:.6g}, "
                        f"{ta.x[-1]:.6g}] s, {lb} [{tb.x[0]:.6g}, {tb.x[-1]:.6g}] s")
    res = DiffResult([run_summary(ra, la), run_summary(rb, lb)])
    res.rows += _curve_rows(ra, rb, la, lb, windows)
    res.rows += _breakage_rows(ra, rb, la, lb)
    return res


def _fmt(v, unit=""):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if unit == "1":
        return f"{100 * v:.3g} %"
    return f"{v:.4g}" + (f" {unit}" if unit and unit != "1" else "")


def table(res):
    """The metrics as text lines (what `diff` prints)."""
    la, lb = res.runs[0]["label"], res.runs[1]["label"]
    lines = [f"runs: A = {la} ({res.runs[0]['path']}), B = {lb} ({res.runs[1]['path']})"]
    for r in res.runs:
        lines.append(f"  {r['label']}: {r['engine_version']}, status {r['status']}, "
                     f"{r['failed_steps']} failed steps of {r['steps']}, "
                     f"wall {r['wall_seconds']:.3g} s, {r['breakages']} breakages")
    head = ("metric", "quantity", "axis", "window", "A", "B", "value", "note")
    body = [(r.metric, r.quantity, r.axis, r.window, _fmt(r.a, r.unit), _fmt(r.b, r.unit),
             _fmt(r.value, r.unit), r.note) for r in res.rows]
    widths = [max(len(str(x[i])) for x in [head] + body) for i in range(len(head) - 1)]
    for x in [head] + body:
        lines.append("  ".join(str(c).ljust(w) for c, w in zip(x, widths)) + "  " + x[-1])
    return lines


def write(res, prefix):
    """PREFIX.csv (the rows) and PREFIX.json (runs and rows)."""
    prefix = Path(prefix)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    data = res.to_json()
    with open(f"{prefix}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(data["rows"][0]) if data["rows"] else ["metric"])
        w.writeheader()
        for r in data["rows"]:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    Path(f"{prefix}.json").write_text(json.dumps(data, indent=2) + "\n")
    return Path(f"{prefix}.csv"), Path(f"{prefix}.json")


def default_prefix(a, b):
    a, b = Path(a), Path(b)
    parent = a.parent if a.parent == b.parent else Path(".")
    return parent / f"diff_{a.name}_{b.name}"


def main(run_a, run_b, window="both", out=None):
    windows = WINDOWS if window == "both" else (window,)
    try:
        ra, rb = load(run_a, "RUN_A"), load(run_b, "RUN_B")
        res = compute(ra, rb, windows)
    except DiffError as e:
        print(f"diff: cannot compare: {e}", file=sys.stderr)
        return 1
    print("\n".join(table(res)))
    csv_path, json_path = write(res, out or default_prefix(run_a, run_b))
    print(f"written: {csv_path}, {json_path}")
    return 0
