"""Reads and checks run output v1; the comparison reads runs only through this."""
import json
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from .. import schema as sch

REQUIRED_META = ("format", "engine", "engine_version", "scene", "scene_sha256", "overrides",
                 "dt", "steps", "wall_seconds", "status", "failed_steps", "warnings", "snapshots")


class RunFormatError(Exception):
    """A folder that is not a finished, well-formed run v1."""


@dataclass
class Run:
    path: Path
    meta: dict
    history: pd.DataFrame
    breakage: pd.DataFrame
    snapshots: dict = field(default_factory=dict)  # requested time -> (grains, contacts)

    @property
    def engine(self):
        return self.meta["engine"]

    @property
    def status(self):
        return self.meta["status"]

    @property
    def ok(self):
        return self.meta["status"] == "ok"

    @property
    def extra_columns(self):
        return list(self.history.columns[len(sch.load().output["history_columns"]):])


def _csv(path, columns, prefix=False):
    if not path.is_file():
        raise RunFormatError(f"{path}: missing")
    # round_trip: the writers print shortest round-trip text, read it back exactly
    df = pd.read_csv(path, dtype={"fragments": str} if "fragments" in columns else None,
                     keep_default_na=True, float_precision="round_trip")
    got = list(df.columns)
    if (got[:len(columns)] if prefix else got) != list(columns):
        raise RunFormatError(f"{path}: expected columns {','.join(columns)}"
                             f"{',...' if prefix else ''}, got {','.join(got)}")
    return df


def read_run(path, snapshots=True):
    path = Path(path)
    out = sch.load().output
    if not path.is_dir():
        partial = path.with_name(path.name + ".partial")
        if partial.is_dir():
            raise RunFormatError(f"{path}: the run did not finish ({partial} is left)")
        raise RunFormatError(f"{path}: no such run folder")
    try:
        meta = json.loads((path / "run.json").read_text())
    except FileNotFoundError:
        raise RunFormatError(f"{path}/run.json: missing") from None
    except json.JSONDecodeError as e:
        raise RunFormatError(f"{path}/run.json: invalid JSON ({e})") from None
    missing = [k for k in REQUIRED_META if k not in meta]
    if missing:
        raise RunFormatError(f"{path}/run.json: missing {', '.join(missing)}")
    if meta["format"] != out["format"]:
        raise RunFormatError(f"{path}/run.json: format {meta['format']}, expected {out['format']}")
    if meta["status"] not in out["statuses"]:
        raise RunFormatError(f"{path}/run.json: status {meta['status']!r} not one of "
                             f"{', '.join(out['statuses'])}")
    history = _csv(path / "history.csv", out["history_columns"], prefix=True)
    breakage = _csv(path / "breakage.csv", out["breakage_columns"])
    run = Run(path, meta, history, breakage)
    for snap in meta["snapshots"]:
        stem = path / "snapshots" / snap["file"]
        g = Path(f"{stem}.grains.csv")
        c = Path(f"{stem}.contacts.csv")
        if snapshots:
            run.snapshots[snap["requested"]] = (_csv(g, out["grains_columns"]),
                                                _csv(c, out["contacts_columns"]))
        elif not (g.is_file() and c.is_file()):
            raise RunFormatError(f"{stem}: snapshot files missing")
    return run
