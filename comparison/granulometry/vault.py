"""The vault effect: how much of the piston's force reaches the floor, against Janssen.

Curves against the piston displacement (history rows, comparison/quantities.py):
floor_ratio = floor_force / piston_force and K0 on the walls
(k0_wall = mean side-wall stress / piston stress).

Janssen (1895) in 2D, for a column of width W and height H between two walls of friction
μ_w with lateral ratio K: a slice's balance W dσ = ρ_b g W dz − 2 μ_w K σ dz gives
σ(z) = σ_∞ + (σ_p − σ_∞) e^(−z/λ), λ = W / (2 K μ_w), σ_∞ = ρ_b g λ; so
floor / piston = e^(−H/λ) + (M g λ / (H F_p)) (1 − e^(−H/λ)) with M the grains' mass
(history `mass`) and F_p the piston force. `janssen_ratio` evaluates it at each row with
K = that row's k0_wall (the measured K0) and H = piston_y. Rows whose piston stress is
below 10 % of the run's largest (quantities.LOADED) have no ratio (NaN): between load
drops the ratios of near-zero forces are noise.
"""
import math

import numpy as np
import pandas as pd

from .. import quantities


def janssen_ratio(W, H, K, mu_w, Mg=0.0, Fp=np.inf):
    W, H, K, Fp = (np.asarray(v, float) for v in (W, H, K, Fp))
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = W / (2.0 * K * mu_w)
        e = np.exp(-H / lam)
        return e + np.where(np.isfinite(Fp) & (Fp > 0), Mg * lam / (H * Fp), 0.0) * (1 - e)


def curves(rd):
    c = quantities.curves(rd.run)
    h = rd.run.history
    Mg = h["mass"].to_numpy(float) * rd.gravity
    c["janssen_ratio"] = janssen_ratio(rd.width, h["piston_y"].to_numpy(float),
                                       c["k0_wall"].to_numpy(float), rd.wall_friction,
                                       Mg, h["piston_force"].to_numpy(float))
    ps = c["piston_stress"].to_numpy(float)
    pmax = np.nanmax(ps) if np.isfinite(ps).any() else math.nan
    unloaded = ~(np.isfinite(ps) & (ps >= quantities.LOADED * pmax))
    for col in ("floor_ratio", "k0_wall", "k0_rev", "janssen_ratio"):
        c.loc[unloaded, col] = np.nan
    return c[["time", "displacement", "piston_stress", "floor_ratio", "k0_wall", "k0_rev",
              "janssen_ratio"]].copy()    # a frame of its own: the caller adds columns


def summary(rd, c=None):
    c = curves(rd) if c is None else c
    s = quantities.scalars(rd.run)
    ps = c["piston_stress"].to_numpy(float)
    pmax = np.nanmax(ps) if np.isfinite(ps).any() else math.nan
    loaded = np.isfinite(ps) & (ps >= quantities.LOADED * pmax)
    jr = c["janssen_ratio"].to_numpy(float)[loaded]
    jr = jr[np.isfinite(jr)]
    return {"floor_ratio": s["floor_ratio"], "k0_wall": s["k0_wall"], "k0_rev": s["k0_rev"],
            "janssen_ratio": float(np.median(jr)) if len(jr) else math.nan}
