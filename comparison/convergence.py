"""`convergence`: does the study's result stop moving as the numerics are refined?

dt (the reference): each scene at the default dt and at dt/2, dt/4, dt/8 over the same
window (up to 1.5 times the coarsest run's first breakage plus 1 ms, at most the scene's
duration). Per level: the first breakage's time and grain id, and the change from the
next coarser level of the pre-break piston stress and REV sigma_yy curves (rel. L2 on
time, up to the earliest first breakage of all levels). Converged when the first-break
time, the curves and the id change by at most 2 % (the id not at all) between the two
finest levels.

Stiffness (YADE against the reference): YADE at young 1e9, 1e10, 1e11 (its step follows
from its stability limit), every packing of the study scene, against the reference at
its default dt; per level the ensemble's relative differences of the quantities that
test contact mechanics (ensemble.py) and the pre-break piston stress rel. L2. The
differences should shrink as YADE stiffens.

Both tables go to results/convergence/ (CSV, JSON) and into README.md between the
markers `<!-- convergence:<kind>:begin -->` and `<!-- convergence:<kind>:end -->`.
"""
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from . import align, ensemble, metrics, quantities, runner
from .paths import REPO
from .runio import RunFormatError, read_run
from .scene import load_scene

OUT = REPO / "results" / "convergence"
README = REPO / "README.md"
TOL = 0.02
DT_SCENES = ("scenes/oedometer32.toml", "scenes/oedometer32_pressure.toml",
             "scenes/oedometer80.toml")
LEVELS = 4                       # default dt, /2, /4, /8
YOUNG = (1e9, 1e10, 1e11)


def _first_member(scene):
    seed, extra = ensemble.members(scene)[0]
    return seed, extra


def _window(run, duration):
    tb = metrics.first_breakage(run)
    if tb is None:
        return duration
    return min(duration, 1.5 * tb + 1e-3)


def _rel_change(a, b, col, upto):
    """rel. L2 of b's column against a's on time up to `upto` (NaN if undefined)."""
    try:
        ca, cb = align.curve(a, col, "time"), align.curve(b, col, "time")
        _, ya, yb = align.common_grid(ca, cb, upto)
        return metrics.rel_l2(ya, yb)
    except (align.AlignError, metrics.Undefined):
        return float("nan")


def dt_table(scenes=DT_SCENES, levels=LEVELS, jobs=2, out=OUT):
    rows = []
    for path in scenes:
        scene = load_scene(REPO / path)
        seed, extra = _first_member(scene)
        dt0 = scene["engine.reference.dt"]
        base = out / "dt" / scene.name
        # the coarsest level first, over the whole run: it sets the window of all
        first = runner.Task("reference", scene.path, tuple(extra), base / "level0_full")
        runner.run([first], jobs=1, desc=f"dt {scene.name} (window)")
        try:
            win = _window(read_run(first.out, snapshots=False), scene["duration"])
        except RunFormatError:
            win = scene["duration"]
        tasks = [runner.Task("reference", scene.path,
                             tuple(extra + [f"engine.reference.dt={dt0 / 2 ** k!r}",
                                            f"duration={win!r}", "snapshot_times=[]"]),
                             base / f"level{k}", {"level": k}) for k in range(levels)]
        runner.run(tasks, jobs=jobs, desc=f"dt {scene.name}")
        runs = []
        for t in tasks:
            try:
                runs.append(read_run(t.out, snapshots=False))
            except RunFormatError:
                runs.append(None)
        firsts = [metrics.first_breakage(r) for r in runs if r is not None]
        upto = min([f for f in firsts if f is not None], default=win)
        for k, run in enumerate(runs):
            row = {"scene": scene.name, "seed": seed, "level": k, "dt": dt0 / 2 ** k,
                   "window_s": win}
            if run is None:
                row["status"] = "failed"
                rows.append(row)
                continue
            fb = quantities.first_break(run)
            row.update(status=run.status, failed_steps=metrics.failed_step_count(run.meta),
                       first_break_time=fb["first_break_time"], first_break_id=fb["first_break_id"],
                       first_break_stress=fb["first_break_stress"],
                       wall_seconds=run.meta.get("wall_seconds"))
            if k > 0 and runs[k - 1] is not None:
                prev = runs[k - 1]
                tp = metrics.first_breakage(prev)
                row["first_break_change"] = abs(fb["first_break_time"] - tp) / tp \
                    if tp and fb["first_break_time"] == fb["first_break_time"] else float("nan")
                pid = quantities.first_break(prev)["first_break_id"]
                row["same_id"] = pid == fb["first_break_id"]
                row["piston_stress_change"] = _rel_change(prev, run, "piston_stress", upto)
                row["rev_syy_change"] = _rel_change(prev, run, "rev_syy", upto)
            rows.append(row)
    df = pd.DataFrame(rows)
    return df, verdicts(df)


def verdicts(df):
    """Per scene: converged when the finest pair changes by at most TOL (id unchanged)."""
    out = {}
    for name, g in df.groupby("scene", sort=False):
        last = g.sort_values("level").iloc[-1]
        checks = {k: last.get(k) for k in ("first_break_change", "piston_stress_change",
                                          "rev_syy_change")}
        ok = all(isinstance(v, float) and math.isfinite(v) and v <= TOL for v in checks.values()) \
            and bool(last.get("same_id")) and (g["status"] == "ok").all()
        out[name] = {"converged": bool(ok), **{k: (None if not isinstance(v, float) or
                                                   not math.isfinite(v) else v)
                                              for k, v in checks.items()},
                     "same_id": bool(last.get("same_id"))}
    return out


def stiffness_table(scene_path="scenes/oedometer80.toml", young=YOUNG, jobs=2, out=OUT,
                    seeds=None, duration=None):
    scene = load_scene(REPO / scene_path)
    members = ensemble.members(scene)
    if seeds is not None:
        members = [m for m in members if m[0] in seeds]
    extra_d = [f"duration={duration!r}", "snapshot_times=[]"] if duration else []
    base = out / "stiffness" / scene.name
    tasks = []
    for seed, extra in members:
        tag = f"seed{seed}" if seed is not None else "run"
        tasks.append(runner.Task("reference", scene.path, tuple(extra + extra_d),
                                 base / tag / "reference", {"seed": seed, "young": None}))
        for E in young:
            tasks.append(runner.Task("yade", scene.path,
                                     tuple(extra + extra_d + [f"engine.yade.young={E!r}"]),
                                     base / tag / f"yade_E{E:.0e}", {"seed": seed, "young": E}))
    runner.run(tasks, jobs=jobs, desc=f"stiffness {scene.name}")
    per = []
    for t in tasks:
        try:
            run = read_run(t.out, snapshots=False)
        except RunFormatError:
            per.append({**t.tags, "status": "failed"})
            continue
        per.append({**t.tags, "status": run.status, **quantities.scalars(run), "_run": run})
    df = pd.DataFrame(per)
    rows = []
    for E in young:
        row = {"young": E}
        ref = df[df["young"].isna()]
        yd = df[df["young"] == E]
        row["yade_status"] = ",".join(sorted(set(yd["status"])))
        for q in ("first_break_time", "first_break_stress", "final_rev_syy", "k0_rev",
                  "k0_wall", "floor_ratio", "breakages"):
            a = ref[q].astype(float).mean() if q in ref else float("nan")
            b = yd[q].astype(float).mean() if q in yd else float("nan")
            row[q] = (b - a) / abs(a) if a and math.isfinite(a) else float("nan")
        l2 = []
        for seed in ref["seed"]:
            ra = ref[ref["seed"] == seed]["_run"].iloc[0] if "_run" in ref else None
            rb = yd[yd["seed"] == seed]["_run"] if "_run" in yd else []
            if ra is None or not len(rb) or not isinstance(rb.iloc[0], object) or \
                    not hasattr(rb.iloc[0], "history"):
                continue
            rb = rb.iloc[0]
            tb = [x for x in (metrics.first_breakage(ra), metrics.first_breakage(rb)) if x]
            l2.append(_rel_change(ra, rb, "piston_stress", min(tb) if tb else None))
        row["pre_break_piston_l2"] = float(np.nanmean(l2)) if l2 else float("nan")
        rows.append(row)
    res = pd.DataFrame(rows)
    return res, df.drop(columns=["_run"], errors="ignore")


# --- README tables -------------------------------------------------------------------
def _pct(v):
    return "—" if v is None or not isinstance(v, (int, float)) or not math.isfinite(v) \
        else f"{100 * v:+.2f} %" if v < 0 else f"{100 * v:.2f} %"


def dt_markdown(df, verdict):
    lines = ["| scene | dt (s) | status | first break (ms) | id | change of first break | "
             "same id | piston stress change | REV σyy change |",
             "|---|---|---|---|---|---|---|---|---|"]
    for _, r in df.iterrows():
        fbt = r.get("first_break_time")
        lines.append(f"| {r['scene']} | {r['dt']:.3g} | {r.get('status')} | "
                     f"{1e3 * fbt:.4g} | {r.get('first_break_id')} | "
                     f"{_pct(r.get('first_break_change'))} | "
                     f"{'' if r['level'] == 0 else ('yes' if r.get('same_id') else 'no')} | "
                     f"{_pct(r.get('piston_stress_change'))} | {_pct(r.get('rev_syy_change'))} |"
                     if isinstance(fbt, float) and math.isfinite(fbt) else
                     f"| {r['scene']} | {r['dt']:.3g} | {r.get('status')} | no breakage | | | | "
                     f"{_pct(r.get('piston_stress_change'))} | {_pct(r.get('rev_syy_change'))} |")
    lines.append("")
    lines.append("Converged (≤ 2 % between the two finest levels, same grain): " + ", ".join(
        f"{k} {'yes' if v['converged'] else 'NO'}" for k, v in verdict.items()) + ".")
    return "\n".join(lines)


def stiffness_markdown(res):
    cols = ("first_break_time", "first_break_stress", "final_rev_syy", "k0_rev", "k0_wall",
            "floor_ratio", "breakages", "pre_break_piston_l2")
    names = ("first break time", "stress at first break", "final REV σyy", "K0 REV",
             "K0 walls", "floor/piston", "breakages", "pre-break piston stress (L2)")
    lines = ["| YADE young (Pa) | status | " + " | ".join(names) + " |",
             "|---|---|" + "---|" * len(cols)]
    for _, r in res.iterrows():
        lines.append(f"| {r['young']:.0e} | {r['yade_status']} | "
                     + " | ".join(_pct(r.get(c)) for c in cols) + " |")
    return "\n".join(lines)


def put_in_readme(kind, text, readme=README):
    begin, end = f"<!-- convergence:{kind}:begin -->", f"<!-- convergence:{kind}:end -->"
    s = readme.read_text()
    if begin not in s or end not in s:
        return False
    a, b = s.index(begin) + len(begin), s.index(end)
    readme.write_text(s[:a] + "\n" + text + "\n" + s[b:])
    return True


def main(kind="all", mode="full", jobs=2):
    OUT.mkdir(parents=True, exist_ok=True)
    stamp = f"Generated by `make convergence` ({mode})"
    if kind in ("dt", "all"):
        df, verdict = dt_table(jobs=jobs)
        df.to_csv(OUT / "dt.csv", index=False)
        (OUT / "dt.json").write_text(json.dumps(verdict, indent=2) + "\n")
        md = dt_markdown(df, verdict)
        print(md)
        put_in_readme("dt", md + f"\n\n{stamp}; data: `results/convergence/dt.csv`.")
    if kind in ("stiffness", "all"):
        seeds = [1] if mode == "quick" else None
        res, per = stiffness_table(jobs=jobs, seeds=seeds,
                                   duration=0.01 if mode == "quick" else None)
        res.to_csv(OUT / "stiffness.csv", index=False)
        per.to_csv(OUT / "stiffness_runs.csv", index=False)
        md = stiffness_markdown(res)
        print(md)
        put_in_readme("stiffness", md + f"\n\n{stamp}; YADE minus reference over the reference, "
                      f"ensemble means; data: `results/convergence/stiffness.csv`.")
    return 0
