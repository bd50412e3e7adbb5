"""snapshot_interval: evenly spaced snapshots besides snapshot_times, the same in both
engines (issue 14: a run that feeds the report's animation and ParaView's time series)."""
import pytest

from robust_helpers import ENGINES, run, status

EXPECT = [0.0, 0.0005, 0.001, 0.002]   # k * 0.001 for k = 0..2, and the explicit 0.0005


@pytest.mark.parametrize("engine", ENGINES)
def test_snapshots_at_the_interval_and_the_given_times(engine, tmp_path):
    out = tmp_path / "r"
    # 0.001 is in both lists: taken once
    r = run(engine, out, ["duration=0.002", "snapshot_times=[0.0005, 0.001]",
                          "snapshot_interval=0.001"])
    assert r.returncode == 0, r.stderr
    snaps = status(out)["snapshots"]
    assert [s["requested"] for s in snaps] == EXPECT
    for s in snaps:
        assert (out / "snapshots" / f"{s['file']}.grains.csv").is_file()
        assert (out / "snapshots" / f"{s['file']}.contacts.csv").is_file()
    assert len(list((out / "snapshots").glob("*.grains.csv"))) == len(EXPECT)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("sets,words", [
    (["snapshot_interval=1e-7"], "snapshot_interval: expected a number >= 1e-06"),
    (["duration=0.02", "snapshot_interval=1e-6"], "expected at most 10000 snapshots"),
    (["duration=0.002", "snapshot_times=[]", "snapshot_interval=0.01"],
     "snapshot_interval: expected a number <= duration"),
])
def test_a_bad_interval_is_bad_input(engine, sets, words, tmp_path):
    out = tmp_path / "r"
    r = run(engine, out, sets)
    assert r.returncode == 2 and words in r.stderr, r.stderr
    assert not out.exists() and not (tmp_path / "r.partial").exists()
