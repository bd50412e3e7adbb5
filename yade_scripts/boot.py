"""Imports YADE as a Python module: no console, no XMLRPC server, chosen thread count.

A `yade` executable run opens a Python console and an XMLRPC server on all interfaces;
importing the package from /usr/bin/python3 opens none (tests/test_yade_ports.py checks
it). OpenMP reads OMP_NUM_THREADS when libgomp is first loaded, i.e. during this import,
so the thread count must be set before it.
"""
import atexit
import contextlib
import io
import os
import shutil
import sys

YADE_PY = os.environ.get("YADE_PY", "/usr/lib/x86_64-linux-gnu/yade-double/py")


def import_yade(threads=1):
    """Imports yade once (its 'Using python version' banner is swallowed); returns the module."""
    if "yade" in sys.modules:
        return sys.modules["yade"]
    os.environ["OMP_NUM_THREADS"] = str(int(threads))
    if YADE_PY not in sys.path:
        sys.path.append(YADE_PY)
    with contextlib.redirect_stdout(io.StringIO()):
        import yade  # noqa: F401  (populates builtins with O, Omega and the classes)
        import yade.utils  # noqa: F401
    _remove_temp_dir_at_exit()
    return sys.modules["yade"]


def _remove_temp_dir_at_exit():
    """YADE makes /tmp/yade-XXXXXX at import and never removes it: this process does."""
    try:
        from yade import O
        d = os.path.dirname(O.tmpFilename())
    except Exception:
        return
    if os.path.basename(d).startswith("yade-") and os.path.isdir(d):
        atexit.register(shutil.rmtree, d, True)


def version():
    """'YADE 2023.02a' (the installed package's version string)."""
    yade = import_yade()
    return f"YADE {yade.config.version}"
