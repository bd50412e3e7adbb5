"""The C++ and the Python validators agree on the inputs issue 14 found them split on
(defect 8): a UTF-8 BOM, CR-only line endings, full-width digits, integers beyond 64 bits."""
import subprocess

import pytest

from comparison.errors import SceneError
from comparison.paths import DEM2D
from comparison.scene import load_scene
from conftest import REPO

SCENE = (REPO / "tests" / "invalid_scenes" / "csv_header.toml").read_text().split("\n", 1)[1]


def _scene(tmp_path, grains, prefix=b""):
    (tmp_path / "g.grains.csv").write_bytes(grains)
    p = tmp_path / "s.toml"
    p.write_bytes(prefix + SCENE.replace('"bad_header.grains.csv"', '"g.grains.csv"').encode())
    return p


def _both(path, sets=()):
    c = subprocess.run([str(DEM2D), "check", str(path), *[a for s in sets for a in ("--set", s)]],
                       capture_output=True, text=True)
    try:
        load_scene(path, list(sets))
        py = 0
    except SceneError:
        py = 2
    return c.returncode, py, c.stderr


GOOD = b"x,y,radius\n0.01,0.005,0.005\n0.02,0.005,0.005\n"


@pytest.mark.parametrize("case,grains,prefix,expect", [
    ("bom", GOOD, b"\xef\xbb\xbf", 0),
    ("cr_only", GOOD.replace(b"\n", b"\r"), b"", 0),
    ("crlf", GOOD.replace(b"\n", b"\r\n"), b"", 0),
    ("full_width", "x,y,radius\n０.01,0.005,0.005\n".encode(), b"", 2),
])
def test_the_validators_agree(case, grains, prefix, expect, tmp_path):
    cpp, py, err = _both(_scene(tmp_path, grains, prefix))
    assert (cpp, py) == (expect, expect), err


@pytest.mark.parametrize("value", ["18446744073709551616", "-9223372036854775809"])
def test_integers_beyond_64_bits_are_rejected_by_both(value, tmp_path):
    cpp, py, err = _both(_scene(tmp_path, GOOD), [f"engine.reference.max_iterations={value}"])
    assert (cpp, py) == (2, 2), err


@pytest.mark.parametrize("value,expect", [("9007199254740993", 0), ("-9007199254740993", 2)])
def test_integers_beyond_2_to_the_53_meet_float_bounds_alike(value, expect, tmp_path):
    # box.width > 0.0: an integer no double holds exactly is still compared as a number
    # (found by test_loader_properties: dem2d read it as 0 after the toml++ change)
    cpp, py, err = _both(_scene(tmp_path, GOOD), [f"box.width={value}"])
    assert (cpp, py) == (expect, expect), err


def test_an_override_whose_text_holds_more_toml_takes_its_v_in_both(tmp_path):
    # tomllib.loads("v = 0.05\nw = 2")["v"]: the value is 0.05, the rest is ignored
    cpp, py, err = _both(_scene(tmp_path, GOOD), ["box.width=0.05\nw = 2"])
    assert (cpp, py) == (0, 0), err
