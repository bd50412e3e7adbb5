"""Run output v1: the writer's atomic rename, the reader's checks."""
import json

import pytest

from comparison import schema
from comparison.runio import RunFormatError, RunWriter, read_run
from comparison.scene import load_scene

COLS = schema.load().output["history_columns"]


def _write(out, scene, rows=3, fail_at=None):
    with RunWriter(out, "test", "test 1.0", scene, extra_columns=["iterations"]) as w:
        for k in range(rows):
            if k == fail_at:
                raise RuntimeError("boom")
            w.history([k * 1e-3, None, None, None, 1.5, 0.0, 0.0, -1e5, -2e5, 3.0,
                       2, 3, 0, 1e-3, 0.1, 7])
        w.breakage(1e-3, 1, 0.01, 0.02, 0.005, 0, 1.0, -2.0, 0.5, range(2, 14))
        w.snapshot(0.0, 1e-5, [[0, -1, 0, 0.01, 0.005, 0.005, 0.0, 0.0, 0.0, -1.0, -2.0, 0.0]],
                   [[0, -1, 0.01, 0.0, 0.0, -1.0, 7.7e-3, 0.0]])
        w.finish("ok", dt=1e-5, steps=rows, simulated_time=rows * 1e-3,
                 failed_steps={"not_converged": 0}, parameters={"dt": 1e-5}, message="")


@pytest.fixture
def scene(base_scene, write_scene):
    return load_scene(write_scene(base_scene))


def test_round_trip(tmp_path, scene):
    out = tmp_path / "run"
    _write(out, scene)
    assert out.is_dir() and not (tmp_path / "run.partial").exists()
    run = read_run(out)
    assert list(run.history.columns) == COLS + ["iterations"] and run.extra_columns == ["iterations"]
    assert run.history["piston_force"].isna().all()  # empty cells: not applicable
    assert run.history["rev_syy"].iloc[0] == -2e5 and run.ok and run.engine == "test"
    assert run.breakage["fragments"].iloc[0] == " ".join(str(i) for i in range(2, 14))
    grains, contacts = run.snapshots[0.0]
    assert grains["syy"].iloc[0] == -2.0 and contacts["j"].iloc[0] == -1
    meta = json.loads((out / "run.json").read_text())
    assert meta["scene_sha256"] == scene.sha256 and meta["status"] == "ok"


def test_floats_are_written_round_trip_exact(tmp_path, scene):
    out = tmp_path / "run"
    _write(out, scene)
    line = (out / "history.csv").read_text().splitlines()[2]
    assert line.startswith("0.001,,,,1.5,0.0,0.0,-100000.0,-200000.0,3.0,2,3,0,0.001,0.1,7")


def test_a_failing_run_leaves_only_the_partial_folder(tmp_path, scene):
    out = tmp_path / "run"
    with pytest.raises(RuntimeError):
        _write(out, scene, fail_at=1)
    assert not out.exists()
    meta = json.loads((tmp_path / "run.partial" / "run.json").read_text())
    assert meta["status"] == "failed" and "boom" in meta["message"]
    with pytest.raises(RunFormatError, match="did not finish"):
        read_run(out)


def test_a_new_run_replaces_the_old_one_whole(tmp_path, scene):
    out = tmp_path / "run"
    _write(out, scene, rows=5)
    _write(out, scene, rows=2)
    assert len(read_run(out).history) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run", "s.toml"]


def test_reader_rejects_wrong_columns_and_metadata(tmp_path, scene):
    out = tmp_path / "run"
    _write(out, scene)
    text = (out / "history.csv").read_text().replace("piston_force", "pistonforce", 1)
    (out / "history.csv").write_text(text)
    with pytest.raises(RunFormatError, match="history.csv: expected columns"):
        read_run(out)
    _write(out, scene)
    meta = json.loads((out / "run.json").read_text())
    meta["status"] = "great"
    (out / "run.json").write_text(json.dumps(meta))
    with pytest.raises(RunFormatError, match="status 'great'"):
        read_run(out)
    del meta["steps"]
    (out / "run.json").write_text(json.dumps(meta))
    with pytest.raises(RunFormatError, match="missing steps"):
        read_run(out)
    with pytest.raises(RunFormatError, match="no such run folder"):
        read_run(tmp_path / "none")
