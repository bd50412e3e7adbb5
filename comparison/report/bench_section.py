"""The report's 'Speed against accuracy' section, from what `make bench` left in bench/.

The work-precision chart of the report's scene is embedded (the report stays
self-contained); everything else is on bench/index.html, linked.
"""
import json
import os
from pathlib import Path

from ..paths import REPO
from .html import esc, fmt, img, table

BENCH = REPO / "bench"
# the bench's two work-precision scenes, by the study scene they stand for
CHART = {"oedometer32": "velocity", "oedometer32_pressure": "pressure"}


def section(scene_name, report_dir, bench=BENCH):
    summary = Path(bench) / "summary.json"
    if not summary.is_file():
        return ("<p class='na'>No benchmark in <code>bench/</code> yet: <code>make bench</code> "
                "(or <code>make bench BENCH=quick</code>) charts speed against accuracy, "
                "stability, scaling and the Siconos peer.</p>")
    s = json.loads(summary.read_text())
    link = os.path.relpath(Path(bench) / "index.html", report_dir)
    head = (f"<p>From <code>make bench</code> ({esc(s.get('mode', '?'))} mode, "
            f"{esc(s.get('date', '?'))}, {esc(s.get('cpu', ''))} × {esc(s.get('cpus', '?'))}, "
            f"load {esc(s.get('load_at_start', ['?'])[0])} at start). All of it — stability "
            f"where methods fail, the jam, scaling, Siconos — on "
            f"<a href='{esc(link)}'>bench/index.html</a>.</p>")
    key = CHART.get(scene_name)
    wp = s.get("work_precision", {}).get(key) if key else None
    if not wp:
        return head
    png = Path(bench) / f"work_precision_{key}.png"
    rows = [[esc(c["group"]), fmt(c["level"], "%"), esc(c["setting"]),
             fmt(c.get("wall_s"), "s", 3), fmt(c.get("error"), "%")]
            for c in wp.get("cheapest", [])]
    body = head + (img(png.read_bytes(), "work-precision") if png.is_file() else "")
    body += ("<p class='caption'>Error against the converged reference (the truth) against "
             "wall time, log-log; lines: each engine's Pareto front. Below, the cheapest "
             "setting per engine that reaches each error level.</p>")
    body += table(["engine", "error level", "cheapest setting", "wall time", "its error"], rows)
    ratios = wp.get("speed_ratio_yade_over_reference") or []
    if ratios:
        body += "<p>YADE's wall time over the reference's at equal error: " + ", ".join(
            f"{fmt(r['yade_over_reference'], '', 3)}× at {fmt(r['level'], '%')}"
            for r in ratios) + ".</p>"
    return body
