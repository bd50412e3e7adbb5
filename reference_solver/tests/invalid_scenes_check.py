"""dem2d must reject every scene of tests/invalid_scenes/ (exit 2) with a message that
contains the file's `# expect: ...` first line. Passes trivially while the folder is empty.

Run from the repository root: /usr/bin/python3 reference_solver/tests/invalid_scenes_check.py DEM2D"""
import subprocess
import sys
from pathlib import Path


def main():
    dem2d = sys.argv[1]
    fails = n = 0
    for scene in sorted(Path("tests/invalid_scenes").glob("*.toml")):
        first = scene.read_text().splitlines()[0] if scene.read_text() else ""
        expect = first.partition("# expect:")[2].strip() if first.startswith("# expect:") else None
        p = subprocess.run([dem2d, "check", str(scene)], capture_output=True, text=True)
        n += 1
        if p.returncode != 2 or (expect and expect not in p.stderr):
            fails += 1
            print(f"{scene}: exit {p.returncode}, stderr {p.stderr.strip()!r}, expected {expect!r}")
    print(f"{n - fails}/{n} invalid scenes rejected as expected")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
