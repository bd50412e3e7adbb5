"""The breakage hook: Coulomb-Mohr on each breakable grain, Apollonian replacement.

Called after a step's forces and integration (every check_interval steps), by the step
loop or, with `[engine.yade] hook = "pyrunner"`, by a PyRunner at the end of O.engines:
the same function at the same point of the step.

Check. Breakable grains ("candidates"): radius >= fragmentation.min_radius and, when
fragmentation.max_generation is given, generation < max_generation; fragments are
candidates again down to min_radius. The criterion reads each grain's stress averaged
over stress_window (stress_window.py, fed by window_feed.py: README's eq. 4,
every term averaged, the omega^2 one included). The window holds those means as numpy
arrays, so the screen (Breakage.screen) is README's index of every live grain itself,
computed from the window's sums in a few whole-array operations (non-candidates have zero
coefficients): nothing is bounded, no grain can be cleared that fails; the screen flags
F >= 1 - 1e-9 (round-off) and the flagged grains are decided by the plain formula
(stress.principal, failure_index) on their means, which breakage.csv records.

Coulomb-Mohr (s1 >= s2, tension positive), failure index
    F = max(s1, 0)/sigma_t + max(-s2, 0)/sigma_c >= 1,
i.e. s1 >= sigma_t when s2 >= 0, s2 <= -sigma_c when s1 <= 0, s1/sigma_t - s2/sigma_c >= 1
in the mixed quadrant.

Replacement. The pattern (scenes/schema.toml [pattern.*]) is described once as a YADE
clumpTemplate (relative radii and positions); its members are appended as free spheres,
never as a clump (appendClumped and clump updates recompute 3D masses and zero the
velocity, replaceByClumps cannot target a grain). Fragment k of parent (centre c, radius
a, velocity v, angular velocity w, principal direction phi1 of s1) sits at
c + a (x_k e1 + y_k e2), e1 = (cos phi1, sin phi1), e2 = (-sin phi1, cos phi1), with
radius r_k a, velocity v + w x (its offset), angular velocity w, generation + 1; mass
rho pi r^2 T with the parent's density ("area") or the density divided by the pattern's
area fraction ("conserve"). All failing grains of the step are collected first, then
erased, then the fragments appended (appending while iterating O.bodies segfaults), in
increasing parent id, so fragment output ids follow README's order.
"""
import math

import numpy as np

from comparison import schema as sch

from . import stress as st
from .scene_builder import add_disc, disc_mass
from .window_feed import mean_stress

# stress terms [C a, C d, C b, C c, q] -> [H, (Ca - Cd)/2, (Cb + Cc)/2]: s1,2 = H +- R
HALF = np.array([[0.5, 0.5, 0.0, 0.0, 1.0], [0.5, -0.5, 0.0, 0.0, 0.0], [0.0, 0.0, 0.5, 0.5, 0.0]])
_max = np.maximum.reduce          # ndarray.max without its Python wrapper
PREBOUND_DIRECTIONS = 16          # the screen's polyhedral pre-bound: 1/cos(pi/16) = 2 % loose


def failure_index(s1, s2, sigma_t, sigma_c):
    """Coulomb-Mohr index F (>= 1: the grain fails), arrays."""
    s1, s2 = np.asarray(s1, dtype=float), np.asarray(s2, dtype=float)
    return np.maximum(s1, 0.0) / sigma_t + np.maximum(-s2, 0.0) / sigma_c


def fragments(pattern, x, y, a, phi1):
    """[(x_k, y_k, r_k, dx_k, dy_k)] of the pattern placed on a parent at (x, y), radius a,
    with the pattern's axis e1 along phi1."""
    c, s = math.cos(phi1), math.sin(phi1)
    out = []
    for r, px, py in pattern:
        dx = a * (px * c - py * s)
        dy = a * (px * s + py * c)
        out.append((x + dx, y + dy, a * r, dx, dy))
    return out


class Breakage:
    def __init__(self, model):
        scene = model.scene
        self.model = model
        self.enabled = bool(scene.has("fragmentation") and scene.get("fragmentation.enabled"))
        self.broken = 0
        self.checks = 0
        self.full_screens = 0
        self.failed_checks = 0
        self.first = None                 # (time, gid) of the first breakage
        self.cand = []
        if not self.enabled:
            return
        self.sigma_c = scene["material.compressive_strength"]
        self.sigma_t = scene["material.tensile_strength"]
        self.max_gen = scene.get("fragmentation.max_generation")      # None: no cap
        self.min_radius = scene["fragmentation.min_radius"]
        self.mass_mode = scene["fragmentation.mass"]
        self.interval = scene["fragmentation.check_interval"]
        self.pattern = sch.load().pattern(scene["fragmentation.pattern"])
        self.area_fraction = sum(r * r for r, _, _ in self.pattern)
        from yade import utils
        from yade.minieigenHP import Vector3
        # The fragment geometry, described once in YADE's own clump-template form.
        self.template = utils.clumpTemplate(
            relRadii=[r for r, _, _ in self.pattern],
            relPositions=[Vector3(px, py, 0.0) for _, px, py in self.pattern])
        self.refresh()

    def breakable(self, radius, generation):
        """The comminution limit and the optional generation cap (reference: fragmentation.cpp)."""
        if radius < self.min_radius:
            return False
        return self.max_gen is None or generation < self.max_gen

    # --- candidates -----------------------------------------------------------------
    def refresh(self):
        """Candidates (live breakable grains, increasing id) and their live-grain columns."""
        g = self.model.grains
        live = g.live()
        ok = np.array([self.breakable(g.radius[i], g.generation[i]) for i in live], dtype=bool)
        self.cand = [int(i) for i in live[ok]]
        self.c_col = np.flatnonzero(ok)
        self.c_all = bool(ok.all())
        it, ic = 1.0 / self.sigma_t, 1.0 / self.sigma_c
        # F = max(s1, 0)/sigma_t + max(-s2, 0)/sigma_c = max(0, x, y, x + y) with
        # x = it (H + R), y = ic (R - H), s1,2 = H +- R: the rows of MIX @ [H, R]
        self.mix = np.array([[it, it], [-ic, ic], [it - ic, it + ic]])
        # The pre-bound: R <= max_j (dA cos t_j + dB sin t_j) / cos(pi/M), t_j = 2 pi j/M
        # (the nearest direction is within pi/M of (dA, dB)), so each of x, y, x + y is at
        # most the largest of M forms linear in the terms: F <= max(0, BOUND @ terms).
        t = 2.0 * math.pi * np.arange(PREBOUND_DIRECTIONS) / PREBOUND_DIRECTIONS
        cos_t, sin_t = (np.array([f(v) for v in t]) for f in (math.cos, math.sin))  # libm: st.atan2
        proj = (np.outer(cos_t, HALF[1]) + np.outer(sin_t, HALF[2])) \
            / math.cos(math.pi / PREBOUND_DIRECTIONS)
        self.bound = np.concatenate([h * HALF[0] + r * proj for h, r in self.mix])

    # --- the check --------------------------------------------------------------------
    def check(self, feed):
        """[(gid, sxx, syy, sxy), ...] of the failing grains, increasing gid (window means)."""
        if not self.cand:
            return []
        self.checks += 1
        flagged = self.screen(feed)
        return self._exact(feed, flagged) if len(flagged) else []

    def screen(self, feed):
        """Live-grain columns whose index F >= 1 - 1e-9, from the window's sums of the stress
        terms (F is positively homogeneous: F(sums) = weight F(mean)). Whole-array calls
        (each costs microseconds in the loop, however few the grains): first the
        polyhedral pre-bound (one product, 2 % above F: it clears every candidate unless
        one is within 2 % of failing), then F itself: U = HALF @ terms =
        [H, (Ca - Cd)/2, (Cb + Cc)/2], R = hypot(U1, U2), MIX @ [H, R]."""
        v, _, w = feed.window.totals()
        if w <= 0.0:
            return []
        cols = None if self.c_all else self.c_col
        vc = v if cols is None else v[:, cols]
        thr = (1.0 - 1e-9) * w
        if _max(self.bound @ vc, axis=None) < thr:      # the pre-bound clears them all
            return []
        self.full_screens += 1
        U = HALF @ vc
        np.hypot(U[1], U[2], out=U[1])
        X = self.mix @ U[:2]
        if _max(X, axis=None) < thr:
            return []
        k = np.flatnonzero(_max(X, axis=0) >= thr)
        return k if cols is None else cols[k]

    def _exact(self, feed, cols):
        """README's F of each flagged column from its window mean (window_feed.mean_stress)."""
        gids = feed.gids[cols]
        sxx, syy, sxy = mean_stress(feed.window.grain_means(cols))
        s1, s2, _ = st.principal(sxx, syy, sxy)
        F = failure_index(s1, s2, self.sigma_t, self.sigma_c)
        k = np.flatnonzero(F >= 1.0)
        self.failed_checks += bool(len(k))
        return [(int(gids[i]), float(sxx[i]), float(syy[i]), float(sxy[i])) for i in k]

    # --- the replacement --------------------------------------------------------------
    def replace(self, failing, time, writer):
        """Erases the failing grains and appends their fragments; writes breakage.csv rows.

        Returns (d_kinetic, d_potential_bound): the change of the grains' kinetic energy
        and of the bound on the potential energy gravity can still release (stability)."""
        from yade import O
        model, g = self.model, self.model.grains
        gx, gy = model.gravity
        W = model.width
        plan = []
        d_ke = d_pe = 0.0
        for gid, sxx, syy, sxy in sorted(failing):
            s = O.bodies[g.yid[gid]].state
            x, y = s.pos[0], s.pos[1]
            vx, vy, w = s.vel[0], s.vel[1], s.angVel[2]
            a, m = g.radius[gid], g.mass[gid]
            s1, s2, phi1 = (float(v) for v in st.principal(sxx, syy, sxy))
            rho = g.density[gid]
            if self.mass_mode == "conserve":
                rho = rho / self.area_fraction
            frs = fragments(self.pattern, x, y, a, phi1)
            plan.append((gid, x, y, a, s1, s2, phi1, rho, vx, vy, w, frs))
            d_ke -= 0.5 * m * (vx * vx + vy * vy) + 0.25 * m * a * a * w * w
            d_pe -= m * (abs(gy) * (y - a) + abs(gx) * max(W - 2 * a, 0.0))
        for gid, *_ in plan:                       # erase first ...
            O.bodies.erase(g.yid[gid])
            g.kill(gid)
        for gid, x, y, a, s1, s2, phi1, rho, vx, vy, w, frs in plan:   # ... then append
            ids = []
            gen = g.generation[gid] + 1
            for fx, fy, fr, dx, dy in frs:
                fv = (vx - w * dy, vy + w * dx)
                ids.append(add_disc(model, fx, fy, fr, rho, gen, gid, fv, w))
                fm = disc_mass(rho, fr, model.thickness)
                d_ke += 0.5 * fm * (fv[0] ** 2 + fv[1] ** 2) + 0.25 * fm * fr * fr * w * w
                d_pe += fm * (abs(gy) * (fy - fr) + abs(gx) * max(W - 2 * fr, 0.0))
            self.broken += 1
            if self.first is None:
                self.first = (time, gid)
            writer.breakage(time, gid, x, y, a, g.generation[gid], s1, s2,
                            float(st.s2_angle(phi1)), ids)
        self.refresh()
        return d_ke, d_pe
