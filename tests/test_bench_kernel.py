"""The bench's kernel part on a small lattice: every variant a row, and the memory-only
lattices (10^6 grains in full mode) one sequential row with bytes per grain."""
import pandas as pd
import pytest

from comparison import engines
from comparison.bench import kernel
from comparison.bench.config import Plan
from comparison.bench.context import Context


@pytest.mark.skipif(engines.get("reference").unavailable() is not None,
                    reason="dem2d not built")
def test_kernel_rows_and_the_memory_only_lattice(tmp_path, monkeypatch):
    monkeypatch.setattr(kernel, "STEPS", {300: (2, 0), 100: (1, 0)})
    plan = Plan(mode="test", kernel_sizes=(300,), kernel_repeats=1, memory_sizes=(100,))
    ctx = Context(plan=plan, out=tmp_path, runner=None, recorder=None)
    res = kernel.run(ctx)
    df = pd.read_csv(tmp_path / "kernel.csv")
    assert len(df) == len(kernel.VARIANTS) + 1 and "error" not in df
    assert set(df[df["grains"] > 200]["variant"]) == set(kernel.VARIANTS)
    mem = df[df["grains"] < 200]
    assert list(mem["variant"]) == ["sequential, 1 thread"] and mem["runs"].iloc[0] == 1
    # a lattice of ~100 discs in rows: about 3 contacts per grain, all closed
    assert 2.0 < mem["contacts"].iloc[0] / mem["grains"].iloc[0] < 3.1
    assert (df["bytes_per_grain"] > 0).all() and (df["ns_per_contact_sweep"] > 0).all()
    assert set(df["lanes"]) <= {"avx512", "avx2", "scalar"} and df["lanes"].nunique() == 1
    assert set(res["thread_speedup"]) == {str(int(df["grains"].max()))}
