"""The YADE engine run for real on small scenes (issue 4's tests).

Each run goes through the engine plug-in's own command line (comparison.engines.yade),
so the tests exercise exactly what the comparison launches. Runs are made once per
module and shared; the whole file costs about a minute of YADE time.
"""
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from comparison import schema
from comparison.engines.yade import YadeEngine
from comparison.runio import read_run
from comparison.scene import load_scene

REPO = Path(__file__).resolve().parent.parent
ENGINE = YadeEngine()
COLUMN = REPO / "scenes" / "verification" / "column.toml"
DISC = REPO / "scenes" / "verification" / "disc_break.toml"
STUDY = REPO / "scenes" / "oedometer32.toml"


def oedometer():
    return STUDY


def touching_piston():
    """--set piston.y0 0.2 mm above the packing: loaded within the first milliseconds."""
    g = load_scene(oedometer()).grains
    return "piston.gap=0.0002"


def run(scene, out, *sets, timeout=600):
    why = ENGINE.unavailable()
    if why:
        pytest.fail(f"the yade engine must be available: {why}")
    p = subprocess.run(ENGINE.command(Path(scene), Path(out), list(sets)), env=ENGINE.env(),
                       capture_output=True, text=True, timeout=timeout)
    return p


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Lazily made runs, keyed by name: (CompletedProcess, folder)."""
    base = tmp_path_factory.mktemp("yade_runs")
    made = {}

    def get(name, scene, *sets):
        if name not in made:
            out = base / name
            made[name] = (run(scene, out, *sets), out)
        return made[name]
    return get


def ok_run(runs, name, scene, *sets):
    p, out = runs(name, scene, *sets)
    assert p.returncode == 0, p.stderr[-2000:]
    return read_run(out)


# ---------------------------------------------------------------- column at rest
def test_column_comes_to_rest_and_contacts_carry_the_weight(runs):
    r = ok_run(runs, "column", COLUMN)
    scene = load_scene(COLUMN)
    g = -scene["gravity"][1]
    rad = scene.grains["radius"]
    m = scene["material.density"] * math.pi * rad ** 2 * scene["thickness"]
    grains, contacts = r.snapshots[max(r.snapshots)]
    # disc k carries the weight of itself and of the discs above it
    order = np.argsort(scene.grains["y"])
    below = np.cumsum(m[order][::-1])[::-1] * g
    for k, gid in enumerate(order):
        other = -1 if k == 0 else int(order[k - 1])
        c = contacts[((contacts.i == gid) & (contacts.j == other))
                     | ((contacts.i == other) & (contacts.j == gid))]
        assert len(c) == 1, f"disc {gid}: contact with {other} missing"
        assert c.fn.iloc[0] == pytest.approx(below[k], rel=0.01)
        # README's stress: sigma_yy = -(F_below + F_above) r / (pi r^2 T)
        above = below[k + 1] if k + 1 < len(order) else 0.0
        syy = -(below[k] + above) / (math.pi * rad[gid] * scene["thickness"])
        assert grains[grains.id == gid].syy.iloc[0] == pytest.approx(syy, rel=0.01)
    assert len(contacts) == len(order)              # no other contact (walls are 2 cm away)
    h = r.history
    assert h.kinetic_energy.iloc[-1] < 1e-9          # at rest
    assert h.floor_force.iloc[-1] == pytest.approx(m.sum() * g, rel=0.01)
    assert h.unbalanced_force.iloc[-1] < 1e-3


# ---------------------------------------------------------------- disc breaks at sigma_c pi r T / 2
def test_disc_breaks_at_the_diametral_force(runs):
    r = ok_run(runs, "disc", DISC)
    scene = load_scene(DISC)
    rad = float(scene.grains["radius"][0])
    T = scene["thickness"]
    F = scene["material.compressive_strength"] * math.pi * rad * T / 2
    assert len(r.breakage) == 1
    b = r.breakage.iloc[0]
    area = scene["box.width"] * T
    applied = (scene["piston.pressure0"] + scene["piston.pressure_rate"] * b.time) * area
    assert applied == pytest.approx(F, rel=0.01)
    assert b.s2 == pytest.approx(-scene["material.compressive_strength"], rel=0.01)
    assert abs(b.s1) < 0.01 * abs(b.s2)
    assert abs(b.angle) == pytest.approx(math.pi / 2, abs=1e-3)   # s2 vertical, in (-pi/2, pi/2]
    frags = [int(x) for x in str(b.fragments).split()]
    assert frags == list(range(1, 13))
    h = r.history
    assert h.grains.iloc[-1] == 12 and h.broken.iloc[-1] == 1
    # the time step was recomputed at the breakage: the a/11 fragments govern it
    p = r.meta["parameters"]
    assert p["dt_changes"] == 1
    assert p["dt_min"] / p["dt_max"] == pytest.approx(math.sqrt(1 / 11), rel=1e-9)
    frac = sum(rr * rr for rr, _, _ in schema.load().pattern("apollonian12"))
    assert h["mass"].iloc[-1] / h["mass"].iloc[0] == pytest.approx(frac, rel=1e-12)
    # the piston force just before the breakage is the applied force (quasi-static)
    before = h[h.time < b.time].dropna(subset=["piston_force"]).iloc[-1]
    assert before.piston_force == pytest.approx(
        (scene["piston.pressure_rate"] * before.time) * area, rel=0.01)


def test_fragments_have_the_reference_geometry_and_orientation(runs):
    r0 = ok_run(runs, "disc", DISC)
    tb = float(r0.breakage.time.iloc[0])
    # the same run (deterministic) with a snapshot at the breakage step: the fragments
    # are there, just appended, at their initial places and velocities
    r = ok_run(runs, "disc_snap", DISC, f"snapshot_times=[{tb!r}]")
    assert r.breakage.equals(r0.breakage)
    b = r.breakage.iloc[0]
    grains, _ = r.snapshots[tb]
    phi1 = b.angle - math.pi / 2 if b.angle > 0 else b.angle + math.pi / 2
    e1 = np.array([math.cos(phi1), math.sin(phi1)])
    e2 = np.array([-math.sin(phi1), math.cos(phi1)])
    pattern = schema.load().pattern("apollonian12")
    assert list(grains.id) == list(range(1, 13))
    for (_, g), (fr, fx, fy) in zip(grains.iterrows(), pattern):
        assert g.parent == 0 and g.generation == 1
        assert g.radius == pytest.approx(fr * b.radius, rel=1e-12)
        c = np.array([b.x, b.y]) + b.radius * (fx * e1 + fy * e2)
        assert (g.x, g.y) == pytest.approx(tuple(c), abs=1e-12)
    # the parent's rigid velocity field: v_k = v + w x (c_k - c), w inherited
    w = grains.omega.to_numpy()
    assert np.all(w == w[0])
    d = np.c_[grains.x - b.x, grains.y - b.y]
    v = np.c_[grains.vx, grains.vy] - w[0] * np.c_[-d[:, 1], d[:, 0]]
    assert np.abs(v - v[0]).max() <= 1e-12 * max(1.0, np.abs(v).max())


def test_conserve_mode_keeps_the_parents_mass(runs):
    r = ok_run(runs, "disc_conserve", DISC, "fragmentation.mass=conserve", "duration=0.0105",
               "snapshot_times=[0.0105]")
    assert len(r.breakage) == 1
    h = r.history
    assert h["mass"].iloc[-1] == pytest.approx(h["mass"].iloc[0], rel=1e-12)


# ---------------------------------------------------------------- output format, bad input, instability
def test_output_is_run_output_v1(runs):
    for name, scene in (("column", COLUMN), ("disc", DISC)):
        r = ok_run(runs, name, scene)
        assert r.engine == "yade" and r.meta["engine_version"].startswith("YADE 2023")
        assert r.extra_columns == ["unbalanced_force"]
        assert r.status == "ok" and r.meta["failed_steps"] == {"unstable": 0}
        s = load_scene(scene)
        n = int(math.floor(s["duration"] / s["output_interval"] + 1e-9)) + 1
        assert len(r.history) == n
        assert r.history.time.iloc[0] > 0                       # the end of the first step
        t_rows = np.arange(n) * s["output_interval"]
        assert np.all(np.abs(r.history.time - t_rows) <= r.meta["parameters"]["dt_max"])
        assert sorted(r.snapshots) == sorted(s["snapshot_times"])
        p = r.meta["parameters"]
        for k in ("law", "young", "poisson", "en", "dt_safety", "dt_initial", "dt_min", "dt_max"):
            assert k in p
        assert r.meta["dt"] == p["dt_initial"] and p["omp_threads"] == 1
        assert r.meta["scene_sha256"] == s.sha256
        for grains, contacts in r.snapshots.values():
            assert (contacts.fn >= 0).all()
            assert np.allclose(np.hypot(contacts.nx, contacts.ny), 1.0)
            walls = contacts[contacts.j < 0]
            assert set(walls.j) <= {-1, -2, -3, -4} and (walls.i >= 0).all()
            pairs = contacts[contacts.j >= 0]
            assert (pairs.i < pairs.j).all()
    # a floor contact: n points from the grain down into the floor
    _, c = ok_run(runs, "column", COLUMN).snapshots[0.05]
    fl = c[c.j == -1]
    assert (fl.ny == -1.0).all()


def test_bad_scene_exits_2_with_the_loaders_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(COLUMN.read_text().replace("friction = 0.2", 'friction = "rough"'))
    out = tmp_path / "out"
    p = run(bad, out)
    assert p.returncode == 2
    assert p.stderr.strip() == f'{bad}: [material] friction: expected a number, got "rough"'
    assert not out.exists() and not (tmp_path / "out.partial").exists()
    p = run(COLUMN, out, "engine.yade.law=elastic")
    assert p.returncode == 2 and "[engine.yade] law: expected one of" in p.stderr
    assert not out.exists() and not (tmp_path / "out.partial").exists()


def test_too_large_dt_safety_is_unstable_exit_3(runs):
    p, out = runs("unstable", oedometer(), "engine.yade.dt_safety=3.0", "duration=0.002",
                  "snapshot_times=[]", touching_piston())
    assert p.returncode == 3, p.stderr[-2000:]
    r = read_run(out)
    assert r.status == "unstable" and r.meta["failed_steps"] == {"unstable": 1}
    assert "blow-up" in r.meta["message"] or "left the box" in r.meta["message"]
    assert r.meta["simulated_time"] < 0.002
    # nothing after the detection: the curve stops before the end
    assert len(r.history) < 21


def test_slow_blow_up_of_the_compressed_packing_is_unstable_exit_3(runs):
    """dt_safety 0.9 is stable for one contact but not for the jammed, fragmented packing
    (a kinematic piston, fragments that do not break again): its stiffest modes grow
    slowly under an energy bound that the piston's work keeps high; the velocity
    correlation between consecutive steps catches them (at 37.6 ms on oedometer32)."""
    p, out = runs("slow_blow_up", oedometer(), "engine.yade.dt_safety=0.9", "snapshot_times=[]",
                  "piston.control=velocity", "fragmentation.max_generation=1", "stress_window=0",
                  touching_piston())
    assert p.returncode == 3, p.stderr[-2000:]
    r = read_run(out)
    assert r.status == "unstable" and "step-scale oscillation" in r.meta["message"]
    assert 0.005 < r.meta["simulated_time"] < 0.04      # late, and before the end
    assert r.meta["parameters"]["min_velocity_correlation"] < 0.5
    assert r.meta["parameters"]["velocity_correlation_test"] is True


def test_undamped_law_rings_without_being_called_unstable(runs):
    """cundall-strack has no dashpot: a stable column keeps its fast contact modes ringing
    (R well below the threshold), so the correlation test is off for it (energy bound only)."""
    p, out = runs("column_cundall", COLUMN, "engine.yade.law=cundall-strack")
    assert p.returncode == 0, p.stderr[-2000:]
    par = read_run(out).meta["parameters"]
    assert par["velocity_correlation_test"] is False
    assert par["min_velocity_correlation"] < 0.5


# ---------------------------------------------------------------- determinism
def test_two_oedometer_runs_give_identical_history(runs):
    sets = ("duration=0.006", "snapshot_times=[0.0005, 0.006]", touching_piston())
    p1, o1 = runs("oed_a", oedometer(), *sets)
    p2, o2 = runs("oed_b", oedometer(), *sets)
    assert p1.returncode == 0 and p2.returncode == 0, p1.stderr[-1000:] + p2.stderr[-1000:]
    assert (o1 / "history.csv").read_bytes() == (o2 / "history.csv").read_bytes()
    assert (o1 / "breakage.csv").read_bytes() == (o2 / "breakage.csv").read_bytes()
    r = read_run(o1)
    assert r.history.contacts.max() > 0 and r.history.piston_force.max() > 0   # it was loaded
    # a stable run's motion is resolved: consecutive steps' velocities correlate (R ~ 1)
    assert r.meta["parameters"]["min_velocity_correlation"] > 0.9


def test_pyrunner_hook_gives_the_same_run(runs):
    p, out = runs("disc_pyrunner", DISC, "engine.yade.hook=pyrunner")
    assert p.returncode == 0, p.stderr[-2000:]
    _, ref = runs("disc", DISC)
    assert (out / "history.csv").read_bytes() == (ref / "history.csv").read_bytes()
    assert (out / "breakage.csv").read_bytes() == (ref / "breakage.csv").read_bytes()
    assert json.loads((out / "run.json").read_text())["parameters"]["hook"] == "pyrunner"


def test_snapshot_stress_is_readmes_formula(runs):
    """At stress_window = 0 a grain's stress is its step's: recompute every grain's stress
    from the snapshot's contacts with README's formula (numpy, independently of
    yade_scripts.stress) and compare (tests/test_yade_window.py checks the window means)."""
    r = ok_run(runs, "oed_tau0", oedometer(), "duration=0.006", "snapshot_times=[0.0005, 0.006]",
               touching_piston(), "stress_window=0")
    scene = load_scene(oedometer())
    T, rho = scene["thickness"], scene["material.density"]
    grains, contacts = max(r.snapshots.values(), key=lambda gc: len(gc[1]))
    assert len(contacts) >= 10
    idx = {int(i): k for k, i in enumerate(grains.id)}
    n = len(grains)
    M = np.zeros((n, 2, 2))
    for c in contacts.itertuples():
        nv = np.array([c.nx, c.ny])
        t = np.array([-c.ny, c.nx])
        f_on_j = c.fn * nv + c.ft * t
        for gid, f in ((c.i, -f_on_j), (c.j, f_on_j)):
            if gid < 0:
                continue
            k = idx[int(gid)]
            b = np.array([c.x - grains.x.iloc[k], c.y - grains.y.iloc[k]])
            M[k] += np.outer(b, f)
    rr = grains.radius.to_numpy()
    m = rho * math.pi * rr ** 2 * T
    w = grains.omega.to_numpy()
    alpha = (M[:, 0, 1] - M[:, 1, 0]) / (0.5 * m * rr ** 2)
    V = math.pi * rr ** 2 * T
    sxx = (M[:, 0, 0] + 0.25 * m * rr ** 2 * w ** 2) / V
    sxy = (M[:, 0, 1] - 0.25 * m * rr ** 2 * alpha) / V
    scale = np.abs(grains.syy).max()
    assert scale > 1e3                                         # loaded by the piston
    assert np.abs(grains.sxx - sxx).max() <= 1e-9 * scale
    assert np.abs(grains.sxy - sxy).max() <= 1e-9 * scale
