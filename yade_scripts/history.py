"""What a run writes: the row/snapshot schedule, the observed state, rows and snapshot rows.

Schedule (README): rows for k = 0..floor(duration/interval), each taken at the end of the
first step whose end time is >= k*interval - dt/2, never before the first step; a snapshot
at requested time s is taken the same way. A row's wall forces and stresses are the
window means of window_feed.py up to the step (stress_window; the step's own
values without fragmentation or at stress_window = 0), and its contacts the step's, all
observed before the step's breakages (`solved`); its grains, broken, mass and kinetic
energy are after them. Snapshots: grains after (a fragment's window starts empty: zero
stress until its first step, then the mean ramps up over the window), contacts of the step.

`observe` reads the YADE state once (grains, interactions) into numpy arrays, with each
grain's stress from its window mean (window_feed.mean_stress); rows and snapshot rows are
computed from those arrays with stress.py.
"""
import math
from dataclasses import dataclass

import numpy as np

from . import stress as st
from .window_feed import mean_stress

ROUND = 1e-9   # floor(duration/interval + 1e-9): guards 0.04/1e-4 = 399.999... (as dem2d)


class Schedule:
    def __init__(self, scene):
        interval, duration = scene["output_interval"], scene["duration"]
        kmax = int(math.floor(duration / interval + ROUND))
        self.rows = [k * interval for k in range(kmax + 1)]
        self.snaps = scene.snapshot_schedule()
        self.i_row = self.i_snap = 0

    @property
    def done(self):
        return self.i_row >= len(self.rows) and self.i_snap >= len(self.snaps)

    def next_time(self):
        """The earliest time still to be taken (inf when done)."""
        t = math.inf
        if self.i_row < len(self.rows):
            t = self.rows[self.i_row]
        if self.i_snap < len(self.snaps):
            t = min(t, self.snaps[self.i_snap])
        return t

    def take(self, t_end, dt):
        """(number of rows due, [snapshot times due]) at the end of a step ending at t_end."""
        lim = t_end + 0.5 * dt
        n = 0
        while self.i_row < len(self.rows) and self.rows[self.i_row] <= lim:
            self.i_row += 1
            n += 1
        snaps = []
        while self.i_snap < len(self.snaps) and self.snaps[self.i_snap] <= lim:
            snaps.append(self.snaps[self.i_snap])
            self.i_snap += 1
        return n, snaps


@dataclass
class State:
    """The observed end-of-step state, output ids throughout."""
    time: float
    gid: np.ndarray          # grain output ids (increasing)
    parent: np.ndarray
    generation: np.ndarray
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    # contacts: i (grain output id), j (grain output id or negative wall id), in README's
    # orientation (i < j for two grains; i the grain, j the wall)
    ci: np.ndarray
    cj: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    sxx: np.ndarray = None
    syy: np.ndarray = None
    sxy: np.ndarray = None


def observe(model, time, feed):
    """Reads grains and real interactions from YADE; every grain's stress from its window
    mean (feed: window_feed.WindowFeed, pushed this step)."""
    from yade import O
    g = model.grains
    gid = g.live()
    n = len(gid)
    bodies = O.bodies
    pos = np.empty((n, 2))
    vel = np.empty((n, 2))
    om = np.empty(n)
    for k, i in enumerate(gid):
        s = bodies[g.yid[i]].state
        p, v = s.pos, s.vel
        pos[k, 0], pos[k, 1] = p[0], p[1]
        vel[k, 0], vel[k, 1] = v[0], v[1]
        om[k] = s.angVel[2]
    row_of = {g.yid[i]: k for k, i in enumerate(gid)}
    wall_out = model.wall_out
    rec = []
    for I in O.interactions:
        geom, phys = I.geom, I.phys
        c, nv, fnv, fsv = geom.contactPoint, geom.normal, phys.normalForce, phys.shearForce
        rec.append((I.id1, I.id2, c[0], c[1], nv[0], nv[1], fnv[0] + fsv[0], fnv[1] + fsv[1]))
    m = len(rec)
    a = np.array(rec, dtype=float).reshape(m, 8)
    id1 = a[:, 0].astype(np.int64)
    id2 = a[:, 1].astype(np.int64)
    r1 = np.array([row_of.get(int(i), -1) for i in id1], dtype=np.int64)
    r2 = np.array([row_of.get(int(i), -1) for i in id2], dtype=np.int64)
    cp, nrm, f2 = a[:, 2:4], a[:, 4:6], a[:, 6:8]
    radius = np.asarray(g.radius)[gid]
    mass = np.asarray(g.mass)[gid]
    sxx, syy, sxy = mean_stress(feed.grain_means())
    # README orientation: n from i to j, force on j = fn n + ft t, t = (-ny, nx).
    # YADE: normal from body 1 to body 2, f2 the force on body 2; (fn, ft) do not depend
    # on which body is called i, only n does.
    fn = np.einsum("ij,ij->i", f2, nrm)
    ft = -f2[:, 0] * nrm[:, 1] + f2[:, 1] * nrm[:, 0]
    w1 = np.array([wall_out.get(int(i), 0) for i in id1], dtype=np.int64)
    w2 = np.array([wall_out.get(int(i), 0) for i in id2], dtype=np.int64)
    gidx = np.asarray(gid, dtype=np.int64)
    out1 = np.where(r1 >= 0, gidx[np.maximum(r1, 0)] if n else w1, w1)
    out2 = np.where(r2 >= 0, gidx[np.maximum(r2, 0)] if n else w2, w2)
    # i must be the grain when there is a wall, the smaller id for two grains
    swap = (r1 < 0) | ((r2 >= 0) & (out2 < out1))
    ci = np.where(swap, out2, out1)
    cj = np.where(swap, out1, out2)
    sign = np.where(swap, -1.0, 1.0)
    return State(time, gid, np.asarray(g.parent)[gid], np.asarray(g.generation)[gid],
                 pos[:, 0].copy(), pos[:, 1].copy(), radius, mass, vel[:, 0].copy(),
                 vel[:, 1].copy(), om + 0.0, ci, cj, cp[:, 0].copy(), cp[:, 1].copy(),
                 sign * nrm[:, 0] + 0.0, sign * nrm[:, 1] + 0.0, fn + 0.0, ft + 0.0,
                 sxx + 0.0, syy + 0.0, sxy + 0.0)


def kinetic_energy(s):
    return float(np.sum(0.5 * s.mass * (s.vx ** 2 + s.vy ** 2)
                        + 0.25 * s.mass * s.radius ** 2 * s.omega ** 2))


def wall_forces(model, feed):
    """(piston_y, piston_force, floor, left, right): window means of the normal forces the
    grains exert (window_feed: the drive's own force taken out of the piston's)."""
    from yade import O
    m = feed.wall_means()
    floor, left, right = (m[k] + 0.0 for k in ("floor", "left", "right"))   # no "-0.0"
    if model.piston is None:
        return None, None, floor, left, right
    return O.bodies[model.walls["piston"]].state.pos[1], m["piston"] + 0.0, floor, left, right


def row(model, s, solved, broken, unbalanced, feed):
    """One history.csv row (standard columns, then unbalanced_force); s after the step's
    breakages, solved before them (the same object when nothing broke)."""
    py, pf, floor, left, right = wall_forces(model, feed)
    area = model.width * model.thickness
    rev = None
    if model.scene.has("rev"):
        lo, hi = model.scene["rev.band"]
        if py is not None:
            top = py
        else:
            top = float(np.max(solved.y + solved.radius)) if len(solved.y) else 0.0
        y_lo, y_hi = st.rev_band(lo, hi, top)
        rev = st.rev_stress(solved.y, solved.radius, solved.sxx, solved.syy, solved.sxy,
                            model.thickness, model.width, y_lo, y_hi)
    rev = rev or (None, None, None)
    ub = unbalanced if (unbalanced is not None and math.isfinite(unbalanced)) else None
    return [s.time, py, pf, None if pf is None else pf / area, floor, left, right,
            rev[0], rev[1], rev[2], int(len(s.gid)), int(np.count_nonzero(solved.fn > 0)),
            int(broken), float(np.sum(s.mass)), kinetic_energy(s), ub]


def snapshot_rows(s, solved):
    """(grain rows of s, contact rows of solved) for snapshots/<t>.grains.csv, .contacts.csv."""
    grains = [(int(i), int(p), int(gen), float(x), float(y), float(r), float(vx), float(vy),
               float(w), float(a), float(b), float(c))
              for i, p, gen, x, y, r, vx, vy, w, a, b, c in zip(
                  s.gid, s.parent, s.generation, s.x, s.y, s.radius, s.vx, s.vy, s.omega,
                  s.sxx, s.syy, s.sxy)]
    c = solved
    order = np.lexsort((c.cj, c.ci))
    contacts = [(int(c.ci[k]), int(c.cj[k]), float(c.cx[k]), float(c.cy[k]), float(c.nx[k]),
                 float(c.ny[k]), float(c.fn[k]), float(c.ft[k])) for k in order]
    return grains, contacts
