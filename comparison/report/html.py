"""HTML pieces of the pages: one self-contained page (templates/page.html.j2, inline
CSS), PNGs as data URIs, tables."""
import base64
import html
import math
from pathlib import Path

import jinja2

# One template for every page (the oedometer report, the granulometry study, the bench).
_ENV = jinja2.Environment(loader=jinja2.FileSystemLoader(Path(__file__).parent / "templates"),
                          autoescape=True, keep_trailing_newline=True)


def esc(s):
    return html.escape(str(s))


def img(png, alt):
    if png is None:
        return f'<p class="na">({esc(alt)}: nothing to draw)</p>'
    return f'<img alt="{esc(alt)}" src="data:image/png;base64,{base64.b64encode(png).decode()}">'


def fmt(v, unit="", digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if unit == "%":
        p = 100 * v
        if p == 0:
            return "0 %"
        if abs(p) >= 10:
            return f"{p:.{max(digits, len(str(int(abs(p)))))}g} %"
        return f"{p:.{max(1, digits - 1)}g} %"
    if isinstance(v, float):
        return f"{v:.{digits}g}" + (f" {unit}" if unit else "")
    return f"{v}" + (f" {unit}" if unit else "")


def table(head, rows, classes=None, left=None):
    """rows: lists of cells (already HTML), a cell may be (CSS class, HTML); classes: per
    row, per cell CSS class or ''. left=None: a text table (every column left-aligned);
    left=(0, ...): a number table, right-aligned but for those columns."""
    nums = left is not None
    lc = lambda k: "l" if nums and k in left else ""  # noqa: E731
    out = [f"<table{' class=nums' if nums else ''}><tr>"
           + "".join(f"<th class='{lc(k)}'>{h}</th>" if lc(k) else f"<th>{h}</th>"
                     for k, h in enumerate(head)) + "</tr>"]
    for n, r in enumerate(rows):
        cls = classes[n] if classes else [""] * len(r)
        cells = []
        for k, (v, c) in enumerate(zip(r, cls)):
            if isinstance(v, tuple):
                c, v = v
            c = " ".join(x for x in (c, lc(k)) if x)
            cells.append(f'<td class="{c}">{v}</td>')
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def page(title, subtitle, body):
    """subtitle and body are HTML; the title is text."""
    return _ENV.get_template("page.html.j2").render(
        title=title, subtitle=jinja2.filters.Markup(subtitle) if subtitle else "",
        body=jinja2.filters.Markup(body))
