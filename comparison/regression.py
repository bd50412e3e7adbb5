"""Stored curves (tests/curves/<engine>/<case>.csv): written by `regold`, compared by pytest.

A stored curve is history.csv's standard columns under a header of `# key: <JSON>` lines
(engine, version, scene and its SHA-256, overrides, date, reason, and one
`# tolerance <column>: {"rel": r, "abs": a}` line per column), like LAMMPS's unit-test
YAML headers. Comparison is CSVDiff-like (MOOSE): a value differs when
|new - stored| > abs AND |new - stored| > rel * max(|new|, |stored|); two empty cells are
equal. Only `regold` writes these files.
"""
import datetime
import io
import json
import math
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from . import engines as eng_mod
from .engines.base import Engine
from . import schema as sch
from .paths import REPO
from .runio import RunFormatError, read_run
from .scene import sha256_file

CURVES = REPO / "tests" / "curves"
COLUMNS = list(sch.load().output["history_columns"])
COUNTS = ("grains", "contacts", "broken")


@dataclass(frozen=True)
class Case:
    name: str
    scene: str                    # path relative to the repository
    sets: tuple = ()              # overrides for every engine
    engine_sets: dict = field(default_factory=dict)   # engine -> extra overrides
    why: str = ""

    def overrides(self, engine):
        return list(self.sets) + list(self.engine_sets.get(engine, ()))


CASES = (
    Case("oedometer32", "scenes/oedometer32.toml", ("duration=0.005", "snapshot_times=[0.005]"),
         why="the paper's oedometer under the press, first 5 ms: loading from the first "
             "step and the first breakage (reference 3.6 ms, YADE 4.2 ms; YADE: about 8 s)"),
    Case("oedometer80", "scenes/oedometer80.toml", ("duration=0.008", "snapshot_times=[0.008]"),
         why="the study scene's first packing, first 8 ms: its first breakages"),
    Case("oedometer32_pressure", "scenes/oedometer32_pressure.toml",
         ("duration=0.005", "snapshot_times=[0.005]"),
         why="the pressure-driven twin, first 5 ms (YADE: about 5 s)"),
    Case("column", "scenes/verification/column.toml", why="verification scene, whole"),
    Case("tilted_roll", "scenes/verification/tilted_roll.toml", why="verification scene, whole"),
    Case("tilted_slide", "scenes/verification/tilted_slide.toml", why="verification scene, whole"),
    Case("disc_break", "scenes/verification/disc_break.toml", why="verification scene, whole"),
)
BY_NAME = {c.name: c for c in CASES}


def _floors(scale):
    """Absolute floors by column (SI units), far below each quantity's physical scale."""
    base = {"time": 1e-12, "piston_y": 1e-12, "piston_force": 1e-9, "piston_stress": 1e-6,
            "floor_force": 1e-9, "left_force": 1e-9, "right_force": 1e-9, "rev_sxx": 1e-6,
            "rev_syy": 1e-6, "rev_sxy": 1e-6, "mass": 1e-15, "kinetic_energy": 1e-12}
    return {k: v * scale for k, v in base.items()}


DEFAULT_TOL = Engine.regression_tolerance   # an engine no longer registered


def tolerances(engine):
    """({column: (rel, abs)}, why)."""
    eng = eng_mod.REGISTRY.get(engine)
    rel, scale, why = eng.regression_tolerance if eng else DEFAULT_TOL
    floors = _floors(scale)
    return {c: ((0.0, 0.0) if c in COUNTS else (rel, floors[c])) for c in COLUMNS}, why


def curve_path(engine, case, root=CURVES):
    return Path(root) / engine / f"{case}.csv"


def header_lines(meta, case, reason, tol, why):
    scene = REPO / case.scene
    head = {
        "engine": meta["engine"], "engine_version": meta["engine_version"], "case": case.name,
        "scene": case.scene, "scene_sha256": sha256_file(scene),
        "grains_sha256": meta.get("grains_sha256"), "overrides": meta.get("overrides", []),
        "status": meta["status"], "failed_steps": meta.get("failed_steps"),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "reason": reason or "(no reason given)", "case_why": case.why, "tolerance_why": why,
    }
    lines = ["# stored curve v1 (rewritten only by `make regold`, compared by "
             "tests/test_regression.py)"]
    lines += [f"# {k}: {json.dumps(v)}" for k, v in head.items()]
    lines += [f"# tolerance {c}: {json.dumps({'rel': r, 'abs': a})}" for c, (r, a) in tol.items()]
    return lines


def _raw_columns(history_csv):
    """The standard columns of a history.csv as the engine wrote them (text, not re-printed)."""
    import csv
    with open(history_csv, newline="") as f:
        rows = list(csv.reader(f))
    idx = [rows[0].index(c) for c in COLUMNS]
    return "\n".join(",".join(r[i] for i in idx) for r in rows) + "\n"


def read_history(run_dir):
    """history.csv parsed round-trip exactly (pandas' default parser may be 1 ulp off)."""
    return pd.read_csv(Path(run_dir) / "history.csv", float_precision="round_trip")


def write_curve(path, run, case, reason):
    tol, why = tolerances(run.meta["engine"])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = _raw_columns(run.path / "history.csv")
    path.write_text("\n".join(header_lines(run.meta, case, reason, tol, why)) + "\n" + body)
    return path


def read_curve(path):
    """(header dict with a 'tolerance' dict, DataFrame)."""
    text = Path(path).read_text()
    head, tol, body = {}, {}, []
    for line in text.splitlines():
        if line.startswith("#"):
            key, sep, val = line[1:].strip().partition(": ")
            if not sep or not re.fullmatch(r"[a-z_0-9]+( [a-z_0-9]+)?", key):
                continue
            if key.startswith("tolerance "):
                t = json.loads(val)
                tol[key[len("tolerance "):]] = (float(t["rel"]), float(t["abs"]))
            else:
                head[key] = json.loads(val)
        else:
            body.append(line)
    head["tolerance"] = tol
    return head, pd.read_csv(io.StringIO("\n".join(body) + "\n"), float_precision="round_trip")


@dataclass
class Mismatch:
    ok: bool
    message: str = ""


def compare(stored, new, tol):
    """CSVDiff-like comparison of the stored DataFrame with the new one, column by column."""
    missing = [c for c in stored.columns if c not in new.columns]
    if missing:
        return Mismatch(False, f"the new run has no column(s) {', '.join(missing)}")
    if len(stored) != len(new):
        return Mismatch(False, f"row count: stored {len(stored)}, new {len(new)} "
                        f"(duration or output_interval changed?)")
    first, worst = None, None
    for c in stored.columns:
        a = stored[c].to_numpy(dtype=float)
        b = new[c].to_numpy(dtype=float)
        rel, ab = tol.get(c, (0.0, 0.0))
        both_nan = np.isnan(a) & np.isnan(b)
        d = np.where(both_nan, 0.0, np.abs(b - a))
        d = np.where(np.isnan(d), np.inf, d)            # one empty cell, one number
        scale = np.maximum(np.abs(a), np.abs(b))
        allowed = np.maximum(ab, rel * np.nan_to_num(scale))
        bad = np.flatnonzero(d > allowed)
        if not len(bad):
            continue
        k = int(bad[0])
        if first is None or k < first[0]:
            first = (k, c)
        ratio = np.where(allowed > 0, d / np.where(allowed > 0, allowed, 1), np.inf)
        kw = int(np.argmax(np.where(d > allowed, ratio, -1)))
        relerr = d[kw] / scale[kw] if scale[kw] > 0 else math.inf
        if worst is None or ratio[kw] > worst[0]:
            worst = (ratio[kw], c, kw, relerr)
    if first is None:
        return Mismatch(True)
    k, c = first
    t = stored["time"].iloc[k] if "time" in stored else k
    _, wc, wk, wrel = worst
    tw = stored["time"].iloc[wk] if "time" in stored else wk
    rel, ab = tol.get(c, (0.0, 0.0))
    msg = (f"first differing row {k} (time {t:.6g}): column {c}: stored "
           f"{stored[c].iloc[k]!r}, new {new[c].iloc[k]!r} (tolerance rel {rel:g}, abs {ab:g}); "
           f"worst column {wc}: relative error {wrel:.3g} at row {wk} (time {tw:.6g}), "
           f"stored {stored[wc].iloc[wk]!r}, new {new[wc].iloc[wk]!r}")
    return Mismatch(False, msg)


def check(engine, case, run_dir, root=CURVES):
    """Mismatch of a fresh run folder against the stored curve (missing curve: a mismatch)."""
    path = curve_path(engine, case.name, root)
    if not path.is_file():
        return Mismatch(False, f"no stored curve {path.relative_to(REPO) if path.is_relative_to(REPO) else path}"
                               f": run `make regold` (or `python3 -m comparison regold "
                               f"--engine {engine}`) to create it")
    head, stored = read_curve(path)
    sha = sha256_file(REPO / case.scene)
    if head.get("scene_sha256") != sha:
        return Mismatch(False, f"{path.name}: {case.scene} changed since the curve was stored "
                               f"(SHA-256 {head.get('scene_sha256', '?')[:12]} -> {sha[:12]}): "
                               f"if on purpose, `make regold --reason ...`")
    if head.get("overrides") != case.overrides(engine):
        return Mismatch(False, f"{path.name}: stored with overrides {head.get('overrides')}, "
                               f"the case now uses {case.overrides(engine)}: make regold")
    try:
        run = read_run(run_dir, snapshots=False)
    except RunFormatError as e:
        return Mismatch(False, f"the new run is not usable: {e}")
    if run.meta.get("grains_sha256") != head.get("grains_sha256"):
        return Mismatch(False, f"{path.name}: the grains file changed since the curve was "
                               f"stored: make regold")
    res = compare(stored, read_history(run_dir), head["tolerance"])
    if not res.ok:
        res.message = f"{path.name} ({engine}, stored {head.get('date')}): {res.message}"
    return res


def run_case(engine, case, out, timeout=600):
    e = eng_mod.REGISTRY[engine]
    return e.run(REPO / case.scene, out, case.overrides(engine), timeout=timeout, quiet=True)


def regold(engines=None, reason="", cases=None, root=CURVES, jobs=2):
    """Re-runs the cases in every available engine and rewrites their stored curves."""
    from concurrent.futures import ThreadPoolExecutor
    names = engines or sorted(eng_mod.REGISTRY)
    todo, code = [], 0
    for n in names:
        why = eng_mod.REGISTRY[n].unavailable()
        if why:
            print(f"regold: engine {n} unavailable ({why}): its curves are left as they are",
                  file=sys.stderr)
            code = 1
            continue
        todo += [(n, BY_NAME[c]) for c in (cases or BY_NAME)]
    tmp = Path(tempfile.mkdtemp(prefix="regold_"))

    def one(job):
        n, case = job
        out = tmp / n / case.name
        try:
            r = run_case(n, case, out)
        except Exception as e:  # the engine could not be started, or timed out
            return n, case, None, f"{type(e).__name__}: {e}"
        try:
            run = read_run(out, snapshots=False)
        except RunFormatError as e:
            return n, case, None, f"exit {r.returncode}: {e}: {r.stderr.strip()[-300:]}"
        return n, case, write_curve(curve_path(n, case.name, root), run, case, reason), ""

    try:
        with ThreadPoolExecutor(max(1, jobs)) as ex:
            for n, case, path, err in ex.map(one, todo):
                if err:
                    print(f"regold: {n} {case.name}: not stored ({err})", file=sys.stderr)
                    code = 1
                else:
                    print(f"regold: wrote {path}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return code
