"""The breakage hook: Coulomb-Mohr on each breakable grain, Apollonian replacement.

Called after a step's forces and integration (every check_interval steps), by the step
loop or, with `[engine.yade] hook = "pyrunner"`, by a PyRunner at the end of O.engines:
the same function at the same point of the step.

Check. Only grains with generation < max_generation can break ("candidates"). Each check
reads YADE's bodyStressTensors() once (one C++ pass over the interactions: sum f (x) b /
(4/3 pi r^3) per body, which times 4 r / (3 T) and symmetrised is README's stress up to
the omega^2 term) and, per candidate, its Frobenius norm and trace (one C++ call each).
These bound the Coulomb-Mohr index from above (see Breakage.check); only a candidate
whose bound reaches 1 is re-evaluated with README's formula from its own interactions
and its omega (stress.stress_from_contacts), and it breaks if that fails: the decision
and breakage.csv use the definition, the screen only skips grains that provably hold.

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
import operator

import numpy as np

from comparison import schema as sch

from . import stress as st
from .scene_builder import add_disc, disc_mass

SCREEN_SLACK = 1e-9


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
        self.skipped = 0
        self.exact_checks = 0
        self.cand = []
        if not self.enabled:
            return
        self.sigma_c = scene["material.compressive_strength"]
        self.sigma_t = scene["material.tensile_strength"]
        self.max_gen = scene["fragmentation.max_generation"]
        self.mass_mode = scene["fragmentation.mass"]
        self.interval = scene["fragmentation.check_interval"]
        self.pattern = sch.load().pattern(scene["fragmentation.pattern"])
        self.area_fraction = sum(r * r for r, _, _ in self.pattern)
        from yade import utils
        from yade.minieigenHP import Matrix3, Vector3
        # The fragment geometry, described once in YADE's own clump-template form.
        self.template = utils.clumpTemplate(
            relRadii=[r for r, _, _ in self.pattern],
            relPositions=[Vector3(px, py, 0.0) for _, px, py in self.pattern])
        self._norm, self._trace = Matrix3.norm, Matrix3.trace
        self._lw = utils.bodyStressTensors
        self._ke = utils.kineticEnergy
        self._fsum = utils.totalForceInVolume      # (sum of |f_x|, |f_y|, |f_z|, avg stiffness)
        self.refresh()

    # --- candidates -----------------------------------------------------------------
    def refresh(self):
        """Candidates: live grains with generation < max_generation, by increasing id."""
        g = self.model.grains
        self.cand = [i for i in g.live() if g.generation[i] < self.max_gen]
        T = self.model.thickness
        self.c_yid = [g.yid[i] for i in self.cand]
        n = len(self.c_yid)
        self.c_r = np.array([g.radius[i] for i in self.cand])
        self.c_m = np.array([g.mass[i] for i in self.cand])
        self.c_V = math.pi * self.c_r ** 2 * T
        # s = C * (LW entry), C = 4 r / (3 T); F-bound coefficients per candidate
        C = 4.0 * self.c_r / (3.0 * T)
        self.c_Ct = C / self.sigma_t
        self.c_Cc = C / self.sigma_c
        self.c_K = self.c_Ct + self.c_Cc
        self.c_Kmax = float(self.c_K.max()) if len(self.c_K) else 0.0
        self.c_qt = 1.0 / (self.c_V * self.sigma_t)        # q / sigma_t <= KE * c_qt
        self.c_qmax = float(self.c_qt.max()) if n else 0.0
        self.l_K, self.l_qt = self.c_K.tolist(), self.c_qt.tolist()
        self.l_Ct, self.l_Cc = self.c_Ct.tolist(), self.c_Cc.tolist()
        # stage -1 coefficient: (1/sigma_t + 1/sigma_c) / (pi r T), largest for the smallest r
        self.c_Smax = float(np.max((1 / self.sigma_t + 1 / self.sigma_c)
                                   / (math.pi * self.c_r * T))) if n else 0.0
        if n == 1:
            y0 = self.c_yid[0]
            self._pick = lambda L: (L[y0],)
        elif n:
            self._pick = operator.itemgetter(*self.c_yid)

    # --- the check --------------------------------------------------------------------
    def check(self):
        """[(gid, sxx, syy, sxy), ...] of the failing grains, increasing gid.

        LW = bodyStressTensors() entry of a candidate, [[a, b], [c, d]] in the plane,
        C = 4 r / (3 T); README's stress is C [[a, (b+c)/2], [(b+c)/2, d]] + q 1 with
        0 <= q = m w^2/(4 pi T) <= KE / V. With tr = a + d and N = |LW|_F, the radius of
        Mohr's circle is ((a-d)^2 + (b+c)^2)^(1/2)/2 <= (2 N^2 - tr^2)^(1/2)/2 (equality
        when b = c, i.e. no contact torque: tight in quasi-static states), so
            F <= max(C (tr/2 + R) + q, 0)/sigma_t + max(C (R - tr/2), 0)/sigma_c.
        Stage -1 (two C++ calls): F <= S (1/sigma_t + 1/sigma_c)/(pi r T) + q/sigma_t, S the sum
        of |f| over all contacts (utils.totalForceInVolume): decides while nothing is loaded.
        Stage 0 (one C++ call per candidate, N only): F <= C N (1/sigma_t + 1/sigma_c) + q/sigma_t.
        Stage 1 (one more call, tr): the bound above. Stage 2 (_exact, rare): README's
        formula from the grain's own interactions decides."""
        if not self.cand:
            return []
        self.checks += 1
        ke = self._ke()
        thr = 1.0 - SCREEN_SLACK
        # stage -1 (two C++ calls in all): |sigma| <= sum over the grain's contacts of
        # |f| |b| / V <= S / (pi r T) with S >= sum of |f| over every contact
        fsum = self._fsum()[0]
        if (fsum[0] + fsum[1] + fsum[2]) * self.c_Smax + ke * self.c_qmax < thr:
            self.skipped += 1
            return []
        Lc = self._pick(self._lw())
        norms = list(map(self._norm, Lc))
        if max(norms) * self.c_Kmax + ke * self.c_qmax < thr:        # stage 0, all at once
            return []
        # stage 1 in plain Python: on a few dozen candidates it is 2-10x faster than numpy
        flagged = []
        trace, sqrt = self._trace, math.sqrt
        for k, (L, N, K, qt, ct, cc) in enumerate(zip(Lc, norms, self.l_K, self.l_qt,
                                                       self.l_Ct, self.l_Cc)):
            q = ke * qt
            if N * K + q < thr:
                continue
            h = 0.5 * trace(L)
            rad = 0.5 * sqrt(max(2.0 * N * N - 4.0 * h * h, 0.0))
            if max(ct * (h + rad) + q, 0.0) + max(cc * (rad - h), 0.0) >= thr:
                flagged.append(k)
        if not len(flagged):
            return []
        return self._exact([self.cand[k] for k in flagged])

    def _exact(self, gids):
        """README's formula from each flagged grain's own interactions."""
        from yade import O
        g, T = self.model.grains, self.model.thickness
        failing = []
        for gid in gids:
            self.exact_checks += 1
            yid = g.yid[gid]
            b = O.bodies[yid]
            p = b.state.pos
            pts, frc = [], []
            for I in b.intrs():
                if not I.isReal:
                    continue
                c = I.geom.contactPoint
                f = I.phys.normalForce + I.phys.shearForce       # on body 2
                sgn = -1.0 if I.id1 == yid else 1.0
                pts.append((c[0], c[1]))
                frc.append((sgn * f[0], sgn * f[1]))
            k = len(pts)
            sxx, syy, sxy = st.stress_from_contacts(
                np.array([[p[0], p[1]]]), [g.radius[gid]], [g.mass[gid]], [b.state.angVel[2]],
                T, np.zeros(k, dtype=np.int64), np.array(pts).reshape(k, 2),
                np.array(frc).reshape(k, 2))
            s1, s2, _ = st.principal(sxx, syy, sxy)
            if failure_index(s1, s2, self.sigma_t, self.sigma_c)[0] >= 1.0:
                failing.append((gid, float(sxx[0]), float(syy[0]), float(sxy[0])))
        return failing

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
            writer.breakage(time, gid, x, y, a, g.generation[gid], s1, s2,
                            float(st.s2_angle(phi1)), ids)
        self.refresh()
        return d_ke, d_pe
