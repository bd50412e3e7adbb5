"""Property-based test of the Python scene loader (python3-hypothesis, bounded examples):
any --set override of any schema key, with any kind of value, either loads or raises
SceneError (never another exception), and dem2d's validator accepts exactly the same."""
import json
import subprocess

from hypothesis import HealthCheck, given, settings, strategies as st

from comparison import schema as sch
from comparison.errors import SceneError
from comparison.paths import DEM2D
from comparison.scene import load_scene
from conftest import REPO

SCENE = REPO / "scenes" / "oedometer32.toml"
KEYS = sorted(sch.load().keys) + ["name", "unknown.key", "piston.unknown"]

scalars = st.one_of(
    st.integers(min_value=-2**70, max_value=2**70).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(
        lambda f: "nan" if f != f else ("inf" if f == float("inf") else
                                        "-inf" if f == float("-inf") else repr(f))),
    st.sampled_from(["true", "false", "0", "-1", "1e308", "5e-4", "0.0", "1e-300"]),
    st.text(max_size=12).map(json.dumps),
    st.text(alphabet="abc./_-", max_size=8),
)
values = st.one_of(scalars, st.lists(scalars, max_size=4).map(lambda v: "[" + ",".join(v) + "]"))
overrides = st.lists(st.tuples(st.sampled_from(KEYS), values), min_size=1, max_size=3)


def _python(sets):
    try:
        load_scene(SCENE, sets)
        return 0
    except SceneError:
        return 2


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(overrides)
def test_any_override_loads_or_is_bad_input_in_both_validators(items):
    sets = [f"{k}={v}" for k, v in items]
    py = _python(sets)            # any other exception fails the test
    c = subprocess.run([str(DEM2D), "check", str(SCENE), *[a for s in sets for a in ("--set", s)]],
                       capture_output=True, text=True, timeout=30)
    assert c.returncode == py, (sets, c.stderr)
