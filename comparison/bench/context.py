"""What every part of the bench shares: the plan, the runner, the output folder, the log."""
import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from .config import Plan
from .machine import Recorder
from .timing import Runner


@dataclass
class Context:
    plan: Plan
    out: Path
    runner: Runner
    recorder: Recorder
    results: dict = field(default_factory=dict)   # part -> its result dict
    t0: float = field(default_factory=time.perf_counter)

    def log(self, msg):
        print(f"[bench {time.perf_counter() - self.t0:6.0f} s] {msg}", flush=True)

    def runs_dir(self, *parts):
        p = self.out.joinpath("runs", *parts)
        p.mkdir(parents=True, exist_ok=True)
        return p

    def csv(self, df, name):
        """Writes bench/<name>.csv; returns the path."""
        path = self.out / f"{name}.csv"
        pd.DataFrame(df).to_csv(path, index=False, float_format="%.6g")
        return path


def slug(tags):
    """A folder name from a point's tags: dt=1e-05_tolerance=0.0001."""
    return "_".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                    for k, v in tags.items()).replace("/", "-")
