"""Clearing a run folder before a run: an engine that then fails to start leaves nothing
that a later step (diff, verify, report) could mistake for its result."""
import shutil
from pathlib import Path


def fresh(out):
    out = Path(out)
    for d in (out, out.with_name(out.name + ".partial")):
        if d.exists():
            shutil.rmtree(d)
