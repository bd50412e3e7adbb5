"""The report's figures (matplotlib Agg), each returned as PNG bytes."""
import io
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch  # noqa: E402

from .. import align, engines, metrics  # noqa: E402
from .diagnose import not_converged_rows, unstable_time  # noqa: E402

OTHER_COLORS = ["#2a9d8f", "#e9a23b", "#6a4c93", "#555555"]
GEN_COLORS = ["#d9d9d9", "#f4a261", "#e76f51", "#9b5de5"]


def color(engine, k=0):
    eng = engines.REGISTRY.get(engine)
    return eng.color if eng else OTHER_COLORS[k % len(OTHER_COLORS)]


def _png(fig, tight=True):
    """PNG bytes. tight=False for a figure laid out by tight_layout already: the cropping
    pass draws the whole figure once more (a third of the granulometry page's time)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight" if tight else None)
    plt.close(fig)
    return buf.getvalue()


def _mark_problems(ax, run, k, c, y_of_t):
    """Not-converged rows as a strip at the bottom, an unstable end as a cross."""
    t_nc = not_converged_rows(run)
    if len(t_nc):
        lo, hi = ax.get_ylim()
        y = lo + (0.02 + 0.03 * k) * (hi - lo)
        ax.plot(1e3 * t_nc, np.full(len(t_nc), y), "|", color=c, ms=7, mew=1.2, alpha=0.8)
    tu = unstable_time(run)
    if tu is not None:
        ax.plot([1e3 * tu], [y_of_t(tu)], "X", color=c, ms=12, mec="black")
        ax.annotate("unstable: run stopped", (1e3 * tu, y_of_t(tu)), textcoords="offset points",
                    xytext=(6, 6), color=c, fontsize=9, weight="bold")


def _clip_unconverged(ax, runs):
    """Keep the y scale on the converged rows: values of not-converged rows (a stalled
    solve of a jammed rigid packing, where the force grows with the iteration cap) may be
    orders of magnitude larger. Clipped values are named in the figure, not hidden."""
    good, allv = [], []
    for run in runs.values():
        h = run.history
        t_nc = set(not_converged_rows(run))
        flag = np.array([t in t_nc for t in h["time"]])
        for col, sign in (("piston_stress", 1), ("rev_syy", -1)):
            v = sign * 1e-6 * h[col].to_numpy(float)
            ok = np.isfinite(v)
            allv.append(v[ok])
            good.append(v[ok & ~flag])
    allv = np.concatenate(allv) if allv else np.zeros(0)
    good = np.concatenate(good) if good else np.zeros(0)
    if not len(allv) or not len(good):
        return
    top, bottom = good.max(), min(good.min(), 0.0)
    span = top - bottom
    if allv.max() > top + 0.5 * span and span > 0:
        ax.set_ylim(bottom - 0.05 * span, top + 0.25 * span)
        ax.text(0.99, 0.98, f"off scale: not-converged rows up to {allv.max():.3g} MPa",
                transform=ax.transAxes, ha="right", va="top", fontsize=9, color="#b30000")


def stress_history(runs):
    """Fig. 6b: -rev_syy and piston_stress against time, every engine, breakages marked."""
    fig, ax = plt.subplots(figsize=(11, 5.2))
    handles = []
    for k, (label, run) in enumerate(runs.items()):
        c = color(run.engine, k)
        h = run.history
        t = h["time"].to_numpy(float)
        ps = h["piston_stress"].to_numpy(float)
        rs = -h["rev_syy"].to_numpy(float)
        # the first run thin and on top, the others wide below: where they agree, the
        # thin line runs inside the wide one
        lw, z = (1.1, 4) if k == 0 else (2.6, 2)
        if np.isfinite(ps).any():
            ax.plot(1e3 * t, 1e-6 * ps, "-", color=c, lw=lw, zorder=z)
        if np.isfinite(rs).any():
            ax.plot(1e3 * t, 1e-6 * rs, "--", color=c, lw=lw * 0.8, alpha=0.9, zorder=z)
        tb = metrics.breakage_times(run)
        if len(tb):
            ok = np.isfinite(ps)
            yb = np.interp(tb, t[ok], ps[ok]) if ok.any() else np.zeros(len(tb))
            ax.plot(1e3 * tb, 1e-6 * yb, "v", color=c, ms=7, mec="black", mew=0.6, zorder=5)
        handles.append(Line2D([], [], color=c, lw=3, label=f"{label} ({len(tb)} breakages)"))
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("stress (MPa), compression positive")
    ax.grid(alpha=0.3)
    _clip_unconverged(ax, runs)
    for k, (label, run) in enumerate(runs.items()):
        h = run.history
        t = h["time"].to_numpy(float)
        ps = h["piston_stress"].to_numpy(float)
        ok = np.isfinite(ps)
        _mark_problems(ax, run, k, color(run.engine, k),
                       lambda tt: 1e-6 * np.interp(tt, t[ok], ps[ok]) if ok.any() else 0.0)
    handles += [Line2D([], [], color="black", lw=1.6, label="piston stress"),
                Line2D([], [], color="black", lw=1.2, ls="--", label="−σyy in the REV band"),
                Line2D([], [], color="gray", marker="v", ls="", mec="black",
                       label="breakage (on the piston curve)"),
                Line2D([], [], color="gray", marker="|", ls="", ms=9,
                       label="history row not converged")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=3,
              fontsize=9, frameon=False)
    ax.set_title("Stress history (paper fig. 6b)")
    return _png(fig)


def _piston_y_at(run, t):
    h = run.history
    py = h["piston_y"].to_numpy(float)
    ok = np.isfinite(py)
    return float(np.interp(t, h["time"].to_numpy(float)[ok], py[ok])) if ok.any() else None


def draw_snapshot(ax, run, label, t_req, snap, width, fmax):
    """One engine's snapshot on ax: discs coloured by generation, contact normal forces as
    segments of width proportional to fn (fmax: the scale), walls and piston."""
    grains, contacts = snap
    actual = next((s["time"] for s in run.meta["snapshots"] if s["requested"] == t_req),
                  t_req)
    gen = grains["generation"].to_numpy(int)
    patches = [Circle((x, y), r) for x, y, r in
               grains[["x", "y", "radius"]].to_numpy(float)]
    pc = PatchCollection(patches, facecolor=[GEN_COLORS[min(g, 3)] for g in gen],
                         edgecolor="#444444", linewidth=0.5)
    ax.add_collection(pc)
    pos = {int(i): (x, y) for i, x, y in grains[["id", "x", "y"]].to_numpy(float)}
    segs, lws = [], []
    for i, j, x, y, fn in contacts[["i", "j", "x", "y", "fn"]].to_numpy(float):
        if not fn > 0:
            continue
        i, j = int(i), int(j)
        a = pos.get(i) if i >= 0 else (x, y)
        b = pos.get(j) if j >= 0 else (x, y)
        if a is None or b is None:
            continue
        segs.append([a, b])
        lws.append(0.4 + 6.0 * fn / fmax if fmax > 0 else 0.5)
    ax.add_collection(LineCollection(segs, linewidths=lws, colors="#b30000",
                                     capstyle="round", zorder=3))
    top = grains["y"].max() + grains["radius"].max() if len(grains) else width
    py = _piston_y_at(run, actual)
    ymax = max(top, py or 0.0)
    ax.plot([0, 0, width, width], [ymax * 1.02, 0, 0, ymax * 1.02], color="black", lw=1.5)
    if py is not None:
        ax.plot([-0.001, width + 0.001], [py, py], color="#1b4332", lw=3)
    ax.set_xlim(-0.002, width + 0.002)
    ax.set_ylim(-0.002, ymax * 1.02 + 0.002)
    n_broken = int((gen > 0).sum())
    ax.set_title(f"{label}, t = {1e3 * actual:.3g} ms\n{len(grains)} grains "
                 f"({n_broken} fragments), {len(segs)} contacts\nmax fn "
                 f"{contacts['fn'].max() if len(contacts) else 0:.3g} N", fontsize=9)


def force_chains(runs, width, snapshots):
    """Fig. 6a: per snapshot time (rows) and engine (columns): discs to scale, coloured by
    generation; contact forces as segments (centre-centre, or centre-contact point for a
    wall) with width proportional to fn, on one scale per row."""
    labels = list(runs)
    times = snapshots
    if not times or not labels:
        return None
    fig, axes = plt.subplots(len(times), len(labels), squeeze=False,
                             figsize=(4.2 * len(labels), 4.6 * len(times)))
    for row, t_req in enumerate(times):
        fmax = 0.0
        for label in labels:
            snap = runs[label].snapshots.get(t_req)
            if snap is not None and len(snap[1]):
                fmax = max(fmax, float(np.nanmax(snap[1]["fn"])))
        for col, label in enumerate(labels):
            ax = axes[row][col]
            run = runs[label]
            snap = run.snapshots.get(t_req)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for sp in ax.spines.values():
                sp.set_visible(False)
            if snap is None:
                ax.text(0.5, 0.5, "no snapshot", ha="center", transform=ax.transAxes)
                ax.set_title(f"{label}, t = {1e3 * t_req:.3g} ms", fontsize=10)
                continue
            draw_snapshot(ax, run, label, t_req, snap, width, fmax)
    leg = [Patch(facecolor=GEN_COLORS[g], edgecolor="#444444", label=f"generation {g}")
           for g in range(3)]
    leg.append(Line2D([], [], color="#b30000", lw=4, label="contact normal force (width ∝ fn, "
                      "one scale per row)"))
    leg.append(Line2D([], [], color="#1b4332", lw=3, label="piston"))
    fig.legend(handles=leg, loc="lower center", ncol=5, fontsize=9, bbox_to_anchor=(0.5, -0.01))
    fig.suptitle("Force chains (paper fig. 6a)", y=1.0)
    fig.tight_layout(rect=(0, 0.03, 1, 0.98))
    return _png(fig)


def breakage_and_mass(runs):
    """Breakage count and grain mass against piston displacement, with the area rule."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    any_piston = False
    for k, (label, run) in enumerate(runs.items()):
        c = color(run.engine, k)
        d = align.displacement(run)
        if not np.isfinite(d).any():
            continue
        any_piston = True
        tb = metrics.breakage_times(run)
        db = align.to_abscissa(run, "displacement", tb)
        grid = np.sort(np.r_[np.nanmin(d), db, np.nanmax(d)])
        a1.step(1e3 * grid, metrics.count_curve(db, grid), where="post", color=c, lw=1.6,
                label=label)
        m = run.history["mass"].to_numpy(float)
        a2.plot(1e3 * d, m / m[0], color=c, lw=1.6, label=f"{label}: history mass")
        try:
            mb = metrics.mass_balance(run)
            r2 = run.breakage["radius"].to_numpy(float) ** 2
            mp = mb["parents"] * r2 / r2.sum() if len(r2) else r2  # parent masses ∝ r²
            order = np.argsort(db)
            cum = np.r_[0.0, np.cumsum(mp[order])]
            xg = np.maximum.accumulate(d[np.isfinite(d)])
            k_done = np.searchsorted(db[order], xg, side="right")
            expected = mb["initial"] - mb["expected_fraction"] * cum[k_done]
            a2.plot(1e3 * xg, expected / mb["initial"], ":", color=c, lw=2,
                    label=f"{label}: −{100 * mb['expected_fraction']:.2f} % per broken grain")
        except metrics.Undefined:
            pass
    for ax in (a1, a2):
        ax.set_xlabel("piston displacement y0 − piston_y (mm)")
        ax.grid(alpha=0.3)
        if any_piston:
            ax.legend(fontsize=8)
    a1.set_ylabel("grains broken")
    a2.set_ylabel("grain mass / initial mass")
    a1.set_title("Breakage count")
    a2.set_title("Mass (solid) against the pattern's area rule (dotted)")
    return _png(fig) if any_piston else None


def solver_health(runs):
    """Engine-specific history columns (iterations, residual, unbalanced force) over time."""
    panels = []
    for label, run in runs.items():
        for col in run.extra_columns:
            v = run.history[col].to_numpy(float)
            if col != "converged" and np.isfinite(v).any():
                panels.append((label, run, col))
    if not panels:
        return None
    fig, axes = plt.subplots(1, len(panels), figsize=(3.8 * len(panels), 3.2), squeeze=False)
    for ax, (label, run, col) in zip(axes[0], panels):
        k = list(runs).index(label)
        t = run.history["time"].to_numpy(float)
        v = run.history[col].to_numpy(float)
        ax.plot(1e3 * t, v, color=color(run.engine, k), lw=1)
        pos = v[np.isfinite(v) & (v > 0)]
        if len(pos) and pos.max() / max(pos.min(), 1e-300) > 1e3:
            ax.set_yscale("log")
        _mark_problems(ax, run, 0, "#b30000",
                       lambda tt: float(np.interp(tt, t[np.isfinite(v)], v[np.isfinite(v)])))
        ax.set_title(f"{label}: {col}", fontsize=10)
        ax.set_xlabel("time (ms)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return _png(fig)


def _on_grid(curves, col, grid):
    """Each run's column interpolated onto the displacement grid (NaN outside its range)."""
    out = []
    for c in curves:
        x = np.maximum.accumulate(np.nan_to_num(c["displacement"].to_numpy(float), nan=-np.inf))
        y = c[col].to_numpy(float)
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 2:
            out.append(np.full(len(grid), np.nan))
            continue
        xs, ys = x[ok], y[ok]
        keep = np.r_[np.diff(xs) > 0, True]
        xs, ys = xs[keep], ys[keep]
        v = np.interp(grid, xs, ys)
        v[(grid < xs[0]) | (grid > xs[-1])] = np.nan
        out.append(v)
    return np.array(out)


ENSEMBLE_PANELS = (
    ("piston_stress", 1e-6, "piston stress (MPa)"),
    ("rev_syy", -1e-6, "−σyy REV (MPa)"),
    ("breakages", 1.0, "breakages"),
    ("k0_rev", 1.0, "K0 in the REV (σxx/σyy)"),
    ("k0_wall", 1.0, "K0 on the walls"),
    ("floor_ratio", 1.0, "floor / piston force"),
)


def ensemble_curves(members, panels=ENSEMBLE_PANELS):
    """members: {engine: [quantities.curves DataFrame per seed]}. Per panel and engine the
    mean over the seeds against piston displacement (line), ± one standard deviation
    (band), each seed thin."""
    n = len(panels)
    cols = 3
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(15, 4.2 * rows), squeeze=False)
    dmax = max((float(np.nanmax(c["displacement"])) for cs in members.values() for c in cs
                if np.isfinite(c["displacement"]).any()), default=0.0)
    if not dmax > 0:
        plt.close(fig)
        return None
    grid = np.linspace(0.0, dmax, 400)
    for ax, (col, scale, label) in zip(axes.ravel(), panels):
        for k, (eng, cs) in enumerate(members.items()):
            if not cs:
                continue
            c = color(eng, k)
            v = scale * _on_grid(cs, col, grid)
            for row in v:
                ax.plot(1e3 * grid, row, color=c, lw=0.5, alpha=0.35)
            with warnings.catch_warnings():   # grid points past every member's end: NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                m = np.nanmean(v, axis=0)
                s = np.nanstd(v, axis=0)
            ax.plot(1e3 * grid, m, color=c, lw=2, label=f"{eng} (mean of {len(cs)})")
            ax.fill_between(1e3 * grid, m - s, m + s, color=c, alpha=0.18, lw=0)
        ax.set_xlabel("piston displacement (mm)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if col.startswith(("k0", "floor")):
            ax.set_ylim(0, 1.6)
    axes.ravel()[0].legend(fontsize=9)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.tight_layout()
    return _png(fig)
