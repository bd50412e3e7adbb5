"""Regression against the stored curves of tests/curves/ (rewritten only by `make regold`)."""

import numpy as np
import pandas as pd
import pytest

from comparison import regression
from comparison.runio import read_run
from conftest import REPO
from engine_runs import ENGINES, case_run
from synthetic import make_run, scene_file

T = np.arange(0, 0.01 + 1e-12, 1e-4)


def _df(**cols):
    return pd.DataFrame({"time": T[:5], **cols})


def test_equal_curves_pass_and_empty_cells_are_equal():
    tol, _ = regression.tolerances("reference")
    a = _df(piston_stress=[0.0, 1e5, 2e5, np.nan, 4e5], grains=[32] * 5)
    assert regression.compare(a, a.copy(), tol).ok


def test_relative_error_with_an_absolute_floor():
    tol = {"time": (0, 0), "x": (1e-6, 1e-3)}
    a = _df(x=[0.0, 1e-4, 1.0, 2000.0, 3000.0])
    b = _df(x=[5e-4, -5e-4, 1.0 + 5e-4, 2000.0 * (1 + 5e-7), 3000.0])  # floor / rel
    assert regression.compare(a, b, tol).ok
    b = _df(x=[0.0, 1e-4, 1.0, 2000.0 * (1 + 1e-5), 3000.0 * (1 + 1e-4)])
    res = regression.compare(a, b, tol)
    assert not res.ok
    assert "first differing row 3 (time 0.0003): column x: stored 2000.0" in res.message
    assert "worst column x: relative error 0.0001 at row 4" in res.message


def test_first_row_and_worst_column_are_reported_separately():
    tol = {"time": (0, 0), "p": (1e-9, 0.0), "q": (1e-9, 0.0)}
    a = _df(p=[1.0] * 5, q=[1.0] * 5)
    b = _df(p=[1.0, 1.0 + 1e-8, 1.0, 1.0, 1.0], q=[1.0, 1.0, 1.0, 1.5, 1.0])
    msg = regression.compare(a, b, tol).message
    assert "first differing row 1" in msg and "column p" in msg
    assert "worst column q: relative error 0.333" in msg


def test_nan_against_a_number_and_row_counts_differ():
    tol = {"time": (0, 0), "x": (1e-6, 1.0)}
    assert not regression.compare(_df(x=[np.nan, 0, 0, 0, 0]), _df(x=[0.0] * 5), tol).ok
    res = regression.compare(_df(x=[0.0] * 5), _df(x=[0.0] * 5).iloc[:4], tol)
    assert not res.ok and "row count: stored 5, new 4" in res.message


def test_counts_are_exact_and_tolerances_are_tight_for_the_reference():
    tol, why = regression.tolerances("reference")
    assert tol["grains"] == (0.0, 0.0) and tol["broken"] == (0.0, 0.0)
    assert tol["piston_stress"][0] <= 1e-9 and "deterministic" in why
    ytol, ywhy = regression.tolerances("yade")
    assert ytol["piston_stress"][0] > tol["piston_stress"][0] and "bit-identical" in ywhy


def test_header_round_trip(tmp_path):
    sc = scene_file(tmp_path)
    run = read_run(make_run(tmp_path / "r", sc, T, 1e8 * T, engine="reference"))
    case = regression.Case("column", "scenes/verification/column.toml")
    path = regression.write_curve(tmp_path / "c.csv", run, case, "because")
    text = path.read_text()
    assert text.startswith("# stored curve v1")
    head, df = regression.read_curve(path)
    assert head["engine"] == "reference" and head["engine_version"] == "reference 1.0"
    assert head["reason"] == "because" and head["scene"] == case.scene
    assert len(head["scene_sha256"]) == 64 and head["date"]
    assert head["tolerance"]["piston_stress"] == regression.tolerances("reference")[0]["piston_stress"]
    assert list(df.columns) == regression.COLUMNS
    assert regression.compare(df, regression.read_history(run.path), head["tolerance"]).ok
    # float text round-trips exactly
    new = regression.read_history(run.path)
    assert (df["piston_stress"].to_numpy() == new["piston_stress"].to_numpy()).all()
    body = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    assert body == (run.path / "history.csv").read_text().splitlines()  # the engine's own text


def test_missing_stored_curve_fails(tmp_path):
    res = regression.check("reference", regression.BY_NAME["column"], tmp_path / "x",
                           root=tmp_path)
    assert not res.ok and "no stored curve" in res.message and "make regold" in res.message


def test_stale_scene_hash_fails(tmp_path):
    sc = scene_file(tmp_path)
    run_dir = make_run(tmp_path / "r", sc, T, 1e8 * T, engine="reference")
    case = regression.BY_NAME["column"]
    path = regression.write_curve(regression.curve_path("reference", "column", tmp_path),
                                  read_run(run_dir), case, "")
    path.write_text(path.read_text().replace(regression.sha256_file(REPO / case.scene), "0" * 64))
    res = regression.check("reference", case, run_dir, root=tmp_path)
    assert not res.ok and "changed since the curve was stored" in res.message


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("case", [c.name for c in regression.CASES])
def test_stored_curve(engine, case):
    res = regression.check(engine, regression.BY_NAME[case], case_run(engine, case))
    assert res.ok, res.message
