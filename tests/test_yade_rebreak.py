"""Re-breakage in YADE: fragmentation.min_radius and the optional max_generation.

scenes/verification/disc_break.toml without its max_generation line: the 5 mm disc breaks
at 393 N under the pressure ramp, the piston goes on crushing the fragments, and those of
radius >= min_radius (1 mm here: a/2 = 2.5 mm, a/3 = 1.67 mm, then 1.25 mm) break again;
none below. (The default, 2 mm, leaves the a/3 fragments on the load axis whole.)
"""
import subprocess
from pathlib import Path

import pytest

from comparison.engines.yade import YadeEngine
from comparison.runio import read_run

REPO = Path(__file__).resolve().parent.parent
DISC = REPO / "scenes" / "verification" / "disc_break.toml"
ENGINE = YadeEngine()


@pytest.fixture(scope="module")
def no_cap(tmp_path_factory):
    """disc_break.toml without max_generation (no cap), in a temporary folder."""
    d = tmp_path_factory.mktemp("rebreak")
    text = "\n".join(line for line in DISC.read_text().splitlines()
                     if not line.startswith("max_generation"))
    scene = d / "disc_no_cap.toml"
    scene.write_text(text + "\n")
    return scene


def run(scene, out, *sets):
    why = ENGINE.unavailable()
    if why:
        pytest.fail(f"the yade engine must be available: {why}")
    sets = ("duration=0.0105", "snapshot_times=[0.0105]") + sets
    p = subprocess.run(ENGINE.command(scene, out, list(sets)), env=ENGINE.env(),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    return read_run(out)


def test_fragments_break_again_down_to_min_radius(no_cap, tmp_path):
    r = run(no_cap, tmp_path / "default", "fragmentation.min_radius=0.001")
    b = r.breakage
    assert b.generation.max() >= 2                       # fragments of fragments broke
    assert (b.radius >= 1e-3).all()                       # min_radius 1 mm
    assert b.radius.min() < 2e-3
    h = r.history
    assert h.grains.iloc[-1] == 1 + 11 * len(b) and h.broken.iloc[-1] == len(b)
    # every broken grain was born before: its parent's row comes first
    ids = {0}
    for frs in b.fragments:
        ids |= {int(x) for x in str(frs).split()}
    assert set(b.id) <= ids
    p = r.meta["parameters"]
    assert p["max_generation"] is None and p["min_radius"] == 1e-3


def test_a_grain_below_min_radius_never_breaks(no_cap, tmp_path):
    r = run(no_cap, tmp_path / "big_limit", "fragmentation.min_radius=0.003")
    assert list(r.breakage.radius) == [0.005]             # the 2.5 mm fragments hold
    r = run(no_cap, tmp_path / "all_small", "fragmentation.min_radius=0.006")
    assert len(r.breakage) == 0                           # the 5 mm disc itself holds
    assert r.history.piston_force.max() > 1.04 * 392.7     # loaded past its 393 N


def test_max_generation_still_caps(no_cap, tmp_path):
    r = run(no_cap, tmp_path / "cap2", "fragmentation.max_generation=2",
            "fragmentation.min_radius=0.001")
    assert set(r.breakage.generation) == {0, 1}
