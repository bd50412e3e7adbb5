"""`diff`: metrics of two synthetic runs with known answers, and the refusals."""
import json
import math
import shutil

import numpy as np
import pytest

from comparison import cli, diff
from comparison.runio import read_run
from synthetic import make_run, scene_file

T = np.arange(0, 0.01 + 1e-12, 1e-4)


@pytest.fixture
def sc(tmp_path):
    return scene_file(tmp_path)


def _pair(tmp_path, sc, fa, fb, breaks_a=(), breaks_b=(), tb=T, **kw):
    a = make_run(tmp_path / "a", sc, T, fa(T), breaks=breaks_a, engine="ea")
    b = make_run(tmp_path / "b", sc, tb, fb(tb), breaks=breaks_b, engine="eb", **kw)
    return read_run(a), read_run(b)


def test_identical_runs_give_zero_everywhere(tmp_path, sc):
    ra, rb = _pair(tmp_path, sc, lambda t: 1e8 * t, lambda t: 1e8 * t,
                   [(0.005, 0.005)], [(0.005, 0.005)])
    res = diff.compute(ra, rb)
    for r in res.rows:
        if r.metric.startswith("rel_"):
            assert r.value == 0.0, r
    assert res.find("first_break", "breakage", "time").value == 0.0
    assert res.find("breakages", "count", "displacement", "all").value == 0
    assert res.find("mass_lost_fraction", "mass").a == pytest.approx(0.133609, abs=1e-6)


def test_scaled_run_and_the_pre_break_window(tmp_path, sc):
    # equal until A breaks at 5 ms, then B is 5 % higher
    fb = lambda t: 1e8 * t * np.where(t >= 0.005, 1.05, 1.0)
    ra, rb = _pair(tmp_path, sc, lambda t: 1e8 * t, fb, [(0.005, 0.005)], [(0.0062, 0.005)])
    res = diff.compute(ra, rb)
    for axis in ("time", "displacement"):
        for q in ("piston_stress", "rev_syy"):
            assert res.find("rel_L2", q, axis, "pre-break").value < 1e-12
            assert res.find("rel_Linf", q, axis, "all").value == pytest.approx(0.05, rel=1e-9)
    pre = res.find("rel_L2", "piston_stress", "time", "pre-break")
    assert "[0, 0.0049]" in pre.note  # the last sample of both runs before the first breakage
    ft = res.find("first_break", "breakage", "time")
    assert (ft.a, ft.b) == (0.005, 0.0062) and ft.value == pytest.approx(0.0012)
    fd = res.find("first_break", "breakage", "displacement")
    assert fd.value == pytest.approx(0.5 * 0.0012)  # piston at 0.5 m/s


def test_shifted_run_on_a_different_grid(tmp_path, sc):
    tau = 2e-4
    tb = np.arange(0, 0.01 + 1e-12, 3e-4)
    ra, rb = _pair(tmp_path, sc, lambda t: 1e8 * t, lambda t: 1e8 * (t - tau), tb=tb)
    res = diff.compute(ra, rb, windows=("all",))
    linf = res.find("rel_Linf", "piston_stress", "time", "all")
    assert linf.value == pytest.approx(tau / 0.0099, rel=1e-6)  # overlap ends at B's 9.9 ms
    note = res.find("rel_L2", "piston_stress", "time", "all").note
    assert note.startswith("100 points")  # A is the denser run on the overlap


def test_breakage_counts_and_missing_breakage(tmp_path, sc):
    ra, rb = _pair(tmp_path, sc, lambda t: 1e8 * t, lambda t: 1e8 * t,
                   [(0.002, 0.005), (0.003, 0.005), (0.004, 0.005)], [])
    res = diff.compute(ra, rb)
    n = res.find("breakages", "count", "displacement", "all")
    assert (n.a, n.b, n.value) == (3, 0, 3)
    ft = res.find("first_break", "breakage", "time")
    assert math.isnan(ft.value) and "no breakage in eb" in ft.note
    pre = res.find("rel_L2", "piston_stress", "time", "pre-break")
    assert pre.value == 0.0


def test_noisy_run(tmp_path, sc):
    rng = np.random.default_rng(7)
    noise = rng.normal(0, 1e3, T.size)
    base = lambda t: 1e5 + 0 * t
    ra, rb = _pair(tmp_path, sc, base, lambda t: base(t) + noise)
    v = diff.compute(ra, rb).find("rel_L2", "piston_stress", "time", "all").value
    assert v == pytest.approx(np.sqrt(np.mean(noise ** 2)) / 1e5, rel=1e-9)


def test_failed_partial_empty_and_disjoint_runs_are_refused(tmp_path, sc, capsys):
    a = make_run(tmp_path / "a", sc, T, 1e8 * T)
    # a partial folder (the run never finished)
    shutil.copytree(a, tmp_path / "p.partial")
    assert cli.main(["diff", str(a), str(tmp_path / "p")]) == 1
    assert "did not finish" in capsys.readouterr().err
    # empty history
    e = make_run(tmp_path / "e", sc, T[:0], 0.0)
    assert cli.main(["diff", str(a), str(e)]) == 1
    assert "0 row(s); nothing to compare" in capsys.readouterr().err
    # status failed in a complete-looking folder
    f = make_run(tmp_path / "f", sc, T, 1e8 * T)
    meta = json.loads((f / "run.json").read_text())
    meta.update(status="failed", message="segfault")
    (f / "run.json").write_text(json.dumps(meta))
    assert cli.main(["diff", str(a), str(f)]) == 1
    assert "status failed (segfault)" in capsys.readouterr().err
    # no overlap in time
    d = make_run(tmp_path / "d", sc, T + 1.0, 1e8 * T)
    assert cli.main(["diff", str(a), str(d)]) == 1
    assert "do not overlap in time" in capsys.readouterr().err


def test_cli_prints_and_writes_csv_and_json(tmp_path, sc, capsys):
    a = make_run(tmp_path / "a", sc, T, 1e8 * T, breaks=[(0.005, 0.005)], engine="ea")
    b = make_run(tmp_path / "b", sc, T, 1.02e8 * T, breaks=[(0.005, 0.005)], engine="eb",
                 status="not_converged", failed_steps={"not_converged": 12})
    prefix = tmp_path / "out" / "d"
    assert cli.main(["diff", str(a), str(b), "--window", "pre-break", "--out", str(prefix)]) == 0
    out = capsys.readouterr().out
    assert "rel_L2" in out and "2 %" in out and "12 failed steps" in out
    data = json.loads((tmp_path / "out" / "d.json").read_text())
    assert data["runs"][1]["status"] == "not_converged"
    assert {r["window"] for r in data["rows"] if r["metric"] == "rel_L2"} == {"pre-break"}
    csv = (tmp_path / "out" / "d.csv").read_text().splitlines()
    assert csv[0] == "metric,quantity,axis,window,a,b,value,unit,note"
    assert cli.main(["diff", str(a), str(b)]) == 0  # default prefix beside the runs
    assert (tmp_path / "diff_a_b.json").is_file()


def test_a_stale_run_beside_an_unfinished_one_is_named(tmp_path, sc, capsys):
    a = make_run(tmp_path / "a", sc, T, 1e6 * T, engine="ea")
    b = make_run(tmp_path / "b", sc, T, 1e6 * T, engine="eb")
    (tmp_path / "b.partial").mkdir()
    assert diff.main(str(a), str(b), out=str(tmp_path / "d")) == 0
    err = capsys.readouterr().err
    assert "RUN_B" in err and "b.partial" in err and "did not finish" in err
