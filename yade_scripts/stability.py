"""Blow-up detector: an energy bound, plus NaN/Inf and grains leaving the box.

An explicit step above the critical one does not produce NaN at first: the contact
oscillators gain energy every step, grains fly apart and contacts vanish, and the curve
can still look plausible. A stable run obeys, at every step,

    KE(t) <= KE(0) + W_piston(t) + B_gravity + B_breakage(t)

(KE of the grains and of a dynamic piston; every contact law here stores or dissipates
energy, never creates it): W_piston is the work the drive puts in (drive.Drive: kinematic
sum of f_y v dt over the steps, f_y the grains' push; pressure the drive's work -P dy;
press the crosshead's work on the spring), B_gravity the most potential energy gravity can
release (each grain falling to the floor and crossing the box, a pressure piston falling
to the floor; the press carries its piston's weight), B_breakage
the kinetic and potential-bound increases at breakages (a "conserve" replacement may
add a little). The run is declared unstable when KE exceeds FACTOR times the bound (plus
a floor of 1e-12 J), or is not finite. FACTOR = 2 leaves room for the leapfrog's energy
error at a stable step, which is bounded and far smaller, while a blow-up grows
geometrically and crosses it within a few tens of steps.

The bound misses a slow blow-up once the piston's work is large (a compressed, jammed
packing stores it elastically): a few stiff modes of the packing (a small fragment held by
several neighbours) exceed the stable step while the one-contact dt_c does not see the
coordination. Their signature is in the velocities. For the leapfrog, a mode of pulsation
w turns by theta per step with 2 sin(theta/2) = w dt, so the correlation of its velocity
between two consecutive steps is cos(theta): ~1 for resolved motion, -1 at the stability
limit w dt = 2, and beyond it the amplification factor is real and negative: the velocity
reverses every step and grows. Every OSC_EVERY steps the monitor takes the grains'
velocities on two consecutive steps and forms the kinetic-energy weighted mean of
cos(theta),

    R = sum(m v1.v0 + I w1 w0) / sum(m |v0|^2 + I w0^2).

R < OSC_MIN (motion with under 6 steps per period carries most of the kinetic energy) on
two samples running is reported as unstable. The test needs a damped law: a dashpot
(viscoelastic, or mindlin with en < 1) kills the fast contact modes of a stable run within
a few periods, so that R stays near 1; an undamped law (cundall-strack, or en = 1) keeps
them ringing in a stable run (a cundall-strack column at rest: R = -0.05), and for it only
the energy bound applies. Measured on oedometer32 (viscoelastic):
R >= 0.978 all run long at dt_safety 0.4 and 0.5; at 0.6, 0.7, 0.8 it drops below 0.5
from 29, 26, 15 ms and reaches -0.9 while the kinetic energy grows 10^2-10^3 x above the
stable run's, the energy bound never tripping.

Grains whose centre leaves the box (or passes the piston) have overlapped a wall by more
than their radius: the contact model has lost them, which is also reported as unstable.
"""
import math

import numpy as np

FACTOR = 2.0
FLOOR = 1e-12          # J
OSC_EVERY = 500        # steps between velocity-correlation samples (two consecutive steps)
OSC_MIN = 0.5          # R below this on two samples running: step-scale oscillation


class Monitor:
    def __init__(self, model, drive):
        from yade import O
        self.model = model
        gx, gy = model.gravity
        g = model.grains
        r = np.asarray(g.radius)
        m = np.asarray(g.mass)
        y = np.array([O.bodies[i].state.pos[1] for i in g.yid])
        W = model.width
        self.bound = float(np.sum(m * (abs(gy) * np.maximum(y - r, 0.0)
                                       + abs(gx) * np.maximum(W - 2 * r, 0.0))))
        self.drive = drive
        if model.piston == "pressure":
            self.bound += model.piston_mass * math.hypot(gx, gy) * model.scene["piston.y0"]
        from yade import utils
        self._ke = utils.kineticEnergy
        self.ke0 = self._ke()
        self._bodies = O.bodies
        self.ke_max = self.ke0
        self.steps = 0
        self.v0 = None                  # {yade id: (vx, vy, w)} at the sample's first step
        self.r_last = self.r_min = None  # the velocity correlation R (None: not sampled)
        self.low = 0                     # samples running with R < OSC_MIN
        law = model.law
        self.osc_test = law.name != "cundall-strack" and law.en < 1.0

    def _velocities(self):
        b = self._bodies
        out = {}
        for i in self.model.grains.live():
            y = self.model.grains.yid[i]
            st = b[y].state
            out[y] = (st.vel[0], st.vel[1], st.angVel[2], st.mass, st.inertia[2])
        return out

    def _sample(self):
        """Two consecutive steps every OSC_EVERY: R over the grains present in both."""
        k = self.steps % OSC_EVERY
        if k == 0:
            self.v0 = self._velocities()
        elif k == 1 and self.v0 is not None:
            num = den = 0.0
            for y, (vx, vy, w, m, inertia) in self._velocities().items():
                o = self.v0.get(y)
                if o is not None:
                    num += m * (vx * o[0] + vy * o[1]) + inertia * w * o[2]
                    den += m * (o[0] * o[0] + o[1] * o[1]) + inertia * o[2] * o[2]
            self.v0 = None
            if den > 0 and math.isfinite(num / den):
                r = num / den
                self.r_last = r
                self.r_min = r if self.r_min is None else min(self.r_min, r)
                self.low = self.low + 1 if r < OSC_MIN else 0

    @property
    def work(self):
        return self.drive.work

    def after_step(self, dt):
        """Accumulates the drive's work over the step just done; samples R."""
        self.steps += 1
        if self.steps % OSC_EVERY < 2:
            self._sample()
        self.drive.after_step(dt)

    def on_breakage(self, d_ke, d_pe):
        self.bound += max(d_ke, 0.0) + max(d_pe, 0.0)

    def allowed(self):
        return FACTOR * (self.ke0 + max(self.work, 0.0) + self.bound) + FLOOR

    def check(self):
        """None, or the reason the run is unstable."""
        ke = self._ke()
        self.ke_max = max(self.ke_max, ke) if math.isfinite(ke) else ke
        if not math.isfinite(ke):
            return f"kinetic energy is {ke} (NaN/Inf)"
        lim = self.allowed()
        if ke > lim:
            return (f"blow-up: kinetic energy {ke:.6g} J exceeds {FACTOR:g} x the energy put in "
                    f"({lim / FACTOR:.6g} J: initial kinetic + piston work + gravity and "
                    f"breakage bounds); the time step is above the critical one")
        if self.osc_test and self.low >= 2:
            return (f"step-scale oscillation: the grains' velocities reverse from one step to "
                    f"the next (kinetic-energy weighted correlation R = {self.r_last:.3g} < "
                    f"{OSC_MIN:g} on two samples {OSC_EVERY} steps apart; kinetic energy "
                    f"{ke:.6g} J): the time step is above the stable one of the packing's "
                    f"stiffest modes (its coordination); lower dt_safety")
        return None


def escaped(model, state, piston_y):
    """None, or a message when a grain's centre is outside the box or above the piston."""
    x, y = state.x, state.y
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return "grain positions are NaN/Inf"
    bad = (x < 0) | (x > model.width) | (y < 0)
    if piston_y is not None:
        bad |= y > piston_y
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        return (f"grain {int(state.gid[k])} left the box (centre at {x[k]:.6g}, {y[k]:.6g} m): "
                f"it overlapped a wall by more than its radius")
    return None
