"""`study SCENE`: every available engine on the scene's packings, then diffs and the report.

A scene with an [ensemble] runs once per seed (ensemble.py): results/<scene>/seed<k>/
<engine>/, the diff of each seed beside its runs, and the ensemble's statistics in
results/<scene>/ensemble_{runs,summary}.csv. The verification scenes run in the same sweep
(results/verification/<scene>/<engine>/). The sweep goes through the one job runner
(runner.py: Dask, reuse of finished runs); the report is reports/<scene>/index.html.
"""
import math
import sys

from . import diff, engines as eng_mod, ensemble, runner, verify
from .errors import SceneError
from .paths import REPO
from .report import build
from .scene import load_scene


def _rel(p, root):
    return p.relative_to(root) if p.is_relative_to(root) else p


def tasks(scene, sets, names, res_dir, ver_dir=None):
    """The sweep: (seed x engine) of the scene, then the verification scenes."""
    out = []
    for seed, extra in ensemble.members(scene):
        for n in names:
            out.append(runner.Task(n, scene.path, tuple(list(sets) + extra),
                                   ensemble.member_dir(res_dir, seed) / n,
                                   {"scene": scene.name, "seed": seed}))
    if ver_dir is not None:
        out += [runner.Task(n, s, (), ver_dir / s.stem / n, {"scene": s.stem})
                for n in names for s in verify.scenes()]
    return out


def main(scene_path, sets=(), engines=None, jobs=2, timeout=3600.0, with_verification=True,
         root=REPO, scheduler=None):
    """root: where results/ and reports/ go (the repository; tests use a temporary one)."""
    try:
        scene = load_scene(scene_path, sets)
    except SceneError as e:
        print(e, file=sys.stderr)
        return 2
    names = engines or list(eng_mod.REGISTRY)
    avail, code = [], 0
    for n in names:
        why = eng_mod.get(n).unavailable()
        if why:
            print(f"study: engine {n} unavailable: {why}", file=sys.stderr)
            code = 1
        else:
            avail.append(n)
    if not avail:
        print("study: no engine available", file=sys.stderr)
        return 1
    res_dir = root / "results" / scene.name
    ver_dir = root / "results" / "verification"
    todo = tasks(scene, sets, avail, res_dir, ver_dir if with_verification else None)
    n_main = len(ensemble.members(scene)) * len(avail)
    print(f"study: {len(todo)} runs ({len(avail)} engines on {scene.path.name}"
          f"{f' x {n_main // len(avail)} packings' if n_main > len(avail) else ''}"
          + (f", {len(todo) - n_main} verification runs" if with_verification else "")
          + f"), {jobs} side by side")
    results = runner.run(todo, jobs=jobs, scheduler=scheduler, desc="study", timeout=timeout)
    for r in results:
        what = {0: "ok", 2: "bad input", 3: "finished, unstable or not converged",
                None: "did not run"}.get(r.returncode, f"exit {r.returncode}")
        print(f"  {r.task.engine:9s} {_rel(r.task.out, root)}: {what}"
              f"{' (reused)' if r.reused else f' ({r.seconds:.1f} s)'}")
        if r.returncode not in (0, 3):
            print(f"      {r.message}", file=sys.stderr)
            if r.task in todo[:n_main]:
                code = 1
    for seed, _ in ensemble.members(scene):
        d = ensemble.member_dir(res_dir, seed)
        runs, _ = build.collect(d)
        for a, b, res in build.diffs(runs):
            where = f"seed {seed}: " if seed is not None else ""
            if isinstance(res, str):
                print(f"study: {where}{b} vs {a}: cannot compare: {res}", file=sys.stderr)
                code = 1
                continue
            if seed is None or seed == ensemble.members(scene)[0][0]:
                print("\n".join(diff.table(res)))
            paths = diff.write(res, d / f"diff_{a}_{b}")
            print(f"written: {', '.join(str(_rel(p, root)) for p in paths)}")
    if scene.has("ensemble"):
        _, summ = ensemble.write(scene, res_dir, avail)
        print(f"ensemble: {_rel(res_dir, root)}/ensemble_summary.csv "
              f"({len(ensemble.members(scene))} packings)")
    if with_verification:
        rows = [r for n in avail for s in verify.scenes()
                for r in verify.evaluate(ver_dir / s.stem / n, n, s.stem)]
        unavailable = {n: eng_mod.get(n).unavailable() for n in names if n not in avail}
        verify.write(rows, ver_dir, unavailable=unavailable)
        n_ok = sum(r.passed for r in rows)
        print(f"verification: {n_ok} of {len(rows)} checks pass")
        for r in rows:
            if not r.passed:  # a missing or unreadable run has no numbers, only its note
                numbers = "" if math.isnan(r.value) else (
                    f"expected {r.expected:.6g}, got {r.value:.6g} "
                    f"(rel {r.rel_error:.2e} > {r.tolerance:.1e}) ")
                print(f"  FAIL {r.engine} {r.scene} {r.check}: {numbers}{r.note}", file=sys.stderr)
        if n_ok != len(rows):
            code = 1
    path, runs, problems = build.build(scene, res_dir, root / "reports" / scene.name,
                                       ver_dir=ver_dir)
    print(f"report: {path}")
    return code
