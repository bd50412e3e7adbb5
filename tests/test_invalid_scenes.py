"""Every file of tests/invalid_scenes/ is rejected: by the scene format's definition
(comparison/scene.py on the schema) with its `# expect:` message, and by every engine
with exit 2, a line naming the same file and place (comparison.errors.location), and no
output. Each engine words the rest in its own language."""
import pytest

from comparison import engines
from comparison.errors import SceneError, location
from comparison.scene import load_scene
from conftest import INVALID, REPO, expected_message

ENGINES = sorted(engines.REGISTRY)


def _run(name, scene, out, sets=()):
    eng = engines.REGISTRY[name]
    why = eng.unavailable()
    assert why is None, f"engine {name} must be available under make test: {why}"
    return eng.run(scene, out, sets, timeout=120, quiet=True)


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_the_definition_says_what_is_expected(path):
    with pytest.raises(SceneError) as e:
        load_scene(path.relative_to(REPO), [])
    assert expected_message(path) in str(e.value)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_engine_rejects(engine, path, tmp_path):
    out = tmp_path / "out"
    r = _run(engine, path.relative_to(REPO), out)
    assert r.returncode == 2, f"{engine} exit {r.returncode} on {path.name}: {r.stderr}"
    where = location(expected_message(path))
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert any(where + ":" in ln for ln in lines), \
        f"{engine} said {r.stderr!r}, expected a line naming {where!r}"
    assert not out.exists() and not (tmp_path / "out.partial").exists()


@pytest.mark.parametrize("engine", ENGINES)
def test_engine_rejects_a_bad_override(engine, tmp_path):
    scene = "scenes/verification/column.toml"
    r = _run(engine, REPO / scene, tmp_path / "out", ["material.friction=slippery"])
    assert r.returncode == 2
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith(f"{REPO / scene}: [material] friction:") and \
        "material.friction=slippery" in line, r.stderr
