"""Running engines for the bench: repeated runs, median wall time, status, peak memory.

Every point is run `repeats` times in rounds (all points once, then all again, ...) so
that a change of the machine's load during a part hits every point alike. The wall time
of a run is the engine's own `run.json wall_seconds` (the simulation: from opening the
output to the final rename, without interpreter start-up and YADE's ~1.2 s import); the
process wall time (what `time` would print) and the peak RSS of the process
(`wait4` rusage) are recorded beside it. Both engines are deterministic
(YADE single-threaded), so the output of the last repetition is the output of all; the
SHA-256 of history.csv of every repetition is compared to say so.
"""
import hashlib
import json
import os
import statistics
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from .. import engines
from ..freshdir import fresh


@dataclass
class Attempt:
    returncode: int
    wall: float          # run.json wall_seconds (nan when the run left no run.json)
    proc_wall: float     # process wall time
    maxrss_kb: int
    history_sha: str
    stderr: str = ""
    meta: dict = field(default_factory=dict)    # this attempt's run.json


@dataclass
class Point:
    engine: str
    scene: Path
    sets: list
    out: Path
    tags: dict = field(default_factory=dict)   # what the point varies (for tables)
    attempts: list = field(default_factory=list)
    meta: dict = field(default_factory=dict)    # run.json of the last attempt

    @property
    def key(self):
        return (self.engine, str(self.scene), tuple(self.sets))

    # --- aggregates -------------------------------------------------------------------
    def _walls(self, attr):
        v = [getattr(a, attr) for a in self.attempts]
        return [x for x in v if x == x]

    @property
    def wall(self):
        w = self._walls("wall")
        return statistics.median(w) if w else float("nan")

    @property
    def proc_wall(self):
        w = self._walls("proc_wall")
        return statistics.median(w) if w else float("nan")

    @property
    def status(self):
        if not self.attempts:
            return "not run"
        if not self.meta:
            a = self.attempts[-1]
            if a.returncode == 2:
                return "bad input"
            return "timeout" if a.returncode == -9 else "failed"
        return self.meta.get("status", "failed")

    @property
    def complete(self):
        return bool(self.meta) and (self.out / "run.json").is_file()

    @property
    def deterministic(self):
        shas = {a.history_sha for a in self.attempts if a.history_sha}
        return len(shas) <= 1

    def failed_steps(self):
        fs = self.meta.get("failed_steps") or {}
        return int(sum(v for v in fs.values() if isinstance(v, (int, float)))) \
            if isinstance(fs, dict) else int(fs)

    def record(self):
        """One CSV row: tags, status, timing."""
        m = self.meta
        walls = self._walls("wall")
        stats = m.get("stats", {})
        params = m.get("parameters", {})
        return {**self.tags, "engine": self.engine, "status": self.status,
                "failed_steps": self.failed_steps() if m else None,
                "steps": m.get("steps"), "dt": m.get("dt"),
                "dt_min": params.get("dt_min", m.get("dt")),
                "wall_s": self.wall, "wall_min_s": min(walls) if walls else None,
                "wall_max_s": max(walls) if walls else None, "runs": len(walls),
                "proc_wall_s": self.proc_wall,
                "max_penetration_m": stats.get("max_penetration"),
                "breakages": stats.get("breakages"),
                "message": (m.get("message") or "")[:200],
                "deterministic": self.deterministic,
                "run_dir": str(self.out)}


def _sha(path):
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ""


def run_process(argv, env=None, timeout=None, cwd=None):
    """(returncode, wall seconds, peak RSS kB, stdout text, stderr text) of one process.

    Peak RSS is the child's VmHWM (/proc/PID/status), polled while it runs: rusage's
    ru_maxrss of a child forked from this (large) Python process starts at the parent's
    RSS, Linux keeping the pre-exec high-water mark (a 4.5 MB dem2d reads as 93 MB).
    On timeout the child is killed (returncode -9).
    """
    import tempfile
    with tempfile.TemporaryFile("w+") as fo, tempfile.TemporaryFile("w+") as fe:
        t0 = time.perf_counter()
        p = subprocess.Popen(argv, env=env, stdout=fo, stderr=fe, text=True, cwd=cwd)
        rc, ru, hwm = None, None, 0
        status_file = f"/proc/{p.pid}/status"
        while True:
            try:
                with open(status_file) as fs:
                    for line in fs:
                        if line.startswith("VmHWM:"):
                            hwm = max(hwm, int(line.split()[1]))
                            break
            except OSError:
                pass
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid:
                rc = os.waitstatus_to_exitcode(status)
                break
            if timeout is not None and time.perf_counter() - t0 > timeout:
                p.kill()
                _, status, ru = os.wait4(p.pid, 0)
                rc = -9
                break
            time.sleep(0.002)
        p.returncode = rc
        wall = time.perf_counter() - t0
        fo.seek(0)
        fe.seek(0)
        return rc, wall, hwm, fo.read(), fe.read()


class Runner:
    """Runs points, each `repeats` times in rounds; remembers points already run."""

    def __init__(self, repeats=3, timeout=900.0, log=print):
        self.repeats, self.timeout, self.log = repeats, timeout, log
        self.done = {}

    def once(self, pt):
        eng = engines.REGISTRY[pt.engine]
        fresh(pt.out)
        pt.out.parent.mkdir(parents=True, exist_ok=True)
        rc, wall, rss, _, err = run_process(eng.command(pt.scene, pt.out, pt.sets), eng.env(),
                                            self.timeout)
        meta = {}
        if (pt.out / "run.json").is_file():
            meta = json.loads((pt.out / "run.json").read_text())
        pt.meta = meta
        pt.attempts.append(Attempt(rc, float(meta.get("wall_seconds", float("nan"))), wall,
                                   rss, _sha(pt.out / "history.csv"), err[-2000:], meta))
        if rc not in (0, 3):
            self.log(f"    {pt.engine} {' '.join(pt.sets)}: exit {rc}: {err.strip()[-300:]}")

    def run(self, points, repeats=None, label=""):
        """Runs every point `repeats` times (rounds); returns the points (shared when
        the same engine, scene and overrides were run before in this bench)."""
        reps = self.repeats if repeats is None else repeats
        out, todo = [], []
        for pt in points:
            if pt.key in self.done and len(self.done[pt.key].attempts) >= reps:
                old = self.done[pt.key]
                old.tags = {**pt.tags, **{k: v for k, v in old.tags.items() if k not in pt.tags}}
                out.append(old)
            else:
                self.done[pt.key] = pt
                out.append(pt)
                todo.append(pt)
        t0 = time.perf_counter()
        for r in range(reps):
            for k, pt in enumerate(todo):
                if len(pt.attempts) > r:
                    continue
                if r > 0 and pt.status in ("timeout", "failed", "bad input"):
                    continue  # do not repeat a run that could not finish
                self.once(pt)
            if todo:
                self.log(f"  {label}: round {r + 1}/{reps} of {len(todo)} runs done "
                         f"({time.perf_counter() - t0:.0f} s)")
        return out
