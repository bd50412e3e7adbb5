"""What a packing's geometry says before any run: its contacts, and whether grains stack
in straight columns from the floor (a near-lattice).

Under a stiff piston a straight column of rigid discs takes the whole load on aligned
contacts: its first breakage is decided by the column, not by the strength distribution
of a random packing. `columns` finds chains of grains in contact whose every contact
normal is within `angle` of vertical, starting from a grain on the floor.
"""
import math

import numpy as np


def contacts(x, y, r, gap=1e-9):
    """(i, j, nx, ny) of pairs whose gap is below gap * (r_i + r_j); n from i to j."""
    x, y, r = (np.asarray(v, dtype=float) for v in (x, y, r))
    dx = x[None, :] - x[:, None]
    dy = y[None, :] - y[:, None]
    d = np.hypot(dx, dy)
    s = r[:, None] + r[None, :]
    i, j = np.nonzero(np.triu(d - s <= gap * s, 1))
    return i, j, dx[i, j] / d[i, j], dy[i, j] / d[i, j]


def columns(x, y, r, angle_deg=1.0, gap=1e-9, from_floor=True):
    """Chains of grains whose contacts are within angle_deg of vertical, from a grain on the
    floor up (from_floor) or from any grain with no such contact below it (a stack, e.g.
    along a side wall).

    Returns a list of chains (grain indices bottom to top), longest first; a chain of one
    grain is not a column."""
    x, y, r = (np.asarray(v, dtype=float) for v in (x, y, r))
    i, j, nx, ny = contacts(x, y, r, gap)
    up = {}
    cos_lim = math.cos(math.radians(angle_deg))
    for a, b, _, vy in zip(i, j, nx, ny):
        if abs(vy) >= cos_lim:
            lo, hi = (a, b) if vy > 0 else (b, a)
            up.setdefault(int(lo), []).append(int(hi))
    above = {m for v in up.values() for m in v}
    starts = [k for k in range(len(r))
              if (y[k] - r[k] <= gap * r[k] if from_floor else k not in above)]
    chains = []

    def walk(k, chain):
        nxt = up.get(k, [])
        if not nxt:
            if len(chain) > 1:
                chains.append(chain)
            return
        for m in nxt:
            walk(m, chain + [m])

    for k in starts:
        walk(k, [k])
    return sorted(chains, key=len, reverse=True)


def summary(x, y, r, angle_deg=1.0):
    """Counts that describe how lattice-like a packing is."""
    i, j, nx, ny = contacts(x, y, r)
    cos_lim = math.cos(math.radians(angle_deg))
    chains = columns(x, y, r, angle_deg)
    stacks = columns(x, y, r, angle_deg, from_floor=False)
    top = float(np.max(np.asarray(y) + np.asarray(r)))
    longest = chains[0] if chains else []
    reach = (float(y[longest[-1]] + r[longest[-1]]) / top) if longest else 0.0
    return {
        "grains": len(r),
        "grain_contacts": int(len(i)),
        "vertical_contacts": int(np.sum(np.abs(ny) >= cos_lim)),
        "longest_column": len(longest),
        "longest_column_reach": reach,        # top of the column / top of the packing
        "longest_stack": len(stacks[0]) if stacks else 0,
    }
