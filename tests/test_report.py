"""The report: a self-contained page with every section, from synthetic runs."""
import json
import re

import numpy as np
import pytest

from comparison import engines, verify
from comparison.report import build, diagnose
from comparison.runio import read_run
from comparison.scene import load_scene
from synthetic import make_run, scene_file

T = np.arange(0, 0.01 + 1e-12, 1e-4)


def _snapshot(shift=0.0):
    grains = [[0, -1, 0, 0.01, 0.005, 0.005, 0, 0, 0, 0, -1e5, 0],
              [1, -1, 0, 0.03 + shift, 0.005, 0.005, 0, 0, 0, 0, -1e5, 0],
              [14, 2, 1, 0.02, 0.012, 0.0025, 0, 0, 0, 0, -1e5, 0]]
    contacts = [[0, -1, 0.01, 0.0, 0.0, -1.0, 5.0, 0.0], [0, 14, 0.015, 0.008, 0.7, 0.7, 2.0, 0],
                [1, -3, 0.035, 0.005, 1.0, 0.0, 1.0, 0.0]]
    return grains, contacts


@pytest.fixture
def results(tmp_path):
    sc = scene_file(tmp_path)
    res = tmp_path / "results" / "synthetic"
    conv = np.where((T > 0.006) & (T < 0.008), 0, 1)
    make_run(res / "reference", sc, T, 1e8 * T, breaks=[(0.005, 0.005)], engine="reference",
             status="not_converged", failed_steps={"not_converged": 200},
             extra={"iterations": 10 + 1990 * (1 - conv), "converged": conv},
             snapshot=_snapshot())
    make_run(res / "yade", sc, T[:80], 1.03e8 * T[:80], breaks=[(0.0055, 0.005)], engine="yade",
             status="unstable", extra={"unbalanced_force": np.linspace(1, 0.01, 80)},
             snapshot=_snapshot(0.001))
    for name in engines.REGISTRY:          # a third engine: a plain run, so that the page
        if name not in ("reference", "yade"):  # does not report it missing
            make_run(res / name, sc, T, 1.01e8 * T, breaks=[(0.0052, 0.005)], engine=name,
                     snapshot=_snapshot(0.0005))
    return sc, res


def test_report_has_every_section_and_is_self_contained(tmp_path, results):
    sc, res = results
    ver = tmp_path / "ver"
    verify.write([verify.Check("column", "contact force", "reference", 1.0, 1.0 + 1e-7, "N",
                               1e-7, 1e-5, True, "rigid"),
                  verify.Check("column", "contact force", "yade", 1.0, 1.02, "N", 0.02, 1e-2,
                               False, "soft")], ver)
    path, runs, problems = build.build(load_scene(sc), res, tmp_path / "rep", ver_dir=ver)
    text = path.read_text()
    for h in ("Stress history", "Force chains", "Breakage and mass", "Metrics", "Runs",
              "Solver health", "Verification"):
        assert f"<h2>{h}</h2>" in text
    assert len(re.findall(r'src="data:image/png;base64,', text)) == 4
    assert not re.search(r'(src|href)="(http|//|file:)', text)  # nothing fetched
    assert "1 of 2 checks pass" in text and "FAIL" in text
    assert "200 of" in text and "jammed under the imposed piston velocity" in text
    assert "numerically unstable" in text and "dt_safety" in text
    assert "rel_L2" in text and "first_break" in text
    assert problems == []


def test_report_names_missing_engines(tmp_path, results):
    sc, res = results
    import shutil
    shutil.rmtree(res / "yade")
    path, runs, problems = build.build(load_scene(sc), res, tmp_path / "rep", ver_dir=tmp_path)
    assert "yade" not in runs and "reference" in runs and [p[0] for p in problems] == ["yade"]
    text = path.read_text()
    assert "No run:" in text and "not run" in text  # verification missing too


def test_findings_in_words(tmp_path, results):
    sc, res = results
    ref = read_run(res / "reference")
    words = " ".join(s for _, s in diagnose.findings(ref))
    assert "200 of 1000 steps did not converge" in words
    assert "flagged on 19 of 101 history rows" in words and "max_iterations" in words
    assert list(diagnose.not_converged_rows(ref)) == list(ref.history.time[ref.history.converged == 0])
    ok = read_run(make_run(tmp_path / "ok", sc, T, 1e8 * T))
    assert diagnose.findings(ok)[0][1].startswith("Ran to the end without a failed step")


def test_cli_report_writes_reports_scene(tmp_path, results, monkeypatch):
    from comparison import cli
    sc, res = results
    assert cli.main(["report", str(sc), "--results", str(res), "--out",
                     str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "index.html").stat().st_size > 10000


def test_study_runs_every_engine_then_diffs_and_reports(tmp_path, monkeypatch, capsys):
    from comparison import engines, study
    from conftest import REPO
    from fake_engine import FakeEngine
    for name, f in (("reference", 1.0), ("yade", 1.1)):
        monkeypatch.setitem(engines.REGISTRY, name, FakeEngine(name, f))
    sc = scene_file(tmp_path)
    code = study.main(sc, ["duration=0.005"], root=tmp_path, jobs=2)
    out = capsys.readouterr().out
    assert "reference" in out and "yade" in out and "report:" in out
    res = tmp_path / "results" / "synthetic"
    assert (res / "reference" / "run.json").is_file() and (res / "yade" / "run.json").is_file()
    data = json.loads((res / "diff_reference_yade.json").read_text())
    row = next(r for r in data["rows"] if r["metric"] == "rel_L2" and r["window"] == "all"
               and r["quantity"] == "piston_stress" and r["axis"] == "time")
    assert row["value"] == pytest.approx(0.1, rel=1e-9)
    ver = json.loads((tmp_path / "results" / "verification" / "verification.json").read_text())
    assert {c["scene"] for c in ver["checks"]} == {"column", "tilted_roll", "tilted_slide",
                                                   "disc_break"}
    assert code == 1  # the fake engines do not pass the analytic checks
    html = (tmp_path / "reports" / "synthetic" / "index.html").read_text()
    assert "yade measured against reference" in html and "<h2>Verification</h2>" in html
    assert not (REPO / "results" / "synthetic").exists()


def test_study_never_reads_an_older_run_of_an_engine_that_fails_to_start(tmp_path, monkeypatch,
                                                                         capsys):
    from comparison import engines, study
    from fake_engine import FakeEngine
    for name, f in (("reference", 1.0), ("yade", 1.1)):
        monkeypatch.setitem(engines.REGISTRY, name, FakeEngine(name, f))
    sc = scene_file(tmp_path)
    study.main(sc, ["duration=0.005"], root=tmp_path, with_verification=False)
    res = tmp_path / "results" / "synthetic"
    assert (res / "yade" / "run.json").is_file()
    broken = FakeEngine("yade", 1.1)
    broken.command = lambda scene, out, sets=(): [str(tmp_path / "no-such-binary")]
    broken.fingerprint = lambda: "a rebuilt engine that no longer starts"  # else: reused
    monkeypatch.setitem(engines.REGISTRY, "yade", broken)
    assert study.main(sc, ["duration=0.005"], root=tmp_path, with_verification=False) == 1
    assert not (res / "yade").exists()  # the older run is gone, not reported as this one
    assert "did not run" in capsys.readouterr().out


def test_study_reuses_finished_runs_and_reruns_what_changed(tmp_path, monkeypatch, capsys):
    from comparison import engines, study
    from fake_engine import FakeEngine
    for name, f in (("reference", 1.0), ("yade", 1.1)):
        monkeypatch.setitem(engines.REGISTRY, name, FakeEngine(name, f))
    sc = scene_file(tmp_path)
    study.main(sc, ["duration=0.005"], root=tmp_path, with_verification=False)
    run_json = tmp_path / "results" / "synthetic" / "yade" / "run.json"
    first = run_json.stat().st_mtime_ns
    capsys.readouterr()
    study.main(sc, ["duration=0.005"], root=tmp_path, with_verification=False)
    assert run_json.stat().st_mtime_ns == first
    assert capsys.readouterr().out.count("(reused)") == 2
    study.main(sc, ["duration=0.004"], root=tmp_path, with_verification=False)   # changed
    assert run_json.stat().st_mtime_ns != first
    assert "(reused)" not in capsys.readouterr().out


def test_bench_section_embeds_the_scene_chart_or_says_how_to_make_it(tmp_path):
    import json as _json
    from comparison.report import bench_section
    assert "make bench" in bench_section.section("oedometer32", tmp_path, bench=tmp_path / "none")
    (tmp_path / "summary.json").write_text(_json.dumps({
        "mode": "quick", "date": "d", "cpus": 2, "load_at_start": [0.5],
        "work_precision": {"velocity": {
            "cheapest": [{"group": "reference", "level": 0.01, "setting": "dt=5e-06 s",
                          "wall_s": 0.034, "error": 0.0034}],
            "speed_ratio_yade_over_reference": [{"level": 0.01, "yade_over_reference": 4.85}]}}}))
    html = bench_section.section("oedometer32", tmp_path / "r", bench=tmp_path)
    assert "dt=5e-06 s" in html and "4.85× at 1 %" in html and "../index.html" in html
    assert "dt=5e-06" not in bench_section.section("column", tmp_path / "r", bench=tmp_path)
