"""`report SCENE`: reports/<scene>/index.html from the runs in results/<scene>/.

Reads run output v1 only (any engine), the verification table that `verify` writes, and
computes the metrics with diff.compute. Colours follow README "Reading the report".
"""
import datetime
import math
import sys
from pathlib import Path

from .. import diff, engines, ensemble, verify
from ..errors import SceneError
from ..paths import REPO
from ..runio import RunFormatError, read_run
from ..scene import load_scene
from . import animation, bench_section, convergence_section, ensemble_section, figures
from .diagnose import findings
from .html import esc, fmt, img, page, table

AGREE, CLOSE = 0.05, 0.20   # relative differences: agree below 5 %, close below 20 %


def grade(v):
    if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
        return "na"
    return "good" if abs(v) < AGREE else "close" if abs(v) < CLOSE else "bad"


def collect(results):
    """({label: Run}, [(label, problem)]): engines in registry order, then other folders."""
    results = Path(results)
    runs, problems = {}, []
    names = list(engines.REGISTRY)
    if results.is_dir():
        names += sorted(p.name for p in results.iterdir() if p.is_dir() and p.name not in names
                        and not p.name.endswith(".partial") and (p / "run.json").is_file())
    for n in names:
        d = results / n
        try:
            runs[n] = read_run(d)
        except RunFormatError as e:
            why = engines.REGISTRY[n].unavailable() if n in engines.REGISTRY else None
            problems.append((n, f"engine unavailable: {why}" if why and not d.exists() and
                             not Path(f"{d}.partial").exists() else str(e)))
    return runs, problems


def diffs(runs):
    """[(label_a, label_b, DiffResult or error message)]: the first run against each other."""
    labels = list(runs)
    out = []
    for other in labels[1:]:
        try:
            out.append((labels[0], other, diff.compute(runs[labels[0]], runs[other],
                                                       labels=(labels[0], other))))
        except diff.DiffError as e:
            out.append((labels[0], other, str(e)))
    return out


def _row(res, metric, q, axis, window):
    try:
        return res.find(metric, q, axis, window)
    except KeyError:
        return None


def _short(note, n=90):
    note = (note or "").split(": no relative")[0]
    return note if len(note) <= n else note[:n - 1] + "…"


WORDS = {"good": "agree", "close": "close", "bad": "disagree", "na": "no value"}


def headline(pairs, ver, runs):
    """One sentence per engine pair: does it agree, over the whole run and before breakage."""
    out = []
    for a, b, res in pairs:
        if isinstance(res, str):
            out.append(f"{esc(b)} cannot be compared with {esc(a)}: {esc(res)}")
            continue
        whole = _row(res, "rel_L2", "piston_stress", "time", "all")
        pre = _row(res, "rel_L2", "piston_stress", "time", "pre-break")
        fb = _row(res, "first_break", "breakage", "time", "")
        g = grade(whole.value if whole is not None and whole.defined else None)
        parts = [f"<b>{esc(b)} and {esc(a)} {WORDS[g] if g != 'na' else 'cannot be graded'}"
                 f"</b>: piston stress over the whole run differs by "
                 f"{fmt(whole.value if whole is not None else None, '%', 3)} (rel. L2)"]
        if pre is not None and pre.defined:
            parts.append(f"{fmt(pre.value, '%', 3)} before the first breakage")
        if fb is not None and fb.defined:
            dt = abs(fb.value)
            when = f"{1e6 * dt:.3g} µs" if dt < 1e-4 else f"{1e3 * dt:.3g} ms"
            parts.append(f"the first breakage is {when} "
                         f"{'later' if fb.value > 0 else 'earlier'} in {esc(b)}"
                         if fb.value else "the first breakage is at the same time")
        out.append("; ".join(parts) + ".")
    for r in runs.values():
        if r.status != "ok":
            fs = r.meta.get("failed_steps") or {}
            n = sum(v for v in fs.values() if isinstance(v, (int, float))) \
                if isinstance(fs, dict) else fs
            out.append(f"{esc(r.meta['engine'])} ended <b>{esc(r.status)}</b> ({n} of "
                       f"{r.meta.get('steps')} steps failed; see Runs).")
    if ver:
        n_ok = sum(c["passed"] for c in ver["checks"])
        out.append(f"Verification: {n_ok} of {len(ver['checks'])} analytic checks pass.")
    return "<p class='headline'>" + " ".join(out) + "</p>"


def ensemble_headline(summ, members):
    """One sentence on the ensemble: how far apart the engines' means are on the quantities
    that test contact mechanics."""
    if not len(summ):
        return ""
    parts = []
    for q in ("first_break_stress", "final_rev_syy", "k0_rev", "floor_ratio", "breakages"):
        sub = summ[(summ["quantity"] == q)]
        if len(sub) < 2:
            continue
        d = sub.iloc[1]["rel_diff"]
        parts.append(f"{ensemble.DESCRIBE[q][0]} {fmt(d, '%', 2)}")
    if not parts:
        return ""
    return (f"<p class='headline'>Over {len(members)} packings, the engines' ensemble means "
            f"differ by: " + "; ".join(esc(p) for p in parts) + ".</p>")


def verdict(pairs, ver, runs, problems):
    cards = []
    for a, b, res in pairs:
        if isinstance(res, str):
            cards.append(("bad", f"{a} vs {b}", "not comparable", esc(res)))
            continue
        axis = "time"  # the control variable of both piston modes (d = v t when driven)
        for q, name in (("piston_stress", "piston stress"), ("rev_syy", "REV σyy")):
            for w, wname in (("all", "whole run"), ("pre-break", "before first breakage")):
                r = _row(res, "rel_L2", q, axis, w)
                v = r.value if r is not None and r.defined else None
                cards.append((grade(v), f"{name}, {wname} ({b} vs {a})",
                              f"{WORDS[grade(v)]}: L2 {fmt(v, '%', 3)}",
                              esc(_short(r.note if r is not None else ""))))
        fb = _row(res, "first_break", "breakage", "time", "")
        if fb is not None:
            if fb.defined:
                rel = fb.value / fb.a if fb.a else float("nan")
                cards.append((grade(rel), "first breakage",
                              f"shift {1e3 * fb.value:+.3g} ms ({fmt(rel, '%', 2)})",
                              f"{a}: {1e3 * fb.a:.4g} ms, {b}: {1e3 * fb.b:.4g} ms"))
            else:
                cards.append(("na", "first breakage", "no shift", esc(fb.note)))
    if ver:
        checks = ver["checks"]
        n_ok = sum(c["passed"] for c in checks)
        cards.append(("good" if checks and n_ok == len(checks) else "bad", "verification",
                      f"{n_ok} of {len(checks)} checks pass",
                      ", ".join(sorted({c['engine'] for c in checks}))))
    else:
        cards.append(("na", "verification", "not run", "run <code>make verify</code>"))
    bad_runs = [n for n, r in runs.items() if r.status != "ok"]
    if bad_runs or problems:
        cards.append(("bad" if problems else "close", "runs",
                      f"{len(runs)} complete, {len(bad_runs)} flagged, {len(problems)} missing",
                      esc(", ".join([f"{n}: {runs[n].status}" for n in bad_runs]
                                    + [f"{n}: {p}" for n, p in problems]))))
    return "<div class='verdict'>" + "".join(
        f"<div class='card {g}'>{esc(t)}<b>{v}</b><small>{n}</small></div>"
        for g, t, v, n in cards) + "</div>"


def metrics_section(pairs):
    out = []
    for a, b, res in pairs:
        out.append(f"<h3>{esc(b)} measured against {esc(a)}</h3>")
        if isinstance(res, str):
            out.append(f"<p class='badtxt'>Not comparable: {esc(res)}</p>")
            continue
        rows, cls = [], []
        for r in res.rows:
            rel = r.unit == "1"
            if r.metric == "first_break":
                unit = "m" if r.axis == "displacement" else "s"
                cells = [fmt(r.a, unit), fmt(r.b, unit), fmt(r.value, unit)]
                g = grade(r.value / r.a if r.defined and r.a else None)
            elif r.metric == "breakages":
                cells = [fmt(int(r.a)), fmt(int(r.b)), fmt(r.value)]
                g = "good" if r.value == 0 else "close"
            elif rel and r.metric.startswith("mass"):
                cells = [fmt(r.a, "%"), fmt(r.b, "%"), fmt(r.value, "%")]
                g = grade(r.value) if r.metric == "mass_balance_error" else ""
            else:
                cells = ["", "", fmt(r.value, "%")]
                g = grade(r.value)
            rows.append([esc(r.metric), esc(r.quantity), esc(r.axis), esc(r.window)] + cells
                        + [esc(r.note)])
            cls.append(["", "", "", "", "num", "num", f"num {g}", "na"])
        out.append(table(["metric", "quantity", "axis", "window", esc(a), esc(b), "value",
                          "note"], rows, cls))
    return "\n".join(out) or "<p class='na'>Only one run: nothing to compare.</p>"


KEY_PARAMS = ("duration", "output_interval", "piston.control", "piston.velocity",
              "piston.pressure_rate", "piston.mass", "material.friction",
              "material.compressive_strength", "material.tensile_strength",
              "fragmentation.mass", "fragmentation.max_generation")


def runs_section(runs, problems, scene):
    out = []
    rows = []
    for n, r in runs.items():
        m = r.meta
        params = m.get("parameters") or {}
        ptxt = ", ".join(f"{k} = {v}" for k, v in params.items()) if isinstance(params, dict) \
            else esc(params)
        rows.append([esc(n), esc(m["engine_version"]), esc(m["status"]),
                     fmt(m.get("steps")), fmt(m.get("dt"), "s"), fmt(m.get("wall_seconds"), "s", 3),
                     fmt(m.get("simulated_time"), "s"), esc(" ".join(m.get("overrides") or [])
                                                           or "—"), esc(ptxt)])
    out.append(table(["run", "version", "status", "steps", "dt", "wall", "simulated",
                      "overrides", "engine parameters (run.json)"], rows,
                     [["", "", "good" if r.status == "ok" else "bad", "num", "num", "num", "num",
                       "", "na"] for r in runs.values()]))
    if scene is not None:
        out.append("<p>Scene: " + ", ".join(f"<code>{k} = {esc(scene.get(k))}</code>"
                                            for k in KEY_PARAMS if scene.get(k) is not None)
                   + f", {len(scene.grains['radius'])} grains.</p>")
    for n, r in runs.items():
        items = "".join(f"<li class='{ {'ok': 'ok', 'warn': 'warn', 'bad': 'badtxt'}[lv] }'>"
                        f"{esc(s)}</li>" for lv, s in findings(r))
        out.append(f"<h3>{esc(n)}</h3><ul class='find'>{items}</ul>")
    for n, p in problems:
        out.append(f"<h3>{esc(n)}</h3><ul class='find'><li class='badtxt'>No run: {esc(p)}"
                   f"</li></ul>")
    return "\n".join(out)


def verification_section(ver):
    if not ver:
        return "<p class='na'>No verification results (results/verification/verification.json)"\
               ": run <code>make verify</code>.</p>"
    checks = ver["checks"]
    engs = sorted({c["engine"] for c in checks})
    keys = []
    for c in checks:
        k = (c["scene"], c["check"])
        if k not in keys:
            keys.append(k)
    by = {(c["scene"], c["check"], c["engine"]): c for c in checks}
    bases = {}  # per engine, the tolerance reason most checks share
    for e in engs:
        whys = [c.get("why_tolerance") or "" for c in checks if c["engine"] == e]
        bases[e] = max(set(whys), key=whys.count) if whys else ""
    head = ["scene", "check", "expected"] + [f"{esc(e)}: value / rel. error / tolerance"
                                             for e in engs]
    rows, cls = [], []
    for s, ch in keys:
        exp = next((by[(s, ch, e)]["expected"] for e in engs if (s, ch, e) in by), None)
        unit = next((by[(s, ch, e)]["unit"] for e in engs if (s, ch, e) in by), "")
        row, cl = [esc(s), esc(ch), fmt(exp, unit, 6)], ["", "", "num"]
        for e in engs:
            c = by.get((s, ch, e))
            if c is None:
                row.append("—")
                cl.append("na")
                continue
            mark = "pass" if c["passed"] else "FAIL"
            base = bases[e]
            extra = (c.get("why_tolerance") or "")
            extra = "" if extra == base else extra
            extra = extra[len(base):].lstrip("; ") if extra.startswith(base) else extra
            small = "; ".join(x for x in (c.get("note"), f"tolerance: {extra}" if extra else "")
                              if x)
            row.append(f"{fmt(c['value'], '', 6)} / {fmt(c['rel_error'], '', 2)} / "
                       f"{fmt(c['tolerance'], '', 2)} <b>{mark}</b>"
                       + (f"<br><small>{esc(small)}</small>" if small else ""))
            cl.append("val good" if c["passed"] else "val bad")
        rows.append(row)
        cls.append(cl)
    whys = [(e, bases[e]) for e in engs]
    un = "".join(f"<li class='badtxt'>{esc(e)} not verified: {esc(w)}</li>"
                 for e, w in ver.get("unavailable", {}).items())
    return (table(head, rows, cls) + "<p class='caption'>Tolerances: "
            + "; ".join(f"<b>{esc(e)}</b>: {esc(w)}" for e, w in whys) + "</p>"
            + (f"<ul>{un}</ul>" if un else ""))


def build(scene, results, out, ver_dir=verify.OUT):
    """The page; for a scene with an [ensemble] the detailed sections show its first
    packing and the Ensemble section all of them."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    members = ensemble.members(scene) if scene is not None else [(None, [])]
    first = ensemble.member_dir(results, members[0][0])
    runs, problems = collect(first)
    pairs = diffs(runs)
    ver = verify.read(ver_dir)
    snaps = sorted({t for r in runs.values() for t in r.snapshots})
    width = scene["box.width"] if scene is not None else 0.05
    body = [headline(pairs, ver, runs), verdict(pairs, ver, runs, problems)]
    if len(members) > 1:
        html, _, summ = ensemble_section.section(scene, results, list(runs) or
                                                 list(engines.REGISTRY), out)
        body[0] = ensemble_headline(summ, members) + body[0]
        body.append("<h2>Ensemble</h2>" + html)
        body.append(f"<p class='caption'>The sections below show the first packing (seed "
                    f"{members[0][0]}).</p>")
    body.append("<h2>Stress history</h2>" + img(figures.stress_history(runs), "stress history")
                + "<p class='caption'>Solid: piston stress (force of the grains on the piston "
                  "over width × thickness). Dashed: −σyy averaged over the REV band (the "
                  "'middle of the packing'). The first run is drawn thin on top of the "
                  "others: where they agree, it runs inside them. Triangles: each breakage, "
                  "on its run's piston "
                  "curve. Ticks at the bottom: history rows whose contact solve did not "
                  "converge; a cross: where an unstable run stopped.</p>")
    body.append("<h2>Force chains</h2>"
                + img(figures.force_chains(runs, width, snaps), "force chains")
                + "<p class='caption'>Discs to scale, coloured by generation (0: initial "
                  "grains). Red segments: contact normal forces, centre to centre (to the "
                  "contact point for a wall), width ∝ fn with one scale per row, so the "
                  "engines compare directly at each time.</p>"
                + "<h3>Force chains over time</h3>"
                + animation.gif_tag(animation.force_chain_gif(runs, width, snaps),
                                    "force chains over time")
                + "<p class='caption'>The same drawing, one frame per snapshot time "
                  f"({animation.FPS} frames a second, looping), one fn scale for the whole "
                  "run; add snapshot times to the scene for a finer animation.</p>")
    body.append("<h2>Breakage and mass</h2>" + img(figures.breakage_and_mass(runs),
                                                  "breakage and mass"))
    body.append("<h2>Metrics</h2>" + metrics_section(pairs)
                + "<p class='caption'>Relative errors divide by the first run's curve "
                  "(README, 'Comparison metrics'). Green &lt; 5 %, yellow &lt; 20 %, red "
                  "above.</p>")
    body.append("<h2>Runs</h2>" + runs_section(runs, problems, scene))
    sh = figures.solver_health(runs)
    if sh is not None:
        body.append("<h2>Solver health</h2>" + img(sh, "solver columns")
                    + "<p class='caption'>The engines' own history columns (reference: "
                      "Gauss-Seidel iterations, residual, change; YADE: unbalanced force). "
                      "Red ticks: rows not converged.</p>")
    body.append("<h2>Verification</h2>" + verification_section(ver))
    name = scene.name if scene is not None else Path(results).name
    body.append("<h2>Convergence</h2>" + convergence_section.section(name))
    body.append("<h2>Speed against accuracy</h2>" + bench_section.section(name, Path(out)))
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    sub = (f"Scene <code>{esc(scene.path if scene is not None else '?')}</code> · "
           f"runs from <code>{esc(results)}</code> · {esc(', '.join(runs) or 'no runs')} · "
           f"written {when}")
    (out / "index.html").write_text(page(f"{name}: engines compared", sub, "\n".join(body)))
    return out / "index.html", runs, problems


def main(scene_path, sets=(), results=None, out=None):
    try:
        scene = load_scene(scene_path, sets)
    except SceneError as e:
        print(e, file=sys.stderr)
        return 2
    results = Path(results) if results else REPO / "results" / scene.name
    out = Path(out) if out else REPO / "reports" / scene.name
    path, runs, problems = build(scene, results, out)
    for n, p in problems:
        print(f"report: {n}: {p}", file=sys.stderr)
    print(f"report: {path} ({len(runs)} run(s): {', '.join(runs) or 'none'})")
    return 0 if runs else 1
