"""Scene format v1 in the Python validator: defaults, conditions, geometry, every invalid file."""
import pytest

from comparison.errors import SceneError
from comparison.scene import load_scene
from conftest import INVALID, REPO, expected_message

VALID = sorted(p for p in (REPO / "scenes").rglob("*.toml") if p.name != "schema.toml"
               and not p.name.endswith(".pack.toml"))


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_scene_is_rejected_with_its_message(path):
    with pytest.raises(SceneError) as e:
        load_scene(path)
    assert expected_message(path) in str(e.value)
    assert str(e.value).startswith(str(path.parent)), "the message must name the file"


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.stem)
def test_repository_scenes_are_valid(path):
    s = load_scene(path)
    assert len(s.grains["radius"]) >= 1 and not s.warnings


def test_defaults_apply_only_where_their_table_is(base_scene, write_scene):
    s = load_scene(write_scene(base_scene))
    assert s["gravity"] == [0.0, -9.81] and s["snapshot_times"] == []
    assert s["engine.reference.dt"] == 1e-5 and s["engine.yade.law"] == "viscoelastic"
    assert not s.has("piston") and "piston.control" not in s.values
    assert not s.has("fragmentation") and "fragmentation.enabled" not in s.values
    assert "material.compressive_strength" not in s.values


def test_conditional_keys_are_ignored_with_a_warning(base_scene, write_scene):
    text = base_scene + '\n[piston]\ny0 = 0.03\ncontrol = "velocity"\nvelocity = 0.5\nmass = 2.0\n'
    s = load_scene(write_scene(text))
    assert s["piston.velocity"] == 0.5 and "piston.mass" not in s.values
    assert any("[piston] mass: ignored" in w for w in s.warnings)


def test_touching_and_round_off_overlaps_are_valid(base_scene, write_scene):
    load_scene(write_scene(base_scene))  # x = 0.01, 0.02 with r = 0.005: touching
    text = base_scene.replace("x = [0.01, 0.02]", "x = [0.01, 0.019999999999]")
    load_scene(write_scene(text))  # overlap 1e-12 m < 1e-9 * (r_i + r_j)
    text = base_scene.replace("x = [0.01, 0.02]", "x = [0.01, 0.0199999]")
    with pytest.raises(SceneError, match="overlaps grain 1 by 1e-07 m"):
        load_scene(write_scene(text))


def test_overlap_check_scales_to_many_grains(write_scene, tmp_path):
    import numpy as np
    n = 200
    x = 0.005 + 0.01 * np.arange(n)
    rows = "\n".join(f"{xi!r},0.005,0.005" for xi in x)
    (tmp_path / "row.csv").write_text("x,y,radius\n" + rows + "\n")
    text = (f'name = "row"\nthickness = 0.01\nduration = 1.0\noutput_interval = 0.1\n'
            f'[material]\ndensity = 1.0\nfriction = 0.0\n[box]\nwidth = {0.01 * n!r}\n'
            f'[grains]\nfile = "row.csv"\n')
    assert len(load_scene(write_scene(text))["grains.file"]) > 0
    (tmp_path / "row.csv").write_text("x,y,radius\n" + rows + f"\n{x[-1] - 0.002!r},0.005,0.005\n")
    with pytest.raises(SceneError, match=rf"row.csv: line {n}: grain {n - 2}: overlaps grain {n} by 0.002 m"):
        load_scene(write_scene(text))


def test_overrides_are_validated_and_named(base_scene, write_scene):
    p = write_scene(base_scene)
    s = load_scene(p, ["engine.reference.dt=2e-6", "box.width=0.05"])
    assert s["engine.reference.dt"] == 2e-6 and s["box.width"] == 0.05
    assert s.overrides == ["engine.reference.dt=2e-6", "box.width=0.05"]
    with pytest.raises(SceneError) as e:
        load_scene(p, ["engine.reference.dt=fast"])
    assert str(e.value) == (f'{p}: [engine.reference] dt: expected a number, got "fast" '
                            f'(from --set engine.reference.dt=fast)')
    with pytest.raises(SceneError, match=r"\[engine.reference\] dtt: unknown key"):
        load_scene(p, ["engine.reference.dtt=1"])


def test_hash_covers_the_file_bytes(base_scene, write_scene):
    a = load_scene(write_scene(base_scene, "a.toml"))
    b = load_scene(write_scene(base_scene + "\n# a comment\n", "b.toml"))
    assert a.values == b.values and a.sha256 != b.sha256 and len(a.sha256) == 64
