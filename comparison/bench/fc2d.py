"""Siconos 2D frictional contact problems in Python: read, write, shared residual.

The text format is the one Siconos's `frictionContact_printInFile` writes and
`frictionContact_new_from_filename` reads (and `dem2d --dump-problem` writes):
the dimension (2), the number of contacts nc, the matrix W (2nc x 2nc) as a
NumericsMatrix - storage 0 dense (column-major, sizes repeated), 1 sparse-block
(block counts, cumulative block sizes, row pointers, column indices, then each block's
number and its column-major values), 2 CSparse (its `cs_print` text, compressed columns
or triplets) - then q (2nc) and mu (nc). Per contact [n, t]; u = W r + q.

The one residual used for every answer (ours and Siconos's):
    ||r - P_K(r - u^)|| / max(||q||, ||r||, ||u||),  u^ = (u_n + mu |u_t|, u_t),
P_K the Euclidean projection on the Coulomb cone {r_n >= 0, |r_t| <= mu r_n}.
"""
import re
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


@dataclass
class Problem:
    W: sp.csr_matrix       # 2nc x 2nc
    q: np.ndarray          # 2nc
    mu: np.ndarray         # nc
    storage: int = 1       # the storage the file used

    @property
    def contacts(self):
        return len(self.mu)

    def dense(self):
        return self.W.toarray()


class FormatError(Exception):
    pass


_num = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?:nan|inf)", re.I)


class _Tokens:
    def __init__(self, lines):
        self.lines, self.i, self.buf = lines, 0, []

    def next(self):
        while not self.buf:
            if self.i >= len(self.lines):
                raise FormatError("unexpected end of file")
            self.buf = self.lines[self.i].split()[::-1]
            self.i += 1
        return self.buf.pop()

    def ints(self, n):
        return [int(self.next()) for _ in range(n)]

    def floats(self, n):
        out = np.empty(n)
        k = 0
        while k < n:
            if not self.buf:
                if self.i >= len(self.lines):
                    raise FormatError("unexpected end of file")
                row = self.lines[self.i].split()
                self.i += 1
                take = min(len(row), n - k)
                out[k:k + take] = [float(x) for x in row[:take]]
                self.buf = row[take:][::-1]
                k += take
            else:
                out[k] = float(self.buf.pop())
                k += 1
        return out

    def line(self):
        """The rest of the current line (or the next line) as text."""
        if self.buf:
            s = " ".join(self.buf[::-1])
            self.buf = []
            return s
        if self.i >= len(self.lines):
            raise FormatError("unexpected end of file")
        s = self.lines[self.i]
        self.i += 1
        return s


def read(path):
    """The Problem in a Siconos fc2d text file."""
    lines = open(path).read().splitlines()
    tk = _Tokens(lines)
    dim, nc = int(tk.next()), int(tk.next())
    if dim != 2:
        raise FormatError(f"{path}: dimension {dim}, expected 2")
    storage, n0, n1 = tk.ints(3)
    if n0 != 2 * nc or n1 != 2 * nc:
        raise FormatError(f"{path}: W is {n0}x{n1}, expected {2 * nc}x{2 * nc}")
    if storage == 0:
        tk.ints(2)
        vals = tk.floats(n0 * n1)
        W = sp.csr_matrix(vals.reshape(n1, n0).T)
    elif storage == 1:
        nb = int(tk.next())
        rows, cols, data = [], [], []
        if nb > 0:
            bn0, bn1 = tk.ints(2)
            bs0, bs1 = tk.ints(bn0), tk.ints(bn1)
            f1, f2 = tk.ints(2)
            i1, i2 = tk.ints(f1), tk.ints(f2)
            start0 = [0] + bs0[:-1]
            start1 = [0] + bs1[:-1]
            for row in range(f1 - 1):
                for blk in range(i1[row], i1[row + 1]):
                    col = i2[blk]
                    nr, ncl = bs0[row] - start0[row], bs1[col] - start1[col]
                    tk.next()  # block number
                    v = tk.floats(nr * ncl)
                    for k in range(nr * ncl):
                        rows.append(start0[row] + k % nr)
                        cols.append(start1[col] + k // nr)
                        data.append(v[k])
        W = sp.csr_matrix((data, (rows, cols)), shape=(n0, n1))
    elif storage == 2:
        tk.next()  # origin
        tk.line() if tk.buf else None
        head = tk.line()
        while not head.strip():
            head = tk.line()
        if head.startswith("CSparse"):
            head = tk.line()
        rows, cols, data = [], [], []
        if head.startswith("triplet:"):
            nz = int(re.search(r"nnz:\s*(\d+)", head)[1])
            for _ in range(nz):
                parts = tk.line().replace(":", " ").split()
                rows.append(int(parts[0]))
                cols.append(int(parts[1]))
                data.append(float(parts[2]))
        else:
            for c in range(n1):
                m = re.match(r"\s*col (\d+) : locations (\d+) to (-?\d+)", tk.line())
                if not m:
                    raise FormatError(f"{path}: bad CSparse column line")
                a, b = int(m[2]), int(m[3])
                for _ in range(a, b + 1):
                    i, v = tk.line().split(":")
                    rows.append(int(i))
                    cols.append(c)
                    data.append(float(v))
        W = sp.csr_matrix((data, (rows, cols)), shape=(n0, n1))
    else:
        raise FormatError(f"{path}: unknown matrix storage {storage}")
    q = tk.floats(2 * nc)
    mu = tk.floats(nc)
    return Problem(W, q, mu, storage)


def write(path, prob, storage=1):
    """Writes the problem as Siconos does (storage 1: sparse block, 0: dense)."""
    nc, n = prob.contacts, 2 * prob.contacts
    out = ["2", str(nc)]
    f = lambda v: f"{v:32.24e}"  # noqa: E731
    if storage == 0:
        D = prob.W.toarray()
        out += ["0", str(n), str(n), f"{n}\t{n}"]
        for c in range(n):
            out.append(" ".join(f(v) for v in D[:, c]) + " ")
    elif storage == 1:
        W = sp.csr_matrix(prob.W)
        blocks = {}
        coo = W.tocoo()
        for i, j, v in zip(coo.row, coo.col, coo.data):
            blocks.setdefault((i // 2, j // 2), np.zeros(4))[2 * (j % 2) + (i % 2)] += v
        keys = sorted(blocks)
        out += ["1", str(n), str(n), str(len(keys))]
        if keys:
            out += [str(nc), str(nc), "\t".join(str(2 * (k + 1)) for k in range(nc)) + "\t",
                    "\t".join(str(2 * (k + 1)) for k in range(nc)) + "\t",
                    str(nc + 1), str(len(keys))]
            ptr, acc = [], 0
            for r in range(nc):
                ptr.append(acc)
                acc += sum(1 for k in keys if k[0] == r)
            ptr.append(acc)
            out.append("\t".join(map(str, ptr)) + "\t")
            out.append("\t".join(str(k[1]) for k in keys) + "\t")
            for num, k in enumerate(keys):
                out.append(str(num))
                out += [f(v) for v in blocks[k]]
    else:
        raise ValueError("storage 0 or 1")
    out.append(" ".join(f(v) for v in prob.q) + " ")
    out.append(" ".join(f(v) for v in prob.mu) + " ")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def project_cone(zn, zt, mu):
    """Euclidean projection of (zn, zt) on {n >= 0, |t| <= mu n}, elementwise."""
    zn, zt, mu = np.asarray(zn, float), np.asarray(zt, float), np.asarray(mu, float)
    at = np.abs(zt)
    pn = np.where(at <= mu * zn, zn, (zn + mu * at) / (1.0 + mu * mu))
    pt = np.where(at <= mu * zn, zt, np.copysign(mu * pn, zt))
    sep = mu * at <= -zn
    return np.where(sep, 0.0, pn), np.where(sep, 0.0, pt)


def residual(prob, r):
    """||r - P_K(r - u^)|| / max(||q||, ||r||, ||u||) with u = W r + q (0 when all are 0)."""
    r = np.asarray(r, float)
    u = prob.W @ r + prob.q
    rn, rt, un, ut = r[0::2], r[1::2], u[0::2], u[1::2]
    pn, pt = project_cone(rn - (un + prob.mu * np.abs(ut)), rt - ut, prob.mu)
    num = np.sqrt(np.sum((rn - pn) ** 2 + (rt - pt) ** 2))
    den = max(np.linalg.norm(prob.q), np.linalg.norm(r), np.linalg.norm(u))
    return float(num / den) if den > 0 else 0.0


def dem2d_residual(prob, r):
    """dem2d's acceptance residual (gauss_seidel.hpp contact_residual) on a file problem:
    max(||r - P_K(r - u^)||, ||min(u_n, 0)||) / max(||q||, ||W r||, ||u||): ||W r|| in
    place of ||r|| (a huge self-stress cannot make a violated constraint look small) and
    the contacts still closing. Its definition, not its number: dem2d's ||q|| leaves out
    the gap shift and runs over every contact of its table, a dump holds the closing and
    warm-started ones with the shift in q, so the two scales differ (measured on
    oedometer32 dumps: ||q|| 0.17-3.7 here against 0.5-11 in dem2d, i.e. up to 14x
    stricter here where ||q|| sets the scale)."""
    r = np.asarray(r, float)
    wr = prob.W @ r
    u = wr + prob.q
    rn, rt, un, ut = r[0::2], r[1::2], u[0::2], u[1::2]
    pn, pt = project_cone(rn - (un + prob.mu * np.abs(ut)), rt - ut, prob.mu)
    num = max(np.sqrt(np.sum((rn - pn) ** 2 + (rt - pt) ** 2)),
              np.sqrt(np.sum(np.minimum(un, 0.0) ** 2)))
    den = max(np.linalg.norm(prob.q), np.linalg.norm(wr), np.linalg.norm(u))
    return float(num / den) if den > 0 else 0.0
