"""The bench's charts (matplotlib Agg, PNG in bench/), each drawn from the CSV beside it.

Every chart: axes with units, a legend, failure regions marked (shaded bands or crosses,
named in the legend), and the CSV that holds its numbers named in the page's caption.
"""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from .. import engines as _eng

REF = _eng.REGISTRY["reference"].color
YADE = _eng.REGISTRY["yade"].color
FAMILY = {"reference": (REF, "o"), "reference anderson=0": ("#8ecae6", "o"),
          "yade viscoelastic": (YADE, "s"),
          "yade cundall-strack": ("#e9a23b", "^"), "yade mindlin": ("#6a4c93", "D")}
FAIL = "#f2c4c4"
GREY = "#dddddd"
NC = "#f28e2b"        # ring: a run with steps flagged not converged
LEVELS = (0.1, 0.01, 0.001)


def _save(fig, path):
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path



def _frame(ax, xlabel, ylabel, title, log="", which="both"):
    """Labels, title, legend and grid of one panel; log: "x", "y" or "xy"."""
    if "x" in log:
        ax.set_xscale("log")
    if "y" in log:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which=which)

def _f(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        return math.nan
    return v


def _df(rows):
    return pd.DataFrame(rows) if rows else pd.DataFrame()


# ------------------------------------------------------------------ truth
def truth(res, out):
    df = _df(res["rows"])
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    for c, key in enumerate(("pressure", "velocity")):
        d = df[df["scene"] == key]
        info = res["scenes"][key]
        ax = axes[0, c]
        for k, (tol, g) in enumerate(d.groupby("tolerance")):
            g = g.sort_values("dt")
            ax.plot(g["dt"], 1e3 * g["t_break_s"].astype(float), ("o-", "s--", "^:")[k % 3],
                    ms=9 - 2.5 * k, label=f"tolerance {tol:g}")
        ax.axhline(1e3 * info["t_break_s"], color="k", lw=0.8, ls=":",
                   label=f"truth: {1e3 * info['t_break_s']:.4g} ms")
        nb = d[d["t_break_s"].isna()]
        if len(nb):
            ax.plot(nb["dt"], np.full(len(nb), 1e3 * info["duration"]), "x", color="#b00",
                    ms=9, label="no breakage in the window")
        ax.set_xscale("log")
        ax.set_xlabel("reference time step dt [s]")
        ax.set_ylabel("first breakage t [ms]")
        ax.set_title(f"{'oedometer32_pressure' if key == 'pressure' else 'oedometer32'}: "
                     f"first breakage vs dt")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        ax = axes[1, c]
        for col, lab, m in (("err_l2", "rel. L2 of piston stress(d)", "o"),
                            ("err_break_d", "first-break displacement", "s"),
                            ("err_break_t", "first-break time", "^"),
                            ("change_to_half_dt", "change when dt is halved (max of the three)", "x")):
            g = d[d["tolerance"] == info["tolerance"]].sort_values("dt")
            y = g[col].astype(float)
            ok = y > 0
            if ok.any():
                ax.plot(g["dt"][ok], y[ok], m + "-", label=lab, ms=5)
        unc = info.get("uncertainty")
        if unc:
            ax.axhspan(1e-6, unc, color=GREY, alpha=0.7, label=f"truth uncertainty {unc:.2g}: not resolved")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(1e-5, 50)
        _frame(ax, "reference time step dt [s]", "relative error against the truth [-]", f"errors at tolerance {info['tolerance']:g}; truth dt = {info['dt']:.3g} s")
    fig.suptitle("Truth: the reference refined in dt (and tolerance) until the first breakage "
                 "stops moving", fontsize=12)
    fig.tight_layout()
    return _save(fig, out / "truth.png")


# ------------------------------------------------------------------ work-precision
def work_precision(res, out, truth_res):
    df = _df(res["rows"])
    paths = []
    for key in ("pressure", "velocity"):
        d = df[df["scene"] == key]
        if d.empty:
            continue
        fig, ax = plt.subplots(figsize=(13, 7))
        handles = []
        top = 30.0
        for fam, g in d.groupby("family"):
            col, m = FAMILY.get(fam, ("#555", "o"))
            ok = g[(g["status"].isin(["ok", "not_converged"])) & (~g["lower_bound"].astype(bool))
                   & g["error"].notna()]
            lb = g[g["lower_bound"].astype(bool) & g["error"].notna()]
            bad = g[~g["status"].isin(["ok", "not_converged"])]
            ax.scatter(ok["wall_s"], ok["error"].clip(lower=1e-6), marker=m, s=46, color=col,
                       edgecolor="k", linewidth=0.4, zorder=3)
            ax.scatter(lb["wall_s"], lb["error"].clip(lower=1e-6), marker=m, s=46,
                       facecolor="none", edgecolor=col, linewidth=1.2, zorder=3)
            for x, y in zip(lb["wall_s"], lb["error"]):
                ax.annotate("", (x, y * 2.2), (x, y), arrowprops=dict(arrowstyle="->", color=col, lw=0.8))
            ax.scatter(bad["wall_s"].fillna(d["wall_s"].min()), np.full(len(bad), top * 0.6),
                       marker="x", s=60, color=col, zorder=3)
            # a completed run whose solver flagged steps (converged = 0) is ringed, not hidden
            nc = g[(g["status"] == "not_converged") & g["error"].notna()]
            ax.scatter(nc["wall_s"], nc["error"].clip(lower=1e-6), marker="o", s=110,
                       facecolor="none", edgecolor=NC, linewidth=1.3, zorder=4)
            handles.append(Line2D([], [], marker=m, ls="", color=col, mec="k", label=fam))
        for eng, col in (("reference", REF), ("yade", YADE)):
            f = d[(d["engine"] == eng) & d["on_front"].astype(bool)].sort_values("wall_s")
            if len(f):
                x = list(f["wall_s"]) + [f["wall_s"].max() * 1.5]
                yv = list(f["error"]) + [f["error"].iloc[-1]]
                ax.step(x, yv, where="post", color=col, lw=1.6, alpha=0.8)
                ax.scatter(f["wall_s"], f["error"], s=140, facecolor="none", edgecolor=col,
                           linewidth=1.2, zorder=2)
                handles.append(Line2D([], [], color=col, lw=1.6, label=f"{eng} Pareto front"))
        unc = (truth_res or {}).get("scenes", {}).get(key, {}).get("uncertainty")
        if unc:
            ax.axhspan(1e-6, unc, color=GREY, alpha=0.7, zorder=0)
            handles.append(Patch(color=GREY, label=f"below the truth's uncertainty ({unc:.2g})"))
        ax.axhspan(top * 0.35, top, color=FAIL, zorder=0)
        handles.append(Patch(color=FAIL, label="failed runs (x: blown up / no result)"))
        if (d["status"] == "not_converged").any():
            handles.append(Line2D([], [], marker="o", ls="", ms=9, mfc="none", mec=NC, mew=1.3,
                                  label="ringed: some steps not converged (failed_steps in the CSV)"))
        handles.append(Line2D([], [], marker="o", ls="", mfc="none", mec="k",
                              label="hollow + arrow: no breakage in the window (lower bound)"))
        for lv in LEVELS:
            ax.axhline(lv, color="k", lw=0.6, ls=":")
            ax.text(1.005, lv, f"{lv:.0%}" if lv >= 0.01 else f"{lv:.1%}", fontsize=8,
                    va="center", transform=ax.get_yaxis_transform())
        ax.set_xscale("log")
        ax.set_yscale("log")
        emin = d["error"][d["error"] > 0].min() if (d["error"] > 0).any() else 1e-3
        ax.set_ylim(max(1e-6, min(0.3 * (unc or 1e-4), 0.5 * emin, 5e-4)), top)
        ax.set_xlabel("wall time, median of the repeated runs [s] (run.json wall_seconds)")
        what = ("max(rel. L2 of piston stress(d), first-break displacement and time errors)"
                if key == "pressure" else "first-break displacement error (= time error; "
                "L2 undefined: zero piston stress before the jam)")
        ax.set_ylabel(f"error against the truth [-]\n{what}", fontsize=9)
        name = "oedometer32_pressure" if key == "pressure" else "oedometer32"
        tw = (truth_res or {}).get("scenes", {}).get(key, {})
        ax.set_title(f"Work-precision, {name}: {1e3 * tw.get('duration', 0):.3g} ms simulated, "
                     f"truth's first breakage at {1e3 * (tw.get('t_break_s') or 0):.4g} ms")
        ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.06, 1.0))
        ax.grid(alpha=0.3, which="both")
        paths.append(_save(fig, out / f"work_precision_{key}.png"))
    return paths


# ------------------------------------------------------------------ stability
def stability(res, out):
    paths = []
    y = _df(res["yade"]["rows"])
    thr = res["yade"]["thresholds"]
    if not y.empty:
        # one panel per scene window: (scene, duration), the whole-study scan last
        keys = sorted(set(zip(y["scene"], y["duration"])),
                      key=lambda k: (k[1] > 0.02, k[0] != "velocity"))
        fig, axes = plt.subplots(1, len(keys), figsize=(6.5 * len(keys), 5), squeeze=False)
        for ax, (key, dur) in zip(axes[0], keys):
            d = y[(y["scene"] == key) & (y["duration"] == dur)]
            thr_k = [t for t in thr if t["scene"] == key and t["duration_s"] == dur]
            firsts = [t["first_unstable"] for t in thr_k if t["first_unstable"]]
            if firsts:
                ax.axvspan(min(firsts), d["dt_safety"].max() * 1.1, color=FAIL, alpha=0.35,
                           label=f"some law blown up (from dt_safety {min(firsts):g})")
            for k, (law, g) in enumerate(d.groupby("law")):
                col, m = FAMILY.get(f"yade {law}", ("#555", "o"))
                g = g.sort_values("dt_safety")
                st = g[~g["blown_up"].astype(bool)]
                full = st[~st["lower_bound"].astype(bool)]
                lb = st[st["lower_bound"].astype(bool)]
                ax.plot(st["dt_safety"], st["error"].clip(lower=1e-6), "-", color=col, lw=1)
                ax.plot(full["dt_safety"], full["error"].clip(lower=1e-6), m, color=col,
                        label=f"{law}: error where stable")
                if len(lb):
                    ax.plot(lb["dt_safety"], lb["error"].clip(lower=1e-6), m, mfc="none", mec=col,
                            label=f"{law}: no breakage in the window (lower bound)")
                bu = g[g["blown_up"].astype(bool)]
                ax.plot(bu["dt_safety"], np.full(len(bu), 30.0 / 1.6 ** k), "x", color=col, ms=10,
                        mew=2, label=f"{law}: blown up (engine's detector)")
                t1 = next((t["first_unstable"] for t in thr_k if t["law"] == law), None)
                if t1:
                    ax.axvline(t1, color=col, ls="--", lw=1)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_ylim(top=60)
            ax.set_xlabel("dt_safety = dt / critical step of the stiffest one-contact oscillator [-]")
            ax.set_ylabel("error against the truth [-]")
            ax.set_title(f"YADE stability, {'oedometer32_pressure' if key == 'pressure' else 'oedometer32'}"
                         f" ({1e3 * dur:.3g} ms); dashed: first blow-up per law")
            ax.legend(fontsize=7, loc="best")
            ax.grid(alpha=0.3, which="both")
        fig.tight_layout()
        paths.append(_save(fig, out / "stability_yade.png"))

    g = _df(res["gamma"]["rows"])
    loc = _df(res["gamma"]["local"])
    fig, axes = plt.subplots(1, 3, figsize=(17, 5))
    ax = axes[0]
    for L, d in loc.groupby("local_iterations"):
        d = d.sort_values("gamma")
        ax.plot(d["gamma"], d["residual"], "o-", label=f"{L} local iteration(s) per contact")
    ax.axvspan(2 / 3, max(1.6, loc["gamma"].max() * 1.05), color=FAIL, alpha=0.6,
               label="gamma W_nn > 2/3: one step does not contract")
    _frame(ax, "gamma x W_nn (bipotential step, relative to the local block) [-]", f"residual after {int(loc['sweeps'].max())} sweeps [-]", "local problem (pressure twin, step 50)", log="y")
    ax = axes[1]
    for L, d in g.groupby("local_iterations"):
        d = d.sort_values("gamma")
        ax.plot(d["gamma"], d["not_converged_fraction"], "o-", label=f"steps not converged, L={L}")
        ax.plot(d["gamma"], d["sweeps_per_step"] / 1000.0, "s--", label=f"sweeps per step / 1000, L={L}")
    ax.axvspan(2 / 3, max(1.6, g["gamma"].max() * 1.05), color=FAIL, alpha=0.6, label="gamma W_nn > 2/3")
    _frame(ax, "gamma x W_nn [-]", "fraction of steps [-]; sweeps/1000 [-]", f"scene run, oedometer32_pressure, dt {g['dt_set'].iloc[0]:.3g} s", which="major")
    ax = axes[2]
    for L, d in g.groupby("local_iterations"):
        d = d.sort_values("gamma")
        ax.plot(d["gamma"], d["error"].clip(lower=1e-6), "o-", label=f"error, L={L}")
    ax.axvspan(2 / 3, max(1.6, g["gamma"].max() * 1.05), color=FAIL, alpha=0.6, label="gamma W_nn > 2/3")
    _frame(ax, "gamma x W_nn [-]", "error against the truth [-]", "error of the scene run", log="y")
    fig.tight_layout()
    paths.append(_save(fig, out / "stability_gamma.png"))

    c = _df(res["cap"]["rows"]).sort_values("max_iterations")
    dt = _df(res["dt"]["rows"]).sort_values("dt_set")
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    ax = axes[0]
    ax.plot(c["max_iterations"], c["error"].clip(lower=1e-6), "o-", color=REF, label="error against the truth")
    ax.plot(c["max_iterations"], c["not_converged_fraction"].clip(lower=1e-6), "s--", color="#888",
            label="fraction of steps at the cap")
    bad = c[c["error"] > 0.1]
    if len(bad):
        ax.axvspan(c["max_iterations"].min() * 0.8, bad["max_iterations"].max(), color=FAIL, alpha=0.6,
                   label="error > 10 %")
    _frame(ax, "Gauss-Seidel iteration cap max_iterations [sweeps]", "[-]", f"iteration cap, oedometer32_pressure, dt {c['dt_set'].iloc[0]:.3g} s", log="xy")
    ax = axes[1]
    ax.plot(dt["dt_set"], dt["max_penetration_m"].astype(float), "o-", color="#444", label="largest penetration [m]")
    ax.plot(dt["dt_set"], dt["error"].clip(lower=1e-6), "s-", color=REF, label="error against the truth [-]")
    ax.plot(dt["dt_set"], dt["err_l2"].astype(float).clip(lower=1e-6), "d--", color="#5aa0d8",
            label="of which: rel. L2 of piston stress(d) before the truth's breakage [-]")
    lb = dt[dt["lower_bound"].astype(bool)]
    ax.plot(lb["dt_set"], lb["error"], "^", mfc="none", mec=REF, ms=10, label="no breakage (lower bound)")
    big = dt[dt["max_penetration_m"].astype(float) > 1e-4]
    if len(big):
        ax.axvspan(big["dt_set"].min(), dt["dt_set"].max() * 1.2, color=FAIL, alpha=0.6,
                   label="penetration > 1e-4 m (2 % of a radius)")
    _frame(ax, "reference time step dt [s]", "penetration [m] / error [-]", f"time step, oedometer32_pressure over {1e3 * dt['duration'].iloc[0]:.3g} ms", log="xy")
    fig.tight_layout()
    paths.append(_save(fig, out / "stability_cap_dt.png"))
    return paths


# ------------------------------------------------------------------ jam
def jam(res, out):
    d = _df(res["rows"])
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    styles = {"first jam": ("#b00020", "o-"), "impact (jam detector's first flag)": ("#e9a23b", "s-"),
              "pressure twin": (REF, "^-")}
    for (scene, step, case), g in d.groupby(["scene", "step", "case"]):
        col, st = styles.get(case, ("#555", "o-"))
        if case == "pressure twin" and step > 100:
            st = "v--"
        g = g.sort_values("cap")
        lab = f"{'oedometer32' if scene == 'velocity' else 'pressure twin'} step {step} " \
              f"(t = {1e3 * step * 1e-5:.2f} ms): {case}"
        axes[0].plot(g["cap"], g["piston_force_N"].clip(lower=1e-3), st, color=col, label=lab)
        axes[1].plot(g["cap"], (-g["piston_un_min_mps"]).clip(lower=1e-12), st, color=col, label=lab)
        for e in res.get("exact", []):
            if (e["scene"], e["step"]) == (scene, step) and e.get("solution"):
                axes[0].axhline(max(e["piston_force_N"], 1e-3), color=col, ls=":", lw=1.2,
                                label=f"step {step}: exact solution (Siconos Lemke), "
                                      f"residual {e['residual']:.1g}")
    s = res["summary"]
    axes[0].set_xscale("log")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("Gauss-Seidel sweeps allowed (iteration cap) [-]")
    axes[0].set_ylabel("piston force = piston normal impulse / dt [N]")
    axes[0].set_title("the jam: Gauss-Seidel's force grows with the cap, toward the exact one (dotted)")
    axes[0].legend(fontsize=7)
    axes[0].grid(alpha=0.3, which="both")
    axes[1].axhspan(1e-3 * 0.5, 10, color=FAIL, alpha=0.6, label="piston still penetrating (> 0.1 % of 0.5 m/s)")
    axes[1].set_xscale("log")
    axes[1].set_yscale("log")
    axes[1].set_xlabel("Gauss-Seidel sweeps allowed (iteration cap) [-]")
    axes[1].set_ylabel("penetration speed at the piston, -min u_n [m/s]")
    axes[1].set_title(f"first jammed step of the scan: {s.get('first_jam_step')}")
    axes[1].legend(fontsize=7)
    axes[1].grid(alpha=0.3, which="both")
    fig.tight_layout()
    return _save(fig, out / "jam.png")


# ------------------------------------------------------------------ kernel
def kernel(res, out):
    d = _df(res["rows"])
    if "ns_per_contact_sweep" not in d:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    colours = {"sequential, 1 thread": "#888888", "coloured, 1 thread": REF,
               "coloured, 2 threads": "#5aa0d8"}
    for v, g in d.groupby("variant", sort=False):
        g = g.dropna(subset=["ns_per_contact_sweep"]).sort_values("contacts")
        axes[0].errorbar(g["contacts"], g["ns_per_contact_sweep"],
                         yerr=[g["ns_per_contact_sweep"] - g["ns_min"],
                               g["ns_max"] - g["ns_per_contact_sweep"]],
                         fmt="o-", color=colours.get(v), label=v, capsize=3)
    axes[0].axhline(10, color=YADE, ls=":", lw=1, label="target 10 ns")
    axes[0].set_xscale("log")
    axes[0].set_ylim(0, None)
    _frame(axes[0], "contacts [-]", "ns per contact per sweep (median, min-max bars)",
           f"Gauss-Seidel sweep cost, {res.get('sweeps', 50)} fixed sweeps, default solver")
    g = d.dropna(subset=["bytes_per_grain"]).groupby("grains")["bytes_per_grain"].max()
    axes[1].plot(g.index, g.values, "o-", color=REF, label="reference (largest of its variants)")
    axes[1].set_xscale("log")
    axes[1].set_ylim(0, None)
    _frame(axes[1], "grains [-]", "peak resident memory / grains [bytes]",
           "memory per grain (process VmHWM)")
    fig.tight_layout()
    return _save(fig, out / "kernel.png")


# ------------------------------------------------------------------ scaling
def scaling(res, out):
    d = _df(res["rows"])
    fits = res.get("fits", {})
    fig, axes = plt.subplots(1, 3, figsize=(18, 5.2))
    ax = axes[0]
    series = (("kernel_s_per_step", "reference, 50 sweeps, 1 local iteration", REF, "o-"),
              ("converged_s_per_step", "reference to convergence, defaults", "#5aa0d8", "s-"),
              ("paper_converged_s_per_step", "reference to convergence, plain sequential GS", "#888888", "^-"),
              ("yade_s_per_step", "YADE viscoelastic, E = 1e10, dt_safety 0.4", YADE, "D-"))
    for col, lab, c, st in series:
        if col not in d:
            continue
        g = d[["grains", col]].dropna()
        if g.empty:
            continue
        f = fits.get(f"{col} p>=1e3") or fits.get(f"{col} all")
        slope = f" (slope {f['slope']:.2f})" if f else ""
        ax.plot(g["grains"], g[col], st, color=c, label=lab + slope)
        if f:
            x = np.array([g["grains"].min(), g["grains"].max()])
            ax.plot(x, f["prefactor"] * x ** f["slope"], ":", color=c, lw=1)
    x = np.array([d["grains"].min(), d["grains"].max()], float)
    _frame(ax, "grains p [-]", "wall time per step [s]", "cost per step (dotted: fitted power laws)", log="xy")
    ax = axes[1]
    ax.plot(d["grains"], d["kernel_ns_per_contact_sweep"], "o-", color=REF, label="1 local iteration (kernel)")
    ax.plot(d["grains"], d["converged_ns_per_contact_sweep"], "s-", color="#5aa0d8", label="3 local iterations, to convergence")
    ax.set_xscale("log")
    ax.set_xlabel("grains p [-]")
    ax.set_ylabel("Gauss-Seidel ns per contact per sweep [ns]")
    ax.set_ylim(0, None)
    ax.set_title("reference: cost per contact per sweep")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax = axes[2]
    ax.plot(d["grains"], d["peak_rss_mb"], "o-", color=REF, label="reference (dem2d bench-step)")
    if "yade_peak_rss_mb" in d:
        g = d[["grains", "yade_peak_rss_mb"]].dropna()
        ax.plot(g["grains"], g["yade_peak_rss_mb"], "D-", color=YADE, label="YADE (Python + YADE process)")
    _frame(ax, "grains p [-]", "peak resident memory (VmHWM) [MB]", "peak memory", log="xy")
    failed = d[d.get("yade_status", pd.Series(dtype=str)).fillna("ok").astype(str).str.startswith(("exit", "failed"))] \
        if "yade_status" in d else d.iloc[0:0]
    for ax in axes[:1]:
        for p in failed["grains"]:
            ax.axvline(p, color=YADE, ls="--", lw=0.8)
            ax.text(p, ax.get_ylim()[1] * 0.5, " YADE failed/timeout", color=YADE, fontsize=8, rotation=90)
    fig.tight_layout()
    return _save(fig, out / "scaling.png")


# ------------------------------------------------------------------ siconos
def siconos(res, out):
    d = _df(res.get("rows"))
    if d.empty:
        return None
    dumped = d[d["source"] == "dumped"]
    probs = list(dict.fromkeys(dumped["problem"]))
    fig, axes = plt.subplots(1, 2, figsize=(16, 6))
    ax = axes[0]
    sty = {"dem2d": ("o", "-"), "dem2d anderson": ("D", "-."), "nsgs_dense": ("s", "--"),
           "nsgs_sbm": ("^", ":"), "lexicolemke": ("*", "")}
    cols = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    handles = []
    for k, p in enumerate(probs):
        g = dumped[dumped["problem"] == p]
        for s, h in g.groupby("solver"):
            if s == "lexicolemke":
                continue
            h = h.sort_values("tolerance")
            m, ls = sty[s]
            ok = h[h["reached"].astype(bool)]
            ax.plot(ok["tolerance"], ok["seconds"], marker=m, ls=ls, color=cols[k % len(cols)])
            nr = h[~h["reached"].astype(bool)]
            ax.plot(nr["tolerance"], nr["seconds"], "x", color=cols[k % len(cols)], ms=10, mew=2)
        handles.append(Line2D([], [], color=cols[k % len(cols)], label=p))
    handles += [Line2D([], [], color="k", marker=sty[s][0], ls=sty[s][1], label=s)
                for s in ("dem2d", "dem2d anderson", "nsgs_dense", "nsgs_sbm")]
    handles.append(Line2D([], [], color="k", marker="x", ls="", label="tolerance not reached (budget)"))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.invert_xaxis()
    ax.set_xlabel("shared residual tolerance ||r - P_K(r - u^)|| / max(||q||,||r||,||u||) [-]")
    ax.set_ylabel("solve time to reach it, median [s]")
    ax.set_title("dumped problems: time to reach each tolerance (cold start)")
    ax.legend(handles=handles, fontsize=7)
    ax.grid(alpha=0.3, which="both")
    ax = axes[1]
    t = d[(d["source"] != "dumped")]
    if t.empty:
        ax.text(0.5, 0.5, f"Siconos test problems: {res.get('test_problems')}", ha="center",
                va="center", wrap=True, transform=ax.transAxes)
        ax.set_axis_off()
    else:
        names = list(dict.fromkeys(t["problem"]))
        tol = t["tolerance"].dropna().min()
        ax.axhspan(tol, 10, color=FAIL, alpha=0.5, label=f"above the requested {tol:g}: not solved")
        for j, s in enumerate(("dem2d", "dem2d anderson", "nsgs_dense", "nsgs_sbm", "lexicolemke")):
            h = t[(t["solver"] == s) & ((t["tolerance"] == tol) | (s == "lexicolemke"))]
            xs = [names.index(p) + (j - 2) * 0.15 for p in h["problem"]]
            ax.scatter(xs, h["shared_residual"].clip(lower=1e-18), marker=sty[s][0], s=40, label=s)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels([n.replace(".dat", "").replace("FrictionContactProblem", "FCP")
                            .replace("fc2d_granularflowonwall_", "gfow_") for n in names],
                           rotation=40, ha="right", fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel("shared residual of the answer [-]")
        ax.set_title(f"Siconos's own 2D test problems, requested tolerance {tol:g}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both", axis="y")
    fig.tight_layout()
    return _save(fig, out / "siconos_peer.png")


def all_charts(results, out, log):
    figs = {}
    jobs = (("truth", lambda: truth(results["truth"], out)),
            ("work_precision", lambda: work_precision(results["work_precision"], out, results.get("truth"))),
            ("stability", lambda: stability(results["stability"], out)),
            ("jam", lambda: jam(results["jam"], out)),
            ("kernel", lambda: kernel(results["kernel"], out)),
            ("scaling", lambda: scaling(results["scaling"], out)),
            ("siconos", lambda: siconos(results["siconos"], out)))
    for name, fn in jobs:
        if name not in results:
            continue
        try:
            figs[name] = fn()
        except Exception as e:  # a chart must not lose the numbers
            import traceback
            log(f"chart {name} failed: {e}\n{traceback.format_exc()}")
    return figs
