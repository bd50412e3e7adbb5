"""The grains of a scene: reading the CSV file and checking the initial geometry."""
import io
import re

import numpy as np
from scipy.spatial import cKDTree

from .errors import SceneError, show

COLUMNS = ("x", "y", "radius")
# A cell: a decimal number in ASCII digits (float() alone would also take "inf", "1_0"
# and full-width digits). dem2d's parse_decimal checks the same grammar.
DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.ASCII)
SPACE = " \t\n\r\f\v"  # ASCII white space, as C's isspace (str.strip() takes all of Unicode's)


def read_grains_csv(path):
    """CSV with header x,y,radius (any order), cells split at commas (no quoting);
    lines starting with '#' are comments."""
    rows, header, lines = [], None, []
    data = open(path, "rb").read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise SceneError(path, None, f"line {line}: not UTF-8 "
                         f"text (byte 0x{data[e.start]:02x})") from None
    with io.StringIO(text, newline="") as f:
        for lineno, line in enumerate(f, 1):
            if not line.strip(SPACE) or line.lstrip(SPACE).startswith("#"):
                continue
            cells = [c.strip(SPACE) for c in line.split(",")]
            if header is None:
                header = cells
                if sorted(header) != sorted(COLUMNS):
                    raise SceneError(path, None, f"line {lineno}: expected the header x,y,radius, "
                                     f"got {','.join(header)}")
                continue
            if len(cells) != len(header):
                raise SceneError(path, None, f"line {lineno}: expected {len(header)} values, "
                                 f"got {len(cells)}")
            row = []
            for name, text in zip(header, cells):
                if not DECIMAL.fullmatch(text):
                    raise SceneError(path, None, f'line {lineno}: {name}: expected a number, '
                                     f'got "{text}"')
                value = float(text)
                if not np.isfinite(value):
                    raise SceneError(path, None, f"line {lineno}: {name}: expected a finite "
                                     f"number, got {text}")
                row.append(value)
            rows.append(row)
            lines.append(lineno)
    if header is None or not rows:
        raise SceneError(path, None, "expected a header x,y,radius and at least one grain")
    a = np.array(rows)
    out = {name: a[:, header.index(name)].copy() for name in COLUMNS}
    out["line"] = np.array(lines)
    return out


def check_geometry(grains, values, rules, where, inline):
    """Positive radii, inside the box and below the piston, no overlap beyond round-off."""
    x, y, r = grains["x"], grains["y"], grains["radius"]

    def label(i):
        if inline:
            return f"[grains] grain {i}"
        return f"line {grains['line'][i]}: grain {i}"

    def fail(i, message):
        raise SceneError(where, None, f"{label(i)}: {message}")

    bad = np.flatnonzero(~(r > 0))
    if bad.size:
        fail(bad[0], f"radius: expected a number > 0, got {show(float(r[bad[0]]))}")
    tol = rules["wall_tolerance"] * r
    width = values["box.width"]
    for name, cross in (("the left wall x = 0", x - r < -tol),
                        (f"the right wall x = {show(width)}", x + r > width + tol),
                        ("the floor y = 0", y - r < -tol)):
        i = np.flatnonzero(cross)
        if i.size:
            fail(i[0], f"crosses {name} (expected inside the box)")
    if "piston.y0" in values:
        y0 = values["piston.y0"]
        i = np.flatnonzero(y + r > y0 + tol)
        if i.size:
            fail(i[0], f"top {show(float(y[i[0]] + r[i[0]]))} is above the piston "
                       f"y0 = {show(y0)} (expected below it)")
    if len(r) > 1:
        pairs = cKDTree(np.c_[x, y]).query_pairs(2.0 * r.max(), output_type="ndarray")
        if len(pairs):
            i, j = pairs[:, 0], pairs[:, 1]
            s = r[i] + r[j]
            over = s - np.hypot(x[i] - x[j], y[i] - y[j])
            bad = np.flatnonzero(over > rules["overlap_tolerance"] * s)
            if bad.size:
                k = bad[np.lexsort((j[bad], i[bad]))[0]]
                a, b = sorted((int(i[k]), int(j[k])))
                fail(a, f"overlaps grain {b} by {over[k]:.3g} m (expected at most touching)")
