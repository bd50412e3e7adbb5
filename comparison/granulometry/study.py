"""`python3 -m comparison granulometry [run|pack|report|stats]`: the sweep and the page.

run     (family x seed x engine) through the one Dask runner (comparison/runner.py: a
        LocalCluster of --jobs workers, or DASK_SCHEDULER / --scheduler), reusing finished
        runs, one row per task in results/granulometry/<mode>/tasks.csv (failures
        included), then `report`.
report  the statistics of every finished run (runstats.py) into
        results/granulometry/<mode>/stats/*.csv, their means over the seeds, and
        reports/granulometry/index.html with each figure's CSV beside it.
stats   the statistics of the --run folders (any folder in run output v1) into
        <folder>/../<name>.granulometry/ and a printed summary.
pack    the families' packings and scenes (families.py).

Modes: quick = 2 seeds, 12 ms (snapshots at 0, 4, 8, 12 ms); full = 5 seeds, the scene's
20 ms (snapshots every 5 ms).
"""
import sys
import time
from pathlib import Path

import pandas as pd

from .. import engines as eng_mod, runner
from ..paths import REPO
from . import families, runstats

MODES = {
    "quick": {"seeds": (1, 2), "sets": ("duration=0.012",
                                         "snapshot_times=[0.0, 0.004, 0.008, 0.012]")},
    "full": {"seeds": families.SEEDS, "sets": ()},
}
TIMEOUT = 1800.0
# Mean seconds of a quick-study run per engine and family on this 2-core machine (tasks.csv
# of `make granulometry STUDY=quick`, 1 worker, 2026-12-21; the seeds of a family differ
# up to 5x): only the order in which the runner starts the runs (longest first, so that
# no long run starts last), never a result.
TYPICAL_SECONDS = {("yade", "mono"): 6.6, ("yade", "bi"): 3.7, ("yade", "uniform"): 3.6,
                   ("yade", "powerlaw"): 14.1, ("reference", "mono"): 6.3,
                   ("reference", "bi"): 1.2, ("reference", "uniform"): 0.5,
                   ("reference", "powerlaw"): 7.0}


def results_dir(mode, root=REPO):
    return root / "results" / "granulometry" / mode


def tasks(mode, names, root=REPO, fams=None):
    cfg = MODES[mode]
    out = []
    for f in fams or families.FAMILIES:
        for s in cfg["seeds"]:
            sets = (f"grains.file=packings/{f}/seed{s}.grains.csv",) + tuple(cfg["sets"])
            for n in names:
                out.append(runner.Task(n, families.scene_path(f), sets,
                                       results_dir(mode, root) / f / f"seed{s}" / n,
                                       {"family": f, "seed": s, "engine": n, "mode": mode},
                                       cost=TYPICAL_SECONDS.get((n, f), 1.0)))
    return out


def available(names=None):
    avail = []
    for n in names or list(eng_mod.REGISTRY):
        why = eng_mod.get(n).unavailable()
        if why:
            print(f"granulometry: engine {n} unavailable: {why}", file=sys.stderr)
        else:
            avail.append(n)
    return avail


def task_table(results):
    rows = []
    for r in results:
        rows.append({**r.task.tags, "run": str(r.task.out), "status": r.status,
                     "returncode": r.returncode, "reused": r.reused,
                     "seconds": round(r.seconds, 2), "message": r.message})
    return pd.DataFrame(rows)


def sweep(mode="quick", jobs=2, scheduler=None, engines=None, root=REPO, fams=None,
          client=None, stats=None):
    """Runs the sweep; returns (task table, wall seconds). stats: a dict to fill with the
    statistics of the runs it completed ({run folder: _of_run(run folder)})."""
    avail = available(engines)
    if not avail:
        raise SystemExit("granulometry: no engine available")
    todo = tasks(mode, avail, root, fams)
    missing = sorted({str(families.packing_path(t.tags["family"], t.tags["seed"]))
                      for t in todo
                      if not families.packing_path(t.tags["family"], t.tags["seed"]).is_file()})
    if missing:
        raise SystemExit("granulometry: packings missing (make granulometry-packings): "
                         + ", ".join(missing))
    print(f"granulometry ({mode}): {len(todo)} runs ({len(fams or families.FAMILIES)} families"
          f" x {len(MODES[mode]['seeds'])} seeds x {len(avail)} engines), "
          f"{'scheduler ' + (scheduler or '$DASK_SCHEDULER') if (scheduler or __import__('os').environ.get('DASK_SCHEDULER')) else f'LocalCluster of {jobs} workers'}")
    t0 = time.perf_counter()
    # --jobs 1 is a LocalCluster of one worker too (not the runner's in-process loop), so
    # that 1 and 2 workers are timed alike; a lone task runs in this process
    # each run's statistics are taken as soon as it ends (runner.run's then=), on the
    # workers the last runs leave idle
    results = runner.run(todo, jobs=jobs, scheduler=scheduler, desc="granulometry",
                         timeout=TIMEOUT, client=client, then=_of_run,
                         local=True if len(todo) == 1 else None if jobs > 1 or scheduler else False)
    wall = time.perf_counter() - t0
    table = task_table(results)
    if stats is not None:
        stats.update({str(r.task.out): r.after for r in results if r.after is not None})
    out = results_dir(mode, root)
    out.mkdir(parents=True, exist_ok=True)
    prev = out / "tasks.csv"
    table.to_csv(prev, index=False)
    n_re = int(table["reused"].sum())
    bad = table[~table["status"].isin(["ok"])]
    print(f"granulometry: {len(table)} runs, {n_re} reused, {len(bad)} not ok, {wall:.1f} s")
    for _, r in bad.iterrows():
        print(f"  {r['family']} seed {r['seed']} {r['engine']}: {r['status']} {r['message']}",
              file=sys.stderr)
    return table, wall


def _of_run(run):
    """A run's statistics, or the error that stopped them (a task for a Dask worker)."""
    try:
        return runstats.of_run(run), None
    except Exception as e:          # a malformed run: recorded, not dropped
        return None, f"statistics failed: {e}"


def collect(mode, root=REPO, table=None, client=None, pre=None):
    """Every finished run's statistics, tagged family / seed / engine: dict of frames
    (computed on the client's workers when one is given; pre: those the sweep took)."""
    out = results_dir(mode, root)
    if table is None:
        p = out / "tasks.csv"
        if not p.is_file():
            raise SystemExit(f"granulometry report: {p} missing (run the sweep first)")
        table = pd.read_csv(p)
    parts = {}
    rows = [(k, Path(t["run"])) for k, t in table.iterrows()
            if (Path(t["run"]) / "run.json").is_file()]
    pre = pre or {}
    todo = [r for _, r in rows if str(r) not in pre]
    if client is not None:
        got = client.gather(client.map(_of_run, todo, pure=False))
    else:
        got = [_of_run(r) for r in todo]
    of = {**dict(zip(map(str, todo), got)), **pre}
    done = [of[str(r)] for _, r in rows]
    for (k, _run), (tabs, err) in zip(rows, done):
        t = table.loc[k]
        if err:
            table.loc[k, "message"] = err
            continue
        for name, df in tabs.items():
            df = df.copy()
            df.insert(0, "engine", t["engine"]) if "engine" not in df else None
            df.insert(0, "seed", t["seed"])
            df.insert(0, "family", t["family"])
            parts.setdefault(name, []).append(df)
    stats = {k: pd.concat(v, ignore_index=True) for k, v in parts.items()}
    sdir = out / "stats"
    sdir.mkdir(parents=True, exist_ok=True)
    for k, df in stats.items():
        df.to_csv(sdir / f"{k}.csv", index=False)
    return stats, table


def main(action="run", mode="full", jobs=2, scheduler=None, engines=None, force=False,
         runs=(), root=REPO, reason=""):
    if action == "regold":
        from . import golden
        print(f"written: {golden.regold(reason)}")
        return 0
    if action == "pack":
        families.make_all(jobs=jobs, force=force)
        return 0
    if action == "stats":
        if not runs:
            print("granulometry stats: give --run DIR (repeatable)", file=sys.stderr)
            return 2
        for r in runs:
            r = Path(r)
            tabs = runstats.of_run(r)
            dest = r.parent / f"{r.name}.granulometry"
            runstats.write(tabs, dest)
            last = tabs["snapshots"].iloc[-1]
            from .forces import pooled
            fs = tabs["force_samples"]
            pf = pooled(fs[fs["snapshot"] > 0] if (fs["snapshot"] > 0).any() else fs)["n"][0]
            print(f"{r}: {tabs['summary'].iloc[0]['engine']}: snapshots after t = 0 pooled: "
                  f"beta_n {pf['beta']:.3g}, alpha_n {pf['alpha']:.3g} ({pf['contacts']} "
                  f"contacts); last snapshot t = {last['time']:.4g} s: "
                  f"strong fraction {last['strong_fraction']:.3g}, "
                  f"p share {last['p_share_strong']:.3g}, a {last['a_all']:.3g}, "
                  f"D_frag {last['D_frag']:.3g}, Hardin Br {last['hardin_Br']:.3g}, "
                  f"breakages {int(tabs['summary'].iloc[0]['breakages'])} -> {dest}")
        return 0
    table, wall = (None, None)
    if action != "run":
        return _report(mode, root, table, wall, None)
    # One cluster for the sweep and the page's figures.
    with runner.cluster(jobs, scheduler) as client:
        try:
            pre = {}
            table, wall = sweep(mode, jobs, scheduler, engines, root, client=client, stats=pre)
        except KeyboardInterrupt:
            done = sum(1 for t in tasks(mode, available(engines), root)
                       if (t.out / runner.TASK_FILE).is_file())
            print(f"granulometry: interrupted; {done} finished runs are kept (the interrupted "
                  "ones left only DIR.partial/); the same command resumes", file=sys.stderr)
            return 130
        return _report(mode, root, table, wall, client, pre)


def _report(mode, root, table, wall, client, pre=None):
    from . import report
    stats, table = collect(mode, root, table, client, pre)
    path = report.build(stats, table, mode, root / "reports" / "granulometry",
                        sweep_seconds=wall, client=client)
    print(f"report: {path}")
    if mode == "full" and root == REPO and stats and "summary" in stats:
        from .. import readme
        n = stats["summary"].groupby(["family", "engine"]).size()
        seeds = f"{n.min()}" if n.min() == n.max() else f"{n.min()}–{n.max()}"
        readme.put("granulometry", report.readme_table(stats) + (
            f"\n\nGenerated by `make granulometry` (full mode, {seeds} seeds per family and "
            f"engine, engines {' / '.join(report._engines(stats))}) from "
            "the page's data: `reports/granulometry/forces_networks_last.csv` and "
            "`results/granulometry/full/stats/summary.csv`."))
    # a run that finished flagged (unstable, not_converged) is charted; one that did not
    # finish (failed, bad input, cancelled) makes the command fail
    bad = table[~table["status"].isin(["ok", "unstable", "not_converged"])] if len(table) \
        else table
    return 1 if len(bad) else 0
