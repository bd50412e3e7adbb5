"""Clearing a run folder before a run: an engine that then fails to start leaves nothing
that a later step (diff, verify, report) could mistake for its result. Only run folders
are removed (runio/outdir.py): anything else is left alone and named."""
import shutil
from pathlib import Path

from .runio.outdir import OutRefused, check_replaceable


def fresh(out):
    """Removes DIR and DIR.partial; returns "" or why they were left alone."""
    out = Path(out)
    try:
        check_replaceable(out)
    except OutRefused as e:
        return str(e)
    for d in (out, out.with_name(out.name + ".partial")):
        if d.exists():
            shutil.rmtree(d)
    return ""
