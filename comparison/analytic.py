"""Analytic answers of the verification scenes, computed from each scene's own parameters."""
import math

import numpy as np


def masses(scene):
    r = scene.grains["radius"]
    return scene["material.density"] * math.pi * r * r * scene["thickness"]


def expected_column(scene):
    """Contact force below each disc (floor first) and sigma_yy per disc (Love-Weber)."""
    g = -scene["gravity"][1]
    m = masses(scene)
    order = np.argsort(scene.grains["y"])
    carried = np.cumsum(m[order][::-1])[::-1] * g  # weight of disc k and every disc above
    below = {int(order[k]): float(carried[k]) for k in range(len(order))}
    r = scene.grains["radius"]
    syy = {}
    for k, gid in enumerate(order):
        above = float(carried[k + 1]) if k + 1 < len(order) else 0.0
        syy[int(gid)] = -(below[int(gid)] + above) / (math.pi * r[gid] * scene["thickness"])
    return order, below, syy


def expected_tilted(scene):
    """(regime, a, alpha): a disc on the floor under gravity tilted by theta from -y."""
    gx, gy = scene["gravity"]
    g = math.hypot(gx, gy)
    theta = math.atan2(gx, -gy)
    mu = scene["material.friction"]
    r = float(scene.grains["radius"][0])
    if math.tan(abs(theta)) < 3 * mu:
        a = 2.0 / 3.0 * g * math.sin(theta)
        return "rolls", a, -a / r
    a = g * (math.sin(theta) - math.copysign(mu * math.cos(theta), theta))
    return "slides", a, -math.copysign(2 * mu * g * math.cos(theta) / r, theta)


def expected_break_force(scene):
    """F = sigma_c * pi * r * T / 2: diametral load at which Coulomb-Mohr fails."""
    r = float(scene.grains["radius"][0])
    return scene["material.compressive_strength"] * math.pi * r * scene["thickness"] / 2
