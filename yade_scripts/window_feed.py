"""What the stress window is fed each step, read from YADE: the live grains' Love-Weber sums
(one C++ pass, lw_sums.LwSource), their squared angular velocities (spin_reader.SpinReader)
and the normal forces the grains exert on the four walls.

With K > 1 (stress_window > 0) the simulation pushes every step; with K = 1 only at the
steps the window is read (criterion checks, history rows, snapshots). Each grain enters
with its eq.-4 stress terms (stress_window.py): C [a, d, b, c] (C = 4 r / 3 T, the plane
entries of YADE's sum f (x) b / (4/3 pi r^3)) and q = m omega^2 / (4 pi T), filled raw
[a, d, b, c, omega^2] and scaled by the window (StressWindow.scale); its mean stress
is README's eq. 4 averaged over the window term by term (mean_stress): sym(mean C LW),
the alpha term removing the antisymmetric part at every step so also from the mean, plus
mean(q) 1.
"""
import math
import os

import numpy as np

from . import boot
from .lw_sums import LwSource
from .spin_reader import SpinReader
from .stress_window import CA, CB, CC, CD, Q, WIDTH, StressWindow


class WindowFeed:
    def __init__(self, model, drive, tau, dt):
        from yade import O
        self.model, self.drive = model, drive
        g = model.grains
        self.gids = g.live()
        self.window = StressWindow(tau, dt, len(self.gids))
        self.lw = LwSource(os.path.dirname(boot.YADE_PY.rstrip("/")))
        self.spin = SpinReader(O.bodies, g.yid[0] if len(g) else None)
        self._f, self._bodies = O.forces.f, O.bodies
        w = model.walls
        self._walls = (w["floor"], w["left"], w["right"])
        self.has_piston = model.piston is not None
        self._bind()

    def _bind(self):
        g, T = self.model.grains, self.model.thickness
        yids = [g.yid[i] for i in self.gids]
        self.lw.set_bodies(yids, len(self._bodies))
        self.spin.set_bodies(yids)
        r = np.asarray(g.radius, dtype=float)[self.gids]
        m = np.asarray(g.mass, dtype=float)[self.gids]
        coef = np.empty((WIDTH, len(yids)))            # terms = coef * [a, d, b, c, omega^2]
        coef[:4] = 4.0 * r / (3.0 * T)
        coef[Q] = m / (4.0 * math.pi * T)
        self.window.set_scale(np.concatenate([coef.ravel(), np.ones(4)]))

    def broken(self, gids):
        """After a step's breakages (the parents gids left, their fragments appended)."""
        old = self.gids
        self.gids = self.model.grains.live()
        keep = ~np.isin(old, np.asarray(gids, dtype=np.int64))
        self.window.follow(keep, len(self.gids) - int(keep.sum()))
        self._bind()

    def push(self, dt, step_id):
        """This step's values into the window (once per step_id)."""
        win = self.window
        if win.pushed_at == step_id:
            return
        f = self._f
        fl, le, ri = self._walls
        win.wall_block[:] = (self.drive.piston_force() if self.has_piston else 0.0,
                             -f(fl)[1], -f(le)[0], f(ri)[0])
        gb = win.grain_block
        self.lw.entries(out=gb[:4])
        w = self.spin.omega(out=gb[Q])
        np.square(w, out=w)
        win.push(dt, step_id)

    def columns(self, gids):
        """Live-grain columns of output ids gids (all live: increasing, as self.gids)."""
        return np.searchsorted(self.gids, gids)

    def grain_means(self, gids=None):
        """(WIDTH, n) window means of the stress terms of the grains gids (None: all live)."""
        return self.window.grain_means(None if gids is None else self.columns(gids))

    def wall_means(self):
        return self.window.wall_means()

    def source(self):
        return self.lw.source()


def mean_stress(means):
    """README's stress (sxx, syy, sxy) from window means of the terms (WIDTH, n):
    sym(C LW) + q 1 (stress.stress_from_lw, term by term)."""
    return means[CA] + means[Q], means[CD] + means[Q], 0.5 * (means[CB] + means[CC])
