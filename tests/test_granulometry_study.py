"""The granulometry sweep end to end on one tiny reference run: tasks, reuse, the page."""
import pandas as pd
import pytest

from comparison import engines
from comparison.granulometry import families, study


@pytest.fixture
def tiny_mode(monkeypatch):
    monkeypatch.setitem(study.MODES, "tiny", {
        "seeds": (1,), "sets": ("duration=0.003", "snapshot_times=[0.0, 0.003]")})
    return "tiny"


@pytest.mark.skipif(engines.get("reference").unavailable() is not None,
                    reason="dem2d not built")
def test_sweep_reuses_and_writes_the_page(tmp_path, tiny_mode):
    assert families.packing_path("mono", 1).is_file()
    pre = {}
    table, _ = study.sweep(tiny_mode, jobs=1, engines=["reference"], root=tmp_path,
                           fams=["mono"], stats=pre)
    assert list(table["status"]) == ["ok"] and not table["reused"].any()
    run = tmp_path / "results" / "granulometry" / "tiny" / "mono" / "seed1" / "reference"
    assert list(pre) == [str(run)] and pre[str(run)][1] is None   # its statistics, no error
    assert (run / "run.json").is_file() and (run / "task.json").is_file()
    again, _ = study.sweep(tiny_mode, jobs=1, engines=["reference"], root=tmp_path,
                           fams=["mono"])
    assert again["reused"].all()
    assert study.main("report", tiny_mode, root=tmp_path) == 0
    page = (tmp_path / "reports" / "granulometry" / "index.html").read_text()
    for h in ("1. How are the contact forces", "2. Which fragmentation", "3. What is the overall",
              "What this shows", "force_pdf.csv", "contribution.csv"):
        assert h in page
    snaps = pd.read_csv(tmp_path / "results" / "granulometry" / "tiny" / "stats" / "snapshots.csv")
    assert set(snaps["snapshot"]) == {0.0, 0.003}
    assert snaps["contacts_n"].min() > 50
    # README's table is generated from the same statistics (here: one run, one engine)
    from comparison import readme
    from comparison.granulometry import report
    stats, _ = study.collect(tiny_mode, tmp_path)
    table_md = report.readme_table(stats)
    row = [ln for ln in table_md.splitlines() if ln.startswith("| mono |")]
    assert len(row) == 1 and row[0].count("|") == 10 and "—" not in row[0], table_md
    strong = _last(snaps)["strong_fraction"].iloc[0]
    assert f"{100 * strong:.0f} %" in row[0]
    fake = tmp_path / "README.md"
    fake.write_text("before\n<!-- granulometry:begin -->\nold\n<!-- granulometry:end -->\nafter\n")
    assert readme.put("granulometry", table_md, fake)
    assert fake.read_text() == (f"before\n<!-- granulometry:begin -->\n{table_md}\n"
                                "<!-- granulometry:end -->\nafter\n")


def _last(snaps):
    return snaps[snaps["snapshot"] == snaps["snapshot"].max()]


@pytest.mark.skipif(engines.get("reference").unavailable() is not None,
                    reason="dem2d not built")
def test_two_workers_take_each_runs_statistics_as_it_ends(tmp_path, tiny_mode):
    pre = {}
    table, _ = study.sweep(tiny_mode, jobs=2, engines=["reference"], root=tmp_path,
                           fams=["mono", "bi"], stats=pre)
    assert list(table["status"]) == ["ok", "ok"] and sorted(pre) == sorted(table["run"])
    with_pre, _ = study.collect(tiny_mode, tmp_path, pre=pre)
    alone, _ = study.collect(tiny_mode, tmp_path)      # recomputed here: the same frames
    for k in ("snapshots", "summary", "force_hist"):
        pd.testing.assert_frame_equal(with_pre[k], alone[k])
