"""Means over stress_window of each step's values: the grains' stress terms and
the wall forces.

The reference (reference_solver/src/core/stress_window.hpp) averages over the last
K = max(1, round(tau/h)) steps at its constant step h; before K steps have run, over those
that have; a fragment's entries are zero before its birth. YADE's step changes at every
breakage (the smallest fragment sets it), so each entry is weighted by its own step and
the window is a span of time:

    mean = sum_held dt_i x_i / sum_held dt_i,

the held entries being the newest ones, as few as still cover K dt_now - dt_now/2 with
K = max(1, round(tau/dt_now)): at a constant dt exactly the reference's last K steps, and
after a change of dt still about tau (the K dt_now of the reference's rule). For a force
it is (1/span) of the impulse sum dt_i x_i it carried: an impact of impulse J inside the
window reads J/tau, whatever dt. The plain "last K entries" with K from dt_now would
span K dt_old = tau dt_old/dt_new right after dt drops (3.3 tau after oedometer32's first
breakage: an impact read three times too small). K = 1 (tau = 0) returns the step's own
values exactly (no ring, no dt x / dt round-off): the per-step behaviour.

Storage: one flat float64 vector per step, so that a step costs a few whole-array numpy
calls (each costs microseconds however small the array): the step's values `x` =
[grain block (WIDTH, n) row-major | 4 wall forces], n the live grains in increasing id. A
grain's column holds its eq.-4 stress terms [C a, C d, C b, C c, q]: C = 4 r / (3 T) times
the plane entries (a, b; c, d) of its Love-Weber sum (stress = sym of that + q 1) and
q = m omega^2 / (4 pi T), filled raw ([a, d, b, c, omega^2]) and scaled in the push by
`scale` (one multiplication with the weight dt). Walls: [piston, floor, left, right].
K > 1 keeps a ring of the held weighted copies dt x (it grows when dt shrinks) and their
running sum, summed afresh once every K pushes (round-off drift; O(n) a step on average).
`follow` drops the columns of broken grains and appends zero columns for their fragments
(a fragment's window starts empty). Pure numpy, no YADE.
"""
import math

import numpy as np

WALLS = ("piston", "floor", "left", "right")
WIDTH = 5                 # stress terms per grain: C a, C d, C b, C c, q
CA, CD, CB, CC, Q = range(WIDTH)


def window_steps(tau, dt):
    """K = max(1, round(tau/dt)), halves rounded up (the reference's std::lround)."""
    return max(1, int(math.floor(tau / dt + 0.5)))


class StressWindow:
    def __init__(self, tau, dt, grains):
        self.tau = float(tau)
        self.k = window_steps(self.tau, dt)
        self._set_x(np.zeros(WIDTH * grains + 4), grains)
        self._alloc(self.k)
        self.pushes = 0
        self.pushed_at = None                         # caller's step id of the last push

    def _set_x(self, x, n):
        self.n, self.x = n, x
        self.grain_block = x[:WIDTH * n].reshape(WIDTH, n)     # a view: fill it in place
        self.wall_block = x[WIDTH * n:]
        self.set_scale(np.ones(len(x)))

    def set_scale(self, scale):
        """Factors turning the filled raw values into the terms (C for the Love-Weber
        entries, m / (4 pi T) for omega^2, 1 for the walls), flat like x."""
        self.scale = np.asarray(scale, dtype=float)
        self._scale_dt, self._dt = None, None

    def _alloc(self, k):
        self.ring = np.zeros((k + 1, len(self.x))) if k > 1 else None
        self.ring_dt = np.zeros(k + 1)
        self.sums = np.zeros(len(self.x))
        self.dt_sum = 0.0
        self.head = 0                                 # next slot to write
        self.count = 0                                # entries held

    @property
    def every_step(self):
        """K > 1 needs every step's values; K = 1 only those of the steps it is read at."""
        return self.k > 1

    def _held(self):
        """Ring slots of the held entries, oldest first."""
        cap = len(self.ring_dt)
        return (self.head - self.count + np.arange(self.count)) % cap

    # --- columns and K -------------------------------------------------------------------
    def _remap(self, v, keep, added):
        """A flat vector (or rows of them) for the new columns: kept ones, then zeros."""
        lead = v.shape[:-1]
        g = v[..., :WIDTH * self.n].reshape(lead + (WIDTH, self.n))[..., keep]
        g = np.concatenate([g, np.zeros(lead + (WIDTH, added))], axis=-1)
        return np.concatenate([g.reshape(lead + (-1,)), v[..., WIDTH * self.n:]], axis=-1)

    def follow(self, keep, added):
        """After breakages: keep[j] says whether live grain j is still there; `added` new
        grains (the fragments, last in id order) get zero columns."""
        keep = np.flatnonzero(np.asarray(keep, dtype=bool))
        x = self._remap(self.x, keep, added)
        if self.ring is not None:
            self.ring = self._remap(self.ring, keep, added)
        self._set_x(x, len(keep) + added)
        self._resum()

    def set_step(self, dt):
        """A new dt: K = round(tau/dt); the next push keeps the entries that span K dt."""
        k = window_steps(self.tau, dt)
        if k == self.k:
            return
        if (k > 1) == (self.k > 1):
            self.k = k
            return
        if k > 1:                                     # K was 1: start with the last entry
            last, last_dt = self.x * self.ring_dt[0], self.ring_dt[0]   # x was scaled
            held = self.count
            self.k = k
            self._alloc(k)
            if held:
                self.ring[0], self.ring_dt[0] = last, last_dt
                self.count, self.head = 1, 1
        else:                                         # K = 1: the step's own values
            last_dt = self.ring_dt[(self.head - 1) % len(self.ring_dt)] if self.count else 0.0
            self.k = 1
            self._alloc(1)
            self.ring_dt[0], self.count = last_dt, int(last_dt > 0)
        self._resum()

    def _grow(self):
        """Twice the ring's slots, entries kept in order (dt has shrunk: K grew)."""
        idx = self._held()
        ring = np.zeros((2 * len(self.ring_dt), len(self.x)))
        ring_dt = np.zeros(2 * len(self.ring_dt))
        ring[:self.count], ring_dt[:self.count] = self.ring[idx], self.ring_dt[idx]
        self.ring, self.ring_dt, self.head = ring, ring_dt, self.count

    # --- entries ------------------------------------------------------------------------
    def push(self, dt, step_id=None):
        """Enters this step's values, self.x (filled by the caller), with weight dt, and
        drops the oldest entries the window no longer needs."""
        self.pushes += 1
        self.pushed_at = step_id
        if self.ring is None:                         # K = 1: x (scaled) is the mean
            self.x *= self.scale
            self.ring_dt[0] = self.dt_sum = dt
            self.count = 1
            return
        if self.count == len(self.ring_dt):
            self._grow()
        if dt != self._dt:
            self._scale_dt, self._dt = self.scale * dt, dt
        cap = len(self.ring_dt)
        s = self.head
        slot = self.ring[s]
        np.multiply(self.x, self._scale_dt, out=slot)
        self.sums += slot
        self.ring_dt[s] = dt
        self.dt_sum += dt
        self.head = (s + 1) % cap
        self.count += 1
        need = (self.k - 0.5) * dt                    # span to cover, to half a step
        while self.count > 1:
            t = (self.head - self.count) % cap
            if self.dt_sum - self.ring_dt[t] < need:
                break
            self.sums -= self.ring[t]
            self.dt_sum -= self.ring_dt[t]
            self.count -= 1
        if self.pushes % self.k == 0:                 # once every K pushes
            self._resum()

    def _resum(self):
        if self.ring is None:
            self.sums = self.x.copy()
            self.dt_sum = float(self.ring_dt[0])
            return
        idx = self._held()
        self.sums = self.ring[idx].sum(axis=0)
        self.dt_sum = float(self.ring_dt[idx].sum())

    # --- means --------------------------------------------------------------------------
    def totals(self):
        """(grain block (WIDTH, n), wall block (4,), weight): the window's sums, mean =
        sums / weight (K = 1: the step's own values, weight 1)."""
        if self.ring is None:
            return self.grain_block, self.wall_block, 1.0
        n = self.n
        return self.sums[:WIDTH * n].reshape(WIDTH, n), self.sums[WIDTH * n:], self.dt_sum

    def grain_means(self, cols=None):
        """(WIDTH, m) window means of the live grains' stress terms (or of columns cols)."""
        g, _, w = self.totals()
        g = g if cols is None else g[:, np.asarray(cols, dtype=np.int64)]
        return g.copy() if self.ring is None else g / w

    def wall_means(self):
        """{wall name: window mean of its force}."""
        _, v, w = self.totals()
        return {name: float(v[i] / w) for i, name in enumerate(WALLS)}

    def span(self):
        """Simulated time the entries held cover (s)."""
        return self.dt_sum
