"""HTML pieces of the report: one self-contained page, inline CSS, PNGs as data URIs."""
import base64
import html
import math

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1320px;margin:24px auto;
padding:0 16px;color:#1d1d1f;line-height:1.4}
h1{margin-bottom:4px} h2{margin-top:36px;border-bottom:2px solid #ddd;padding-bottom:4px}
.sub{color:#555;margin-top:0}
.headline{font-size:17px;background:#f7f7f9;border-left:5px solid #1f4e9c;padding:8px 12px}
table{border-collapse:collapse;margin:10px 0;font-size:13px}
th,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}
th{background:#f2f2f2} td.val{text-align:right} td small{color:#555}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
.good{background:#d8f3dc}.close{background:#fff3bf}.bad{background:#ffd6d6}.na{color:#777}
.verdict{display:flex;gap:14px;flex-wrap:wrap;margin:14px 0}
.card{border-radius:8px;padding:10px 14px;min-width:230px;max-width:300px;border:1px solid #bbb}
.card b{font-size:20px;display:block}
.ok{color:#1b5e20}.warn{color:#8a5a00}.badtxt{color:#b00020}
ul.find li{margin-bottom:4px}
img{max-width:100%;border:1px solid #eee}
.caption{color:#444;font-size:13px;margin:4px 0 14px}
code{background:#f4f4f4;padding:0 3px}
"""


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


def table(head, rows, classes=None):
    """rows: lists of cells (already HTML); classes: per row, per cell CSS class or ''."""
    out = ["<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"]
    for k, r in enumerate(rows):
        cls = classes[k] if classes else [""] * len(r)
        out.append("<tr>" + "".join(f'<td class="{c}">{v}</td>' for v, c in zip(r, cls))
                   + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def page(title, subtitle, body):
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{esc(title)}</title>"
            f"<style>{CSS}</style></head><body><h1>{esc(title)}</h1>"
            f"<p class='sub'>{subtitle}</p>{body}</body></html>\n")
