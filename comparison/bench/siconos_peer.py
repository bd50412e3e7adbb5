"""Siconos as a peer: the same local problems solved by Siconos 4.4 and by dem2d.

Problems: local problems dumped by `dem2d run --dump-problem` from the pressure twin (two
steps of the ramp), from oedometer32 at the piston's impact (step 43, the jam detector's
first flag: slow, solvable) and from the packing of `plan.sic_pack` grains; plus Siconos's own 2D
test problems when SICONOS_FC2D_DATA names a folder holding them (fc2d_*.dat,
FrictionContactProblem*.dat, FC2D_SliderCrank*.dat from siconos/siconos
numerics/src/FrictionContact/test/data; not in the Debian package, never committed).

Solvers: dem2d local-solve (Gauss-Seidel with the bipotential, cold start), plain and with
the stepper's default Anderson acceleration ("dem2d anderson"), Siconos
fc2d_nsgs_dense on the dense W (up to `plan.sic_dense_max` contacts: its cost per sweep
grows as the square of the size), fc2d_nsgs_sbm on W in sparse block storage (every
problem; the only one that fits the 10^4 packing), fc2d_lexicolemke (up to LEMKE_MAX
contacts). Each iterative solver's sweep cap is what `plan.sic_budget` seconds allow,
from a timed 20-sweep solve of the same problem. Siconos's NSGS starts from r = 0 (no warm start), as
local-solve does. Every answer is judged by the one residual of fc2d.residual, computed
here in Python; the time to reach a tolerance T is that of the first solve (with the
solver's own tolerance T, then T/10) whose shared residual is <= T, median of
`repeats` timings of that solve. Compared: residuals, and macroscopic quantities (total
normal impulse on the piston and on the floor for dumped problems, the total normal
impulse for the others), never raw reactions (not unique in hyperstatic packings).
"""
import json
import math
import os
import statistics
import time
from pathlib import Path

import numpy as np

from . import fc2d, localsolve, packings
from .config import DEFAULT_ANDERSON, SCENES

ENV = "SICONOS_FC2D_DATA"
# dem2d's local-solve variants: plain Gauss-Seidel (the paper's) and with the default
# Anderson memory of the stepper (scenes/schema.toml engine.reference.anderson_memory).
DEM2D = {"dem2d": None, "dem2d anderson": DEFAULT_ANDERSON}
LEMKE_MAX = 100
BUDGET_S = 60.0          # local-solve's process timeout is derived from it
PATTERNS = ("fc2d_*.dat", "FrictionContactProblem*.dat", "FC2D_SliderCrank*.dat")


def available():
    try:
        import siconos.numerics  # noqa: F401
        return None
    except ImportError as e:
        return f"python3-siconos is not installed ({e})"


def test_problems():
    """(folder, files) of Siconos's own test problems, or (None, why not)."""
    d = os.environ.get(ENV)
    if not d:
        return None, f"not available: set {ENV} to a folder with Siconos's fc2d test problems"
    files = sorted({f for pat in PATTERNS for f in Path(d).glob(pat)})
    if not files:
        return None, f"not available: {ENV}={d} holds no fc2d_*.dat / FrictionContactProblem*.dat"
    return Path(d), files


def _macro(prob, r, meta):
    rn = np.asarray(r)[0::2]
    out = {"total_normal": float(np.sum(rn))}
    if meta:
        w = meta["impulse_scale_w_ref"]
        pairs = meta["pairs"]
        out["total_normal_Ns"] = float(np.sum(rn)) / w
        for name, wid in (("piston", -4), ("floor", -1)):
            sel = [k for k, (i, j) in enumerate(pairs) if j == wid]
            out[f"{name}_normal_Ns"] = float(np.sum(rn[sel])) / w if sel else 0.0
    return out


def siconos_solve(kind, prob, sic_sbm, tol, max_iter):
    import siconos.numerics as sn
    n = 2 * prob.contacts
    r, u = np.zeros(n), np.zeros(n)
    if kind == "lexicolemke":
        so = sn.SolverOptions(sn.SICONOS_FRICTION_2D_LEMKE)
        so.dparam[sn.SICONOS_DPARAM_TOL] = tol
        P = sn.FrictionContactProblem(2, prob.dense(), prob.q, prob.mu)
        t = time.perf_counter()
        info = sn.fc2d_lexicolemke(P, r, u, so)
    else:
        so = sn.SolverOptions(sn.SICONOS_FRICTION_2D_NSGS)
        so.dparam[sn.SICONOS_DPARAM_TOL] = tol
        so.iparam[sn.SICONOS_IPARAM_MAX_ITER] = int(max_iter)
        if kind == "nsgs_dense":
            P = sn.FrictionContactProblem(2, prob.dense(), prob.q, prob.mu)
            t = time.perf_counter()
            info = sn.fc2d_nsgs_dense(P, r, u, so)
        else:
            t = time.perf_counter()
            info = sn.fc2d_nsgs_sbm(sic_sbm, r, u, so)
    sec = time.perf_counter() - t
    return {"seconds": sec, "r": r, "info": int(info),
            "iterations": int(so.iparam[sn.SICONOS_IPARAM_ITER_DONE]),
            "own_error": float(so.dparam[sn.SICONOS_DPARAM_RESIDU])}


def _dem2d_solve(path, tol, max_iter, rfile, anderson=None):
    r = localsolve.solve(path, tolerance=tol, max_iterations=int(max_iter), out=rfile,
                         timeout=BUDGET_S * 10 + 60, anderson=anderson)
    return {"seconds": r.get("seconds", math.nan), "r": r.get("r"), "info": r["returncode"],
            "iterations": r.get("sweeps"), "own_error": r.get("residual", math.nan)}


def _solver_call(solver, path, prob, sic_sbm, tol, cap, rfile):
    if solver in DEM2D:
        return _dem2d_solve(path, tol, cap, rfile, DEM2D[solver])
    return siconos_solve(solver, prob, sic_sbm, tol, cap)


def _calibrated_cap(solver, path, prob, sic_sbm, rfile, budget):
    """The sweep cap that `budget` seconds allow, from a timed 20-sweep solve."""
    if solver == "lexicolemke":
        return 0
    probe = _solver_call(solver, path, prob, sic_sbm, 1e-300 if solver in DEM2D else 1e-14,
                         20, rfile)
    per_sweep = max(probe["seconds"], 1e-7) / max(1, probe["iterations"] or 20)
    return int(max(50, min(200000, budget / per_sweep)))


def solve_problem(name, path, prob, meta, tols, repeats, sbm_path, rfile, log, budget=2.0,
                  dense_max=700):
    """Rows, one per solver and tolerance."""
    import siconos.numerics as sn
    sic_sbm = sn.frictionContact_new_from_filename(str(sbm_path))
    solvers = list(DEM2D)
    if prob.contacts <= dense_max:
        solvers.append("nsgs_dense")
    solvers.append("nsgs_sbm")
    if prob.contacts <= LEMKE_MAX:
        solvers.append("lexicolemke")
    rows = []
    for solver in solvers:
        cap = _calibrated_cap(solver, path, prob, sic_sbm, rfile, budget)
        for tol in (tols if solver != "lexicolemke" else [min(tols)]):
            reached, tries = None, []
            for own in (tol, tol / 10):
                res = _solver_call(solver, path, prob, sic_sbm, own, cap, rfile)
                res["shared"] = fc2d.residual(prob, res["r"]) if res["r"] is not None else math.nan
                res["own_tol"] = own
                tries.append(res)
                if res["shared"] <= tol:
                    reached = res
                    break
                if solver == "lexicolemke" or (res["iterations"] or 0) >= cap:
                    break
            best = reached or min(tries, key=lambda x: x["shared"] if x["shared"] == x["shared"]
                                  else math.inf)
            times = [best["seconds"]]
            for _ in range(repeats - 1):
                if best["seconds"] > budget / 4:
                    break
                times.append(_solver_call(solver, path, prob, sic_sbm, best["own_tol"], cap,
                                          rfile)["seconds"])
            row = {"problem": name, "contacts": prob.contacts, "solver": solver,
                   "tolerance": tol if solver != "lexicolemke" else math.nan,
                   "own_tolerance_used": best["own_tol"], "reached": reached is not None,
                   "seconds": statistics.median(times), "timings": len(times),
                   "iterations": best["iterations"], "sweep_cap": cap,
                   "hit_cap": bool(cap and (best["iterations"] or 0) >= cap),
                   "own_error": best["own_error"], "shared_residual": best["shared"],
                   "info": best["info"], **_macro(prob, best["r"], meta)}
            rows.append(row)
    log(f"  siconos peer {name}: {prob.contacts} contacts, "
        + ", ".join(f"{r['solver']}@{r['tolerance']:g}: {r['shared_residual']:.2g} in {r['seconds']:.3g} s"
                    for r in rows if r["tolerance"] == min(tols)))
    return rows


def _dumped(ctx):
    """(name, path, meta) of the problems dumped from the study scenes and a packing."""
    base = ctx.runs_dir("siconos", "dumps")
    out = []
    w = SCENES["pressure"]
    got = localsolve.dump(w.path, w.sets(), [20, 50], base / "pressure")
    for s, p in got.items():
        out.append((f"oedometer32_pressure step {s} (t = {s * 1e-5 * 1e3:.2f} ms)", p))
    w = SCENES["velocity"]
    got = localsolve.dump(w.path, w.sets(["engine.reference.jam_window=0"]), [43], base / "velocity")
    for s, p in got.items():
        out.append((f"oedometer32 step {s} (piston impact, t = 0.43 ms)", p))
    n = ctx.plan.sic_pack
    scene, _, _ = packings.get(n, ctx.out / "packings", ctx.log)
    got = localsolve.dump(scene, ["duration=3e-5", "output_interval=1e-5"], [3], base / f"pack{n}")
    for s, p in got.items():
        out.append((f"pack{n} step {s}", p))
    return [(name, p, json.loads(Path(str(p) + ".json").read_text())) for name, p in out]


def run(ctx):
    why = available()
    if why:
        ctx.log(f"siconos peer skipped: {why}")
        return {"skipped": why}
    rows = []
    tols = list(ctx.plan.sic_tols)
    work = ctx.runs_dir("siconos", "sbm")
    for name, path, meta in _dumped(ctx):
        prob = fc2d.read(path)
        rows += [{"source": "dumped", **r} for r in
                 solve_problem(name, path, prob, meta, tols, ctx.plan.repeats, path,
                               work / (Path(path).name + ".r.csv"), ctx.log,
                               ctx.plan.sic_budget, ctx.plan.sic_dense_max)]
    folder, files = test_problems()
    tests_note = None
    if folder is None:
        tests_note = files
        ctx.log(f"siconos test problems: {files}")
    else:
        for f in files:
            prob = fc2d.read(f)
            if prob.contacts > ctx.plan.sic_test_max:
                ctx.log(f"  siconos peer {f.name}: {prob.contacts} contacts, left to the full mode")
                continue
            sbm = work / f.name
            fc2d.write(sbm, prob, storage=1)
            rows += [{"source": "siconos test data", **r} for r in
                     solve_problem(f.name, f, prob, None, [1e-4, 1e-6], ctx.plan.repeats, sbm,
                                   work / (f.name + ".r.csv"), ctx.log, ctx.plan.sic_budget,
                                   ctx.plan.sic_dense_max)]
    ratios = []
    for name in dict.fromkeys(r["problem"] for r in rows):
        for tol in sorted({r["tolerance"] for r in rows if r["problem"] == name
                           and r["tolerance"] == r["tolerance"]}):
            for variant, s in ((v, s) for v in DEM2D for s in ("nsgs_dense", "nsgs_sbm")):
                d = next((r for r in rows if r["problem"] == name and r["solver"] == variant
                          and r["tolerance"] == tol), None)
                o = next((r for r in rows if r["problem"] == name and r["solver"] == s
                          and r["tolerance"] == tol), None)
                if d and o:
                    both = d["reached"] and o["reached"]
                    rel = {}
                    for q in ("piston_normal_Ns", "floor_normal_Ns", "total_normal"):
                        if q in d and q in o:
                            den = max(abs(d[q]), abs(o[q]))
                            rel[f"rel_diff_{q}"] = abs(d[q] - o[q]) / den if den > 0 else 0.0
                    ratios.append({"problem": name, "tolerance": tol, "dem2d": variant, "peer": s,
                                   "dem2d_s": d["seconds"], "peer_s": o["seconds"],
                                   "peer_over_dem2d": o["seconds"] / d["seconds"]
                                   if both and d["seconds"] > 0 else math.nan,
                                   "dem2d_reached": d["reached"], "peer_reached": o["reached"],
                                   "dem2d_residual": d["shared_residual"],
                                   "peer_residual": o["shared_residual"], **rel})
    return {"rows": rows, "ratios": ratios, "test_problems": tests_note or str(folder),
            "csv": str(ctx.csv(rows, "siconos_peer")),
            "ratios_csv": str(ctx.csv(ratios, "siconos_peer_ratios"))}
