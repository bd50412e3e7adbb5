"""reports/granulometry/index.html: the paper's three questions, families side by side.

Every figure is drawn from a table of means and spreads over the seeds (mean ± one
standard deviation; n seeds given), written beside the page as <figure>.csv; both engines
share each panel's axes (reference blue, YADE red); the families are the columns. Each
section ends with a "what this shows" paragraph written from those numbers.
"""
import math
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from ..report.figures import _png, color  # noqa: E402
from ..report.html import esc, fmt, img, page, table  # noqa: E402
from . import contribution, families  # noqa: E402

FAMS = list(families.FAMILIES)
GRID_N = 60


def _fams(stats):
    present = set(stats["summary"]["family"]) if "summary" in stats else set()
    return [f for f in FAMS if f in present]


def _engines(stats):
    return list(dict.fromkeys(stats["summary"]["engine"])) if "summary" in stats else []


def _ms(v):
    v = np.asarray(v, float)
    v = v[np.isfinite(v)]
    if not len(v):
        return math.nan, math.nan, 0
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0, len(v)


def _agg(df, by, cols):
    rows = []
    for key, g in df.groupby(by, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        r = dict(zip(by, key))
        for c in cols:
            m, s, n = _ms(g[c])
            r[f"{c}_mean"], r[f"{c}_std"], r[f"{c}_n"] = m, s, n
        rows.append(r)
    return pd.DataFrame(rows)


def _last_snapshot(df):
    """Rows of each run's last snapshot."""
    last = df.groupby(["family", "seed", "engine"])["snapshot"].transform("max")
    return df[df["snapshot"] == last]


class Page:
    def __init__(self, out):
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.parts = []

    def figure(self, name, fig, data, caption):
        data.to_csv(self.out / f"{name}.csv", index=False)
        png = _png(fig, tight=False) if fig is not None else None   # every figure: tight_layout
        if png:
            (self.out / f"{name}.png").write_bytes(png)
        self.parts.append(img(png, name) + f"<p class='caption'>{caption} "
                          f"Data: <a href='{name}.csv'>{name}.csv</a>.</p>")

    def html(self, s):
        self.parts.append(s)

    def shows(self, text):
        self.parts.append(f"<p class='headline'><b>What this shows.</b> {text}</p>")


def _band(ax, x, m, s, c, label, marker=None):
    ax.plot(x, m, color=c, label=label, marker=marker, ms=3)
    if s is not None and np.isfinite(s).any():
        ax.fill_between(x, m - s, m + s, color=c, alpha=0.2, lw=0)


def _grid_panels(fams, rows, w=3.2, h=2.6, sharey="row"):
    fig, axes = plt.subplots(len(rows), len(fams), figsize=(w * len(fams), h * len(rows)),
                             squeeze=False, sharey=sharey)
    for j, f in enumerate(fams):
        axes[0, j].set_title(f"{f}: {families.FAMILIES[f].title}", fontsize=8)
    return fig, axes


# --- curves against the displacement (history rows) ---------------------------------------
def curves_on_grid(curves, cols):
    """Each run's curves interpolated on a common displacement grid per family; the mean
    and spread over seeds per (family, engine, d)."""
    out = []
    for f, gf in curves.groupby("family", sort=False):
        dmax = gf.groupby(["seed", "engine"])["displacement"].max().median()
        grid = np.linspace(0.0, dmax, GRID_N)
        for e, ge in gf.groupby("engine", sort=False):
            per = {c: [] for c in cols}
            for _, gr in ge.groupby("seed"):
                d = np.fmax.accumulate(gr["displacement"].to_numpy(float))
                for c in cols:
                    y = gr[c].to_numpy(float)
                    ok = np.isfinite(d) & np.isfinite(y)
                    v = np.full(len(grid), np.nan)
                    if ok.sum() >= 2:
                        dd, idx = np.unique(d[ok], return_index=True)
                        v = np.interp(grid, dd, y[ok][idx], left=np.nan, right=np.nan)
                    per[c].append(v)
            rec = {"family": f, "engine": e, "displacement": grid}
            for c in cols:
                a = np.array(per[c])
                with np.errstate(all="ignore"), __import__("warnings").catch_warnings():
                    __import__("warnings").simplefilter("ignore")
                    rec[f"{c}_mean"] = np.nanmean(a, axis=0)
                    rec[f"{c}_std"] = np.nanstd(a, axis=0, ddof=1) if len(a) > 1 else 0 * grid
                rec[f"{c}_n"] = np.sum(np.isfinite(a), axis=0)
            out.append(pd.DataFrame(rec))
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame()


def _plot_rows(P, name, data, fams, engines, rows, xcol, caption, xscale=1.0, xlabel="",
               logy=False, extra=None):
    fig, axes = _grid_panels(fams, rows)
    for j, f in enumerate(fams):
        for e in engines:
            g = data[(data["family"] == f) & (data["engine"] == e)]
            if not len(g):
                continue
            for i, (col, label) in enumerate(rows):
                _band(axes[i, j], g[xcol] * xscale, g[f"{col}_mean"], g[f"{col}_std"],
                      color(e), e)
        for i, (col, label) in enumerate(rows):
            axes[i, j].set_xlabel(xlabel, fontsize=8)
            axes[i, 0].set_ylabel(label, fontsize=8)
            if logy:
                axes[i, j].set_yscale("log")
            axes[i, j].tick_params(labelsize=7)
            if extra:
                extra(axes[i, j], f, col)
    axes[0, -1].legend(fontsize=7)
    fig.tight_layout()
    P.figure(name, fig, data, caption)


def _num_table(df, fams, engines, cols, last=True):
    """Mean ± sd (n) per family and engine of the given (col, label, unit) at the last
    snapshot (or of the per-run summary)."""
    head = ["family", "engine"] + [lab for _, lab, _ in cols]
    rows = []
    for f in fams:
        for e in engines:
            g = df[(df["family"] == f) & (df["engine"] == e)]
            if not len(g):
                continue
            cells = [esc(f), esc(e)]
            for c, _, unit in cols:
                m, s, n = _ms(g[c]) if c in g else (math.nan, math.nan, 0)
                cells.append(f"{fmt(m, unit, 3)} ± {fmt(s, '', 2)} <small>(n={n})</small>"
                             if n else "—")
            rows.append(cells)
    return table(head, rows)


def _val(df, f, e, c):
    g = df[(df["family"] == f) & (df["engine"] == e)]
    return _ms(g[c])[0] if c in g and len(g) else math.nan


def _range(df, fams, engines, c):
    vals = [(_val(df, f, e, c), f, e) for f in fams for e in engines]
    vals = [v for v in vals if math.isfinite(v[0])]
    return (min(vals), max(vals)) if vals else None


# --- the sections ------------------------------------------------------------------------------
def pooled_forces(st):
    """Per run: α, β of the snapshots after t = 0 pooled; and the pooled histograms' mean and
    spread over seeds per (family, engine, component, bin)."""
    from . import forces
    rows, hists = [], []
    centres = 0.5 * (forces.BINS[1:] + forces.BINS[:-1])
    fs = st.get("force_samples")
    if fs is None or not len(fs):
        return pd.DataFrame(columns=["family", "seed", "engine"]), pd.DataFrame()
    for (f, sd, e), g in fs.groupby(["family", "seed", "engine"], sort=False):
        res = forces.pooled(g[g["snapshot"] > 0] if (g["snapshot"] > 0).any() else g)
        r = {"family": f, "seed": sd, "engine": e}
        for comp, (vals, h) in res.items():
            r.update({f"pooled_{k}_{comp}": v for k, v in vals.items()})
            hists.append(pd.DataFrame({"family": f, "seed": sd, "engine": e, "component": comp,
                                       "x": centres, "density": h}))
        rows.append(r)
    h = pd.concat(hists, ignore_index=True)
    return pd.DataFrame(rows), _agg(h, ["family", "engine", "component", "x"], ["density"])


def section_forces(P, st, fams, engines):
    P.html("<h2>1. How are the contact forces distributed and organised?</h2>")
    snaps = _last_snapshot(st["snapshots"])
    pr, agg = pooled_forces(st)
    snaps = snaps.merge(pr, on=["family", "seed", "engine"], how="left")
    fig, axes = _grid_panels(fams, ["n", "t"])
    for j, f in enumerate(fams):
        for e in engines:
            for i, comp in enumerate(("n", "t")):
                g = agg[(agg["family"] == f) & (agg["engine"] == e) & (agg["component"] == comp)]
                if not len(g):
                    continue
                m = g["density_mean"].to_numpy(float)
                s = g["density_std"].to_numpy(float)
                ax = axes[i, j]
                ax.plot(g["x"], np.where(m > 0, m, np.nan), "o-", ms=3, color=color(e), label=e)
                ax.fill_between(g["x"], np.clip(m - s, 1e-4, None), m + s, color=color(e),
                                alpha=0.2, lw=0)
                beta = _val(snaps, f, e, f"pooled_beta_{comp}")
                if math.isfinite(beta):
                    xx = np.linspace(1, 5, 20)
                    y1 = np.interp(1.0, g["x"], m)
                    ax.plot(xx, y1 * np.exp(-beta * (xx - 1)), "--", color=color(e), lw=1)
        for i, lab in enumerate(("P(fn/<fn>)", "P(|ft|/<|ft|>)")):
            axes[i, j].set_yscale("log")
            axes[i, j].set_ylim(1e-3, 3)
            axes[i, j].set_xlabel("f/<f>", fontsize=8)
            axes[i, 0].set_ylabel(lab, fontsize=8)
            axes[i, j].tick_params(labelsize=7)
            axes[i, j].axvline(1, color="#999", lw=0.5)
    axes[0, -1].legend(fontsize=7)
    fig.tight_layout()
    P.figure("force_pdf", fig, agg, "Contact-force distributions (grain–grain contacts) of "
             "each run's snapshots after t = 0 pooled (each normalised by its own mean), mean "
             "± sd over seeds per bin; dashed: the fitted tail exp(−β x).")
    cols = [("pooled_beta_n", "β normal", ""), ("pooled_alpha_n", "α normal", ""),
            ("pooled_beta_t", "β tangential", ""), ("pooled_alpha_t", "α tangential", ""),
            ("pooled_contacts_n", "contacts pooled", ""),
            ("strong_fraction", "strong fraction", "%"), ("p_share_strong", "p share strong", "%"),
            ("q_share_strong", "q share strong", "%"), ("a_strong", "a strong", ""),
            ("theta_a_strong", "θ_a strong (° from load)", ""), ("a_weak", "a weak", ""),
            ("theta_a_weak", "θ_a weak (° from load)", "")]
    P.html("<p>Mean ± sd over seeds (n seeds). α, β: maximum-likelihood fits of x^−α on "
           "[0.05, 1] and exp(−β x) above 1 (x = f/⟨f⟩) on each run's snapshots after t = 0 "
           "pooled; the network columns are at the last snapshot; strong network: "
           "fn > ⟨fn⟩; shares of the mean stress p and the deviator q (the weak network's "
           "deviator opposes the strong one's, so the strong share of q can exceed 100 %); "
           "a, θ_a: E(θ) = (1 + a cos 2(θ − θ_a))/2π, θ_a from the vertical load axis.</p>")
    P.html(_num_table(snaps, fams, engines, cols))
    snaps.to_csv(P.out / "forces_networks_last.csv", index=False)
    P.html("<p class='caption'>Per run: <a href='forces_networks_last.csv'>"
           "forces_networks_last.csv</a>.</p>")
    # evolution with the displacement
    ev = _agg(st["snapshots"], ["family", "engine", "snapshot"],
              ["displacement", "beta_n", "alpha_n", "strong_fraction", "a_all"])
    ev["displacement"] = ev["displacement_mean"]
    _plot_rows(P, "force_fits_vs_displacement", ev, fams, engines,
               [("beta_n", "β (normal)"), ("alpha_n", "α (normal)"),
                ("strong_fraction", "strong fraction"), ("a_all", "fabric a (all)")],
               "displacement", "The fitted constants, the strong fraction and the fabric "
               "anisotropy at each snapshot against the piston displacement (mean ± sd).",
               xscale=1e3, xlabel="displacement (mm)")
    # fabric
    o = st["orientation"].merge(snaps[["family", "seed", "engine", "snapshot"]],
                                on=["family", "seed", "engine", "snapshot"])
    oa = _agg(o, ["family", "engine", "network", "theta"], ["E2pi"])
    fig, axes = _grid_panels(fams, ["strong", "weak"])
    for j, f in enumerate(fams):
        for e in engines:
            for i, net in enumerate(("strong", "weak")):
                g = oa[(oa["family"] == f) & (oa["engine"] == e) & (oa["network"] == net)]
                if len(g):
                    _band(axes[i, j], np.degrees(g["theta"]), g["E2pi_mean"], g["E2pi_std"],
                          color(e), e)
        for i, net in enumerate(("strong", "weak")):
            axes[i, j].axhline(1, color="#999", lw=0.5)
            axes[i, j].axvline(90, color="#999", lw=0.5, ls=":")
            axes[i, 0].set_ylabel(f"2π E(θ), {net}", fontsize=8)
            axes[i, j].set_xlabel("θ (°, 90 = load axis)", fontsize=8)
            axes[i, j].tick_params(labelsize=7)
    axes[0, -1].legend(fontsize=7)
    fig.tight_layout()
    P.figure("fabric", fig, oa, "Orientation of the contact normals (θ from the x axis, mod "
             "180°) in the strong and the weak network at the last snapshot; 1 is isotropic.")
    # what this shows
    txt = []
    for e in engines:
        b = [(_val(snaps, f, e, "pooled_beta_n"), f) for f in fams]
        a = [(_val(snaps, f, e, "pooled_alpha_n"), f) for f in fams]
        sf = [(_val(snaps, f, e, "strong_fraction"), f) for f in fams]
        ps = [(_val(snaps, f, e, "p_share_strong"), f) for f in fams]
        b_ok = [v for v in b if math.isfinite(v[0])]
        if not b_ok:
            continue
        inside = [f for v, f in b_ok if 1.4 <= v <= 1.8]
        txt.append(
            f"In {e}, the normal-force tail constant β ranges from {min(b_ok)[0]:.2f} "
            f"({min(b_ok)[1]}) to {max(b_ok)[0]:.2f} ({max(b_ok)[1]}) "
            + (f"— inside the 1.4–1.8 of dense 2D packings for {', '.join(inside)}"
               if inside else "— outside the 1.4–1.8 reported for dense 2D packings "
               f"({'a wider' if max(b_ok)[0] < 1.4 else 'a narrower'} tail than in those "
               "packings, which were neither driven by a press nor broken)")
            + f"; α from {min(v for v in a if math.isfinite(v[0]))[0]:.2f} to "
            f"{max(v for v in a if math.isfinite(v[0]))[0]:.2f} (literature 0–0.3). "
            f"The strong network holds {min(sf)[0]:.0%}–{max(sf)[0]:.0%} of the contacts "
            f"(≈ 40 % in the literature) and carries {min(ps)[0]:.0%}–{max(ps)[0]:.0%} of "
            "the mean stress.")
    if len(engines) > 1:
        d = [(abs(_val(snaps, f, engines[0], "pooled_beta_n") - _val(snaps, f, engines[1],
                                                                   "pooled_beta_n")), f)
             for f in fams]
        d = [v for v in d if math.isfinite(v[0])]
        if d:
            txt.append(f"The two engines' β differ by {min(d)[0]:.2f} ({min(d)[1]}) to "
                       f"{max(d)[0]:.2f} ({max(d)[1]}).")
    ta = [(_val(snaps, f, e, "theta_a_strong"), f, e) for f in fams for e in engines]
    ta = [v for v in ta if math.isfinite(v[0])]
    if ta:
        txt.append(f"The strong network's preferred direction is {np.mean([v[0] for v in ta]):.0f}° "
                   "from the load axis on average (0° = along the load); the weak network's "
                   f"is {np.nanmean([_val(snaps, f, e, 'theta_a_weak') for f in fams for e in engines]):.0f}°.")
    P.shows(" ".join(txt) or "No finished run.")


def section_fragmentation(P, st, fams, engines):
    P.html("<h2>2. Which fragmentation mechanisms occur, and how does the granulometry "
           "change them?</h2>")
    snaps = st["snapshots"]
    first = snaps[snaps["snapshot"] == snaps.groupby(["family", "seed", "engine"])["snapshot"]
                  .transform("min")]
    last = _last_snapshot(snaps)
    gr = st["grading"]
    g0 = gr.merge(first[["family", "seed", "engine", "snapshot"]])
    g1 = gr.merge(last[["family", "seed", "engine", "snapshot"]])
    a0 = _agg(g0, ["family", "engine", "d"], ["F"]).assign(when="initial")
    a1 = _agg(g1, ["family", "engine", "d"], ["F"]).assign(when="last")
    ag = pd.concat([a0, a1], ignore_index=True)
    fig, axes = _grid_panels(fams, ["F"], h=2.8)
    for j, f in enumerate(fams):
        for e in engines:
            for when, ls in (("initial", ":"), ("last", "-")):
                g = ag[(ag["family"] == f) & (ag["engine"] == e) & (ag["when"] == when)]
                if len(g):
                    axes[0, j].plot(g["d"] * 1e3, g["F_mean"], ls, color=color(e),
                                    label=f"{e} {when}")
        axes[0, j].set_xscale("log")
        axes[0, j].set_xlabel("d (mm)", fontsize=8)
        axes[0, j].tick_params(labelsize=7)
    axes[0, 0].set_ylabel("area fraction finer than d", fontsize=8)
    axes[0, -1].legend(fontsize=6)
    fig.tight_layout()
    P.figure("grading", fig, ag, "Grading curves initially (dotted) and at the last snapshot "
             "(solid), mean over seeds.")
    ev = _agg(snaps, ["family", "engine", "snapshot"],
              ["displacement", "hardin_Br", "D_frag", "grains", "mean_coordination"])
    ev["displacement"] = ev["displacement_mean"]
    _plot_rows(P, "breakage_vs_displacement", ev, fams, engines,
               [("hardin_Br", "Hardin B_r (2D)"), ("D_frag", "D of the fragments"),
                ("grains", "grains")], "displacement",
               "Hardin's relative breakage (area fractions, cutoff 2·min_radius/11), the "
               "fractal dimension of the fragments' sizes N(>d) ∝ d^−D (ML fit from the "
               "smallest to the largest fragment; needs ≥ 5 fragments) and the grain count, "
               "at each snapshot (mean ± sd).", xscale=1e3, xlabel="displacement (mm)")
    b = st.get("breaks", pd.DataFrame())
    if len(b):
        # modes histograms: mean count per run ± sd
        runs = st["summary"][["family", "seed", "engine"]]
        specs = [("e1_to_load_deg", np.linspace(0, 90, 10), "e1 to load axis (°)"),
                 ("d_over_d50", np.linspace(0, 2, 11), "d / d50 (initial)"),
                 ("y_rel", np.linspace(0, 1, 11), "height / piston height"),
                 ("coordination", np.arange(-0.5, 8.5, 1.0), "contacts at the last snapshot before")]
        recs = []
        for col, bins, lab in specs:
            for (f, s, e), _ in runs.groupby(["family", "seed", "engine"]):
                x = b[(b["family"] == f) & (b["seed"] == s) & (b["engine"] == e)][col]
                h, _ = np.histogram(x.dropna(), bins=bins)
                for k in range(len(h)):
                    recs.append({"quantity": col, "family": f, "seed": s, "engine": e,
                                 "bin_lo": bins[k], "bin_hi": bins[k + 1], "count": h[k]})
        hr = pd.DataFrame(recs)
        ha = _agg(hr, ["quantity", "family", "engine", "bin_lo", "bin_hi"], ["count"])
        fig, axes = _grid_panels(fams, [s[0] for s in specs], h=2.2)
        for i, (col, bins, lab) in enumerate(specs):
            for j, f in enumerate(fams):
                for k, e in enumerate(engines):
                    g = ha[(ha["quantity"] == col) & (ha["family"] == f) & (ha["engine"] == e)]
                    if not len(g):
                        continue
                    w = (bins[1] - bins[0]) / (len(engines) + 1)
                    axes[i, j].bar(g["bin_lo"] + w * (k + 0.5), g["count_mean"], w,
                                   yerr=g["count_std"], color=color(e), alpha=0.8, label=e,
                                   error_kw={"lw": 0.6})
                axes[i, j].set_xlabel(lab, fontsize=8)
                axes[i, j].tick_params(labelsize=7)
            axes[i, 0].set_ylabel("breaks per run", fontsize=8)
        axes[0, -1].legend(fontsize=7)
        fig.tight_layout()
        P.figure("fragmentation_modes", fig, ha, "Which grains break: the angle of e1 (the "
                 "line of the two a/2 fragments) to the load axis, the size relative to the "
                 "initial median, the height, and the coordination number; mean count per run "
                 "± sd over seeds.")
        # count against stress
        recs = []
        for (f, e), g in b.groupby(["family", "engine"]):
            smax = np.nanmax(g["piston_stress_max"]) if len(g) else 0
            grid = np.linspace(0, smax, 40)
            per = []
            for s in runs[(runs["family"] == f) & (runs["engine"] == e)]["seed"]:
                gs = g[g["seed"] == s]["piston_stress_max"].to_numpy(float)
                per.append(np.searchsorted(np.sort(gs), grid, side="right"))
            per = np.array(per, float)
            recs.append(pd.DataFrame({"family": f, "engine": e, "stress": grid,
                                      "count_mean": per.mean(0),
                                      "count_std": per.std(0, ddof=1) if len(per) > 1 else 0 * grid,
                                      "count_n": len(per)}))
        cs = pd.concat(recs, ignore_index=True)
        _plot_rows(P, "breakage_vs_stress", cs, fams, engines, [("count", "breakages")],
                   "stress", "Breakages against the largest piston stress reached so far "
                   "(mean ± sd over seeds).", xscale=1e-6, xlabel="piston stress (MPa)")
    summ = st["summary"]
    cols = [("breakages", "breakages", ""), ("initial_grains_broken_fraction",
             "initial grains broken", "%"), ("gen0_fraction", "breaks of initial grains", "%"),
            ("mean_break_d_over_d50", "d/d50 of broken", ""),
            ("mean_break_coordination", "z of broken", ""),
            ("initial_mean_coordination", "z initial (all)", ""),
            ("mean_e1_to_load_deg", "e1 to load (°)", ""), ("mean_break_y_rel", "height of break", "")]
    P.html(_num_table(summ, fams, engines, cols))
    P.html(_num_table(last, fams, engines, [("hardin_Br", "Hardin B_r", "%"),
                                             ("D", "D (all grains)", ""),
                                             ("D_frag", "D fragments", ""),
                                             ("grains", "grains", "")]))
    txt = []
    for e in engines:
        br = [(_val(last, f, e, "hardin_Br"), f) for f in fams]
        br = [v for v in br if math.isfinite(v[0])]
        nb = [(_val(summ, f, e, "breakages"), f) for f in fams]
        dd = [(_val(summ, f, e, "mean_break_d_over_d50"), f) for f in fams]
        dd = [v for v in dd if math.isfinite(v[0])]
        ang = [v for v in (_val(summ, f, e, "mean_e1_to_load_deg") for f in fams)
               if math.isfinite(v)]
        if not br:
            continue
        txt.append(f"In {e}, {max(nb)[1]} breaks most ({max(nb)[0]:.1f} breakages per run) and "
                   f"{min(nb)[1]} least ({min(nb)[0]:.1f}); Hardin's B_r at the end goes from "
                   f"{min(br)[0]:.1%} ({min(br)[1]}) to {max(br)[0]:.1%} ({max(br)[1]}).")
        if dd:
            txt.append(f"Broken grains are {'smaller' if np.mean([v for v, _ in dd]) < 1 else 'larger'} "
                       f"than the initial median on average (d/d50 {min(dd)[0]:.2f}–{max(dd)[0]:.2f}).")
        if ang:
            txt.append(f"e1 lies {np.mean(ang):.0f}° from the load axis on average "
                       f"({'mostly across the load: the grains split along it' if np.mean(ang) > 45 else 'mostly along the load'}).")
    P.shows(" ".join(txt) or "No breakage in the finished runs.")


def section_behaviour(P, st, fams, engines):
    P.html("<h2>3. What is the overall behaviour, and what does each particle contribute?</h2>")
    cv = curves_on_grid(st["curves"], ["piston_stress", "floor_ratio", "janssen_ratio",
                                       "k0_wall", "solid_fraction"])

    def janssen(ax, f, col):
        if col != "floor_ratio":
            return
        for e in engines:
            g = cv[(cv["family"] == f) & (cv["engine"] == e)]
            ax.plot(g["displacement"] * 1e3, g["janssen_ratio_mean"], "--", color=color(e),
                    lw=1)
    _plot_rows(P, "behaviour", cv, fams, engines,
               [("piston_stress", "piston stress (Pa)"), ("floor_ratio", "floor / piston force"),
                ("k0_wall", "K0 on the walls"), ("solid_fraction", "solid fraction (sample)")],
               "displacement", "Against the piston displacement, mean ± sd over seeds: the "
               "piston stress, the floor / piston force ratio (dashed: Janssen's prediction "
               "e^(−H/λ) + weight, λ = W/(2 K0 μ_w) with the measured K0 and the wall "
               "friction), K0 = side-wall stress / piston stress, and the whole sample's solid "
               "fraction.", xscale=1e3, xlabel="displacement (mm)", extra=janssen)
    ev = _agg(st["snapshots"], ["family", "engine", "snapshot"],
              ["displacement", "rev_solid_fraction", "sample_solid_fraction"])
    ev["displacement"] = ev["displacement_mean"]
    _plot_rows(P, "rev_solid_fraction", ev, fams, engines,
               [("rev_solid_fraction", "REV solid fraction")], "displacement",
               "The REV band's solid fraction (grains counted by centre) at each snapshot "
               "(mean ± sd).", xscale=1e3, xlabel="displacement (mm)")
    c = st["contribution"].merge(_last_snapshot(st["snapshots"])[["family", "seed", "engine",
                                                                 "snapshot"]])
    ca = _agg(c, ["family", "engine", "kind", "group"], ["stress_share", "area_share"])
    fig, axes = _grid_panels(fams, ["size", "generation"], h=2.6)
    for i, (kind, labels) in enumerate((("size", contribution.SIZE_LABELS),
                                        ("generation", contribution.GEN_LABELS))):
        x = np.arange(len(labels))
        for j, f in enumerate(fams):
            for k, e in enumerate(engines):
                g = ca[(ca["family"] == f) & (ca["engine"] == e) & (ca["kind"] == kind)]
                g = g.set_index("group").reindex(labels)
                w = 0.8 / len(engines)
                axes[i, j].bar(x + w * k - 0.4 + w / 2, g["stress_share_mean"], w,
                               yerr=g["stress_share_std"], color=color(e), alpha=0.8, label=e,
                               error_kw={"lw": 0.6})
                axes[i, j].plot(x + w * k - 0.4 + w / 2, g["area_share_mean"], "k_", ms=8)
            axes[i, j].set_xticks(x, labels, fontsize=6)
            axes[i, j].tick_params(labelsize=7)
        axes[i, 0].set_ylabel(f"REV stress share by {kind}", fontsize=8)
    axes[0, -1].legend(fontsize=7)
    fig.tight_layout()
    P.figure("contribution", fig, ca, "Share of the REV's mean stress carried per size class "
             "and per generation at the last snapshot (bars, mean ± sd); black ticks: the "
             "class's share of the REV's grain area.")
    summ = st["summary"]
    P.html(_num_table(summ, fams, engines, [("floor_ratio", "floor/piston", ""),
                                            ("janssen_ratio", "Janssen", ""),
                                            ("k0_wall", "K0 walls", ""),
                                            ("k0_rev", "K0 REV", "")]))
    txt = []
    for e in engines:
        fr = [(_val(summ, f, e, "floor_ratio"), f) for f in fams]
        jr = [(_val(summ, f, e, "janssen_ratio"), f) for f in fams]
        fr = [v for v in fr if math.isfinite(v[0])]
        if not fr:
            continue
        frd = dict((f, v) for v, f in fr)
        dif = [frd[f] - v for v, f in jr if math.isfinite(v) and f in frd]
        jok = [v for v, _ in jr if math.isfinite(v)]
        txt.append(f"In {e}, the floor receives {min(fr)[0]:.0%} ({min(fr)[1]}) to "
                   f"{max(fr)[0]:.0%} ({max(fr)[1]}) of the piston's force (median over the "
                   "loaded rows; the grains' weight adds to the floor's share, the walls' friction "
                   "takes from it)."
                   + (f" Janssen's formula with the measured K0, which assumes the wall "
                      f"friction fully mobilised, predicts {min(jok):.0%}–{max(jok):.0%}; the "
                      f"measured ratio is {'above' if np.mean(dif) > 0 else 'below'} it by "
                      f"{abs(np.mean(dif)):.2f} on average"
                      + (" in every family: the walls' friction is not fully mobilised"
                         if all(d > 0 for d in dif) else "") + "." if dif else ""))
        g = ca[(ca["engine"] == e) & (ca["kind"] == "generation") & (ca["group"] != "gen 0")]
        if len(g):
            fr_s = g.groupby("family")["stress_share_mean"].sum()
            fr_a = g.groupby("family")["area_share_mean"].sum()
            txt.append("Fragments carry " + ", ".join(
                f"{fr_s[f]:.0%} of the REV stress for {fr_a[f]:.0%} of its area ({f})"
                for f in fams if f in fr_s) + ".")
    ev_last = _last_snapshot(st["snapshots"])
    sf = [(_val(ev_last, f, e, "sample_solid_fraction"), f, e) for f in fams for e in engines]
    sf = [v for v in sf if math.isfinite(v[0])]
    if sf:
        txt.append(f"The sample's solid fraction ends between {min(sf)[0]:.3f} ({min(sf)[1]}, "
                   f"{min(sf)[2]}) and {max(sf)[0]:.3f} ({max(sf)[1]}, {max(sf)[2]}).")
    P.shows(" ".join(txt) or "No finished run.")


def section_runs(P, table_df, mode, sweep_seconds):
    P.html("<h2>Runs</h2>")
    if table_df is None or not len(table_df):
        P.html("<p>No task recorded.</p>")
        return
    t = table_df.copy()
    ok = (t["status"] == "ok").sum()
    P.html(f"<p>{len(t)} tasks ({mode} mode), {ok} ok, {int(t['reused'].sum())} reused"
           + (f"; the sweep took {sweep_seconds:.0f} s" if sweep_seconds else "")
           + ". Every task is listed, failed ones included (their message says why).</p>")
    rows, cls = [], []
    for _, r in t.iterrows():
        bad = r["status"] != "ok"
        rows.append([esc(r["family"]), esc(r["seed"]), esc(r["engine"]), esc(r["status"]),
                     "yes" if r["reused"] else "no", fmt(float(r["seconds"]), "s", 3),
                     esc(r.get("message", "") if isinstance(r.get("message", ""), str) else "")])
        cls.append([""] * 3 + ["bad" if bad else "good"] + [""] * 3)
    P.html(table(["family", "seed", "engine", "status", "reused", "seconds", "message"], rows,
                 cls))
    t.to_csv(P.out / "tasks.csv", index=False)
    P.html("<p class='caption'>Data: <a href='tasks.csv'>tasks.csv</a>.</p>")


SECTIONS = {"forces": section_forces, "fragmentation": section_fragmentation,
            "behaviour": section_behaviour}


def _section(name, stats, fams, engines, out):
    """One section's HTML parts (its figures and CSVs written into `out`): a task that
    can run on a Dask worker, which sees `out` at the same path."""
    P = Page(out)
    SECTIONS[name](P, stats, fams, engines)
    return P.parts


def build(stats, table_df, mode, out, sweep_seconds=None, client=None):
    """The page; with a Dask client the sections' figures are drawn on its workers at
    once (matplotlib's layout and rendering are most of the page's time)."""
    P = Page(out)
    fams, engines = (_fams(stats), _engines(stats)) if stats else ([], [])
    fam_rows = [[esc(f), esc(families.FAMILIES[f].title), esc(families.FAMILIES[f].params)]
                for f in families.FAMILIES]
    P.html("<p>Granulometry families (comparison/granulometry/families.py), 80 grains each, "
           "in oedometer80's box and press drive; seeds are independent packings. "
           "Spreads are one standard deviation over the seeds.</p>")
    P.html(table(["family", "grading", "parameters"], fam_rows))
    if stats and "summary" in stats:
        args = (stats, fams, engines, str(out))
        if client is not None:
            futs = [client.submit(_section, n, *args, pure=False) for n in SECTIONS]
            parts = client.gather(futs)
        else:
            parts = [_section(n, *args) for n in SECTIONS]
        for p in parts:
            P.parts.extend(p)
    else:
        P.html("<p class='bad'>No finished run to take statistics from.</p>")
    section_runs(P, table_df, mode, sweep_seconds)
    path = Path(out) / "index.html"
    sub = (f"{mode} mode; families {', '.join(fams) or '—'}; engines "
           f"{', '.join(engines) or '—'}; generated by <code>python3 -m comparison "
           f"granulometry</code>")
    path.write_text(page("Granulometry study: forces, fragmentation, behaviour", sub,
                         "\n".join(P.parts)))
    return path


def readme_table(stats):
    """README's granulometry table: per family, reference / YADE means over the seeds of the
    page's own columns (pooled β ± sd and α of the normal forces; the strong network's
    fraction and share of p and Hardin's B_r at the last snapshot; breakages, floor/piston
    and Janssen's ratio per run)."""
    fams, engines = _fams(stats), _engines(stats)
    snaps = _last_snapshot(stats["snapshots"]).merge(pooled_forces(stats)[0],
                                                     on=["family", "seed", "engine"], how="left")
    summ = stats["summary"]
    cols = [("β normal", snaps, "pooled_beta_n", "pm"), ("α normal", snaps, "pooled_alpha_n", ".2f"),
            ("strong fraction", snaps, "strong_fraction", "%"),
            ("its share of p", snaps, "p_share_strong", "%"), ("Hardin B_r", snaps, "hardin_Br", "%"),
            ("breakages", summ, "breakages", ".0f"), ("floor/piston", summ, "floor_ratio", ".2f"),
            ("Janssen", summ, "janssen_ratio", ".2f")]

    def cell(df, f, e, c, how):
        g = df[(df["family"] == f) & (df["engine"] == e)]
        m, s, n = _ms(g[c]) if c in g and len(g) else (math.nan, math.nan, 0)
        if not n:
            return "—"
        if how == "pm":
            return f"{m:.2f} ± {s:.2g}"
        return f"{100 * m:.0f} %" if how == "%" else format(m, how)

    lines = ["| family | " + " | ".join(lab for lab, *_ in cols) + " |",
             "|---|" + "---|" * len(cols)]
    for f in fams:
        lines.append(f"| {f} | " + " | ".join(" / ".join(cell(df, f, e, c, how) for e in engines)
                                              for _, df, c, how in cols) + " |")
    return "\n".join(lines)
