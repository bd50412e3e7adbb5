"""Every engine rejects every file of tests/invalid_scenes/ with exit 2, its message, no output."""
import pytest

from comparison import engines
from conftest import INVALID, REPO, expected_message

ENGINES = sorted(engines.REGISTRY)


def _run(name, scene, out, sets=()):
    eng = engines.REGISTRY[name]
    why = eng.unavailable()
    assert why is None, f"engine {name} must be available under make test: {why}"
    return eng.run(scene, out, sets, timeout=120, quiet=True)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_engine_rejects(engine, path, tmp_path):
    out = tmp_path / "out"
    r = _run(engine, path.relative_to(REPO), out)
    assert r.returncode == 2, f"{engine} exit {r.returncode} on {path.name}: {r.stderr}"
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert any(expected_message(path) in ln for ln in lines), \
        f"{engine} said {r.stderr!r}, expected {expected_message(path)!r}"
    assert not out.exists() and not (tmp_path / "out.partial").exists()


@pytest.mark.parametrize("engine", ENGINES)
def test_engine_rejects_a_bad_override(engine, tmp_path):
    scene = "scenes/verification/column.toml"
    r = _run(engine, REPO / scene, tmp_path / "out", ["material.friction=slippery"])
    assert r.returncode == 2
    assert ('[material] friction: expected a number, got "slippery" '
            '(from --set material.friction=slippery)') in r.stderr
