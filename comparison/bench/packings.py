"""Seeded generated packings for the scaling runs, cached under bench/packings/.

`dem2d pack` settles N discs of radius 5 mm (density 1000 kg/m^3, friction 0.2, 10 mm
thick, as the oedometer) in a box about as wide as the settled pile is deep (width
0.01 sqrt(N) m, rounded), seed 1; 10^5 grains are 10 copies of the 10^4 packing side
by side (`dem2d tile`). Each comes with a scene (`--scene-out`): a pressure piston of
0.01 kg at 0.1 MPa resting on the top grain, no breakage. Settling 10^4 grains takes
about 11 minutes here, so a packing is reused when the file exists and its `# command:`
line has the same arguments; delete bench/packings/ to regenerate.
"""
import time

from ..paths import DEM2D
from .timing import run_process

WIDTH = {100: 0.1, 1000: 0.32, 10000: 1.0}
SETTLE = ["--radius", "0.005", "--seed", "1", "--fraction", "0.45", "--dt", "1e-4",
          "--tolerance", "1e-3", "--max-iterations", "200", "--rest-speed", "1e-2",
          "--rest-steps", "20", "--max-time", "3"]
TILE = {100000: (10000, 10)}


def _args(n):
    return ["--n", str(n), *SETTLE[:2], "--width", repr(WIDTH[n]), *SETTLE[2:]]


def _command_line(csv):
    try:
        with open(csv) as f:
            for line in f:
                if not line.startswith("#"):
                    break
                if line.startswith("# command:"):
                    return line.split(":", 1)[1].strip()
                if line.startswith("# ") and "copies side by side" in line:
                    return line.strip()
    except OSError:
        return None
    return None


def get(n, where, log=print):
    """(scene path, csv path, info) of the packing of n grains; generates it when missing."""
    where.mkdir(parents=True, exist_ok=True)
    csv, toml = where / f"pack{n}.csv", where / f"pack{n}.toml"
    info = {"grains": n, "csv": str(csv), "scene": str(toml), "cached": False}
    if n in TILE:
        src_n, copies = TILE[n]
        src_scene, src_csv, _ = get(src_n, where, log)
        cmd = _command_line(csv)
        if toml.is_file() and cmd and f"{copies} copies" in cmd and src_csv.name in cmd:
            info["cached"] = True
            return toml, csv, info
        t0 = time.perf_counter()
        rc, _, _, out, err = run_process([str(DEM2D), "tile", src_csv.name, "--copies", str(copies),
                                          "--width", repr(WIDTH[src_n]), "--out", csv.name,
                                          "--scene-out", toml.name], timeout=3600,
                                         cwd=where)
        if rc != 0:
            raise RuntimeError(f"dem2d tile failed ({rc}): {err.strip()[-300:]}")
        info["seconds"] = time.perf_counter() - t0
        log(f"  packing {n}: tiled from {src_csv.name} in {info['seconds']:.1f} s")
        return toml, csv, info
    args = _args(n)
    want = "dem2d pack " + " ".join(args)
    if toml.is_file() and _command_line(csv) == f"{want} --out {csv.name}":
        info["cached"] = True
        return toml, csv, info
    log(f"  packing {n}: settling (dem2d pack; 10^4 grains take ~11 min)")
    t0 = time.perf_counter()
    rc, _, _, out, err = run_process([str(DEM2D), "pack", *args, "--out", csv.name,
                                      "--scene-out", toml.name, "--quiet"], timeout=7200, cwd=where)
    info["seconds"] = time.perf_counter() - t0
    if rc not in (0,):
        raise RuntimeError(f"dem2d pack {n} failed or not at rest ({rc}): {(out + err).strip()[-300:]}")
    log(f"  packing {n}: {out.strip()}")
    return toml, csv, info
