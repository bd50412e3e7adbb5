"""Writes run output v1 into DIR.partial/ and renames it to DIR/ only when the run ends.

A run that raises leaves DIR.partial/ (with run.json status "failed", or "interrupted"
on SIGINT/SIGTERM/SIGHUP) and no DIR/. Which folders may be replaced, and the lock that
keeps two runs out of one folder: outdir.py. DIR.partial/run.json is written first as a
padded placeholder (status "failed": what a killed run leaves), so that a final status
can be written over it even on a full disk.
Floats are written with repr(): shortest round-trip text, so runs are byte-comparable.
"""
import datetime
import json
import math
import os
import platform
import shutil
import signal
import time
from pathlib import Path

from .. import schema as sch
from .interrupt import signal_of
from .outdir import Claim

RESERVE = 4096          # bytes of the placeholder run.json (reference_solver: kRunJsonReserve)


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

    def __init__(self, out, engine, engine_version, scene, extra_columns=(), claim=None):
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
        self.claim = claim              # an outdir.Claim taken earlier, or None
        self._t0 = time.perf_counter()

    def __enter__(self):
        if self.claim is None:
            self.claim = Claim(self.final)    # raises OutRefused: nothing touched
        self.claim.prepare()
        try:
            text = self._meta_text(dict(self.meta, status="failed", message=(
                f"the run did not finish: it was killed, or is still running "
                f"({self.claim.lock} is then held)")))
            (self.partial / "run.json").write_text(text + " " * max(0, RESERVE - len(text)))
            self._history = _Csv(self.partial / "history.csv",
                                 self.out["history_columns"] + self.extra)
            self._breakage = _Csv(self.partial / "breakage.csv", self.out["breakage_columns"])
            self._history.f.flush()
            self._breakage.f.flush()
        except OSError:
            shutil.rmtree(self.partial, ignore_errors=True)   # not even the headers fit
            self.claim.release()
            raise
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

    @staticmethod
    def _meta_text(meta):
        """run.json's text; NaN and Inf become null (as dem2d writes them)."""
        def clean(v):
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            if isinstance(v, float) and not math.isfinite(v):
                return None
            return v
        return json.dumps(clean(meta), indent=2, allow_nan=False, default=float) + "\n"

    def _write_meta(self, where):
        """run.json through run.json.tmp and a rename: a reader never sees half a file."""
        tmp = where / "run.json.tmp"
        try:
            tmp.write_text(self._meta_text(self.meta))
        except OSError:
            tmp.unlink(missing_ok=True)
            raise
        os.replace(tmp, where / "run.json")

    def _write_meta_in_place(self, where):
        """A short run.json over the placeholder's reserved bytes (no new space needed)."""
        keys = ("format", "engine", "engine_version", "scene", "scene_sha256", "grains_file",
                "grains_sha256", "overrides", "started", "status", "message")
        text = self._meta_text({k: self.meta.get(k) for k in keys})
        if len(text.encode()) > RESERVE:
            text = self._meta_text({"format": self.meta["format"], "status": self.meta["status"],
                                    "message": self.meta["message"][:RESERVE // 2]})
        try:
            with open(where / "run.json", "r+b") as f:
                f.write(text.encode())
                f.truncate()
        except OSError:
            pass

    def finish(self, status, **fields):
        """Writes run.json and renames DIR.partial -> DIR."""
        if status not in self.out["statuses"]:
            raise ValueError(f"unknown status {status!r}")
        self._history.close()
        self._breakage.close()
        self.meta.update(fields, status=status,
                         wall_seconds=time.perf_counter() - self._t0)
        self._write_meta(self.partial)
        os.rename(self.partial, self.final)
        self.finished = True
        self.claim.release()

    def __exit__(self, etype, exc, tb):
        if getattr(self, "finished", False):
            return False
        for c in (self._history, self._breakage):
            try:
                c.f.close()
            except OSError:
                pass
        sig = signal_of(exc)
        if sig is not None:
            status, message = "interrupted", f"interrupted by {signal.Signals(sig).name}"
            message += f" ({self.progress})" if getattr(self, "progress", "") else ""
        elif isinstance(exc, OSError):
            status, message = "failed", f"write failed: {exc}"
        else:
            status = "failed"
            message = f"{etype.__name__}: {exc}" if etype else "run did not finish"
        self.meta.update(status=status, message=message,
                         wall_seconds=time.perf_counter() - self._t0)
        try:
            self._write_meta(self.partial)
        except OSError:
            self._write_meta_in_place(self.partial)
        self.claim.release()
        return False
