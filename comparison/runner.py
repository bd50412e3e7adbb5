"""The one job runner: a set of engine runs (engine x scene x overrides -> folder) on Dask.

By default the runs go to a `distributed.LocalCluster` of `jobs` single-threaded worker
processes on this machine; with `DASK_SCHEDULER=tcp://host:8786` (or `scheduler=`) they
go to an existing cluster whose workers were started with `dask worker tcp://host:8786`
on machines that see this repository at the same path (the engines, scenes and output
folders are read and written there) and have its dependencies (`make deps`, `make build`).

A run folder is reused when it is complete (run.json, written last by the engine) and
its `task.json` (written by this runner after the engine returned) records the same
engine fingerprint (the dem2d binary's SHA-256, YADE's version and the SHA-256 of
yade_scripts), scene SHA-256, grains SHA-256 and overrides: a re-run resumes, a changed
scene, override or engine re-runs. An interrupted sweep (Ctrl-C) cancels what has not
started, stops what runs (the engines leave `DIR.partial`, never a complete-looking
`DIR`), and keeps what finished. Failures are recorded per task, never dropped.
"""
import contextlib
import hashlib
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import engines
from .engines import child
from .freshdir import fresh

TASK_FILE = "task.json"


@dataclass
class Task:
    engine: str
    scene: Path
    sets: tuple
    out: Path
    tags: dict = field(default_factory=dict)     # what the task varies (tables, reports)
    cost: float = 1.0     # expected seconds, relative: the costliest start first

    @property
    def key(self):
        return (self.engine, str(self.scene), tuple(self.sets), str(self.out))


@dataclass
class Result:
    task: Task
    returncode: int | None        # None: did not run (cancelled, worker lost)
    status: str                   # run.json status, or failed / bad input / cancelled
    seconds: float
    reused: bool = False
    message: str = ""
    peak_rss_kb: int = 0
    after: object = None          # run(then=f): f(out) of a run that completed

    @property
    def complete(self):
        return (self.task.out / "run.json").is_file()


# --- identity of a run ----------------------------------------------------------------
def _sha_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def identity(task):
    """What decides whether a finished folder is this task's result."""
    from .scene import load_scene
    scene = load_scene(task.scene, list(task.sets))
    return {"engine": task.engine, "fingerprint": engines.get(task.engine).fingerprint(),
            "scene_sha256": scene.sha256, "grains_sha256": scene.grains_sha256,
            "overrides": list(task.sets)}


def reusable(task, ident):
    try:
        old = json.loads((task.out / TASK_FILE).read_text())
    except (OSError, ValueError):
        return False
    return (task.out / "run.json").is_file() and old.get("identity") == ident


# --- one task, where it runs (a Dask worker or this process) ---------------------------
def execute(task, ident, argv, env, timeout=None):
    """Runs one task (the engine's argv and environment, made by its plug-in where the
    sweep started) into task.out; returns a Result (never raises for a failed run)."""
    why = fresh(task.out)
    if why:                                    # not a run folder: never removed
        return Result(task, 2, "bad input", 0.0, message=why)
    task.out.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        rc, err, note = child.run(argv, env, timeout, subprocess.DEVNULL)
    except OSError as e:                       # the engine cannot start: nothing written
        return Result(task, None, "failed", time.perf_counter() - t0,
                      message=f"cannot start {argv[0]}: {e.strerror}")
    err = (note + "\n" if note else "") + (err or "")
    wall = time.perf_counter() - t0
    status, msg = _status(task.out, rc, err)
    if (task.out / "run.json").is_file():
        tmp = task.out / (TASK_FILE + ".tmp")
        tmp.write_text(json.dumps({"identity": ident, "returncode": rc, "tags": task.tags,
                                   "seconds": wall}, indent=1, default=str))
        tmp.replace(task.out / TASK_FILE)
    return Result(task, rc, status, wall, message=msg)


def _how(task):
    eng = engines.get(task.engine)
    return eng.command(task.scene, task.out, task.sets), eng.env()


def _status(out, rc, err):
    try:
        meta = json.loads((out / "run.json").read_text())
        return meta.get("status", "failed"), meta.get("message", "")
    except (OSError, ValueError):
        pass
    tail = " ".join((err or "").strip().splitlines()[-2:])[-400:]
    if rc == 2:
        return "bad input", tail
    if rc is not None and rc < 0:
        return "interrupted", tail
    return "failed", tail


# --- many tasks --------------------------------------------------------------------------
def _client(jobs, scheduler):
    from distributed import Client, LocalCluster
    address = scheduler or os.environ.get("DASK_SCHEDULER")
    if address:
        return Client(address, timeout="20s"), None
    cluster = LocalCluster(n_workers=max(1, jobs), threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


@contextlib.contextmanager
def cluster(jobs=2, scheduler=None):
    """A Dask client for a whole command (its sweep, then other work such as a report's
    figures): a LocalCluster of `jobs` workers, or the scheduler given / $DASK_SCHEDULER."""
    client, local = _client(jobs, scheduler)
    try:
        yield client
    finally:
        client.close()
        if local is not None:
            local.close()


def _after(then, res):
    return then(res.task.out) if res.complete else None


def run(tasks, jobs=2, scheduler=None, desc="runs", timeout=None, local=None, log=None,
        client=None, then=None):
    """Runs the tasks (reusing finished ones); returns one Result per task, in order.

    local=True runs them in this process one after the other (no Dask): for a single
    task, and for the bench's timing, where a second worker would disturb the clock.
    client: an open Dask client (from `cluster()`) to use instead of starting one.
    then: a function of a run folder, applied to each run this call completes (not to
    reused ones), into Result.after: on the cluster it is submitted when its run ends,
    after every run, so it fills the workers the last runs leave idle."""
    from tqdm import tqdm
    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    results, todo = [None] * len(tasks), []
    for k, t in enumerate(tasks):
        ident = identity(t)
        if reusable(t, ident):
            meta = json.loads((t.out / "run.json").read_text())
            results[k] = Result(t, 0 if meta.get("status") == "ok" else 3, meta.get("status"),
                                0.0, reused=True, message=meta.get("message", ""))
        else:
            todo.append((k, t, ident))
    # Longest first (Graham's LPT order): a long run started last would leave the other
    # workers idle at the end. Stable, so equal costs keep the caller's order.
    todo.sort(key=lambda x: -x[1].cost)
    if todo and local is None:
        local = len(todo) == 1 or jobs <= 1 and not (scheduler or os.environ.get("DASK_SCHEDULER"))
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=desc, unit="run",
               file=sys.stderr, disable=None, dynamic_ncols=True)
    failed, slots, left = 0, 1, len(todo)

    def status_line():
        bar.set_postfix_str(f"running {min(slots, left)}, failed or flagged {failed}")

    def done(k, res):
        nonlocal failed, left
        results[k] = res
        failed += res.status not in ("ok",)
        left -= 1
        bar.update(1)
        status_line()
        if not bar.disable:
            return
        log(f"  {res.task.engine:9s} {res.task.out}: {res.status} ({res.seconds:.1f} s)")

    try:
        if local:
            status_line()
            for k, t, ident in todo:
                res = execute(t, ident, *_how(t), timeout)
                if then is not None:
                    res.after = _after(then, res)
                done(k, res)
        elif todo:
            from distributed import as_completed
            own = client is None
            if own:
                client, local_cluster = _client(jobs, scheduler)
            try:
                try:        # what runs at once: the cluster's worker threads
                    slots = max(1, sum(w.get("nthreads", 1) for w in
                                       client.scheduler_info().get("workers", {}).values()))
                except Exception:
                    slots = max(1, jobs)
                status_line()
                futs = {client.submit(execute, t, ident, *_how(t), timeout,
                                      key=f"run-{k}-{t.engine}", pure=False): k
                        for k, t, ident in todo}
                afters = {}
                for fut in as_completed(futs):
                    k = futs[fut]
                    try:
                        res = fut.result()
                    except Exception as e:          # worker lost, task error
                        res = Result(tasks[k], None, "failed", 0.0, message=repr(e)[:400])
                    if then is not None and res.complete:
                        afters[k] = client.submit(_after, then, res, key=f"then-{k}",
                                                  pure=False)
                    done(k, res)
                for k, f in afters.items():
                    try:
                        results[k].after = f.result()
                    except Exception as e:          # worker lost: the caller redoes it
                        log(f"  {tasks[k].out}: then failed: {e!r}"[:400])
            finally:
                if own:
                    client.close()
                    if local_cluster is not None:
                        local_cluster.close()
    except KeyboardInterrupt:
        bar.close()
        for k, t in enumerate(tasks):
            if results[k] is None:
                results[k] = Result(t, None, "cancelled", 0.0)
        log(f"{desc}: interrupted; finished runs are kept and reused by the next run")
        raise
    bar.close()
    return results
