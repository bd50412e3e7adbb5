"""Every statistic of one run folder, as tidy tables (one row per snapshot, bin, break…).

`of_run(path)` -> dict of DataFrames:
  snapshots     one row per snapshot: forces (α, β), networks, grading (D, Hardin), solid
                fractions, mean coordination;
  force_hist    P(f/<f>) per snapshot, normal (n) and tangential (t), on forces.BINS;
  force_samples x = f/<f> of every grain-grain contact per snapshot and component (the
                page pools them over a run's loaded snapshots: forces.pooled);
  orientation   2π E(θ) per snapshot for all / strong / weak contacts;
  grading       F(d) per snapshot on a common logarithmic grid of d;
  breaks        one row per breakage (modes.breaks);
  curves        per history row: floor ratio, K0, Janssen's ratio, the sample's solid fraction;
  contribution  REV stress and area shares per size class and generation, per snapshot;
  summary       one row: the run's scalars (modes and vault summaries, status).
`write(tables, out)` writes them as out/<name>.csv.
"""
from pathlib import Path

import numpy as np
import pandas as pd

from . import compaction, contribution, forces, grading, modes, networks, snapshot, vault

D_GRID = np.logspace(np.log10(2e-4), np.log10(3e-2), 60)


def of_run(path):
    rd = snapshot.load(path)
    return of_data(rd)


def of_data(rd):
    snaps, hist, orient, grad, contrib, samples = [], [], [], [], [], []
    centres = 0.5 * (forces.BINS[1:] + forces.BINS[:-1])
    th = 0.5 * (networks.ORIENT_BINS[1:] + networks.ORIENT_BINS[:-1])
    for s in rd.snaps:
        row = {"snapshot": s.requested, "time": s.time, "displacement": s.displacement,
               "piston_y": s.piston_y, "mean_coordination": modes.mean_coordination(s)}
        row.update(forces.of_snap(s))
        row.update(networks.of_snap(s))
        row.update(grading.of_snap(s, rd.initial, rd.min_radius))
        row.update(compaction.of_snap(s, rd))
        snaps.append(row)
        gc = s.grain_contacts
        for k, col in (("n", "fn"), ("t", "ft")):
            samples.append(pd.DataFrame({"snapshot": s.requested, "component": k,
                                         "x": forces.normalised(gc[col])}))
        for k, h in forces.histograms_of_snap(s).items():
            hist.append(pd.DataFrame({"snapshot": s.requested, "component": k, "x": centres,
                                      "density": h}))
        for name, strong in (("all", None), ("strong", True), ("weak", False)):
            orient.append(pd.DataFrame({"snapshot": s.requested, "network": name,
                                        "theta": th,
                                        "E2pi": networks.orientation_histogram(s, strong)}))
        grad.append(pd.DataFrame({"snapshot": s.requested, "d": D_GRID,
                                  "F": grading.curve(2 * s.grains["radius"], D_GRID)}))
        cs = contribution.of_snap(s, rd)
        cs.insert(0, "snapshot", s.requested)
        contrib.append(cs)
    b = modes.breaks(rd)
    cv = vault.curves(rd)
    cv["solid_fraction"] = compaction.sample_curve(rd)["solid_fraction"].to_numpy()
    summ = {"run": str(rd.path), "engine": rd.engine, "status": rd.run.status,
            "wall_seconds": rd.run.meta.get("wall_seconds")}
    summ.update(modes.summary(rd, b))
    summ.update(vault.summary(rd, cv))
    cat = lambda xs: pd.concat(xs, ignore_index=True) if xs else pd.DataFrame()
    return {"snapshots": pd.DataFrame(snaps), "force_hist": cat(hist),
            "force_samples": cat(samples), "orientation":
            cat(orient), "grading": cat(grad), "breaks": b, "curves": cv,
            "contribution": cat(contrib), "summary": pd.DataFrame([summ])}


def write(tables, out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for k, df in tables.items():
        p = out / f"{k}.csv"
        df.to_csv(p, index=False)
        paths.append(p)
    return paths
