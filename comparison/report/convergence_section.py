"""The report's convergence section: the tables `make convergence` wrote for this scene
(results/convergence/dt.csv rows of the scene; stiffness.csv when it is the stiffness
table's scene), or a line saying how to make them."""
import math

import pandas as pd

from ..convergence import OUT, STIFF_EN, YOUNG
from .html import esc, fmt, table

STIFF_COLS = (("first_break_time", "first break time"),
              ("first_break_stress", "stress at first break"),
              ("final_rev_syy", "final REV σyy"), ("k0_rev", "K0 REV"), ("k0_wall", "K0 walls"),
              ("floor_ratio", "floor/piston"), ("breakages", "breakages"),
              ("pre_break_piston_l2", "pre-break piston stress (L2)"))


def _pct(v):
    return "—" if not isinstance(v, float) or not math.isfinite(v) else f"{100 * v:+.1f} %"


def section(scene_name, out=OUT):
    parts = []
    dt = out / "dt.csv"
    if dt.is_file():
        d = pd.read_csv(dt)
        d = d[d["scene"] == scene_name]
        if len(d):
            rows = [[fmt(r["dt"], " s", 3), esc(r.get("status", "")),
                     fmt(1e3 * r["first_break_time"], " ms", 4)
                     if isinstance(r.get("first_break_time"), float) else "—",
                     esc(r.get("first_break_id", "")), _pct(r.get("first_break_change")),
                     _pct(r.get("piston_stress_change")), _pct(r.get("rev_syy_change"))]
                    for _, r in d.iterrows()]
            parts.append("<p>In dt (the reference, its first packing; changes from the next "
                         "coarser level):</p>" + table(
                             ["dt", "status", "first break", "grain", "change of first break",
                              "piston stress change", "REV σyy change"], rows))
    st = out / "stiffness.csv"
    if st.is_file() and (out / "stiffness" / scene_name).is_dir():
        s = pd.read_csv(st)
        rows = [[fmt(r["young"], " Pa", 2), esc(r.get("yade_status", ""))]
                + [_pct(r.get(c)) for c, _ in STIFF_COLS] for _, r in s.iterrows()]
        parts.append(f"<p>YADE against the reference as YADE stiffens (young "
                     f"{', '.join(f'{e:.0e}' for e in YOUNG)} Pa, en = {STIFF_EN}; ensemble "
                     f"means, YADE minus reference over the reference):</p>"
                     + table(["young", "YADE status"] + [n for _, n in STIFF_COLS], rows))
    if not parts:
        return ("<p>No convergence tables for this scene yet: <code>make convergence</code> "
                "writes them (README, <i>Is the result converged?</i>).</p>")
    return "\n".join(parts)
