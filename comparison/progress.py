"""Progress of one engine run, read from the history it is writing (either engine).

`comparison run` polls DIR.partial/history.csv and breakage.csv while the engine runs:
on a terminal, a tqdm bar over the simulated time (rows written of the scene's
floor(duration/output_interval) + 1, the time reached, breakages so far, rate, ETA)
that appears once the run has lasted PROGRESS_DELAY seconds (default 2); elsewhere a plain
line every PLAIN_EVERY seconds (none when $CI is set). Either way one line at the end.
"""
import math
import os
import sys
import time
from pathlib import Path

DELAY = float(os.environ.get("PROGRESS_DELAY", "2"))
PLAIN_EVERY = float(os.environ.get("PROGRESS_PLAIN_EVERY", "30"))


class _Tail:
    """Counts the complete lines of a growing file; keeps the last one."""

    def __init__(self, path):
        self.path, self.offset, self.lines, self.last, self._rest = Path(path), 0, 0, "", b""

    def poll(self):
        try:
            with open(self.path, "rb") as f:
                f.seek(self.offset)
                data = f.read()
        except OSError:
            return
        self.offset += len(data)
        data = self._rest + data
        *done, self._rest = data.split(b"\n")
        if done:
            self.lines += len(done)
            self.last = done[-1].decode("utf-8", "replace")


class RunProgress:
    def __init__(self, out, duration, interval, engine="", stream=None):
        self.stream = stream or sys.stderr
        self.partial = Path(str(out).rstrip("/") + ".partial")
        self.duration = duration
        self.rows = math.floor(duration / interval + 1e-9) + 1
        self.engine = engine
        self.hist, self.brk = _Tail(self.partial / "history.csv"), _Tail(self.partial / "breakage.csv")
        self.t0 = time.monotonic()
        self.last_plain = self.t0
        self.tty = self.stream.isatty()
        self.bar = None

    def _state(self):
        self.hist.poll()
        self.brk.poll()
        rows = max(0, self.hist.lines - 1)
        try:
            t = float(self.hist.last.split(",", 1)[0]) if rows else 0.0
        except ValueError:
            t = 0.0
        return rows, t, max(0, self.brk.lines - 1)

    def tick(self):
        rows, t, nb = self._state()
        now = time.monotonic()
        if self.tty:
            if self.bar is None and now - self.t0 >= DELAY:
                from tqdm import tqdm
                self.bar = tqdm(total=self.rows, desc=f"{self.engine} run", unit="row",
                                file=self.stream, dynamic_ncols=True, leave=False)
            if self.bar is not None:
                self.bar.set_postfix_str(f"t={t:.4g}/{self.duration:.4g} s, {nb} breakages",
                                         refresh=False)
                self.bar.update(rows - self.bar.n)
        elif not os.environ.get("CI") and now - self.last_plain >= PLAIN_EVERY:
            self.last_plain = now
            print(f"{self.engine}: t = {t:.4g} of {self.duration:.4g} s ({rows}/{self.rows} "
                  f"rows, {nb} breakages, {now - self.t0:.0f} s)", file=self.stream, flush=True)

    def close(self, returncode):
        if self.bar is not None:
            self.bar.close()
        out = Path(str(self.partial)[:-len(".partial")])
        where = out if out.is_dir() else self.partial
        self.hist, self.brk = _Tail(where / "history.csv"), _Tail(where / "breakage.csv")
        rows, t, nb = self._state()
        if not where.exists():
            return
        how = f"exit {returncode}" if returncode is not None else "stopped"
        print(f"{self.engine}: {how}, {where} (t = {t:.4g} s, {rows} rows, "
              f"{nb} breakages, {time.monotonic() - self.t0:.1f} s)", file=self.stream, flush=True)
