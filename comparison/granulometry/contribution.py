"""Each particle's contribution: the share of the REV stress per size class and generation.

The REV stress is σ = (1/V) Σ_{p∈REV} V_p σ_p (grains counted by centre in the band). The
share of a group G is Σ_{p∈G} V_p p_p / Σ_{p∈REV} V_p p_p with p_p = −(σxx + σyy)/2 of the
grain (compression positive; V_p ∝ r²). Size classes: diameters in octaves
(< 2, 2–4, 4–8, 8–16, ≥ 16 mm); generations 0 (initial), 1, 2, ≥ 3. Also the share of the
REV's grain area per class, so that a class carrying more than its area share stands out.
"""
import math

import numpy as np
import pandas as pd

SIZE_EDGES = (0.0, 0.002, 0.004, 0.008, 0.016, math.inf)
SIZE_LABELS = ("<2 mm", "2–4 mm", "4–8 mm", "8–16 mm", "≥16 mm")
GEN_LABELS = ("gen 0", "gen 1", "gen 2", "gen ≥3")


def shares(g, band, height):
    """DataFrame: group kind, group, stress share, area share (grains of the REV)."""
    lo, hi = band[0] * height, band[1] * height
    g = g[(g["y"] >= lo) & (g["y"] < hi)]
    w = g["radius"].to_numpy(float) ** 2
    p = -0.5 * (g["sxx"].to_numpy(float) + g["syy"].to_numpy(float))
    wp = w * p
    tot, atot = wp.sum(), w.sum()
    d = 2 * g["radius"].to_numpy(float)
    size = np.digitize(d, SIZE_EDGES[1:-1])
    gen = np.minimum(g["generation"].to_numpy(int), 3)
    rows = []
    for kind, labels, idx in (("size", SIZE_LABELS, size), ("generation", GEN_LABELS, gen)):
        for k, lab in enumerate(labels):
            m = idx == k
            rows.append({"kind": kind, "group": lab, "grains": int(m.sum()),
                         "stress_share": wp[m].sum() / tot if tot else math.nan,
                         "area_share": w[m].sum() / atot if atot else math.nan})
    return pd.DataFrame(rows)


def of_snap(snap, rd):
    return shares(snap.grains, rd.band, snap.piston_y)
