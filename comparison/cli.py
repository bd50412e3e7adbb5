"""`/usr/bin/python3 -m comparison <command>`: one entry point for runs, diffs, reports, benches."""
import argparse
import sys

from . import engines
from .errors import SceneError


def cmd_run(a):
    eng = engines.get(a.engine)
    why = eng.unavailable()
    if why:
        print(f"engine {eng.name}: {why}", file=sys.stderr)
        return 1
    return eng.run(a.scene, a.out, a.set).returncode


def cmd_check(a):
    from .scene import load_scene
    try:
        s = load_scene(a.scene, a.set)
    except SceneError as e:
        print(e, file=sys.stderr)
        return 2
    print(f"{s.path}: ok, {len(s.grains['radius'])} grains, sha256 {s.sha256[:12]}")
    for w in s.warnings:
        print("warning:", w)
    return 0


def cmd_engines(a):
    for name, eng in engines.REGISTRY.items():
        why = eng.unavailable()
        print(f"{name:10s} {'unavailable: ' + why if why else eng.version()}")
    return 0


def cmd_docs(a):
    from . import docs
    ok = docs.main(check=a.check)
    if not ok:
        print("scenes/README.md is stale: run `make docs`", file=sys.stderr)
    return 0 if ok else 1


def _scene_args(p, out=True):
    p.add_argument("scene")
    if out:
        p.add_argument("--out", required=True)
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")


def parser():
    ap = argparse.ArgumentParser(prog="python3 -m comparison", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run one engine on a scene")
    p.add_argument("--engine", required=True, choices=sorted(engines.REGISTRY))
    _scene_args(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("check", help="validate a scene")
    _scene_args(p, out=False)
    p.set_defaults(func=cmd_check)
    sub.add_parser("engines", help="list engines").set_defaults(func=cmd_engines)
    p = sub.add_parser("docs", help="regenerate scenes/README.md's key table")
    p.add_argument("--check", action="store_true", help="only report whether it is stale")
    p.set_defaults(func=cmd_docs)
    return ap


def main(argv=None):
    a = parser().parse_args(argv)
    return a.func(a)
