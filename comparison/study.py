"""`study SCENE`: every available engine on the scene, side by side, then diff and report.

Runs go to results/<scene name>/<engine>/, the verification scenes to
results/verification/<scene>/<engine>/ (in the same pool of `jobs` workers, the study
runs first), the diffs to results/<scene name>/diff_<a>_<b>.{csv,json}, the report to
reports/<scene name>/index.html.
"""
import sys
import time
from concurrent.futures import ThreadPoolExecutor

from . import diff, engines as eng_mod, verify
from .errors import SceneError
from .freshdir import fresh
from .paths import REPO
from .report import build
from .scene import load_scene


def _rel(p, root):
    return p.relative_to(root) if p.is_relative_to(root) else p


def _run(job, timeout):
    name, scene, out, sets = job
    t0 = time.perf_counter()
    fresh(out)
    try:
        r = eng_mod.REGISTRY[name].run(scene, out, sets, timeout=timeout, quiet=True)
        return job, r.returncode, r.stderr, time.perf_counter() - t0
    except Exception as e:  # timeout
        return job, None, str(e), time.perf_counter() - t0


def main(scene_path, sets=(), engines=None, jobs=2, timeout=1800.0, with_verification=True,
         root=REPO):
    """root: where results/ and reports/ go (the repository; tests use a temporary one)."""
    try:
        scene = load_scene(scene_path, sets)
    except SceneError as e:
        print(e, file=sys.stderr)
        return 2
    names = engines or list(eng_mod.REGISTRY)
    avail, code = [], 0
    for n in names:
        why = eng_mod.REGISTRY[n].unavailable()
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
    todo = [(n, scene.path, res_dir / n, list(sets)) for n in avail]
    if with_verification:
        todo += [(n, s, ver_dir / s.stem / n, []) for n in avail for s in verify.scenes()]
    print(f"study: {len(todo)} runs ({len(avail)} engines on {scene.path.name}"
          + (f", {len(todo) - len(avail)} verification runs" if with_verification else "")
          + f"), {jobs} side by side")
    with ThreadPoolExecutor(max(1, jobs)) as ex:
        for (n, s, out, _), rc, err, wall in ex.map(lambda j: _run(j, timeout), todo):
            what = {0: "ok", 2: "bad input", 3: "finished, unstable or not converged",
                    None: "did not run"}.get(rc, f"exit {rc}")
            print(f"  {n:9s} {s.name:26s} {what} ({wall:.1f} s) -> {_rel(out, root)}")
            if rc not in (0, 3):
                tail = err.strip().splitlines()[-3:]
                print("\n".join("      " + ln for ln in tail), file=sys.stderr)
                if out.parent == res_dir:
                    code = 1
    runs, problems = build.collect(res_dir)
    for a, b, res in build.diffs(runs):
        if isinstance(res, str):
            print(f"study: {b} vs {a}: cannot compare: {res}", file=sys.stderr)
            code = 1
            continue
        print("\n".join(diff.table(res)))
        paths = diff.write(res, res_dir / f"diff_{a}_{b}")
        print(f"written: {', '.join(str(_rel(p, root)) for p in paths)}")
    if with_verification:
        rows = [r for n in avail for s in verify.scenes()
                for r in verify.evaluate(ver_dir / s.stem / n, n, s.stem)]
        unavailable = {n: eng_mod.REGISTRY[n].unavailable() for n in names if n not in avail}
        verify.write(rows, ver_dir, unavailable=unavailable)
        n_ok = sum(r.passed for r in rows)
        print(f"verification: {n_ok} of {len(rows)} checks pass")
        for r in rows:
            if not r.passed:
                print(f"  FAIL {r.engine} {r.scene} {r.check}: expected {r.expected:.6g}, "
                      f"got {r.value:.6g} (rel {r.rel_error:.2e} > {r.tolerance:.1e}) {r.note}",
                      file=sys.stderr)
        if n_ok != len(rows):
            code = 1
    path, runs, problems = build.build(scene, res_dir, root / "reports" / scene.name,
                                     ver_dir=ver_dir)
    print(f"report: {path}")
    return code
