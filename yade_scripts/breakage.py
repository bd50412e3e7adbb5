"""The breakage hook: Coulomb-Mohr on each breakable grain, Apollonian replacement.

Called after a step's forces and integration (every check_interval steps), by the step
loop or, with `[engine.yade] hook = "pyrunner"`, by a PyRunner at the end of O.engines:
the same function at the same point of the step.

Check. Only grains with generation < max_generation can break ("candidates"). A screen
(Breakage.screen) clears the candidates that provably hold; only those it cannot clear are
re-evaluated with README's formula from their own interactions and omega
(stress.stress_from_contacts), and a grain breaks if that fails: the decision and
breakage.csv use the definition. The screen takes each candidate's Love-Weber sum from
YADE's Shop::getStressLWForEachBody (sum f (x) b / (4/3 pi r^3) per body, one C++ pass over
the interactions; times 4 r / (3 T) and symmetrised it is README's stress up to the
omega^2 term). utils.bodyStressTensors() returns exactly that, as one Python Matrix3 per
body slot: once grains have broken, making and freeing the fragments' objects are a third
of its cost, so the function is called through ctypes into a buffer read in place
(LwReader; checked bit for bit against bodyStressTensors() at first use, which is the
fallback). With one or two candidates among many fragments, their own contacts are read
instead (cheaper than the pass over every interaction).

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
import os

import numpy as np

from comparison import schema as sch

from . import stress as st
from .lw_sums import LwReader
from .scene_builder import add_disc, disc_mass

SCREEN_SLACK = 1e-9
DIRECT_SLOTS = 160      # body slots per candidate from which the screen reads contacts
GLOBAL_WAIT = 64        # checks without stage -1 after it failed by 2x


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
        self.wait = 0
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
        from yade import O
        self._O = O
        from . import boot
        self.reader = LwReader.make(os.path.dirname(boot.YADE_PY.rstrip("/")))
        self.validated = False
        self.refresh()

    def lw_source(self):
        """Where the screen's Love-Weber sums came from (run.json)."""
        if not self.enabled:
            return None
        return "Shop::getStressLWForEachBody (ctypes)" if getattr(self, "reader", None) is not None \
            and self.validated else "bodyStressTensors()"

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
        # s = C * (LW entry), C = 4 r / (3 T); the screen's coefficients per candidate
        C = 4.0 * self.c_r / (3.0 * T)
        self.c_Ct = C / self.sigma_t
        self.c_Cc = C / self.sigma_c
        self.c_Kmax = float(np.hypot(self.c_Ct, self.c_Cc).max()) if n else 1.0
        self.c_Ccmax = float(self.c_Cc.max()) if n else 1.0
        self.c_qt = 1.0 / (self.c_V * self.sigma_t)        # q / sigma_t <= KE * c_qt
        self.c_qmax = float(self.c_qt.max()) if n else 0.0
        self.l_qt = self.c_qt.tolist()
        self.l_Ct, self.l_Cc = self.c_Ct.tolist(), self.c_Cc.tolist()
        offs = [o for y in self.c_yid for o in (9 * y, 9 * y + 1, 9 * y + 3, 9 * y + 4)]
        self._gather = operator.itemgetter(*offs) if n else None   # LwReader: 4 plane entries
        # stage -1 coefficients: k (r + dt v) / (pi r^2 T), k = 1/sigma_t + 1/sigma_c, with
        # v = (2 KE / m)^(1/2): the largest of k / (pi r T) and of k (2/m)^(1/2) / (pi r^2 T)
        k = (1 / self.sigma_t + 1 / self.sigma_c) / (math.pi * self.c_r * T)
        self.c_Smax = float(k.max()) if n else 0.0
        self.c_Sv = float((k * np.sqrt(2.0 / self.c_m) / self.c_r).max()) if n else 0.0
        # Reading a candidate's own contacts from Python costs about 35 us (4.5 us a
        # contact), the C++ pass about 0.15 us per body slot (0.1 us a contact): "direct"
        # from DIRECT_SLOTS body slots per candidate (a choice of speed only).
        bodies = self._O.bodies
        self.slots = len(bodies)                        # erased ones included
        self.direct = n * DIRECT_SLOTS <= len(bodies)
        own = [bodies[y] for y in self.c_yid] if self.direct else []
        self.c_own = [(gid, b.id, b, b.state, 1.0 / V, m / (4 * math.pi * T)) for gid, b, V, m
                      in zip(self.cand, own, self.c_V.tolist(), self.c_m.tolist())]
        if n == 1:
            y0 = self.c_yid[0]
            self._pick = lambda L: (L[y0],)
        elif n:
            self._pick = operator.itemgetter(*self.c_yid)

    # --- the check --------------------------------------------------------------------
    def check(self):
        """[(gid, sxx, syy, sxy), ...] of the failing grains, increasing gid."""
        if not self.cand:
            return []
        self.checks += 1
        flagged = self.screen()
        return self._exact(flagged) if flagged else []

    def screen(self):
        """Gids of the candidates the screen cannot clear (a superset of the failing ones).

        Direct (one or two candidates among many bodies, see refresh): each candidate's
        README stress, summed from its own interactions (b.intrs(): real ones) and omega;
        flagged when F >= 1 - SCREEN_SLACK (the slack covers the round-off against _exact).

        Otherwise bounds, with C = 4 r / (3 T), Ct = C/sigma_t, Cc = C/sigma_c, qt = q/sigma_t.
        Stage -1 (no per-body data): |sigma - q 1| <= sum over the grain's contacts of
        |f| |b| / V <= S |b|max / V, S = sum of |f| over all contacts
        (utils.totalForceInVolume), and |b| <= r + v dt: the contact point is r - depth/2
        from the centre the step's geometry saw (depth >= 0 on a real contact: the stock
        laws drop the others), the centre has since moved by vel dt, |vel| <= (2 KE/m)^(1/2).
        So F <= S (1/sigma_t + 1/sigma_c)(r + v dt)/(pi r^2 T) + qt; it decides while
        nothing is loaded and is skipped for GLOBAL_WAIT checks after failing by 2x.
        Then the Love-Weber sums (_norms_traces): with a candidate's [[a, b], [c, d]] in the
        plane, README's stress is C [[a, (b+c)/2], [(b+c)/2, d]] + q 1, 0 <= q = m w^2/(4 pi T)
        <= KE / V (KE >= I w^2/2 = m r^2 w^2/4). With h = (a + d)/2 and
        N = (a^2 + b^2 + c^2 + d^2)^(1/2): |h| <= N/sqrt(2), and Mohr's radius
        ((a-d)^2 + (b+c)^2)^(1/2)/2 <= (N^2/2 - h^2)^(1/2) = R (2bc <= b^2 + c^2; equal when
        b = c, i.e. no contact torque: tight in quasi-static states). s1 = C (h + R') + q,
        s2 = C (h - R') + q with R' <= R, so
            F <= max(Ct (h + R) + qt, 0) + max(Cc (R - h), 0)                    (stage 1)
              <= N sqrt(Ct^2 + Cc^2) + qt                                         (stage 0)
        (both terms: the dot product of (Ct - Cc, Ct + Cc) with (h, R), a vector of norm
        N/sqrt(2); one term: Ct N or Cc N at most); and when a + d <= -N (h <= -N/2, so
        R <= N/2 <= -h and s1 <= q), F <= Cc (R - h) + qt <= Cc N + qt (R - h <= N), which
        clears most loaded (compressed) grains with two comparisons. Stage 0 all at once
        (max N), then per candidate: stage 0, the compressed case, stage 1."""
        thr = 1.0 - SCREEN_SLACK
        if self.direct:
            return self._own(thr)
        ke = self._ke()
        qmax = ke * self.c_qmax
        if self.wait:
            self.wait -= 1
        else:
            S = self._fsum()[0].sum()                                          # stage -1
            bound = S * (self.c_Smax + self.c_Sv * self._O.dt * math.sqrt(ke)) + qmax
            if bound < thr:
                self.skipped += 1
                return []
            if bound > 2.0:
                self.wait = GLOBAL_WAIT
        norms, traces = self._norms_traces()
        lim = (thr - qmax) / self.c_Kmax               # stage 0 clears N < lim ...
        if max(norms) < lim:                            # ... all at once
            return []
        limc = (thr - qmax) / self.c_Ccmax              # compressive case clears N < limc
        # per candidate, plain Python (on a few dozen candidates 2-10x faster than numpy);
        # lim, limc use the largest coefficients: exact for equal radii, else conservative
        ks = [k for k, N in enumerate(norms) if N >= lim]
        ks = [k for k in ks if norms[k] >= limc or traces[k] + norms[k] > 0]
        flagged = []
        for k in ks:                                    # stage 1, with the grain's own C
            N, h, q = norms[k], 0.5 * traces[k], ke * self.l_qt[k]
            ct, cc = self.l_Ct[k], self.l_Cc[k]
            rad = math.sqrt(max(0.5 * N * N - h * h, 0.0))
            if max(ct * (h + rad) + q, 0.0) + max(cc * (rad - h), 0.0) >= thr:
                flagged.append(self.cand[k])
        return flagged

    def _norms_traces(self):
        """Each candidate's N and a + d: from LwReader (whose first buffer is compared with
        bodyStressTensors() whole), else from bodyStressTensors() (Matrix3 norm and trace:
        the same in the plane, z entries being 0, and never smaller)."""
        E = self.reader.read(self.slots) if self.reader is not None else None
        if E is not None and not self.validated:
            self.validated = list(E) == [M[i, j] for M in self._lw() for j in range(3)
                                         for i in range(3)]
            if not self.validated:
                self.reader = E = None
        if E is None:
            Lc = self._pick(self._lw())
            return list(map(self._norm, Lc)), list(map(self._trace, Lc))
        v = self._gather(E)
        a, d = v[::4], v[3::4]
        return list(map(math.hypot, a, v[1::4], v[2::4], d)), list(map(operator.add, a, d))

    def _own(self, thr):
        """The direct screen: README's stress from each candidate's own interactions."""
        flagged = []
        it, ic = 1.0 / self.sigma_t, 1.0 / self.sigma_c
        for gid, yid, b, s, iV, cq in self.c_own:
            p = s.pos
            px, py = p[0], p[1]
            mxx = myy = mxy = 0.0          # sum b_x f_x, sum b_y f_y, sum (b_x f_y + b_y f_x)
            for I in b.intrs():
                c = I.geom.contactPoint
                ph = I.phys
                nf, sf = ph.normalForce, ph.shearForce
                fx, fy = nf[0] + sf[0], nf[1] + sf[1]           # the force on body 2
                if I.id1 == yid:
                    fx, fy = -fx, -fy
                bx, by = c[0] - px, c[1] - py
                mxx += bx * fx
                myy += by * fy
                mxy += bx * fy + by * fx
            w = s.angVel[2]
            h = 0.5 * (mxx + myy) * iV + cq * w * w           # centre of Mohr's circle
            rad = 0.5 * math.hypot(mxx - myy, mxy) * iV
            if max(h + rad, 0.0) * it + max(rad - h, 0.0) * ic >= thr:
                flagged.append(gid)
        return flagged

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
