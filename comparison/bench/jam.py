"""The jam: piston force against the Gauss-Seidel iteration cap, on fixed local problems.

Runs of the scene with different caps leave different trajectories (grains break at
different steps), so the cap is varied on the same problem: the local problems of
oedometer32's default run are dumped (`dem2d run --dump-problem`) and solved by
`dem2d local-solve` with a tolerance it cannot reach (1e-12), so that each solve runs
exactly `cap` sweeps; the piston force is the normal impulse of the piston contacts
(the dump's sidecar names them) over dt.

- The first jam: the first scanned step whose piston force still grows >= 2x per decade
  of sweeps at the largest scan cap while the piston keeps penetrating the packing
  (u_n < -0.1 % of the piston speed): Gauss-Seidel is far from any solution there.
  Steps before it converge, however slowly (a cap-independent force once enough sweeps
  are allowed).
- Beside it: step 43 (t = 0.43 ms), the step the piston meets the packing and dem2d's jam
  detector's first flag: an impact, solvable (the force converges with the cap).
- The pressure twin's steps 50 (0.5 ms, the ramp) and 800 (8 ms, 0.8 MPa): the answer
  stops depending on the cap once the solve converges.

The Gauss-Seidel rows' `residual` is Siconos's measure (fc2d.residual, ||r|| in the
scale, as local-solve reports it). Each case is also solved exactly, by Siconos's
pivoting solver fc2d_lexicolemke on the same problem (up to EXACT_MAX contacts), judged
by dem2d's acceptance residual as defined on the dumped problem (fc2d.dem2d_residual): the
growth with the cap says Gauss-Seidel has not converged, not that no solution exists
(on the plain Gauss-Seidel trajectory, step 2500: Lemke's answer has residual 1.2e-6 and
a piston force of 1.2e5 N, against 2.9e3 N after 10^4 sweeps: the packing nearly locks,
and the rigid answer carries forces ~10^3 times the weight).
"""
import json
import math

import numpy as np

from . import fc2d, localsolve, siconos_peer
from .config import SCENES

DT = 1e-5              # both scenes' default dt: the dumped steps' impulses are over DT
TOL = 1e-12
SPEED = 0.5            # m/s, oedometer32's piston
GROWTH = 2.0
PENETRATING = 1e-3     # of SPEED
EXACT_MAX = 400        # contacts: Lemke (dense pivoting) took 8.7 s at 314
EXACT_TOL = 1e-4       # dem2d's default tolerance: an answer below it is a solution


def _solve(path, meta, prob, cap, rfile):
    sel = [k for k, (i, j) in enumerate(meta["pairs"]) if j == -4]
    r = localsolve.solve(path, tolerance=TOL, max_iterations=cap, out=rfile, timeout=3600)
    rr = r["r"]
    u = prob.W @ rr + prob.q
    w = meta["impulse_scale_w_ref"]
    return {"piston_force_N": float(rr[0::2][sel].sum() / w / DT) if sel else 0.0,
            "piston_un_min_mps": float(u[0::2][sel].min()) if sel else math.nan,
            "min_un_mps": float(u[0::2].min()), "residual": fc2d.residual(prob, rr),
            "sweeps": r.get("sweeps"), "seconds": r.get("seconds"),
            "contacts": prob.contacts, "piston_contacts": len(sel)}


def _exact(prob, meta, scene, step, what):
    """Siconos fc2d_lexicolemke on the problem: piston force and dem2d's residual."""
    row = {"scene": scene, "step": step, "time_s": step * DT, "case": what,
           "contacts": prob.contacts, "solver": "siconos fc2d_lexicolemke"}
    why = siconos_peer.available()
    if why is None and prob.contacts > EXACT_MAX:
        why = f"{prob.contacts} contacts > {EXACT_MAX} (dense pivoting)"
    if why is not None:
        return {**row, "note": why}
    res = siconos_peer.siconos_solve("lexicolemke", prob, None, 1e-10, 0)
    r = np.asarray(res["r"])
    u = prob.W @ r + prob.q
    sel = [k for k, (i, j) in enumerate(meta["pairs"]) if j == -4]
    w = meta["impulse_scale_w_ref"]
    resid = fc2d.dem2d_residual(prob, r)
    return {**row, "info": res["info"], "seconds": res["seconds"], "residual": resid,
            "solution": bool(math.isfinite(resid) and resid <= EXACT_TOL),
            "piston_force_N": float(r[0::2][sel].sum() / w / DT) if sel else 0.0,
            "piston_un_min_mps": float(u[0::2][sel].min()) if sel else math.nan, "note": ""}


def _load(path):
    return fc2d.read(path), json.loads(open(str(path) + ".json").read())


def run(ctx):
    mode = ctx.plan.mode
    base = ctx.runs_dir("jam")
    rfile = base / "r.csv"
    scan = list(range(1000, 4001, 100)) if mode == "full" else [1500, 2000, 2500]
    scan_caps = (1000, 10000, 100000) if mode == "full" else (1000, 10000)
    w = SCENES["velocity"]
    dur = (max(scan) + 1) * DT
    vel = localsolve.dump(w.path, [f"duration={dur!r}", "snapshot_times=[]"], [43] + scan,
                          base / "velocity")
    rows, scan_rows = [], []
    jam_step = None
    for s in scan:
        if s not in vel:
            continue
        prob, meta = _load(vel[s])
        if not any(j == -4 for _, j in meta["pairs"]):
            continue
        res = [_solve(vel[s], meta, prob, c, rfile) for c in scan_caps]
        growth = res[-1]["piston_force_N"] / max(res[-2]["piston_force_N"], 1e-30)
        jammed = growth >= GROWTH and res[-1]["piston_un_min_mps"] < -PENETRATING * SPEED
        for c, r in zip(scan_caps, res):
            scan_rows.append({"step": s, "time_s": s * DT, "cap": c, **r,
                              "growth_last_decade": growth, "jammed": jammed})
        if jammed:
            jam_step = s
            break
    ctx.log(f"jam: first jammed step of the scan: {jam_step}")
    wp = SCENES["pressure"]
    pre = localsolve.dump(wp.path, [f"duration={801 * DT!r}", "snapshot_times=[]"], [50, 800],
                          base / "pressure")
    cases = [("velocity", 43, vel.get(43), "impact (jam detector's first flag)")]
    if jam_step is not None:
        cases.append(("velocity", jam_step, vel[jam_step], "first jam"))
    cases += [("pressure", s, p, "pressure twin") for s, p in sorted(pre.items())]
    caps = sorted(set(ctx.plan.jam_caps))
    exact = []
    for scene, step, path, what in cases:
        if path is None:
            continue
        prob, meta = _load(path)
        for c in caps:
            rows.append({"scene": scene, "step": step, "time_s": step * DT, "case": what,
                         "cap": c, **_solve(path, meta, prob, c, rfile)})
        exact.append(_exact(prob, meta, scene, step, what))
        e = exact[-1]
        ctx.log(f"jam: {scene} step {step} exact: " + (
            e["note"] or f"residual {e['residual']:.3g}, piston force {e['piston_force_N']:.4g} N"))
    summary = {"first_jam_step": jam_step, "first_jam_time_s": jam_step * DT if jam_step else None,
               "scan_steps": scan, "scan_caps": list(scan_caps)}
    for r in rows:
        if r["cap"] in (100, 1000, 10000, 100000):
            summary[f"{r['scene']} step {r['step']} cap {r['cap']} N"] = r["piston_force_N"]
    for e in exact:
        if not e["note"]:
            summary[f"{e['scene']} step {e['step']} exact N"] = e["piston_force_N"]
            summary[f"{e['scene']} step {e['step']} exact residual"] = e["residual"]
    ctx.log("jam: " + "; ".join(f"{k} = {v:.4g}" for k, v in summary.items()
                                if isinstance(v, float) and " N" in k))
    return {"rows": rows, "scan": scan_rows, "exact": exact, "summary": summary,
            "csv": str(ctx.csv(rows, "jam")), "scan_csv": str(ctx.csv(scan_rows, "jam_scan")),
            "exact_csv": str(ctx.csv(exact, "jam_exact"))}
