"""dem2d must reject every scene of tests/invalid_scenes/ (exit 2) with a message line
naming the file and place of its `# expect: ...` first line (comparison.errors.location).

Run from the repository root: /usr/bin/python3 reference_solver/tests/invalid_scenes_check.py DEM2D"""
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from comparison.errors import location  # noqa: E402


def main():
    dem2d = sys.argv[1]
    scenes = sorted(Path("tests/invalid_scenes").glob("*.toml"))
    fails = 0
    for scene in scenes:
        first = scene.read_text().splitlines()[0]
        where = location(first.removeprefix("# expect: "))
        p = subprocess.run([dem2d, "check", str(scene)], capture_output=True, text=True)
        if p.returncode != 2 or not any(where + ":" in ln for ln in p.stderr.splitlines()):
            fails += 1
            print(f"{scene}: exit {p.returncode}, stderr {p.stderr.strip()!r}, expected {where!r}")
    print(f"{len(scenes) - fails}/{len(scenes)} invalid scenes rejected as expected")
    return 1 if fails or not scenes else 0


if __name__ == "__main__":
    sys.exit(main())
