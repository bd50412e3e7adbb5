"""The granulometry families: seeded grain-size generators, their packings and scenes.

Every family has 80 grains (one reference run ≈ 10 s, YADE ≈ 30 s for 20 ms) in the study's
box and drive (copied from scenes/oedometer80.toml: width 90 mm, press at 0.5 m/s, the
same material, fragmentation and REV band). Diameters (d = 2 r):

- ``mono``: monodisperse, d = 10 mm.
- ``bi``: bidisperse, size ratio d_large / d_small = 2, equal total areas of the two
  sizes (so 4 small grains per large one: 64 of 7.91 mm and 16 of 15.81 mm; the total
  area is that of 80 grains of 10 mm).
- ``uniform``: diameters uniform in [d_min, d_max] with d_max / d_min = 3 (5–15 mm, mean 10 mm).
- ``powerlaw``: a fractal grading N(> d) ∝ d^−D between d_min and d_max
  (D = 1.5, 4–20 mm by default: pdf ∝ d^−D−1, truncated).

Random families are sampled by stratified inverse-CDF sampling (grain k at the quantile
(k + u_k)/n, u_k uniform in [0, 1) from numpy's default_rng(seed)): each seed has its own
sizes but every seed follows the target grading closely. The sizes are then placed by
`dem2d pack --radii` (random sequential addition with that seed, settled under gravity
until at rest, overlaps projected out) with the settling options of the Makefile's
`packing` target. Grains of radius below fragmentation.min_radius (2 mm) never break:
the powerlaw family's smallest grains sit on that limit.

Files: scenes/granulometry/packings/<family>/seed<k>.grains.csv (made by `make granulometry-packings`,
kept and reused) and scenes/granulometry/<family>.toml (the scene with its [ensemble]).
"""
import math
import subprocess
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..paths import DEM2D, REPO

N_GRAINS = 80
SEEDS = (1, 2, 3, 4, 5)
BASE_SCENE = REPO / "scenes" / "oedometer80.toml"
SCENE_DIR = REPO / "scenes" / "granulometry"
PACK_DIR = REPO / "scenes" / "granulometry" / "packings"
SNAPSHOTS = (0.0, 0.005, 0.01, 0.015, 0.02)
# The Makefile's `packing` settling options (oedometer80's packings).
PACK_OPTIONS = ("--friction", "0.2", "--dt", "1e-5", "--tolerance", "1e-5",
                "--max-iterations", "2000", "--rest-speed", "1e-5", "--rest-steps", "1000",
                "--quiet")


@dataclass(frozen=True)
class Family:
    name: str
    title: str
    params: dict = field(default_factory=dict)

    def diameters(self, seed, n=N_GRAINS):
        """n diameters (m), largest first (random sequential addition places them in order)."""
        return np.sort(_GENERATORS[self.name](np.random.default_rng(seed), n, **self.params))[::-1]

    def radii(self, seed, n=N_GRAINS):
        return 0.5 * self.diameters(seed, n)


def _strata(rng, n):
    return (np.arange(n) + rng.random(n)) / n


def mono(rng, n, d=0.010):
    return np.full(n, float(d))


def bi(rng, n, d_mean_equiv=0.010, ratio=2.0):
    """n_small = ratio² n_large (equal areas); total area = n discs of d_mean_equiv."""
    n_large = int(round(n / (1 + ratio ** 2)))
    n_small = n - n_large
    d_small = d_mean_equiv * math.sqrt(n / (n_small + n_large * ratio ** 2))
    return np.concatenate([np.full(n_small, d_small), np.full(n_large, ratio * d_small)])


def uniform(rng, n, d_min=0.005, ratio=3.0):
    return d_min + (ratio - 1) * d_min * _strata(rng, n)


def powerlaw(rng, n, d_min=0.004, d_max=0.020, D=1.5):
    """Inverse of the truncated N(>d) ∝ d^−D: F(>d) = (d^−D − d_max^−D)/(d_min^−D − d_max^−D)."""
    q = _strata(rng, n)
    a, b = d_min ** -D, d_max ** -D
    return (b + q * (a - b)) ** (-1.0 / D)


_GENERATORS = {"mono": mono, "bi": bi, "uniform": uniform, "powerlaw": powerlaw}
FAMILIES = {
    "mono": Family("mono", "monodisperse, d = 10 mm", {"d": 0.010}),
    "bi": Family("bi", "bidisperse, ratio 2, equal areas", {"d_mean_equiv": 0.010, "ratio": 2.0}),
    "uniform": Family("uniform", "uniform in d, d_max/d_min = 3 (5–15 mm)",
                      {"d_min": 0.005, "ratio": 3.0}),
    "powerlaw": Family("powerlaw", "power law N(>d) ∝ d^−1.5, 4–20 mm",
                       {"d_min": 0.004, "d_max": 0.020, "D": 1.5}),
}


def packing_path(family, seed):
    return PACK_DIR / family / f"seed{seed}.grains.csv"


def scene_path(family):
    return SCENE_DIR / f"{family}.toml"


def make_packing(family, seed, dem2d=DEM2D, force=False):
    """Settles one packing with `dem2d pack --radii`; kept when it exists (force: redo)."""
    out = packing_path(family, seed)
    if out.is_file() and not force:
        return out, "kept"
    fam = FAMILIES[family]
    out.parent.mkdir(parents=True, exist_ok=True)
    radii = out.with_suffix(".radii.txt")
    r = fam.radii(seed)
    radii.write_text(f"# {fam.title}: {len(r)} radii (m), seed {seed}, "
                     f"parameters {fam.params}\nradius\n" + "".join(f"{v!r}\n" for v in r))
    width = _base()["box"]["width"]
    cmd = [str(dem2d), "pack", "--radii", str(radii), "--width", repr(width),
           "--seed", str(seed), *PACK_OPTIONS, "--out", str(out)]
    tmp = out.with_name(out.name + ".tmp")
    cmd[-1] = str(tmp)
    p = subprocess.run(cmd, capture_output=True, text=True)
    radii.unlink(missing_ok=True)
    if p.returncode != 0:
        tmp.unlink(missing_ok=True)
        raise RuntimeError(f"dem2d pack {family} seed {seed}: exit {p.returncode}: "
                           f"{p.stderr.strip() or p.stdout.strip()}")
    text = tmp.read_text().replace(str(tmp), str(out.relative_to(REPO)))
    text = text.replace(str(radii), f"<{fam.name} radii, seed {seed}>")
    out.write_text(f"# granulometry family {fam.name}: {fam.title} "
                   f"(comparison/granulometry/families.py, parameters {fam.params})\n" + text)
    tmp.unlink()
    return out, "made"


def _base():
    return tomllib.loads(BASE_SCENE.read_text())


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def scene_text(family, seeds=SEEDS):
    """The family's scene: oedometer80's keys, its own packings, more snapshots."""
    base = _base()
    fam = FAMILIES[family]
    base["name"] = f"granulometry_{family}"
    base["snapshot_times"] = list(SNAPSHOTS)
    base["grains"] = {"file": f"packings/{family}/seed{seeds[0]}.grains.csv"}
    base["ensemble"] = {"grains": f"packings/{family}/seed{{seed}}.grains.csv",
                        "seeds": list(seeds)}
    lines = [f"# Granulometry family {family}: {fam.title}.",
             "# Generated by comparison/granulometry/families.py from scenes/oedometer80.toml",
             "# (box, press drive, material, fragmentation and REV copied; snapshots every 5 ms).",
             "# Regenerate with `make granulometry-packings`."]
    tables = {k: v for k, v in base.items() if isinstance(v, dict)}
    for k, v in base.items():
        if not isinstance(v, dict):
            lines.append(f"{k} = {_toml_value(v)}")
    for t, vals in tables.items():
        lines.append(f"\n[{t}]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in vals.items()]
    return "\n".join(lines) + "\n"


def write_scenes():
    SCENE_DIR.mkdir(parents=True, exist_ok=True)
    out = []
    for f in FAMILIES:
        p = scene_path(f)
        p.write_text(scene_text(f))
        out.append(p)
    return out


def make_all(families=None, seeds=SEEDS, jobs=2, force=False, log=print):
    """Every family's packings (2 side by side), then the scenes."""
    from concurrent.futures import ThreadPoolExecutor
    todo = [(f, s) for f in (families or FAMILIES) for s in seeds]
    with ThreadPoolExecutor(max(1, jobs)) as ex:
        for (f, s), res in zip(todo, ex.map(lambda fs: make_packing(*fs, force=force), todo)):
            log(f"packing {f} seed {s}: {res[1]} {res[0].relative_to(REPO)}")
    for p in write_scenes():
        log(f"scene: {p.relative_to(REPO)}")
