"""The stored statistics of one small run: a regression case for the granulometry modules.

The case: the reference engine on scenes/granulometry/mono.toml, seed 1, cut to 4 ms with
snapshots at 0, 2 and 4 ms. Stored in tests/granulometry_golden/<case>.csv: the pooled
P(fn/<fn>) histogram's bins, α and β (normal and tangential), the last snapshot's network,
fabric, grading and solid-fraction numbers, one `quantity,value` row each, under `# key:`
header lines (engine version, date, reason). `python3 -m comparison granulometry regold
[--reason TEXT]` rewrites it (the only thing that does); tests/test_granulometry_golden.py
re-runs the case and compares: a value differs when |new − stored| > ABS and
> REL · max(|new|, |stored|) (the reference is deterministic; counts are exact).
"""
import datetime
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from .. import engines
from ..paths import REPO
from . import families, forces, runstats

CASE = "mono_seed1_reference_4ms"
ENGINE = "reference"
SETS = ("grains.file=packings/mono/seed1.grains.csv", "duration=0.004",
        "snapshot_times=[0.0, 0.002, 0.004]")
FILE = REPO / "tests" / "granulometry_golden" / f"{CASE}.csv"
REL, ABS = 1e-6, 1e-9
LAST = ("strong_fraction", "p_share_strong", "q_share_strong", "a_all", "a_strong", "a_weak",
        "theta_a_strong", "mean_coordination", "rev_solid_fraction", "sample_solid_fraction",
        "hardin_Br", "grains", "contacts_n")


def run_case(out):
    eng = engines.get(ENGINE)
    res = eng.run(families.scene_path("mono"), Path(out), SETS, quiet=True)
    if res.returncode not in (0, 3):
        raise RuntimeError(f"{CASE}: exit {res.returncode}: {res.stderr[-400:]}")
    return Path(out)


def values(run_dir):
    t = runstats.of_run(run_dir)
    fs = t["force_samples"]
    pooled = forces.pooled(fs[fs["snapshot"] > 0])
    out = {}
    for comp, (v, h) in pooled.items():
        for k in ("alpha", "beta", "contacts"):
            out[f"pooled_{k}_{comp}"] = float(v[k])
        if comp == "n":
            for lo, d in zip(forces.BINS[:-1], h):
                out[f"hist_n_{lo:.2f}"] = float(d)
    last = t["snapshots"].iloc[-1]
    for k in LAST:
        out[f"last_{k}"] = float(last[k])
    return out


def compute():
    with tempfile.TemporaryDirectory() as d:
        return values(run_case(Path(d) / "run"))


def regold(reason=""):
    vals = compute()
    FILE.parent.mkdir(parents=True, exist_ok=True)
    head = {"case": CASE, "engine": ENGINE, "engine_version": engines.get(ENGINE).version(),
            "scene": "scenes/granulometry/mono.toml", "overrides": list(SETS),
            "date": datetime.date.today().isoformat(), "reason": reason,
            "tolerance": {"rel": REL, "abs": ABS}}
    lines = [f"# {k}: {json.dumps(v)}" for k, v in head.items()] + ["quantity,value"]
    lines += [f"{k},{v!r}" for k, v in vals.items()]
    FILE.write_text("\n".join(lines) + "\n")
    return FILE


def stored():
    return pd.read_csv(FILE, comment="#").set_index("quantity")["value"].to_dict()


def differences(new, old):
    out = []
    for k in sorted(set(new) | set(old)):
        a, b = new.get(k, math.nan), old.get(k, math.nan)
        both_nan = not math.isfinite(a) and not math.isfinite(b)
        if both_nan:
            continue
        if not (math.isfinite(a) and math.isfinite(b)) or (
                abs(a - b) > ABS and abs(a - b) > REL * max(abs(a), abs(b))):
            out.append((k, b, a))
    return out
