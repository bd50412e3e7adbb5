"""Where things are: the repository root and the one interpreter everything runs on."""
import os
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCHEMA = REPO / "scenes" / "schema.toml"
# YADE embeds Debian's /usr/bin/python3; the comparison and the tests use the same one.
PYTHON = os.environ.get("PYTHON", "/usr/bin/python3")
YADE_PY = os.environ.get("YADE_PY", "/usr/lib/x86_64-linux-gnu/yade-double/py")
DEM2D = Path(os.environ.get("DEM2D", REPO / "reference_solver" / "build" / "dem2d"))
