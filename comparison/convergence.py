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
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from . import align, ensemble, metrics, quantities, runner
from .paths import DEM2D, REPO
from .readme import put as readme_put
from .runio import RunFormatError, read_run
from .scene import load_scene

OUT = REPO / "results" / "convergence"
README = REPO / "README.md"
TOL = 0.02
DT_SCENES = ("scenes/oedometer32.toml", "scenes/oedometer32_pressure.toml",
             "scenes/oedometer80.toml")
LEVELS = 4                       # default dt, /2, /4, /8
YOUNG = (1e9, 1e10, 1e11)
# YADE's restitution in the stiffness table: the reference's impacts are perfectly
# inelastic (e = 0); ViscElMat's en -> 0 tends to critical damping, and 0.01 is the
# smallest value measured stable here (FACTS) with dt_safety 0.4
STIFF_EN = 0.01
# the stiffness table's columns: ensemble quantities (quantities.scalars), then the curves'
STIFF_COLUMNS = (("first_break_time", "first break time"),
                 ("first_break_stress", "stress at first break"),
                 ("final_rev_syy", "final REV σyy"), ("k0_rev", "K0 REV"),
                 ("k0_wall", "K0 walls"), ("floor_ratio", "floor/piston"),
                 ("breakages", "breakages"),
                 ("pre_break_piston_l2", "pre-break piston stress (L2)"))
# s simulated to find the first breakage, which sets the dt levels' window (the whole run
# of the pressure twin at the default tolerance takes most of an hour)
PROBE = 0.012
# the unseen scene: the example, in the study scene's material, rules and press
UNSEEN_SCENE = "scenes/oedometer80.toml"
UNSEEN_N, UNSEEN_RADII, UNSEEN_WIDTH = 40, (0.004, 0.006), 0.07
SEAT = 5e4          # Pa: seated as the study scene's packings are (Makefile `packing`)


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
        if upto is not None:
            # the last sample of either run before the break: no interpolation across it
            ends = [align.last_sample_before(c, upto) for c in (ca, cb)]
            upto = min(e for e in ends if e is not None) if any(e is not None for e in ends) \
                else upto
        _, ya, yb = align.common_grid(ca, cb, upto)
        return metrics.rel_l2(ya, yb)
    except (align.AlignError, metrics.Undefined):
        return float("nan")


def dt_case(label, scene_path, extra=(), levels=LEVELS, jobs=2, out=OUT, seed=None,
            whole=False):
    """One scene (with `extra` overrides): the coarsest level first, over the first PROBE
    seconds (or the whole run when `whole`), which sets the window of all; then the levels
    over that window; one table row per level."""
    scene = load_scene(Path(scene_path) if Path(scene_path).is_absolute() else REPO / scene_path)
    extra = list(extra)
    dt0 = scene["engine.reference.dt"]
    base = out / "dt" / label
    span = scene["duration"] if whole else min(scene["duration"], PROBE)
    first = runner.Task("reference", scene.path,
                        tuple(extra + ([] if whole else [f"duration={span!r}",
                                                          "snapshot_times=[]"])),
                        base / ("level0_full" if whole else "level0_probe"))
    runner.run([first], jobs=1, desc=f"dt {label} ({'whole run' if whole else 'window'})")
    try:
        full = read_run(first.out, snapshots=False)
        win = _window(full, span)
    except RunFormatError:
        full, win = None, span
    tasks = [runner.Task("reference", scene.path,
                         tuple(extra + [f"engine.reference.dt={dt0 / 2 ** k!r}",
                                        f"duration={win!r}", "snapshot_times=[]"]),
                         base / f"level{k}", {"level": k}) for k in range(levels)]
    runner.run(tasks, jobs=jobs, desc=f"dt {label}")
    runs = []
    for t in tasks:
        try:
            runs.append(read_run(t.out, snapshots=False))
        except RunFormatError:
            runs.append(None)
    firsts = [metrics.first_breakage(r) for r in runs if r is not None]
    upto = min([f for f in firsts if f is not None], default=win)
    rows = []
    for k, run in enumerate(runs):
        row = {"scene": label, "seed": seed, "level": k, "dt": dt0 / 2 ** k, "window_s": win}
        if k == 0 and whole:
            # the whole run at the default dt: does it reach its end with every step converged?
            row.update(full_status=full.status if full else "failed",
                       full_failed_steps=metrics.failed_step_count(full.meta) if full else None,
                       full_breakages=int(len(full.breakage)) if full else None,
                       full_wall_seconds=full.meta.get("wall_seconds") if full else None)
        if run is None:
            row["status"] = "failed"
            rows.append(row)
            continue
        fb = quantities.first_break(run)
        row.update(status=run.status, failed_steps=metrics.failed_step_count(run.meta),
                   first_break_time=fb["first_break_time"], first_break_id=fb["first_break_id"],
                   first_break_ids=fb["first_break_ids"],
                   first_break_stress=fb["first_break_stress"],
                   wall_seconds=run.meta.get("wall_seconds"))
        if k > 0 and runs[k - 1] is not None:
            prev = runs[k - 1]
            tp = metrics.first_breakage(prev)
            row["first_break_change"] = abs(fb["first_break_time"] - tp) / tp \
                if tp and fb["first_break_time"] == fb["first_break_time"] else float("nan")
            # the same grain: each level's first (most overloaded) grain is among those
            # the other breaks on its first breaking step (an impact breaks several)
            pf = quantities.first_break(prev)
            row["same_id"] = str(pf["first_break_id"]) in fb["first_break_ids"].split() and \
                str(fb["first_break_id"]) in pf["first_break_ids"].split()
            row["piston_stress_change"] = _rel_change(prev, run, "piston_stress", upto)
            row["rev_syy_change"] = _rel_change(prev, run, "rev_syy", upto)
        rows.append(row)
    return rows


def dt_table(scenes=DT_SCENES, levels=LEVELS, jobs=2, out=OUT):
    rows = []
    for path in scenes:
        scene = load_scene(REPO / path)
        seed, extra = _first_member(scene)
        rows += dt_case(scene.name, path, extra, levels, jobs, out, seed)
    df = pd.DataFrame(rows)
    return df, verdicts(df)


def unseen_table(seed=None, levels=LEVELS, jobs=2, out=OUT):
    """A packing the project has never seen: UNSEEN_N discs of radii uniform in
    UNSEEN_RADII in a box UNSEEN_WIDTH wide, settled by `dem2d pack` from `seed` (the
    clock's if None), run in the study scene's rules and drive to its end, then dt-refined."""
    if seed is None:
        seed = int(time.time()) % 100000
    label = f"unseen_seed{seed}"
    pk = out / "dt" / label / "packing.grains.csv"
    pk.parent.mkdir(parents=True, exist_ok=True)
    if not pk.is_file():
        subprocess.run([str(DEM2D), "pack", "--n", str(UNSEEN_N),
                        "--radius", repr(UNSEEN_RADII[0]), "--radius-max", repr(UNSEEN_RADII[1]),
                        "--width", repr(UNSEEN_WIDTH), "--seed", str(seed), "--friction", "0.2",
                        "--dt", "1e-5", "--tolerance", "1e-5", "--max-iterations", "2000",
                        "--rest-speed", "1e-5", "--rest-steps", "1000", "--quiet",
                        "--seat-pressure", repr(SEAT), "--out", str(pk)], check=True)
    extra = [f"box.width={UNSEEN_WIDTH!r}", f"grains.file={pk}", "snapshot_times=[]"]
    rows = dt_case(label, UNSEEN_SCENE, extra, levels, jobs, out, seed, whole=True)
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
                                     tuple(extra + extra_d + [f"engine.yade.young={E!r}",
                                                              f"engine.yade.en={STIFF_EN!r}"]),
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
        for q, _ in STIFF_COLUMNS[:-1]:                 # the last is the curves' L2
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


def _whole(r):
    st = r.get("full_status")
    if not isinstance(st, str):
        return ""
    n = r.get("full_failed_steps")
    return f"{st}, {int(n) if n == n and n is not None else '?'} flagged, " \
           f"{int(r.get('full_breakages') or 0)} breakages"


def dt_markdown(df, verdict):
    lines = ["| scene | dt (s) | whole run at this dt | first break (ms) | grain | "
             "change of first break | same grain | piston stress change | REV σyy change |",
             "|---|---|---|---|---|---|---|---|---|"]
    for _, r in df.iterrows():
        fbt = r.get("first_break_time")
        head = f"| {r['scene']} | {r['dt']:.3g} | {_whole(r)} | "
        if isinstance(fbt, float) and math.isfinite(fbt):
            ids = str(r.get("first_break_ids") or "").split()
            grain = f"{r.get('first_break_id')}" + (f" (of {' '.join(ids)})" if len(ids) > 1 else "")
            lines.append(head + f"{1e3 * fbt:.4g} | {grain} | "
                         f"{_pct(r.get('first_break_change'))} | "
                         f"{'' if r['level'] == 0 else ('yes' if r.get('same_id') else 'no')} | "
                         f"{_pct(r.get('piston_stress_change'))} | "
                         f"{_pct(r.get('rev_syy_change'))} |")
        else:
            lines.append(head + f"{'failed' if r.get('status') == 'failed' else 'no breakage'}"
                         f" | | | | {_pct(r.get('piston_stress_change'))} | "
                         f"{_pct(r.get('rev_syy_change'))} |")
    lines.append("")
    lines.append("Grain: the first broken grain (of several broken on that step, the one with "
                 "the largest Coulomb–Mohr index; the list gives them all); same grain: each "
                 "level's is among the other's. ")
    lines.append("Converged (≤ 2 % between the two finest levels, same grain): " + ", ".join(
        f"{k} {'yes' if v['converged'] else 'NO'}" for k, v in verdict.items()) + ".")
    return "\n".join(lines)


def stiffness_markdown(res):
    lines = ["| YADE young (Pa) | status | " + " | ".join(n for _, n in STIFF_COLUMNS) + " |",
             "|---|---|" + "---|" * len(STIFF_COLUMNS)]
    for _, r in res.iterrows():
        lines.append(f"| {r['young']:.0e} | {r['yade_status']} | "
                     + " | ".join(_pct(r.get(c)) for c, _ in STIFF_COLUMNS) + " |")
    return "\n".join(lines)


def put_in_readme(kind, text, readme=README):
    return readme_put(f"convergence:{kind}", text, readme)


def main(kind="all", mode="full", jobs=2, seed=None):
    OUT.mkdir(parents=True, exist_ok=True)
    stamp = f"Generated by `make convergence` ({mode})"
    if kind in ("dt", "all"):
        df, verdict = dt_table(jobs=jobs)
        df.to_csv(OUT / "dt.csv", index=False)
        (OUT / "dt.json").write_text(json.dumps(verdict, indent=2) + "\n")
        md = dt_markdown(df, verdict)
        print(md)
        put_in_readme("dt", md + f"\n\n{stamp}; data: `results/convergence/dt.csv`.")
    if kind in ("unseen", "all"):
        df, verdict = unseen_table(seed=seed, jobs=jobs)
        name = df["scene"].iloc[0]
        df.to_csv(OUT / f"{name}.csv", index=False)
        (OUT / f"{name}.json").write_text(json.dumps(verdict, indent=2) + "\n")
        md = dt_markdown(df, verdict)
        print(md)
        put_in_readme("unseen", md + f"\n\nGenerated by `python3 -m comparison convergence "
                      f"--kind unseen --seed {df['seed'].iloc[0]}`; data: "
                      f"`results/convergence/{name}.csv`.")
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
