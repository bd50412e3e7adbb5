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


# ---------------------------------------------------------------- xdist scheduling
# `make test` runs `-n 2 --dist loadfile`: a file goes to one worker, files in collection
# order. Two changes, neither affecting what a test checks: files that share a costly
# per-process set-up form one unit (the stored-curve runs of engine_runs.py, made once per
# worker process, serve test_regression and test_verify: on two workers they were made
# twice), and the longest units start first, so that no long file starts last.
SHARED_UNITS = {"tests/test_verify.py": "tests/test_regression.py"}
LONGEST_FIRST = ("tests/test_regression.py", "tests/test_verify.py", "tests/test_yade_runs.py",
                 "tests/test_yade_press_friction.py", "tests/test_report.py",
                 "tests/test_robust_out.py", "tests/test_yade_screen.py")


def pytest_collection_modifyitems(config, items):
    rank = {f: k for k, f in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda it: rank.get(it.nodeid.split("::", 1)[0], len(rank)))  # stable


@pytest.hookimpl(optionalhook=True)   # a hook of xdist: pytest without it runs too
def pytest_xdist_make_scheduler(config, log):
    if config.getoption("dist") != "loadfile":
        return None
    from xdist.scheduler import LoadFileScheduling

    class SharedUnits(LoadFileScheduling):
        def _split_scope(self, nodeid):
            scope = super()._split_scope(nodeid)
            return SHARED_UNITS.get(scope, scope)

    return SharedUnits(config, log)
