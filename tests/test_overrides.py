"""`--set key.path=value`: TOML values, bare strings, bad syntax."""
import pytest

from comparison.errors import SceneError
from comparison.overrides import apply, parse


@pytest.mark.parametrize("item, expected", [
    ("engine.yade.young=1e10", ("engine.yade.young", 1e10)),
    ("fragmentation.max_generation=2", ("fragmentation.max_generation", 2)),
    ("fragmentation.enabled=false", ("fragmentation.enabled", False)),
    ("piston.control=pressure", ("piston.control", "pressure")),
    ('piston.control="pressure"', ("piston.control", "pressure")),
    ("gravity=[0.0, -1.62]", ("gravity", [0.0, -1.62])),
    ("name = spaced ", ("name", "spaced")),
    ("grains.file=a=b.csv", ("grains.file", "a=b.csv")),
])
def test_parse(item, expected):
    assert parse(item) == expected


@pytest.mark.parametrize("item", ["novalue", "=1", ".a=1", "a..b=1"])
def test_parse_rejects(item):
    with pytest.raises(SceneError, match="expected key.path=value"):
        parse(item)


def test_apply_creates_tables_and_rejects_scalars_as_tables():
    raw = {"box": {"width": 1.0}, "thickness": 0.01}
    apply(raw, ["engine.reference.dt=1e-6", "box.width=2"], "s.toml")
    assert raw["engine"]["reference"]["dt"] == 1e-6 and raw["box"]["width"] == 2
    with pytest.raises(SceneError, match=r"s.toml: thickness: is not a table"):
        apply(raw, ["thickness.x=1"], "s.toml")
