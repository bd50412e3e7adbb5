"""Absurd input ends as bad input (exit 2, one line, nothing written) or as an honest run,
never as a run that simulated nothing, a hang, an abort or a traceback (issue 14,
defects 3, 5, 6), in every engine."""
import os
import resource
import subprocess
from pathlib import Path

import pytest

from comparison import runner
from robust_helpers import ENGINES, REPO, SCENE, lines, run, status, tree

COLUMN = REPO / "scenes" / "verification" / "column.toml"


def _bad_input(r, tmp_path, *words):
    assert r.returncode == 2, (r.returncode, r.stderr)
    msg = lines(r.stderr)
    assert len(msg) == 1, r.stderr
    for w in words:
        assert w in msg[0], msg[0]
    assert "Traceback" not in r.stderr
    assert [p.name for p in tmp_path.iterdir() if p.name != "in"] == []
    return msg[0]


@pytest.mark.parametrize("sets", [["duration=1e308", "output_interval=1e308"],
                                  ["duration=0.04", "output_interval=0.04",
                                   "engine.reference.dt=1e-300", "engine.yade.dt_safety=1e-300"]],
                         ids=["duration", "dt"])
@pytest.mark.parametrize("engine", ENGINES)
def test_a_step_count_beyond_the_limit_is_bad_input(engine, sets, tmp_path):
    r = run(engine, tmp_path / "r", sets)
    _bad_input(r, tmp_path, "expected at most 1000000000.0 steps", "dt")


@pytest.mark.parametrize("engine", ENGINES)
def test_too_many_history_rows_are_bad_input(engine, tmp_path):
    r = run(engine, tmp_path / "r", ["output_interval=1e-300"])
    _bad_input(r, tmp_path, "output_interval", "history rows")


@pytest.mark.parametrize("engine", ENGINES)
def test_a_grains_file_outside_the_scene_is_refused_without_showing_it(engine, tmp_path):
    r = run(engine, tmp_path / "r", ["grains.file=../../../../../../../etc/passwd"])
    msg = _bad_input(r, tmp_path, "[grains] file")
    assert "root:" not in r.stderr and msg.endswith('"../../../../../../../etc/passwd" '
                                                   '(from --set grains.file=../../../../../../'
                                                   '../etc/passwd)')


@pytest.mark.parametrize("engine", ENGINES)
def test_a_scene_name_that_is_a_path_is_refused(engine, tmp_path):
    r = run(engine, tmp_path / "r", ["name=../../../victim"])
    _bad_input(r, tmp_path, "name: expected")


@pytest.mark.parametrize("kind", ["fifo", "zero"])
@pytest.mark.parametrize("engine", ENGINES)
def test_a_scene_that_is_not_a_regular_file_is_refused(engine, kind, tmp_path):
    (tmp_path / "in").mkdir()
    if kind == "fifo":
        scene = tmp_path / "in" / "s.toml"
        os.mkfifo(scene)
    else:
        scene = "/dev/zero"
    r = run(engine, tmp_path / "r", [], scene=scene, timeout=30)
    _bad_input(r, tmp_path, "not a regular file")


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))


@pytest.mark.parametrize("engine", ENGINES)
def test_two_grains_far_apart_run_in_bounded_memory(engine, tmp_path):
    sets = ["box.width=2e6", "grains.x=[0.02,1e6]", "grains.y=[0.005,1e6]",
            "grains.radius=[0.005,0.005]", "duration=2e-4", "output_interval=1e-4",
            "snapshot_times=[]"]
    r = run(engine, tmp_path / "r", sets, scene=COLUMN, preexec_fn=_limit_memory)
    assert r.returncode == 0, r.stderr
    assert status(tmp_path / "r")["status"] == "ok"


@pytest.mark.parametrize("engine", ENGINES)
def test_an_absurd_density_is_not_a_traceback(engine, tmp_path):
    # (thickness = 1e308 is refused by the schema since YADE crashed on it: invalid_scenes/)
    r = run(engine, tmp_path / "r", ["material.density=1e308", "duration=2e-4",
                                     "snapshot_times=[]"])
    assert "Traceback" not in r.stderr
    if r.returncode == 2:                # YADE: cannot build the bodies
        _bad_input(r, tmp_path, "YADE cannot build the scene")
    else:                                # the reference: the solve is NaN at once
        assert r.returncode == 3, r.stderr
        assert status(tmp_path / "r")["status"] == "unstable"


def test_the_runner_never_removes_a_folder_that_is_not_a_run(tmp_path):
    out = tmp_path / "reference"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    before = tree(tmp_path)
    task = runner.Task("reference", SCENE, ("duration=5e-4",), out)
    res = runner.execute(task, {}, ["/bin/true"], dict(os.environ))
    assert res.status == "bad input" and "not a run folder" in res.message
    assert tree(tmp_path) == before


def test_yade_leaves_no_temporary_folder(tmp_path):
    code = ("import sys; sys.path.insert(0, %r)\n"
            "from yade_scripts import boot\nboot.import_yade()\n"
            "from yade import O\nprint(O.tmpFilename())\n") % str(REPO)
    from robust_helpers import PYTHON, env
    r = subprocess.run([PYTHON, "-c", code], env=env("yade"), capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    d = Path(r.stdout.strip().splitlines()[-1]).parent
    assert d.name.startswith("yade-") and not d.exists()
