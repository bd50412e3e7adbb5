"""Everything runs on the interpreter YADE embeds: Debian's /usr/bin/python3."""
import os
import sys

from comparison.paths import PYTHON


def test_runs_on_the_yade_interpreter():
    assert os.path.realpath(sys.executable) == os.path.realpath(PYTHON), (
        f"pytest runs on {sys.executable}, the project uses {PYTHON}: run `make test`")
    assert sys.version_info[:2] == (3, 11)


def test_debian_stack_is_importable():
    import matplotlib, numpy, pandas, scipy  # noqa: F401
    assert numpy.__file__.startswith("/usr/lib/python3/dist-packages")
