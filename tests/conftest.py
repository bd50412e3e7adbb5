"""Shared fixtures: the repository, the engines, scenes in temporary folders."""
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

INVALID = sorted((REPO / "tests" / "invalid_scenes").glob("*.toml"))


def expected_message(path):
    first = Path(path).read_text().splitlines()[0]
    assert first.startswith("# expect: "), f"{path}: first line must be '# expect: ...'"
    return first[len("# expect: "):]


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture
def write_scene(tmp_path):
    """write_scene(text, name='s.toml') -> path of a scene file in a temporary folder."""
    def write(text, name="s.toml"):
        p = tmp_path / name
        p.write_text(text)
        return p
    return write


BASE_SCENE = '''name = "tiny"
thickness = 0.01
duration = 0.01
output_interval = 0.001

[material]
density = 1000.0
friction = 0.2

[box]
width = 0.04

[grains]
x = [0.01, 0.02]
y = [0.005, 0.005]
radius = [0.005, 0.005]
'''


@pytest.fixture
def base_scene():
    return BASE_SCENE
