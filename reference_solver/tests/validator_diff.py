"""Differential test: dem2d's validator against comparison/scene.py on many bad scenes.

Run from the repository root: /usr/bin/python3 reference_solver/tests/validator_diff.py DEM2D
Each case is a scene text plus --set items; both validators must give the same exit
status, the same ok line (grains, hash) and name the same file and place in each error or
warning (comparison.errors.location); each words the rest in its own language."""
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from comparison.errors import SceneError, location  # noqa: E402
from comparison.scene import load_scene  # noqa: E402

BASE = """name = "t"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.01
output_interval = 1.0e-3
snapshot_times = [0.0, 0.005]

[material]
density = 1000.0
friction = 0.2
compressive_strength = 5.0e6
tensile_strength = 0.5e6

[box]
width = 0.04

[piston]
y0 = 0.05
control = "velocity"
velocity = 0.5

[grains]
x = [0.01, 0.02, 0.03]
y = [0.005, 0.005, 0.005]
radius = [0.005, 0.005, 0.005]

[fragmentation]
enabled = true

[rev]
band = [0.25, 0.75]

[engine.reference]
dt = 1e-5
"""

CSV = "x,y,radius\n0.01,0.005,0.005\n0.02,0.005,0.005\n"


def cases():
    sets = [
        [], ["piston.velocity=fast"], ["piston.velocity=inf"], ["piston.velocity=nan"],
        ["thickness=0"], ["thickness=-1"], ["thickness=true"], ["thickness=\"a\""],
        ["duration=0.0"], ["output_interval=1.0"], ["snapshot_times=[0.0, 0.5]"],
        ["snapshot_times=[0.005, 0.001]"], ["snapshot_times=[-1.0]"], ["snapshot_times=[1, \"a\"]"],
        ["snapshot_times=[1, true]"], ["snapshot_times=[[1]]"], ["gravity=[1.0]"],
        ["gravity=[1.0, 2.0, 3.0]"], ["gravity=1.0"], ["format=2"], ["format=1.0"],
        ["name=3"], ["foo=1"], ["foo.bar=1"], ["material.foo=1"], ["engine.foo=1"],
        ["engine.reference.foo=1"], ["engine.reference.theta=0.2"], ["engine.reference.theta=1.5"],
        ["engine.reference.max_iterations=0"], ["engine.reference.max_iterations=10.0"],
        ["engine.reference.on_not_converged=never"], ["engine.yade.law=x"],
        ["piston.control=pressure"], ["piston.control=pressure", "piston.mass=0.01"],
        ["piston.control=pressure", "piston.mass=-1"], ["piston.control=weird"],
        ["piston.mass=1"], ["piston.y0=0.001"], ["piston.y0=0.0101"], ["box.width=0.03"],
        ["box.width=0.005"], ["box=1"], ["material=\"x\""], ["material.density=0"],
        ["material.friction=-0.1"], ["fragmentation.enabled=false"],
        ["fragmentation.enabled=1"], ["fragmentation.mass=volume"],
        ["fragmentation.max_generation=0"], ["fragmentation.check_interval=0"],
        ["rev.band=[0.7, 0.2]"], ["rev.band=[0.2, 1.2]"], ["rev.band=[0.2]"],
        ["grains.x=[0.01, 0.02]"], ["grains.radius=[0.005, 0.0, 0.005]"],
        ["grains.radius=[0.005, -1, 0.005]"], ["grains.x=[0.004, 0.02, 0.03]"],
        ["grains.x=[0.01, 0.02, 0.036]"], ["grains.y=[0.005, 0.004, 0.005]"],
        ["grains.x=[0.01, 0.019, 0.03]"], ["grains.x=[0.01, 0.0199999999, 0.03]"],
        ["grains.x=[0.01, 0.02, 0.03]", "grains.file=g.csv"], ["grains.file=g.csv"],
        ["grains.file=missing.csv"], ["grains.file=3"], ["piston.velocity.x=1"],
        ["=3"], ["a..b=3"], ["noequals"], ["thickness= 0.02 "], ["duration=1979-05-27"],
        ["engine.reference.gamma=0"], ["engine.reference.tolerance=-1"],
        ["engine.yade.en=2"], ["engine.yade.threads=0"],
    ]
    for s in sets:
        yield BASE, s, None
    no_piston = BASE.replace('[piston]\ny0 = 0.05\ncontrol = "velocity"\nvelocity = 0.5\n', "")
    yield no_piston, [], None
    yield no_piston, ["piston.y0=0.05"], None
    yield BASE.replace("[material]", "[materials]"), [], None
    yield BASE.replace("[box]\nwidth = 0.04\n", ""), [], None
    yield BASE.replace("friction = 0.2\n", ""), [], None
    yield BASE.replace("name = \"t\"\n", ""), [], None
    yield BASE.replace("x = [0.01, 0.02, 0.03]\n", ""), [], None
    yield BASE.replace("x = [0.01, 0.02, 0.03]\ny = [0.005, 0.005, 0.005]\n"
                       "radius = [0.005, 0.005, 0.005]\n", ""), [], None
    yield BASE.replace("compressive_strength = 5.0e6\n", ""), [], None
    yield BASE.replace("[fragmentation]\nenabled = true\n", ""), [], None
    yield BASE + "\n[engine.yade]\nyoung = \"x\"\n", [], None
    yield BASE.replace("velocity = 0.5", "velocity = [0.5]"), [], None
    yield BASE.replace("[rev]", "[rev.sub]"), [], None
    yield BASE.replace("width = 0.04", "width = 4"), ["box.width=0.02"], None
    yield "name = ", [], None
    yield BASE + "\nthickness = 2\n", [], None
    # grains files
    g = BASE.replace("x = [0.01, 0.02, 0.03]\ny = [0.005, 0.005, 0.005]\n"
                     "radius = [0.005, 0.005, 0.005]\n", 'file = "g.csv"\n')
    for csv in [CSV, "# c\n\n" + CSV, "x,y\n1,2\n", "y,x,radius\n0.005,0.01,0.005\n",
                "x,y,radius\n", "", "x,y,radius\n0.01,0.005\n", "x,y,radius\n0.01,a,0.005\n",
                "x,y,radius\n0.01,inf,0.005\n", "x,y,radius\n0.01,0.005,0\n",
                "x,y,radius\n0.01,0.005,-0.005\n", "x,y,radius\n0.001,0.005,0.005\n",
                "x,y,radius\n0.01,0.005,0.005\n0.015,0.005,0.005\n",
                "x,y,radius\n0.01,0.005,0.005\n0.01,0.0149999,0.005\n0.02,0.005,0.005\n",
                "x,y,radius\n0.01,0.06,0.005\n", "x , y , radius\n 0.01 , 0.005 , 0.005 \n",
                "x,y,radius\n1e-2,5e-3,5E-3\n", "x,y,radius\n0.01,0.005,0.005,\n",
                'x,y,radius\n"0.01",0.005,0.005\n', "x,y,radius\n0x1,0.005,0.005\n",
                "x,y,radius\n0.01,0.005,nan\n", "x,y,radius\n0.01,0.005,\n"]:
        yield g, [], csv
    yield g, ["piston.y0=0.009"], CSV


def main():
    dem2d = sys.argv[1]
    failures = 0
    n = 0
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        for k, (text, sets, csv) in enumerate(cases()):
            scene = Path(f"s{k}.toml")
            scene.write_text(text)
            if csv is not None:
                Path("g.csv").write_text(csv)
            elif Path("g.csv").exists():
                Path("g.csv").write_text(CSV)
            try:
                s = load_scene(scene, sets)
                py = (0, "\n".join([f"{s.path}: ok, {len(s.grains['radius'])} grains, sha256 "
                                    f"{s.sha256[:12]}"] + [f"warning: {w}" for w in s.warnings]))
            except SceneError as e:
                py = (2, str(e))
            argv = [dem2d, "check", str(scene)] + [a for s_ in sets for a in ("--set", s_)]
            p = subprocess.run(argv, capture_output=True, text=True)
            cc = (p.returncode, (p.stdout if p.returncode == 0 else p.stderr).strip())
            n += 1
            if py[0] == 2:  # one line: its file and place
                py, cc = (py[0], location(py[1])), (cc[0], location(cc[1]))
            else:           # the ok line, then the warnings' places
                py, cc = [(t[0], t[1].splitlines()[:1] + [location(ln) for ln in t[1].splitlines()[1:]])
                          for t in (py, cc)]
            if py != cc:
                failures += 1
                print(f"case {k} sets={sets}\n  python: {py}\n  dem2d:  {cc}")
    print(f"{n - failures}/{n} cases agree")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
