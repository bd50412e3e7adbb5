"""comparison/bench/targets.py: the issues' speed targets judged from run.json files."""
import pytest

from comparison.bench import targets, timing


def _point(tmp_path, engine, walls, status="not_converged", shares=None):
    p = timing.Point(engine, tmp_path / "s.toml", [], tmp_path / engine)
    shares = shares or [None] * len(walls)
    p.attempts = [timing.Attempt(0 if status == "ok" else 3, w, w + 1.0, 1, "h",
                                 meta={"status": status, "parameters": {"hook_share": s}})
                  for w, s in zip(walls, shares)]
    p.meta = p.attempts[-1].meta
    return p


def _by(rows):
    return {(r["engine"], r["quantity"]): r for r in rows}


def test_verdicts_use_medians_and_the_limits(tmp_path):
    pts = {"reference": _point(tmp_path, "reference", [0.9, 12.0, 11.0]),
           "yade": _point(tmp_path, "yade", [20.0, 16.0, 17.0], "ok", [0.30, 0.18, 0.19])}
    v = _by(targets.verdicts(pts))
    assert v["reference", "wall_s"]["measured"] == 11.0 and v["reference", "wall_s"]["met"] is False
    assert v["yade", "wall_s"]["measured"] == 17.0 and v["yade", "wall_s"]["met"] is True
    assert v["yade", "hook_share"]["measured"] == pytest.approx(0.19)
    assert v["yade", "hook_share"]["met"] is True
    assert v["yade", "hook_share"]["runs"] == 3


def test_a_run_that_did_not_finish_is_no_result_not_a_fast_run(tmp_path):
    pts = {"reference": _point(tmp_path, "reference", [0.01], "unstable")}
    v = _by(targets.verdicts(pts))
    assert v["reference", "wall_s"]["measured"] is None and v["reference", "wall_s"]["met"] is None
    assert v["yade", "wall_s"]["status"] == "not run" and v["yade", "hook_share"]["met"] is None


def test_solve_breakdown_shares():
    meta = {"stats": {"solves": {
        "converged": {"steps": 10, "sweeps": 200, "contact_sweeps": 1000.0},
        "jam_detected": {"steps": 5, "sweeps": 300, "contact_sweeps": 3000.0},
        "iteration_cap": {"steps": 0, "sweeps": 0, "contact_sweeps": 0.0}}},
        "timing": {"solve_seconds_by_ending": {"converged": 1.0, "jam_detected": 3.0,
                                               "iteration_cap": 0.0}}}
    rows = {r["ending"]: r for r in targets.solve_breakdown(meta)}
    assert rows["converged"]["sweeps_per_step"] == 20 and rows["jam_detected"]["sweeps_per_step"] == 60
    assert rows["iteration_cap"]["sweeps_per_step"] is None
    assert rows["jam_detected"]["contact_sweep_share"] == pytest.approx(0.75)
    assert rows["converged"]["solve_share"] == pytest.approx(0.25)
    assert sum(r["solve_share"] for r in rows.values()) == pytest.approx(1.0)


def test_phase_breakdown_of_a_real_run_adds_up_to_its_wall_time():
    import json
    from engine_runs import case_run
    meta = json.loads((case_run("reference", "oedometer32") / "run.json").read_text())
    rows = targets.phase_breakdown(meta)
    names = [r["phase"] for r in rows]
    assert names == ["setup", "detection", "solve", "solve: Newton stage", "integration",
                     "stress", "fragmentation", "output", "other"]
    phases = [r for r in rows if r["phase"] != "solve: Newton stage"]
    assert all(r["seconds"] >= 0 for r in rows)
    assert sum(r["share"] for r in phases) == pytest.approx(1.0, abs=1e-6)
    by = {r["phase"]: r["seconds"] for r in rows}
    assert by["solve: Newton stage"] <= by["solve"]
    assert by["solve"] > by["detection"] > 0     # 5 ms of the press: the solve dominates


def test_phase_breakdown_of_a_run_without_phases_is_empty():
    assert targets.phase_breakdown({"timing": {"solve_seconds": 1.0}, "wall_seconds": 2.0}) == []
