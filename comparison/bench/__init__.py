"""`python3 -m comparison bench --mode quick|full [--only PART]`: speed against accuracy,
stability where methods fail, scaling and a Siconos peer, into bench/.

Parts (in order; a part that needs the truth runs it first):
targets (the issues' speed targets on the default study), truth, work_precision, stability, jam, scaling, siconos; then the charts (PNG + the CSV
behind each), bench/index.html, bench/summary.json and bench/machine.json.
README "Benchmarks" says how to run and read them.
"""
import json
import math
import sys
import time
from pathlib import Path

PARTS = ("targets", "truth", "work_precision", "stability", "jam", "kernel", "scaling",
         "siconos")
NEEDS_TRUTH = ("work_precision", "stability")


def _clean(v):
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if hasattr(v, "item"):          # numpy scalars
        return _clean(v.item())
    if isinstance(v, Path):
        return str(v)
    return v


def save_part(out, name, res):
    d = out / "parts"
    d.mkdir(parents=True, exist_ok=True)
    (d / f"{name}.json").write_text(json.dumps(_clean(res), indent=1) + "\n")


def load_parts(out):
    res = {}
    for name in PARTS:
        p = out / "parts" / f"{name}.json"
        if p.is_file():
            res[name] = json.loads(p.read_text())
    return res


def rebuild_page(out, mode=None):
    """Charts, summary.json and index.html again from bench/parts/ and machine.json."""
    from . import charts, page, summary
    results = load_parts(out)
    if not results:
        print(f"bench: nothing in {out / 'parts'} to build a page from", file=sys.stderr)
        return 1
    machine = json.loads((out / "machine.json").read_text())
    mode = machine.get("mode", mode)
    figs = charts.all_charts(results, out, print)
    summ = summary.build(results, machine, mode)
    (out / "summary.json").write_text(json.dumps(_clean(summ), indent=2) + "\n")
    page.write(out / "index.html", results, summ, machine, figs)
    print(f"bench: rebuilt {out / 'index.html'} and {out / 'summary.json'} ({mode} results)")
    return 0


def main(mode="full", only=None, out=None):
    from . import (charts, jam, kernel, page, scaling, siconos_peer, stability, summary,
                   targets, truth, work_precision)
    from .config import BENCH, plan as make_plan
    from .context import Context
    from .machine import Recorder, loadavg
    from .timing import Runner
    from .. import engines

    plan = make_plan(mode)
    out = Path(out) if out else BENCH
    out.mkdir(parents=True, exist_ok=True)
    if only and list(only) == ["page"]:
        return rebuild_page(out, mode)
    todo = [p for p in only if p != "page"] if only else list(PARTS)
    for p in todo:
        if p not in PARTS:
            print(f"bench: unknown part {p!r} (parts: {', '.join(PARTS)})", file=sys.stderr)
            return 2
    missing = [n for n in ("reference", "yade") if engines.REGISTRY[n].unavailable()]
    for n in missing:
        print(f"bench: engine {n} unavailable: {engines.REGISTRY[n].unavailable()}", file=sys.stderr)
    if "reference" in missing:
        return 1
    if any(p in NEEDS_TRUTH for p in todo) and "truth" not in todo:
        todo.insert(0, "truth")
    rec = Recorder(out / "machine.json")
    rec.data.update(mode=mode, parts_run=todo)
    ctx = Context(plan, out, Runner(plan.repeats, plan.timeout), rec)
    ctx.runner.log = ctx.log
    ctx.results = load_parts(out) if only else {}
    mods = {"targets": targets, "truth": truth, "work_precision": work_precision, "stability": stability,
            "jam": jam, "kernel": kernel, "scaling": scaling, "siconos": siconos_peer}
    t0 = time.perf_counter()
    for name in PARTS:
        if name not in todo:
            continue
        if name in ("work_precision", "stability") and "yade" in missing:
            ctx.log(f"{name}: YADE unavailable, its points are skipped")
        ctx.log(f"part {name}: start (load {loadavg()})")
        rec.part(name, "start")
        t = time.perf_counter()
        res = mods[name].run(ctx)
        res["wall_seconds"] = time.perf_counter() - t
        ctx.results[name] = res
        save_part(out, name, res)
        rec.part(name, "end", wall_seconds=res["wall_seconds"])
        ctx.log(f"part {name}: done in {res['wall_seconds']:.0f} s")
    ctx.results = load_parts(out)
    figs = charts.all_charts(ctx.results, out, ctx.log)
    total = time.perf_counter() - t0
    rec.finish(wall_seconds=total)
    summ = summary.build(ctx.results, rec.data, mode)
    (out / "summary.json").write_text(json.dumps(_clean(summ), indent=2) + "\n")
    page.write(out / "index.html", ctx.results, summ, rec.data, figs)
    ctx.log(f"bench {mode}: {total:.0f} s; wrote {out / 'index.html'}, {out / 'summary.json'}")
    return 0
