"""Writes run output v1 into DIR.partial/ and renames it to DIR/ only when the run ends.

A run that raises leaves DIR.partial/ (with run.json status "failed") and no DIR/.
Floats are written with repr(): shortest round-trip text, so runs are byte-comparable.
"""
import datetime
import json
import math
import os
import platform
import shutil
import time
from pathlib import Path

from .. import schema as sch


def snapshot_name(t):
    """File stem of the snapshot at requested time t (seconds): '0.020000'."""
    return f"{t:.6f}"


def _cell(v):
    if v is None:
        return ""  # not applicable (no piston, empty REV)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else repr(v))
    return str(v)


class _Csv:
    def __init__(self, path, columns):
        self.f = open(path, "w", newline="")
        self.columns = list(columns)
        self.f.write(",".join(self.columns) + "\n")

    def row(self, values):
        if len(values) != len(self.columns):
            raise ValueError(f"{self.f.name}: {len(values)} values for {len(self.columns)} columns")
        self.f.write(",".join(_cell(v) for v in values) + "\n")

    def close(self):
        self.f.close()


class RunWriter:
    """with RunWriter(out, engine, version, scene, extra_columns) as w: w.history(...); w.finish(...)"""

    def __init__(self, out, engine, engine_version, scene, extra_columns=()):
        self.final = Path(out)
        self.partial = self.final.with_name(self.final.name + ".partial")
        self.out = sch.load().output
        self.meta = {
            "format": self.out["format"], "engine": engine, "engine_version": engine_version,
            "scene": str(scene.path), "scene_sha256": scene.sha256,
            "grains_file": str(scene.grains_file) if scene.grains_file else None,
            "grains_sha256": scene.grains_sha256, "overrides": list(scene.overrides),
            "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "host": {"machine": platform.machine(), "node": platform.node(),
                     "cpus": os.cpu_count(), "python": platform.python_version()},
            "warnings": list(scene.warnings), "snapshots": [],
        }
        self.extra = list(extra_columns)
        self._t0 = time.perf_counter()

    def __enter__(self):
        if self.partial.exists():
            shutil.rmtree(self.partial)
        (self.partial / "snapshots").mkdir(parents=True)
        self._history = _Csv(self.partial / "history.csv", self.out["history_columns"] + self.extra)
        self._breakage = _Csv(self.partial / "breakage.csv", self.out["breakage_columns"])
        return self

    def history(self, values):
        """One row: the standard columns then the engine's extra ones, in order."""
        self._history.row(values)

    def breakage(self, time_, gid, x, y, radius, generation, s1, s2, angle, fragments):
        self._breakage.row([time_, gid, x, y, radius, generation, s1, s2, angle,
                            " ".join(str(int(f)) for f in fragments)])

    def snapshot(self, requested, actual, grains_rows, contact_rows):
        stem = snapshot_name(requested)
        for kind, rows in (("grains", grains_rows), ("contacts", contact_rows)):
            c = _Csv(self.partial / "snapshots" / f"{stem}.{kind}.csv", self.out[f"{kind}_columns"])
            for r in rows:
                c.row(list(r))
            c.close()
        self.meta["snapshots"].append({"requested": requested, "time": actual, "file": stem})

    def warn(self, message):
        self.meta["warnings"].append(message)

    def _write_meta(self, where):
        with open(where / "run.json", "w") as f:
            json.dump(self.meta, f, indent=2, allow_nan=False, default=float)
            f.write("\n")

    def finish(self, status, **fields):
        """Writes run.json and renames DIR.partial -> DIR (replacing an older DIR)."""
        if status not in self.out["statuses"]:
            raise ValueError(f"unknown status {status!r}")
        self._history.close()
        self._breakage.close()
        self.meta.update(fields, status=status,
                         wall_seconds=time.perf_counter() - self._t0)
        self._write_meta(self.partial)
        old = self.final.with_name(self.final.name + ".old")
        if self.final.exists():
            if old.exists():
                shutil.rmtree(old)
            os.rename(self.final, old)
        os.rename(self.partial, self.final)
        if old.exists():
            shutil.rmtree(old)
        self.finished = True

    def __exit__(self, etype, exc, tb):
        if getattr(self, "finished", False):
            return False
        for c in (self._history, self._breakage):
            c.f.close()
        self.meta.update(status="failed", wall_seconds=time.perf_counter() - self._t0,
                         message=f"{etype.__name__}: {exc}" if etype else "run did not finish")
        self._write_meta(self.partial)
        return False
