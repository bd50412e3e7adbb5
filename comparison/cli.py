"""`/usr/bin/python3 -m comparison <command>`: one entry point for runs, diffs, reports, benches."""
import argparse
import signal
import sys
from pathlib import Path

from . import engines
from .errors import SceneError


def cmd_run(a):
    eng = engines.get(a.engine)
    why = eng.unavailable()
    if why:
        print(f"engine {eng.name}: {why}", file=sys.stderr)
        return 1
    from .progress import RunProgress
    from .scene import load_scene
    try:
        s = load_scene(a.scene, a.set)
        progress = RunProgress(a.out, s["duration"], s["output_interval"], eng.name)
    except SceneError:
        progress = None                       # the engine says why, with exit 2
    try:
        return eng.run(a.scene, a.out, a.set, progress=progress).returncode
    except KeyboardInterrupt:                 # the engine has left DIR.partial by now
        return 130


def cmd_check(a):
    from .scene import load_scene
    try:
        s = load_scene(a.scene, a.set)
    except SceneError as e:
        print(e, file=sys.stderr)
        return 2
    print(f"{s.path}: ok, {len(s.grains['radius'])} grains, sha256 {s.sha256[:12]}")
    for w in s.warnings:
        print("warning:", w)
    return 0


def cmd_engines(a):
    for name, eng in engines.REGISTRY.items():
        why = eng.unavailable()
        print(f"{name:10s} {'unavailable: ' + why if why else eng.version()}")
    return 0


def cmd_docs(a):
    from . import docs
    ok = docs.main(check=a.check)
    if not ok:
        print("scenes/README.md is stale: run `make docs`", file=sys.stderr)
    return 0 if ok else 1


def cmd_diff(a):
    from . import diff
    return diff.main(a.run_a, a.run_b, a.window, a.out)


def cmd_study(a):
    from . import study
    return study.main(a.scene, a.set, engines=a.engine, jobs=a.jobs, timeout=a.timeout,
                      scheduler=a.scheduler)


def cmd_report(a):
    from .report import build
    return build.main(a.scene, a.set, results=a.results, out=a.out)


def cmd_verify(a):
    from . import verify
    return verify.main(engines=a.engine, scenes=a.scene, jobs=a.jobs)


def cmd_regold(a):
    from . import regression
    return regression.regold(engines=a.engine, reason=a.reason, cases=a.case)


def cmd_convergence(a):
    from . import convergence
    return convergence.main(kind=a.kind, mode=a.mode, jobs=a.jobs, seed=a.seed)


def cmd_sensitivity(a):
    from . import sensitivity
    return sensitivity.main(mode=a.mode, jobs=a.jobs)


def cmd_vtk(a):
    from . import vtk_export
    return vtk_export.main(a.run_dir, a.out)


def cmd_granulometry(a):
    from .granulometry import study
    return study.main(action=a.action, mode=a.mode, jobs=a.jobs, scheduler=a.scheduler,
                      engines=a.engine, force=a.force, runs=a.run, reason=a.reason,
                      **({"root": Path(a.root).resolve()} if a.root else {}))


def cmd_bench(a):
    from . import bench
    return bench.main(mode=a.mode, only=a.only, out=a.out)


def _scene_args(p, out=True):
    p.add_argument("scene")
    if out:
        p.add_argument("--out", required=True)
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")


def parser():
    ap = argparse.ArgumentParser(prog="python3 -m comparison", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run one engine on a scene")
    p.add_argument("--engine", required=True, choices=sorted(engines.REGISTRY))
    _scene_args(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("check", help="validate a scene")
    _scene_args(p, out=False)
    p.set_defaults(func=cmd_check)
    sub.add_parser("engines", help="list engines").set_defaults(func=cmd_engines)
    p = sub.add_parser("diff", help="metrics table of two runs (printed, CSV and JSON)")
    p.add_argument("run_a", help="the run the other is measured against")
    p.add_argument("run_b")
    p.add_argument("--window", choices=["pre-break", "all", "both"], default="both",
                   help="before the first breakage in either run, the whole run, or both")
    p.add_argument("--out", metavar="PREFIX", help="writes PREFIX.csv and PREFIX.json "
                   "(default: diff_<A>_<B> beside the runs)")
    p.set_defaults(func=cmd_diff)
    p = sub.add_parser("study", help="every available engine on a scene, then diff and report")
    p.add_argument("scene")
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    p.add_argument("--engine", action="append", choices=sorted(engines.REGISTRY),
                   help="only this engine (repeatable; default: every available one)")
    p.add_argument("--jobs", type=int, default=2, help="runs side by side (default 2)")
    p.add_argument("--timeout", type=float, default=3600.0, help="seconds per run")
    p.add_argument("--scheduler", help="address of a Dask scheduler (default: $DASK_SCHEDULER, "
                   "else a local cluster of --jobs workers)")
    p.set_defaults(func=cmd_study)
    p = sub.add_parser("report", help="reports/<scene>/index.html from the runs in results/")
    p.add_argument("scene")
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    p.add_argument("--results", help="folder with one run per engine (default results/<name>)")
    p.add_argument("--out", help="report folder (default reports/<name>)")
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("verify", help="analytic checks of scenes/verification/ in every engine")
    p.add_argument("--engine", action="append", choices=sorted(engines.REGISTRY))
    p.add_argument("--scene", action="append", help="only this verification scene (repeatable)")
    p.add_argument("--jobs", type=int, default=2)
    p.set_defaults(func=cmd_verify)
    p = sub.add_parser("regold", help="rewrite the stored curves of tests/curves/ (on purpose)")
    p.add_argument("--engine", action="append", choices=sorted(engines.REGISTRY))
    p.add_argument("--case", action="append", help="only this stored-curve case (repeatable)")
    p.add_argument("--reason", default="", help="why the curves change (goes into the header)")
    p.set_defaults(func=cmd_regold)
    from .bench import PARTS as BENCH_PARTS
    p = sub.add_parser("bench", help="speed against accuracy, stability, scaling, Siconos peer "
                       "into bench/ (README \"Benchmarks\")")
    p.add_argument("--mode", choices=["quick", "full"], default="full",
                   help="quick: the reduced version (under 5 minutes); full: everything")
    p.add_argument("--only", action="append", metavar="PART",
                   choices=[*BENCH_PARTS, "page"],
                   help="run only this part (repeatable; the truth is run when a part needs "
                        "it; the page is rebuilt from the parts already in bench/parts/); "
                        "`--only page` only rebuilds the charts, summary.json and index.html")
    p.add_argument("--out", help="output folder (default bench/)")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("convergence", help="dt and YADE-stiffness convergence tables "
                       "(results/convergence/, README)")
    p.add_argument("--kind", choices=["dt", "unseen", "stiffness", "all"], default="all",
                   help="dt: the three scenes refined in dt; unseen: a packing never seen "
                        "(40 discs of radii 4-6 mm, 70 mm box) run to its end and refined; "
                        "stiffness: YADE at young 1e9-1e11 against the reference")
    p.add_argument("--seed", type=int, help="the unseen packing's seed (default: the clock's)")
    p.add_argument("--mode", choices=["quick", "full"], default="full")
    p.add_argument("--jobs", type=int, default=2)
    p.set_defaults(func=cmd_convergence)
    p = sub.add_parser("sensitivity", help="one-at-a-time sweep of the assumptions "
                       "(results/sensitivity/, README)")
    p.add_argument("--mode", choices=["quick", "full"], default="quick")
    p.add_argument("--jobs", type=int, default=2)
    p.set_defaults(func=cmd_sensitivity)
    p = sub.add_parser("vtk", help="a run's snapshots as VTK PolyData (.vtp) and a .pvd "
                       "time series for ParaView")
    p.add_argument("run_dir")
    p.add_argument("--out", help="folder of the files (default RUN_DIR/vtk)")
    p.set_defaults(func=cmd_vtk)
    p = sub.add_parser("granulometry", help="the granulometry study: families x seeds x "
                       "engines, statistics, reports/granulometry/index.html (README)")
    p.add_argument("action", nargs="?", choices=["run", "pack", "report", "stats", "regold"],
                   default="run", help="run: sweep then report (default); pack: make the "
                   "families' packings and scenes; report: the page from the runs in results/; "
                   "stats: the statistics of the --run folders only; regold: rewrite the stored "
                   "statistics tests/granulometry_golden/ (on purpose)")
    p.add_argument("--mode", choices=["quick", "full"], default="full",
                   help="quick: 2 seeds, 12 ms; full: 5 seeds, 20 ms")
    p.add_argument("--jobs", type=int, default=2, help="LocalCluster workers (default 2)")
    p.add_argument("--scheduler", help="Dask scheduler address (default: $DASK_SCHEDULER, "
                   "else a LocalCluster of --jobs workers)")
    p.add_argument("--engine", action="append", choices=sorted(engines.REGISTRY),
                   help="only this engine (repeatable; default: every available one)")
    p.add_argument("--force", action="store_true", help="pack: redo existing packings")
    p.add_argument("--run", action="append", default=[], metavar="DIR",
                   help="stats: a run folder in run output v1 (repeatable)")
    p.add_argument("--root", help="where results/ and reports/ go (default: the repository)")
    p.add_argument("--reason", default="", help="regold: why the stored statistics change")
    p.set_defaults(func=cmd_granulometry)
    p = sub.add_parser("docs", help="regenerate scenes/README.md's key table")
    p.add_argument("--check", action="store_true", help="only report whether it is stale")
    p.set_defaults(func=cmd_docs)
    return ap


def main(argv=None):
    # Python keeps an inherited SIG_IGN (a background job of a script): a sweep must stop
    # on SIGINT all the same, as its engines do.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    a = parser().parse_args(argv)
    return a.func(a)
