"""YADE's per-body Love-Weber sums read from C++ into one buffer (the stress window's input).

utils.bodyStressTensors() returns sum f (x) b / (4/3 pi r^3) for every body as one Python
Matrix3 per body; making and freeing those objects is a third of its cost once the grains
have broken into hundreds of fragments and only a few candidates are left. LwReader calls
the C++ function behind it, yade::Shop::getStressLWForEachBody, through ctypes into a
std::vector kept here, and reads the numbers in place. The breakage hook compares the first
buffer bit for bit with bodyStressTensors() and falls back to it on any mismatch, a missing
library or symbol (tests/test_yade_screen.py checks both paths on real states).
LwSource gathers the plane entries of the live grains from it as one numpy array a step.
"""
import ctypes
import os

import numpy as np

# yade::Shop::getStressLWForEachBody(std::vector<Eigen::Matrix3d>&) in libpre_dem.so; the
# mangled name pins the argument type (double, 3x3, column-major, std::allocator)
LW_SYMBOL = ("_ZN4yade4Shop22getStressLWForEachBodyERSt6vectorIN5Eigen6MatrixIdLi3ELi3ELi0"
             "ELi3ELi3EEESaIS4_EE")


class LwReader:
    """YADE's per-body Love-Weber sums without a Python object per body.

    Calls Shop::getStressLWForEachBody, the C++ function behind utils.bodyStressTensors(),
    on a std::vector kept here (libstdc++: begin, end, end-of-storage pointers; the callee
    sizes it with its own allocator, the buffer is reused from call to call and left to the
    process at exit), and reads the buffer as doubles: body i's entry (r, c) at 9 i + 3 c + r.
    make() returns None without the library or the symbol; read() returns None when the
    buffer is not 72 bytes per body slot."""

    def __init__(self, fn):
        self.fn = fn
        self.vec = (ctypes.c_void_p * 8)()              # 3 pointers used, the rest slack
        self.arg = ctypes.byref(self.vec)
        self.begin, self.view = None, None

    @classmethod
    def make(cls, lib_dir):
        try:
            fn = getattr(ctypes.PyDLL(os.path.join(lib_dir, "libpre_dem.so")), LW_SYMBOL)
        except (OSError, AttributeError):
            return None
        fn.restype = None
        return cls(fn)

    def read(self, slots):
        """The flat entries of every body for this step's forces, or None."""
        self.fn(self.arg)
        begin, end = self.vec[0], self.vec[1]
        if not begin or end - begin != 72 * slots:
            return None
        if begin != self.begin or len(self.view) != 9 * slots:     # (re)allocated
            buf = (ctypes.c_double * (9 * slots)).from_address(begin)
            self.begin, self.view = begin, memoryview(buf).cast("B").cast("d")
            self.array = np.frombuffer(self.view, dtype=np.float64)   # the same memory
        return self.view


# Entries (0,0), (1,1), (0,1), (1,0) of a body's 3x3 column-major block: [a, d, b, c]
PLANE = np.array([0, 4, 3, 1], dtype=np.int64)


class LwSource:
    """The Love-Weber entries [a, d, b, c] (sum f (x) b / (4/3 pi r^3), (row, col)) of chosen
    bodies for this step's forces: LwReader's buffer, compared bit for bit with
    bodyStressTensors() at first use, which is the fallback."""

    def __init__(self, lib_dir):
        from yade import utils
        self._lw = utils.bodyStressTensors
        self.reader = LwReader.make(lib_dir)
        self.validated = False
        self.idx, self.slots = np.zeros((4, 0), dtype=np.int64), 0

    def set_bodies(self, yids, slots):
        """The YADE ids to gather (in the caller's order) and the body slots (erased included)."""
        self.idx = PLANE[:, None] + 9 * np.asarray(yids, dtype=np.int64)[None, :]   # (4, n)
        self.slots = slots

    def _public(self):
        return np.array([M[i, j] for M in self._lw() for j in range(3) for i in range(3)])

    def flat(self):
        """All body slots' entries, 9 per slot, column-major."""
        if self.reader is not None and self.reader.read(self.slots) is not None:
            if not self.validated:
                self.validated = self.reader.array.tobytes() == self._public().tobytes()
                if not self.validated:
                    self.reader = None
                    return self._public()
            return self.reader.array
        self.reader = None
        return self._public()

    def entries(self, out=None):
        """(4, n) entries [a, d, b, c] of the chosen bodies (into out, contiguous)."""
        if out is None:
            return self.flat().take(self.idx)
        return np.take(self.flat(), self.idx, out=out, mode="clip")   # clip: no buffering

    def source(self):
        fast = self.reader is not None and self.validated
        return "Shop::getStressLWForEachBody (ctypes)" if fast else "bodyStressTensors()"
