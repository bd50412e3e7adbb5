#!/usr/bin/python3
"""YADE engine: run a scene v1 into a run-output-v1 folder.

    PYTHONPATH=/usr/lib/x86_64-linux-gnu/yade-double/py:REPO OMP_NUM_THREADS=1 \\
        /usr/bin/python3 yade_scripts/run_scene.py SCENE --out DIR [--set key=value ...]
    /usr/bin/python3 yade_scripts/run_scene.py --version

YADE is imported as a module (no console, no XMLRPC listener). The scene is validated by
comparison.scene.load_scene, the one implementation of the schema's rules, before YADE
is even imported: bad input exits with status 2 and its one-line message, writing
nothing; so does an --out that is not a run folder or that another run holds (lock).
Exit status: 0 ok, 2 bad input, 3 unstable (the folder is complete, run.json says why),
1 failed (a write failed: DIR.partial, run.json status "failed"), 128 + signal number
on SIGINT/SIGTERM/SIGHUP (DIR.partial, run.json status "interrupted").
"""
import os
import signal
import sys


def _before_main(signum, frame):
    # Until main() installs the run's handlers (comparison.runio.interrupt), nothing is
    # written: exit at once. A KeyboardInterrupt here would be raised in this module's
    # top-level lines, outside any handler, and Python would die by the signal (-2), not 130.
    os.write(2, b"run_scene.py: interrupted by SIGINT before the run started\n")
    os._exit(130)


# First of all: Python keeps an inherited SIG_IGN (a background job of a script), and a
# run must stop on SIGINT from its first line, as dem2d does.
signal.signal(signal.SIGINT, _before_main)

REPO = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
if REPO not in sys.path:
    sys.path.insert(0, REPO)


def parser():
    import argparse
    ap = argparse.ArgumentParser(prog="run_scene.py", description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?")
    ap.add_argument("--out")
    ap.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    ap.add_argument("--version", action="store_true", help="print the YADE version and exit")
    return ap


def main(argv=None):
    from comparison.runio import interrupt
    interrupt.install()                   # first: a signal from here on ends the run
    ap = parser()
    a = ap.parse_args(argv)
    from yade_scripts import boot
    if a.version:
        print(boot.version())
        return 0
    if not a.scene or not a.out:
        ap.print_usage(sys.stderr)
        print("run_scene.py: error: SCENE and --out DIR are required", file=sys.stderr)
        return 2
    from comparison.errors import SceneError
    from comparison.runio.outdir import Claim, OutRefused
    from comparison.scene import load_scene
    try:
        scene = load_scene(a.scene, a.set)
        claim = Claim(a.out)              # the lock, before YADE's import; nothing removed yet
        try:
            with interrupt.deferred():    # never inside YADE's import (see deferred)
                boot.import_yade(scene["engine.yade.threads"])
            from yade_scripts.simulation import BadInput, Run
            try:
                return Run(scene, a.out, boot.version(), claim).execute()
            except BadInput as e:
                print(e, file=sys.stderr)
                return 2
        finally:
            claim.release()
    except (SceneError, OutRefused) as e:
        print(e, file=sys.stderr)
        return 2
    except (KeyboardInterrupt, interrupt.Interrupted) as e:
        sig = interrupt.signal_of(e)
        print(f"{a.out}: interrupted by {signal.Signals(sig).name}", file=sys.stderr)
        return 128 + sig
    except OSError as e:
        print(f"run_scene.py: write failed: {e}; left in {a.out}.partial", file=sys.stderr)
        return 1

if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:             # before main's own handling: nothing is written yet
        print("run_scene.py: interrupted by SIGINT before the run started", file=sys.stderr)
        sys.exit(130)
