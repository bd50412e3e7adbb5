"""Compaction and dilatancy: the solid fraction against the displacement.

- REV (snapshots): Σ π r² of the grains whose centre is in the REV band (fractions
  rev.band of the floor..piston height, as the engines count the REV stress) over the
  band's area W (hi − lo) H;
- whole sample (every history row): the grains' area (history `mass` / (ρ T)) over
  W · piston_y.
"""
import math

import numpy as np
import pandas as pd


def rev_fraction(snap, width, band):
    g = snap.grains
    lo, hi = band[0] * snap.piston_y, band[1] * snap.piston_y
    m = (g["y"] >= lo) & (g["y"] < hi)
    area = float(np.sum(math.pi * g["radius"][m] ** 2))
    return area / (width * (hi - lo)) if hi > lo else math.nan


def sample_curve(rd):
    h = rd.run.history
    from .. import align
    area = h["mass"].to_numpy(float) / (rd.density * rd.thickness)
    return pd.DataFrame({"time": h["time"], "displacement": align.displacement(rd.run),
                         "solid_fraction": area / (rd.width * h["piston_y"].to_numpy(float))})


def of_snap(snap, rd):
    g = snap.grains
    return {"rev_solid_fraction": rev_fraction(snap, rd.width, rd.band),
            "sample_solid_fraction": float(np.sum(math.pi * g["radius"] ** 2))
            / (rd.width * snap.piston_y)}
