"""A stand-in engine for pipeline tests: `fake_engine.py SCENE --out DIR --factor F`.

It writes run output v1 with the real RunWriter: piston stress F * 1e8 Pa/s * t, one
breakage at 40 % of the duration, a snapshot of the scene's grains at each snapshot time.
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from comparison import schema  # noqa: E402
from comparison.engines.base import Engine  # noqa: E402
from comparison.paths import PYTHON  # noqa: E402
from comparison.runio import RunWriter  # noqa: E402
from comparison.scene import load_scene  # noqa: E402

NCOL = len(schema.load().output["history_columns"])


class FakeEngine(Engine):
    def __init__(self, name, factor):
        self.name, self.factor = name, factor

    def unavailable(self):
        return None

    def version(self):
        return f"fake {self.factor}"

    def fingerprint(self):
        return self.version()

    def command(self, scene, out, sets=()):
        return [PYTHON, __file__, str(scene), "--out", str(out), "--factor", str(self.factor),
                "--name", self.name]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--out")
    ap.add_argument("--factor", type=float)
    ap.add_argument("--name")
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    s = load_scene(a.scene, a.set)
    dur, dt_out = s["duration"], s["output_interval"]
    n = int(dur / dt_out + 1e-9) + 1
    g = s.grains
    with RunWriter(a.out, a.name, f"fake {a.factor}", s) as w:
        tb = 0.4 * dur
        for k in range(n):
            t = k * dt_out
            y0 = s.get("piston.y0")
            py = None if y0 is None else y0 - 0.1 * t
            ps = None if y0 is None else a.factor * 1e8 * t
            w.history([t, py, None if ps is None else ps * s["box.width"] * s["thickness"], ps,
                       1.0, 0.0, 0.0, 0.0, -a.factor * 5e7 * t, 0.0, len(g["x"]), 1,
                       int(t >= tb), 1.0, 0.0])
        w.breakage(tb, 0, float(g["x"][0]), float(g["y"][0]), float(g["radius"][0]), 0, 0.0,
                   -5e6, 0.0, range(100, 112))
        for ts in s["snapshot_times"]:
            w.snapshot(ts, ts, [[i, -1, 0, g["x"][i], g["y"][i], g["radius"][i], 0, 0, 0, 0,
                                 0, 0] for i in range(len(g["x"]))],
                       [[0, -1, float(g["x"][0]), 0.0, 0.0, -1.0, 1.0, 0.0]])
        w.finish("ok", dt=1e-5, steps=n, simulated_time=dur, failed_steps={}, message="")


if __name__ == "__main__":
    main()
