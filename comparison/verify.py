"""`verify`: every engine on scenes/verification/*.toml against the analytic answers.

Expected values come from analytic.py, computed from each scene's own parameters (never
stored); each engine is held to the tolerance it can claim (`base_tolerance`). Runs go to
results/verification/<scene>/<engine>/, the table the report reads to
results/verification/verification.{csv,json}.
"""
import csv
import json
import math
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

from . import engines as eng_mod
from .engines.base import Engine
from . import metrics
from . import schema as sch
from .analytic import expected_break_force, expected_column, expected_tilted, masses
from .freshdir import fresh
from .paths import REPO
from .runio import RunFormatError, read_run
from .runscene import scene_of

SCENES_DIR = REPO / "scenes" / "verification"
OUT = REPO / "results" / "verification"
WALL = {"floor": -1, "left": -2, "right": -3, "piston": -4}


@dataclass
class Check:
    scene: str
    check: str
    engine: str
    expected: float
    value: float
    unit: str
    rel_error: float
    tolerance: float
    passed: bool
    why_tolerance: str = ""
    note: str = ""


def base_tolerance(engine, scene):
    """(relative tolerance, why) an engine can claim on a smooth analytic answer."""
    eng = eng_mod.REGISTRY.get(engine)
    return eng.accuracy(scene) if eng else Engine().accuracy(scene)


def _rel(value, expected):
    if expected == 0:
        return abs(value)
    return abs(value - expected) / abs(expected)


def _mk(scene, name, engine, expected, value, unit, tol, why, note=""):
    ok = math.isfinite(value) and _rel(value, expected) <= tol
    return Check(scene, name, engine, float(expected), float(value), unit,
                 float(_rel(value, expected)) if math.isfinite(value) else float("nan"),
                 float(tol), bool(ok), why, note)


def _final_snapshot(run):
    if not run.snapshots:
        raise RunFormatError(f"{run.path}: no snapshot")
    req = max(run.snapshots)
    snap = next(s for s in run.meta["snapshots"] if s["requested"] == req)
    grains, contacts = run.snapshots[req]
    return float(snap["time"]), grains, contacts


def _contact_fn(contacts, i, j):
    c = contacts[((contacts.i == i) & (contacts.j == j)) | ((contacts.i == j) & (contacts.j == i))]
    return float(c.fn.sum()) if len(c) else float("nan")


def check_column(scene, run, engine):
    tol, why = base_tolerance(engine, scene)
    name = scene.name
    t, grains, contacts = _final_snapshot(run)
    order, below, syy = expected_column(scene)
    out = []
    for k, gid in enumerate(order):
        other = WALL["floor"] if k == 0 else int(order[k - 1])
        label = "floor" if k == 0 else f"disc {other}"
        out.append(_mk(name, f"contact force {label} - disc {gid} (weight carried)", engine,
                       below[int(gid)], _contact_fn(contacts, int(gid), other), "N", tol, why,
                       f"snapshot t = {t:.6g} s"))
    for gid in order:
        g = grains[grains.id == gid]
        v = float(g.syy.iloc[0]) if len(g) else float("nan")
        out.append(_mk(name, f"sigma_yy disc {gid}", engine, syy[int(gid)], v, "Pa", tol, why))
    return out


def check_tilted(scene, run, engine):
    tol, why = base_tolerance(engine, scene)
    regime, a, alpha = expected_tilted(scene)
    t, grains, _ = _final_snapshot(run)
    g = grains[grains.id == 0]
    if not len(g) or t <= 0:
        vx = om = float("nan")
    else:
        vx, om = float(g.vx.iloc[0]) / t, float(g.omega.iloc[0]) / t
    note = f"vx/t and omega/t at the snapshot t = {t:.6g} s (starts at rest)"
    what = "(2/3) g sin(theta)" if regime == "rolls" else "g (sin(theta) - mu cos(theta))"
    out = [_mk(scene.name, f"acceleration ({regime}: {what})", engine, a, vx, "m/s^2", tol,
               why, note),
           _mk(scene.name, "angular acceleration (" + ("-a/r" if regime == "rolls"
               else "-2 mu g cos(theta)/r") + ")", engine, alpha, om, "rad/s^2", tol, why, note)]
    return out


def check_disc_break(scene, run, engine):
    tol, why = base_tolerance(engine, scene)
    name = scene.name
    F = expected_break_force(scene)
    area = scene["box.width"] * scene["thickness"]
    rate, p0 = scene["piston.pressure_rate"], scene.get("piston.pressure0", 0.0)
    g = math.hypot(*scene["gravity"])
    # terms the formula neglects: the disc's and the piston's weight
    weights = (float(masses(scene)[0]) / 2 + scene["piston.mass"]) * g / F
    out = []
    tb = metrics.first_breakage(run)
    if tb is None:
        nan = float("nan")
        out.append(_mk(name, "applied force at breakage p(t_break - tau/2) width T", engine, F, nan,
                       "N", tol, why, "the disc never broke"))
        return out
    dt = float(run.meta.get("dt") or 0.0)
    # the criterion is checked once a step and the theta-scheme loads at mid-step: the
    # force crosses F anywhere within a step and is seen up to half a step later
    step = 2 * rate * area * dt / F
    # it reads the mean over the stress window tau, which lags a linear ramp by tau / 2
    lag = 0.5 * scene["stress_window"]
    out.append(_mk(name, "applied force at breakage p(t_break - tau/2) width T", engine, F,
                   (p0 + rate * (tb - lag)) * area, "N", tol + step + weights,
                   why + f"; + two time steps of the ramp ({step:.1e}) + weights ({weights:.1e})",
                   f"t_break = {tb:.6g} s, tau = {scene['stress_window']:.3g} s"))
    h = run.history
    before = h[h.time < tb].dropna(subset=["piston_force"])
    if len(before) >= 2:
        (t1, f1), (t2, f2) = before[["time", "piston_force"]].to_numpy()[-2:]
        fh = f2 + (f2 - f1) / (t2 - t1) * (tb - t2)
        out.append(_mk(name, "piston force at breakage (history, extrapolated to t_break)",
                       engine, F, fh, "N", tol + step + weights, why + "; + step + weights",
                       f"from rows t = {t1:.6g}, {t2:.6g} s"))
    frags = str(run.breakage["fragments"].iloc[0]).split()
    out.append(_mk(name, "fragments of the breakage", engine, 12, len(frags), "", 0.0,
                   "a count: exact"))
    out.append(_mk(name, "grains at the end", engine, 12, float(h["grains"].iloc[-1]), "", 0.0,
                   "a count: exact (fragments do not break again)"))
    frac = metrics.pattern_area_fraction(scene.get("fragmentation.pattern", "apollonian12"))
    kept = frac if scene.get("fragmentation.mass", "area") == "area" else 1.0
    out.append(_mk(name, "mass kept (area rule: fragment area fraction)", engine, kept,
                   float(h["mass"].iloc[-1] / h["mass"].iloc[0]), "", 1e-9, "masses: round-off"))
    return out


CHECKS = {"column": check_column, "tilted_roll": check_tilted, "tilted_slide": check_tilted,
          "disc_break": check_disc_break}


def evaluate(run_dir, engine, scene_name):
    """The checks of one run folder (a failed or missing run is one failing row)."""
    try:
        run = read_run(run_dir)
    except RunFormatError as e:
        return [Check(scene_name, "run", engine, float("nan"), float("nan"), "", float("nan"),
                      0.0, False, "", str(e))]
    scene, note = scene_of(run)
    if scene is None:
        return [Check(scene_name, "run", engine, float("nan"), float("nan"), "", float("nan"),
                      0.0, False, "", note)]
    rows = CHECKS[scene.name](scene, run, engine)
    fs = metrics.failed_step_count(run.meta)
    rows.append(Check(scene_name, "run status ok, no failed step", engine, 0.0, float(fs), "",
                      float(fs), 0.0, run.status == "ok" and fs == 0, "the run itself",
                      f"status {run.status}, {fs} failed steps of {run.meta.get('steps')}"
                      + (f": {run.meta['message']}" if run.meta.get("message") else "")))
    if note:
        for r in rows:
            r.note = (r.note + "; " if r.note else "") + note
    return rows


def scenes(only=None):
    found = sorted(SCENES_DIR.glob("*.toml"))
    if only:
        found = [p for p in found if p.stem in only or str(p) in only]
    return found


def write(rows, out=OUT, unavailable=None):
    out.mkdir(parents=True, exist_ok=True)
    data = {"checks": [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                        for k, v in asdict(r).items()} for r in rows],
            "unavailable": unavailable or {},
            "passed": all(r.passed for r in rows) and bool(rows)}
    (out / "verification.json").write_text(json.dumps(data, indent=2) + "\n")
    with open(out / "verification.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(Check.__dataclass_fields__))
        w.writeheader()
        for r in data["checks"]:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    return out / "verification.json"


def read(out=OUT):
    p = Path(out) / "verification.json"
    return json.loads(p.read_text()) if p.is_file() else None


def run_all(names=None, only=None, jobs=2, out=OUT, timeout=600):
    """Runs the verification scenes; returns (rows, {engine: why unavailable})."""
    names = names or sorted(eng_mod.REGISTRY)
    unavailable, todo = {}, []
    for n in names:
        why = eng_mod.REGISTRY[n].unavailable()
        if why:
            unavailable[n] = why
        else:
            todo += [(n, s) for s in scenes(only)]

    def one(job):
        n, s = job
        d = out / s.stem / n
        fresh(d)
        try:
            eng_mod.REGISTRY[n].run(s, d, (), timeout=timeout, quiet=True)
        except Exception as e:  # a timeout: the run is reported as missing
            print(f"verify: {n} on {s.name}: {e}", file=sys.stderr)
        return evaluate(d, n, s.stem)

    with ThreadPoolExecutor(max(1, jobs)) as ex:
        rows = [r for rs in ex.map(one, todo) for r in rs]
    return rows, unavailable


def _fmt(v):
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.6g}"


def main(engines=None, scenes=None, jobs=2):
    rows, unavailable = run_all(engines, scenes, jobs)
    for n, why in unavailable.items():
        print(f"verify: engine {n} unavailable: {why}", file=sys.stderr)
    for r in rows:
        print(f"{'PASS' if r.passed else 'FAIL'}  {r.engine:9s} {r.scene:12s} {r.check}: "
              f"expected {_fmt(r.expected)}, got {_fmt(r.value)} {r.unit} "
              f"(rel. error {_fmt(r.rel_error)}, tolerance {r.tolerance:.2g})"
              + (f" [{r.note}]" if r.note and not r.passed else ""))
    path = write(rows, unavailable=unavailable)
    n_ok = sum(r.passed for r in rows)
    print(f"verify: {n_ok} of {len(rows)} checks pass; written {path}")
    return 0 if rows and n_ok == len(rows) and not unavailable else 1
