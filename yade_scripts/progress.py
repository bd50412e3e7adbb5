"""Progress of a direct YADE run on stderr, as `dem2d run` shows it: on a terminal a tqdm
bar over the simulated time once the run has lasted 2 s (t, rate, breakages so far,
ETA); elsewhere a plain line every 30 s, none when $CI is set (PROGRESS_DELAY and
PROGRESS_PLAIN_EVERY change the 2 s and 30 s, as for comparison's runner). RUN_PROGRESS=0 turns both
off (comparison's runner, which draws its own bar from the history file, sets it)."""
import os
import sys
import time

DELAY = float(os.environ.get("PROGRESS_DELAY", "2"))
PLAIN_EVERY = float(os.environ.get("PROGRESS_PLAIN_EVERY", "30"))


class Progress:
    def __init__(self, duration):
        self.duration, self.t0 = duration, time.monotonic()
        self.last = self.t0
        off = os.environ.get("RUN_PROGRESS") in ("0", "off")
        self.tty = not off and sys.stderr.isatty()
        self.plain = not off and not self.tty and not os.environ.get("CI")
        self.bar = None
        if self.tty:
            from tqdm import tqdm
            # simulated milliseconds: the rate reads as simulated ms per wall second
            self.bar = tqdm(total=round(1e3 * duration, 9), desc="yade run", unit="ms",
                            delay=DELAY, file=sys.stderr, dynamic_ncols=True)

    def tick(self, t, breakages):
        if self.bar is not None:
            self.bar.update(round(1e3 * min(t, self.duration), 9) - self.bar.n)
            self.bar.set_postfix_str(f"{breakages} breakages", refresh=False)
        elif self.plain and time.monotonic() - self.last >= PLAIN_EVERY:
            self.last = time.monotonic()
            wall = self.last - self.t0
            print(f"yade run: {100 * t / self.duration:3.0f}% t = {t:.4g}/{self.duration:.4g} s, "
                  f"{breakages} breakages, {wall:.0f} s", file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()
