"""bench/index.html: one self-contained page (figures embedded), readable offline.

It links the CSVs beside it (bench/*.csv) by relative paths; the main report can link
or embed it. Tables are drawn from the same part results as the charts and summary.json.
"""
import html
import math
from pathlib import Path

from ..report.html import img, page, table

def _v(x, fmt="{:.3g}", unit=""):
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        if isinstance(x, float) and not math.isfinite(x):
            return "—"
        return fmt.format(x) + unit
    return html.escape(str(x))


def _pct(x):
    return _v(None if x is None else 100 * x, "{:.3g}", " %")


def _table(head, rows, left=(0,)):
    """A number table (report/html.py): a cell is its HTML, or (class, HTML) for a marked one."""
    return table([html.escape(h) for h in head], rows, left=left)


def _img(path, alt):
    return "<p>" + img(Path(path).read_bytes() if path and Path(path).is_file() else None,
                       alt) + "</p>"


def _csv(name):
    return f"<a href='{name}.csv'>{name}.csv</a>"


def _figs(figs, key):
    f = figs.get(key)
    return f if isinstance(f, list) else ([f] if f else [])


def _verdict(met):
    if met is None:
        return ("bad", "no result")
    return ("good", "met") if met else ("bad", "missed")


def _targets(tg):
    h = ["<h2>The issues' speed targets (default oedometer32, whole run)</h2>",
         "<p>Each engine runs <code>scenes/oedometer32.toml</code> as <code>make run</code> does; "
         "median of the repeated runs (the engine's own <code>wall_seconds</code>).</p>"]
    rows = []
    for r in tg["rows"]:
        share = r["unit"] == ""
        m = _pct(r["measured"]) if share else _v(r["measured"], "{:.3g}", " s")
        lim = _pct(r["limit"]) if share else _v(r["limit"], "{:.3g}", " s")
        rows.append([html.escape(f"{r['engine']} {r['quantity']}"), f"&lt; {lim}", m,
                     html.escape(r["status"]), _v(r["runs"]), html.escape(r["issue"]),
                     _verdict(r["met"])])
    h.append(_table(["target", "limit", "measured (median)", "status", "runs", "issue", "verdict"],
                    rows))
    if tg.get("reference_solves"):
        h.append("<p>Where the reference's time goes: Gauss–Seidel work by how each step's "
                 "solve ended (the stall detector stops a solve whose residual stagnates while "
                 "its impulses keep growing — a jammed packing under the imposed piston "
                 "velocity, whose rigid answer, if any, carries huge forces; the cap stops slow "
                 "solves).</p>")
        rows = [[html.escape(r["ending"]), _v(r["steps"], "{:.0f}"), _v(r["sweeps_per_step"], "{:.0f}"),
                 _v(r["contact_sweeps"], "{:.3g}"), _pct(r["contact_sweep_share"]),
                 _v(r["solve_s"], "{:.3g}", " s"), _pct(r["solve_share"])]
                for r in tg["reference_solves"]]
        h.append(_table(["solve ended", "steps", "sweeps/step", "contact sweeps", "share",
                         "solve time", "share"], rows))
    if tg.get("reference_phases"):
        h.append("<p>The reference's wall time by phase of a step (<code>run.json</code> "
                 "<code>timing.phases_seconds</code>, last run): setup (scene, world), contact "
                 "detection, the solve (free and local velocities, Gauss–Seidel, then Newton, "
                 "Lemke and the certificate where a step needs them; the Newton stage's part "
                 "on its own row), integration, the grains' stresses and their window, "
                 "Coulomb–Mohr and the fragments, output rows and snapshots, and the rest of "
                 "the loop.</p>")
        rows = [[html.escape(r["phase"]), _v(r["seconds"], "{:.3g}", " s"), _pct(r["share"])]
                for r in tg["reference_phases"]]
        h.append(_table(["phase", "wall time", "share of the run"], rows))
    y = tg.get("yade") or {}
    if y:
        h.append(f"<p>YADE: {_v(y.get('steps'), '{:.0f}')} steps, "
                 f"{_v(y.get('breakage_checks'), '{:.0f}')} breakage "
                 f"checks, hook {_v(y.get('hook_cpu_s'), '{:.3g}', ' s')} of "
                 f"{_v(y.get('loop_cpu_s'), '{:.3g}', ' s')} loop CPU (last run).</p>")
    h.append(f"<p class='note'>Data: {_csv('targets')}, {_csv('targets_reference_solves')}, "
             f"{_csv('targets_reference_phases')}.</p>")
    return h


def write(path, results, summ, machine, figs):
    h = []
    v = machine.get("versions", {})
    h.append(f"<p class='note'>Mode <b>{html.escape(str(summ.get('mode')))}</b>, "
             f"{html.escape(str(machine.get('date')))}, host {html.escape(str(machine.get('host')))}: "
             f"{html.escape(str(machine.get('cpu')))}, {machine.get('cpus')} CPUs, "
             f"{machine.get('memory_gb')} GB, {html.escape(str(machine.get('os')))}. "
             f"Load average (1, 5, 15 min) at start {machine.get('load_at_start')}, at end "
             f"{machine.get('load_at_end')} (the machine is shared: every ratio below is between "
             f"runs of this same bench, repeated runs interleaved). Bench wall time "
             f"{_v(machine.get('wall_seconds'), '{:.0f}', ' s')}. Versions: "
             + ", ".join(f"{html.escape(k)} {html.escape(str(x))}" for k, x in v.items()
                         if x and not k.startswith("deb:"))
             + ". Everything below is in <code>machine.json</code>, <code>summary.json</code> "
               "and the CSVs named under each chart.</p>")

    tg = results.get("targets")
    if tg:
        h.extend(_targets(tg))

    t = results.get("truth")
    if t:
        h.append("<h2>Truth</h2>")
        h.append("<p>The reference solver refined: dt halved from 1e-5 s to 7.8e-8 s, Gauss–Seidel "
                 "tolerance 1e-4 → 1e-5 (→ 1e-6 at the finest dt in full mode). The truth is the "
                 "finest run; the error of each run against it and the change when dt is halved "
                 "are below. The work-precision runs simulate the same window (just past the "
                 "truth's first breakage).</p>")
        rows = []
        for k, s in t["scenes"].items():
            rows.append([k, _v(s["dt"]), _v(s["tolerance"]), _v(s["duration"] * 1e3, "{:.3g}", " ms"),
                         _v(s["t_break_s"] * 1e3 if s["t_break_s"] else None, "{:.5g}", " ms"),
                         _v(s["d_break_m"] * 1e3 if s["d_break_m"] else None, "{:.5g}", " mm"),
                         _pct(s["change_last_halving"]["error"]), _pct(s.get("uncertainty")),
                         "yes" if s["stopped_moving"] else "<b>no</b>"])
        h.append(_table(["scene", "truth dt [s]", "tolerance", "window", "first breakage t",
                         "first breakage d", "change on the last halving", "uncertainty",
                         "stopped moving (< 1 %)"], rows))
        for f in _figs(figs, "truth"):
            h.append(_img(f, "truth refinement"))
        h.append(f"<p class='note'>Data: {_csv('truth')}.</p>")

    w = results.get("work_precision")
    if w:
        h.append("<h2>Work–precision</h2>")
        h.append("<p>Error = the largest of: rel. L2 of piston stress against piston displacement "
                 "(comparison/metrics.rel_l2 on comparison/align's common grid) up to the truth's "
                 "first breakage (and first jam), and the relative errors of the first-breakage "
                 "displacement and time. Filled markers: the run completed (status ok, or "
                 "not_converged: the reference flags steps that reached the cap); hollow with an "
                 "arrow: no breakage in the window, so the error is only a lower bound; crosses "
                 "in the red band: blown up. Wall time: median of the repeated runs, the "
                 "engine's own <code>wall_seconds</code> (YADE's ~1.2 s import and the "
                 "process start are not in it; <code>proc_wall_s</code> in the CSV has them).</p>")
        for f in _figs(figs, "work_precision"):
            h.append(_img(f, "work-precision"))
        for key, s in w["scenes"].items():
            h.append(f"<h3>{html.escape(key)}: cheapest setting per error level</h3>")
            rows = [[html.escape(r["group"]), _pct(r["level"]), html.escape(r["setting"]),
                     _v(r["wall_s"], "{:.3g}", " s"), _pct(r["error"]), html.escape(str(r["status"])),
                     _pct(r["best_error"])] for r in s["cheapest"]]
            h.append(_table(["engine / law", "error ≤", "cheapest setting", "wall (median)",
                             "its error", "status", "best error reached"], rows, left=(0, 2)))
            rows = [[_pct(r["level"]), _v(r["reference_s"], "{:.3g}", " s"),
                     _v(r["yade_s"], "{:.3g}", " s"), _v(r["yade_over_reference"], "{:.3g}", "×")]
                    for r in s["ratios"] if r["kind"] == "table level"]
            h.append("<p>Speed ratio at equal error (least wall time at which each engine's "
                     "points reach the level):</p>")
            h.append(_table(["error ≤", "reference", "YADE", "YADE / reference"], rows))
        h.append(f"<p class='note'>Data: {_csv('work_precision')} (every point, each run's "
                 f"status, wall min/median/max, process wall, errors), "
                 f"{_csv('work_precision_cheapest')}, {_csv('work_precision_ratios')}.</p>")

    st = results.get("stability")
    if st:
        h.append("<h2>Stability where methods fail</h2>")
        rows = [[html.escape(r["scene"]), html.escape(r["law"]), _v(r["duration_s"] * 1e3, "{:.3g}", " ms"),
                 _v(r["last_stable"]), _v(r["first_unstable"]),
                 html.escape((r["message"] or "")[:110])] for r in st["yade"]["thresholds"]]
        h.append("<p>YADE: time step dt = dt_safety × the critical step (yade_scripts); "
                 "blown up = status <code>unstable</code> from the engine's own detector.</p>")
        h.append(_table(["scene", "law", "window", "last stable dt_safety",
                         "first blown up", "detector's message"], rows, left=(0, 1, 5)))
        for f in _figs(figs, "stability"):
            h.append(_img(f, "stability"))
        rows = [[_v(L), _v(x["last_converging"]), _v(x["first_diverging"]), _v(x["best_residual"])]
                for L, x in st["gamma"]["thresholds"].items()]
        h.append("<p>Reference, γ (× 1/W_nn): a local problem solved with a fixed number of "
                 "sweeps; diverging = a residual more than 1000× the best one.</p>")
        h.append(_table(["local iterations", "last converging γ", "first diverging γ",
                         "best residual"], rows))
        rows = [[_v(r["gamma"]), _v(r["local_iterations"]), html.escape(r["status"]),
                 _pct(r["not_converged_fraction"]), _v(r["sweeps_per_step"], "{:.0f}"),
                 _pct(r["error"])] for r in st["gamma"]["rows"]]
        h.append(_table(["γ", "local it.", "status", "steps not converged", "sweeps/step",
                         "error"], rows))
        rows = [[_v(r["max_iterations"]), html.escape(r["status"]), _pct(r["not_converged_fraction"]),
                 _pct(r["err_l2"]), _pct(r["error"]), _v(r["wall_s"], "{:.3g}", " s")]
                for r in st["cap"]["rows"]]
        h.append("<p>Reference, iteration cap:</p>")
        h.append(_table(["max_iterations", "status", "steps at the cap", "L2 error", "error",
                         "wall"], rows))
        rows = [[_v(r["dt_set"]), html.escape(r["status"]), _v(r["max_penetration_m"], "{:.3g}", " m"),
                 _v(r["t_break_s"] * 1e3 if r["t_break_s"] else None, "{:.4g}", " ms"),
                 _pct(r["err_l2"]), _pct(r["error"]), _v(r["wall_s"], "{:.3g}", " s")]
                for r in st["dt"]["rows"]]
        h.append("<p>Reference, time step (pressure twin over 9.5 ms):</p>")
        h.append(_table(["dt [s]", "status", "largest penetration", "first breakage", "L2 error",
                         "error", "wall"], rows))
        h.append(f"<p class='note'>Data: {_csv('stability_yade_dt_safety')}, "
                 f"{_csv('stability_yade_thresholds')}, {_csv('stability_reference_gamma')}, "
                 f"{_csv('stability_reference_gamma_local')}, {_csv('stability_reference_cap')}, "
                 f"{_csv('stability_reference_dt')}.</p>")

    j = results.get("jam")
    if j:
        h.append("<h2>The jam</h2>")
        s = j["summary"]
        h.append(f"<p>Local problems dumped from oedometer32's default run, solved with exactly "
                 f"N sweeps; first jammed step of the scan ({', '.join(map(str, s['scan_steps'][:3]))}…, "
                 f"caps {s['scan_caps']}): <b>{s.get('first_jam_step')}</b> "
                 f"(t = {_v((s.get('first_jam_time_s') or math.nan) * 1e3, '{:.4g}', ' ms')}).</p>")
        rows = []
        exact = {(e["scene"], e["step"]): e for e in j.get("exact", [])}
        for (sc, step, case) in dict.fromkeys((r["scene"], r["step"], r["case"]) for r in j["rows"]):
            rs = {r["cap"]: r for r in j["rows"] if (r["scene"], r["step"]) == (sc, step)}
            e = exact.get((sc, step), {})
            if e.get("note") or not e:
                ex = html.escape(e.get("note", "not run"))
            else:
                ex = (f"{_v(e['piston_force_N'], '{:.4g}', ' N')} (residual "
                      f"{_v(e['residual'], '{:.2g}')}: {'a solution' if e['solution'] else 'not a solution'})")
            rows.append([html.escape(f"{sc} step {step}: {case}")] +
                        [_v(rs[c]["piston_force_N"], "{:.4g}", " N") if c in rs else "—"
                         for c in (100, 1000, 10000, 100000)] +
                        [_v(rs[max(rs)]["piston_un_min_mps"], "{:.2g}", " m/s"), ex])
        h.append(_table(["problem", "cap 100", "cap 1 000", "cap 10 000", "cap 100 000",
                         "piston u_n at the largest cap", "exact (Siconos Lemke)"], rows))
        h.append("<p>The exact column solves the same problem by pivoting (fc2d_lexicolemke), "
                 "judged by dem2d's residual definition on the dumped problem (tolerance "
                 "1e-4): a force growing with the cap means Gauss–Seidel has not converged, "
                 "and where Lemke finds a solution its force is where the growth is "
                 "heading.</p>")
        for f in _figs(figs, "jam"):
            h.append(_img(f, "jam"))
        h.append(f"<p class='note'>Data: {_csv('jam')}, {_csv('jam_scan')}, {_csv('jam_exact')}.</p>")

    kn = results.get("kernel")
    if kn:
        h.append("<h2>The kernel</h2>")
        h.append("<p>Triangular lattices of equal discs at rest under a 0.1 MPa piston "
                 f"(every contact closed), <code>dem2d bench-step --sweeps {kn.get('sweeps', 50)}</code> with the "
                 "default solver settings; ns per contact per sweep = solve time / (contacts "
                 "× sweeps), median of the repetitions (taken in rounds); memory = the "
                 "process's peak RSS per grain. Lanes: the widest vector instructions the "
                 "coloured sweep used on this processor (AVX-512, AVX2 or scalar; the same "
                 "results with each).</p>")
        rows = [[_v(r["grains"], "{:.0f}"), _v(r.get("contacts"), "{:.0f}"),
                 html.escape(r["variant"]), _v(r.get("ns_per_contact_sweep"), "{:.3g}", " ns"),
                 _v(r.get("ns_min"), "{:.3g}"), _v(r.get("ns_max"), "{:.3g}"),
                 _v(r.get("bytes_per_grain"), "{:.0f}", " B"),
                 html.escape(str(r.get("lanes") or "")) if "coloured" in r["variant"] else "",
                 html.escape(r.get("error", ""))]
                for r in kn["rows"]]
        h.append(_table(["grains", "contacts", "variant", "ns/contact/sweep", "min", "max",
                         "bytes/grain", "lanes", "error"], rows, left=(2,)))
        if kn.get("thread_speedup"):
            h.append("<p>2 threads over 1 (coloured; median over the rounds of each round's ratio): " + ", ".join(
                f"{k} grains {v:.2f}×" for k, v in sorted(kn["thread_speedup"].items(),
                                                          key=lambda kv: int(kv[0]))) + ".</p>")
        for f in _figs(figs, "kernel"):
            h.append(_img(f, "kernel"))
        h.append(f"<p class='note'>Data: {_csv('kernel')}.</p>")

    sc = results.get("scaling")
    if sc:
        h.append("<h2>Scaling</h2>")
        rows = [[_v(r["grains"], "{:.0f}"), _v(r.get("contacts"), "{:.0f}"),
                 _v(r.get("kernel_s_per_step"), "{:.3g}", " s"), _v(r.get("kernel_ns_per_contact_sweep"), "{:.3g}", " ns"),
                 _v(r.get("converged_s_per_step"), "{:.3g}", " s"), _v(r.get("converged_sweeps_per_step"), "{:.0f}"),
                 _v(r.get("peak_rss_mb"), "{:.3g}", " MB"), _v(r.get("yade_s_per_step"), "{:.3g}", " s"),
                 _v(r.get("yade_peak_rss_mb"), "{:.3g}", " MB"), html.escape(str(r.get("yade_status", "not run")))]
                for r in sc["rows"]]
        h.append(_table(["grains", "contacts", "ref. s/step (50 sweeps)", "ns/contact/sweep",
                         "ref. s/step (converged)", "sweeps/step", "ref. peak RSS",
                         "YADE s/step", "YADE peak RSS", "YADE"], rows))
        rows = [[html.escape(k), _v(f["slope"], "{:.3f}"), _v(f["r2"], "{:.4f}"), _v(f["points"])]
                for k, f in sc["fits"].items()]
        h.append(_table(["series, sizes", "exponent", "r²", "sizes"], rows))
        for f in _figs(figs, "scaling"):
            h.append(_img(f, "scaling"))
        h.append(f"<p class='note'>Data: {_csv('scaling')}, {_csv('scaling_fits')}; packings "
                 f"cached in <code>bench/packings/</code>.</p>")

    si = results.get("siconos")
    if si:
        h.append("<h2>Siconos peer</h2>")
        if "rows" not in si:
            h.append(f"<p>{html.escape(str(si.get('skipped')))}</p>")
        else:
            h.append(f"<p>Siconos's test problems: {html.escape(str(si.get('test_problems')))}. "
                     "Every answer is judged by one residual computed in Python "
                     "(comparison/bench/fc2d.py); times are each solver's own solve time, "
                     "cold start.</p>")
            rows = [[html.escape(r["problem"]), _v(r["contacts"]), html.escape(r["solver"]),
                     _v(r["tolerance"]), "yes" if r["reached"] else "<b>no</b>",
                     _v(r["seconds"], "{:.3g}", " s"), _v(r["iterations"]),
                     _v(r["shared_residual"], "{:.2g}"), _v(r["own_error"], "{:.2g}"),
                     _v(r.get("piston_normal_Ns"), "{:.4g}"), _v(r.get("total_normal"), "{:.5g}")]
                    for r in si["rows"]]
            h.append(_table(["problem", "contacts", "solver", "tolerance", "reached", "time",
                             "sweeps", "shared residual", "own error",
                             "piston normal impulse [N s]", "Σ r_n (file units)"], rows,
                            left=(0, 2)))
            rows = [[html.escape(r["problem"]), _v(r["tolerance"]),
                     html.escape(r.get("dem2d", "dem2d")), html.escape(r["peer"]),
                     _v(r["dem2d_s"], "{:.3g}", " s"), _v(r["peer_s"], "{:.3g}", " s"),
                     _v(r["peer_over_dem2d"], "{:.3g}", "×"),
                     _pct(r.get("rel_diff_piston_normal_Ns", r.get("rel_diff_total_normal")))]
                    for r in si["ratios"]]
            h.append("<p>Time ratios (both reached the tolerance) and the relative difference of "
                     "the macroscopic quantity (piston normal impulse for dumped problems, "
                     "Σ r_n otherwise):</p>")
            h.append(_table(["problem", "tolerance", "dem2d", "peer", "dem2d time", "peer time",
                             "peer / dem2d", "macro difference"], rows, left=(0, 2, 3)))
            for f in _figs(figs, "siconos"):
                h.append(_img(f, "siconos"))
            h.append(f"<p class='note'>Data: {_csv('siconos_peer')}, {_csv('siconos_peer_ratios')}.</p>")
    Path(path).write_text(page("Benchmarks: the speed targets, speed against accuracy, "
                               "stability, scaling, Siconos peer", "", "\n".join(h)))
