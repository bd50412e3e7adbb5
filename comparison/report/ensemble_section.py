"""The report's ensemble section: every packing of the scene, both engines, mean ± spread."""
import math

from .. import ensemble, quantities
from ..runio import RunFormatError, read_run
from . import figures
from .html import esc, fmt, img, table


def _curves(scene, res_dir, engines):
    members = {e: [] for e in engines}
    for seed, _ in ensemble.members(scene):
        for e in engines:
            try:
                run = read_run(ensemble.member_dir(res_dir, seed) / e, snapshots=False)
            except RunFormatError:
                continue
            if run.status == "ok":
                members[e].append(quantities.curves(run))
    return members


def _cell(row, unit):
    if row is None or not row["n"]:
        return "—"
    m, s = row["mean"], row["std"]
    txt = fmt(m, unit, 4)
    if isinstance(s, float) and math.isfinite(s):
        txt += f" ± {fmt(s, '', 2)}"
    return txt + f" <small>[{fmt(row['min'], '', 3)}, {fmt(row['max'], '', 3)}], n = {row['n']}</small>"


def section(scene, res_dir, engines, out_dir):
    """HTML of the section; writes ensemble_runs.csv / ensemble_summary.csv beside the page."""
    runs, summ = ensemble.write(scene, res_dir, engines)
    for name, df in (("ensemble_runs.csv", runs), ("ensemble_summary.csv", summ)):
        df.to_csv(out_dir / name, index=False)
    seeds = [s for s, _ in ensemble.members(scene)]
    bad = runs[runs["status"] != "ok"] if len(runs) else runs
    head = ["quantity"] + [esc(e) for e in engines] + \
        [f"{esc(e)} − {esc(engines[0])} (of the mean)" for e in engines[1:]]
    rows, cls = [], []
    for q in ensemble.QUANTITIES:
        sub = summ[summ["quantity"] == q] if len(summ) else summ
        if not len(sub):
            continue
        name, unit = ensemble.DESCRIBE[q]
        by = {r["engine"]: r for _, r in sub.iterrows()}
        row = [esc(name)] + [_cell(by.get(e), unit) for e in engines]
        cl = [""] + ["num"] * len(engines)
        for e in engines[1:]:
            d = by[e]["rel_diff"] if e in by else None
            row.append(fmt(d, "%", 3))
            g = "na" if d is None or not math.isfinite(d) else \
                "good" if abs(d) < 0.05 else "close" if abs(d) < 0.20 else "bad"
            cl.append(f"num {g}")
        rows.append(row)
        cls.append(cl)
    html = [f"<p>{len(seeds)} packings (seeds {', '.join(map(str, seeds))}) of the same "
            f"generator, every engine on each. Mean ± standard deviation over the packings, "
            f"[min, max] and the number of finished runs; the last column is the relative "
            f"difference of the ensemble means. Data: <a href='ensemble_runs.csv'>"
            f"ensemble_runs.csv</a>, <a href='ensemble_summary.csv'>ensemble_summary.csv"
            f"</a>.</p>", table(head, rows, cls)]
    if len(bad):
        html.append("<ul>" + "".join(
            f"<li class='badtxt'>seed {esc(r['seed'])}, {esc(r['engine'])}: "
            f"{esc(r['status'])} — {esc(r.get('message', ''))}</li>" for _, r in bad.iterrows())
            + "</ul>")
    png = figures.ensemble_curves(_curves(scene, res_dir, engines))
    html.append(img(png, "ensemble curves") + "<p class='caption'>Against piston "
                "displacement: each packing thin, the mean over the packings bold, ± one "
                "standard deviation shaded. Ratios are drawn where their denominator is at "
                "least 1 % of its largest value (quantities.py).</p>")
    return "\n".join(html), runs, summ
