"""The report's convergence section: the tables `make convergence` wrote for this scene
(results/convergence/dt.csv rows of the scene; stiffness.csv when it is the stiffness
table's scene), or a line saying how to make them."""
import pandas as pd

from ..convergence import OUT, STIFF_COLUMNS, STIFF_EN, YOUNG, _pct
from .html import esc, fmt, table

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
                + [_pct(r.get(c)) for c, _ in STIFF_COLUMNS] for _, r in s.iterrows()]
        parts.append(f"<p>YADE against the reference as YADE stiffens (young "
                     f"{', '.join(f'{e:.0e}' for e in YOUNG)} Pa, en = {STIFF_EN}; ensemble "
                     f"means, YADE minus reference over the reference):</p>"
                     + table(["young", "YADE status"] + [n for _, n in STIFF_COLUMNS], rows))
    if not parts:
        return ("<p>No convergence tables for this scene yet: <code>make convergence</code> "
                "writes them (README, <i>Is the result converged?</i>).</p>")
    return "\n".join(parts)
