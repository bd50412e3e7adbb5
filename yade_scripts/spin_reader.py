"""The grains' angular velocities in one numpy gather a step (eq. 4's omega^2 term in the window).

YADE 2023.02a has no bulk accessor for body states: `b.state.angVel[2]` costs about 1 us a
grain from Python, as much as the physics of a small packing, every step. Each State is a
C++ object that does not move while its body lives, with angVel inline (Eigen's fixed-size
Vector3r), so SpinReader finds each grain's State address once, from the boost.python
wrapper (instance -> holder -> shared_ptr's pointer), and the byte offsets of `pos` and
`angVel` inside State once per process, by writing sentinel values through YADE's own
Python API and finding them in the object (then restoring them). Each step it reads the
z components of all grains' angVel with one numpy gather over a view spanning their
addresses. Every address is checked when it is taken: the two doubles at its `pos` offset
must be the body's position bit for bit. On any failure (another layout, another Python)
the reader falls back to the Python reads, exact and slow; run.json `spin_source` says
which. Addresses are retaken after every breakage (erased bodies' States are freed).
"""
import ctypes

import numpy as np

INSTANCE_HOLDER = 40      # CPython 3.11 boost.python instance: VAR_HEAD (24), dict, weakrefs
HOLDER_POINTER = 16       # pointer_holder<shared_ptr<State>>: vtable, next, then the pointer
SCAN = 512                # bytes of a State searched for the sentinels (offsets ~150-200 here)


def _state_address(state):
    holder = ctypes.c_void_p.from_address(id(state) + INSTANCE_HOLDER).value
    return ctypes.c_void_p.from_address(holder + HOLDER_POINTER).value if holder else None


def _find(address, values):
    """Byte offset of the consecutive doubles `values` in the first SCAN bytes, or None."""
    buf = np.frombuffer(ctypes.string_at(address, SCAN), dtype=np.float64)
    hits = [i for i in np.flatnonzero(buf == values[0]) if i + len(values) <= len(buf)
            and np.array_equal(buf[i:i + len(values)], values)]
    return 8 * int(hits[0]) if len(hits) == 1 else None


class SpinReader:
    def __init__(self, bodies, probe_yid):
        self.bodies = bodies
        self.fast = False
        self.yids = []
        try:
            self.fast = self._layout(bodies[probe_yid].state)
        except Exception:            # noqa: BLE001 (any failure: the exact slow path)
            self.fast = False

    def _layout(self, state):
        """Finds the offsets of pos and angVel in State with sentinels (then restores)."""
        from yade.minieigenHP import Vector3
        addr = _state_address(state)
        if not addr:
            return False
        pos, av = Vector3(state.pos), Vector3(state.angVel)
        sp = (1.234567e-300, -2.345678e-299, 3.456789e-298)
        sa = (-4.567891e-297, 5.678912e-296, -6.789123e-295)
        state.pos, state.angVel = Vector3(*sp), Vector3(*sa)
        try:
            self.off_pos, self.off_w = _find(addr, np.array(sp)), _find(addr, np.array(sa))
        finally:
            state.pos, state.angVel = pos, av
        if self.off_pos is None or self.off_w is None:
            return False
        self.off_w += 16                  # the z component
        return True

    def set_bodies(self, yids):
        """The grains to read, in the caller's order (after every breakage)."""
        self.yids = list(yids)
        if not self.fast or not self.yids:
            return
        addrs = []
        for y in self.yids:
            s = self.bodies[y].state
            a = _state_address(s)
            p = s.pos
            if not a or (ctypes.c_double.from_address(a + self.off_pos).value != p[0]
                         or ctypes.c_double.from_address(a + self.off_pos + 8).value != p[1]):
                self.fast = False
                return
            addrs.append(a + self.off_w)
        addrs = np.array(addrs, dtype=np.int64)
        base = int(addrs.min())
        if np.any((addrs - base) % 8):
            self.fast = False
            return
        span = (int(addrs.max()) - base) // 8 + 1
        self.view = np.frombuffer((ctypes.c_double * span).from_address(base), dtype=np.float64)
        self.idx = (addrs - base) // 8

    def omega(self, out=None):
        """(n,) angular velocities about z of the chosen grains, now (into out)."""
        if self.fast and self.yids:
            if out is None:
                return self.view.take(self.idx)
            return np.take(self.view, self.idx, out=out, mode="clip")    # clip: no buffering
        b = self.bodies
        w = np.array([b[y].state.angVel[2] for y in self.yids], dtype=float)
        if out is not None:
            out[...] = w
        return w

    def source(self):
        return "State memory (ctypes, checked)" if self.fast else "Python (state.angVel)"
