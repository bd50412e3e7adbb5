"""A run folder (run output v1, any engine or program) as the statistics need it.

`load(path)` reads the folder through comparison.runio and returns a RunData: the run, the
box and material it was made in (from its scene when run.json names one that loads, else
read off the data: width = the initial grains' right edge, wall friction unknown), and one
Snap per snapshot with the grains, the contacts split into grain-grain and grain-wall,
the piston height and the displacement at that time.
"""
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import align
from ..runio import read_run
from ..runscene import scene_of


@dataclass
class Snap:
    requested: float
    time: float
    grains: pd.DataFrame
    contacts: pd.DataFrame          # every contact (fn > 0)
    piston_y: float                 # height floor..piston (top of the packing without one)
    displacement: float

    @property
    def grain_contacts(self):
        c = self.contacts
        return c[(c["i"] >= 0) & (c["j"] >= 0)]


@dataclass
class RunData:
    path: object
    run: object
    engine: str
    width: float
    thickness: float
    density: float
    wall_friction: float
    band: tuple
    min_radius: float
    gravity: float
    snaps: list = field(default_factory=list)
    note: str = ""

    @property
    def initial(self):
        return self.snaps[0] if self.snaps else None


def _get(scene, key, default):
    if scene is None:
        return default
    v = scene.get(key)
    return default if v is None else v


def load(path):
    run = read_run(path, snapshots=True)
    scene, note = scene_of(run)
    h = run.history
    first = min(run.snapshots) if run.snapshots else None
    g0 = run.snapshots[first][0] if first is not None else None
    width = float(_get(scene, "box.width", float((g0["x"] + g0["radius"]).max())
                       if g0 is not None else math.nan))
    grav = _get(scene, "gravity", [0.0, -9.81])
    rd = RunData(path=run.path, run=run, engine=run.engine, width=width,
                 thickness=float(_get(scene, "thickness", math.nan)),
                 density=float(_get(scene, "material.density", math.nan)),
                 wall_friction=float(_get(scene, "material.wall_friction",
                                          _get(scene, "material.friction", math.nan))),
                 band=tuple(_get(scene, "rev.band", (1 / 3, 2 / 3))),
                 min_radius=float(_get(scene, "fragmentation.min_radius", 0.0)),
                 gravity=float(abs(grav[1])), note=note)
    t_hist = h["time"].to_numpy(float)
    py = h["piston_y"].to_numpy(float)
    disp = align.displacement(run) if np.isfinite(py).any() else np.full(len(h), np.nan)
    times = {s["requested"]: s.get("time", s["requested"]) for s in run.meta["snapshots"]}
    for req in sorted(run.snapshots):
        g, c = run.snapshots[req]
        t = float(times.get(req, req))
        if np.isfinite(py).any():
            k = int(np.clip(np.searchsorted(t_hist, t - 1e-12), 0, len(h) - 1))
            y, d = float(py[k]), float(disp[k])
        else:
            y, d = float((g["y"] + g["radius"]).max()), math.nan
        rd.snaps.append(Snap(float(req), t, g, c, y, d))
    return rd


def branch_vectors(snap):
    """(lx, ly) for each contact of snap.contacts: centre of i to centre of j for a
    grain-grain contact, centre of i to the contact point for a wall (j < 0)."""
    g = snap.grains.set_index("id")
    c = snap.contacts
    xi = g["x"].reindex(c["i"]).to_numpy(float)
    yi = g["y"].reindex(c["i"]).to_numpy(float)
    wall = c["j"].to_numpy() < 0
    jj = np.where(wall, c["i"], c["j"])
    xj = np.where(wall, c["x"], g["x"].reindex(jj).to_numpy(float))
    yj = np.where(wall, c["y"], g["y"].reindex(jj).to_numpy(float))
    return xj - xi, yj - yi
