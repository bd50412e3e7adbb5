"""The window means and the breakage screen on real YADE states (yade_scripts.breakage).

A YADE run of the oedometer (piston touching, re-breakage on, stress_window 1e-4) records,
at every step the window is fed, every live grain's README stress terms with the step's
dt, independently of yade_scripts: YADE's bodyStressTensors() (sum f (x) b / (4/3 pi r^3))
scaled to a disc (x 4r / 3T, symmetrised) plus q = m omega^2 / (4 pi T); every
CROSS_EVERY-th record also straight from the grain's interactions in Python (M = sum b (x)
f over b.intrs(), the README's formula), which must agree to 1e-12 (the Python loop over
interactions at every step cost 5x as much and most of this test's time). Every PROBE_EVERY-th check, and
at every check whose screen flags a grain, the test forms each grain's window mean from
its own record by the rule written out (the newest entries spanning K dt - dt/2, zero
before a grain's birth) and compares it with the window's; then, for each candidate with
README's index F > 0 on that mean, it scales both strengths by F so that the grain sits
exactly at failure: the screen must flag it, must not flag it with strengths 1e-7 above
(it computes F, to round-off), and the same probes with the screen's index or its
pre-bound shrunk by 20 % must miss grains. LwReader's buffer must equal
bodyStressTensors() and the spin reader Python's angVel, bit for bit.
"""
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from comparison.engines.yade import YadeEngine
from comparison.scene import load_scene

REPO = Path(__file__).resolve().parent.parent
STUDY = REPO / "scenes" / "oedometer32.toml"
PROBE_EVERY = 200
CROSS_EVERY = 100
# A stiffer press than the study's, so that grains break early: breakages at 1.0, 8.2 and
# 9.3 ms, a fragment at 9.4 (3e6 N/m).
STIFFNESS, DURATION = 3e6, 0.0095

SCRIPT = r'''
import json, math, sys
import numpy as np
from yade_scripts import boot
from comparison.scene import load_scene
scene_file, result, every, cross_every, *sets = sys.argv[1:]
scene = load_scene(scene_file, sets)
boot.import_yade(1)
from yade import O, utils
from yade_scripts import breakage as bk, stress as st, window_feed as wf
from yade_scripts.stress_window import window_steps
from yade_scripts.simulation import Run
TAU = scene["stress_window"]
MUTANTS = ("mutate", "mutate_bound")     # the screen's index, or its pre-bound, 20 % low
res = {"states": 0, "tested": 0, "missed": [], "not_tight": [], "f_max": 0.0,
       "missed_mutate": [], "missed_mutate_bound": [],
       "mean_err": 0.0, "reader_differs": 0, "spin_differs": 0, "breakages_seen": 0,
       "dt_values": [], "crossed": 0, "cross_err": 0.0}
record = []          # per pushed step: (dt, grain ids, rows [sxx, syy, sxy])
last_ids = [None] * 5   # the grain list of the last record, its bodies and factors
pushed = [0]

def terms_fast(run):
    """Every live grain's README stress of this step, from YADE's bodyStressTensors():
    (the grain ids, one row [sxx, syy, sxy] each)."""
    g, T = run.model.grains, run.model.thickness
    ids = tuple(int(gid) for gid in g.live())
    if ids != last_ids[0]:         # a new grain list: its bodies and factors, once
        y = [g.yid[gid] for gid in ids]
        r, m = np.array([g.radius[gid] for gid in ids]), np.array([g.mass[gid] for gid in ids])
        last_ids[:] = ids, y, [O.bodies[k].state for k in y], 4 * r / (3 * T), m / (4 * math.pi * T)
    ids, y, states, k, qm = last_ids   # one object per grain list: brute_means groups on it
    S = utils.bodyStressTensors()
    s = np.array([(S[j][0, 0], S[j][1, 1], S[j][0, 1] + S[j][1, 0]) for j in y]).reshape(-1, 3)
    q = qm * np.array([st.angVel[2] for st in states]) ** 2
    return ids, np.column_stack((k * s[:, 0] + q, k * s[:, 1] + q, 0.5 * k * s[:, 2]))

def terms(run):
    """Every live grain's README stress of this step, from its own interactions."""
    g, T = run.model.grains, run.model.thickness
    out = {}
    for gid in g.live():
        b = O.bodies[g.yid[gid]]
        p = b.state.pos
        M = np.zeros((2, 2))
        for I in b.intrs():
            c, f = I.geom.contactPoint, I.phys.normalForce + I.phys.shearForce
            s = -1.0 if I.id1 == b.id else 1.0
            M += np.outer([c[0] - p[0], c[1] - p[1]], [s * f[0], s * f[1]])
        r, m, w = g.radius[gid], g.mass[gid], b.state.angVel[2]
        V = math.pi * r * r * T
        q = m * w * w / (4 * math.pi * T)
        out[int(gid)] = np.array([M[0, 0] / V + q, M[1, 1] / V + q, 0.5 * (M[0, 1] + M[1, 0]) / V])
    return out

def brute_means(dt_now):
    """Every grain's window mean by the rule: the newest entries spanning K dt - dt/2
    (at least one), zero where a grain did not exist yet; the dt-weighted sum is taken
    over each stretch of entries with one grain list."""
    need = (window_steps(TAU, dt_now) - 0.5) * dt_now
    span, n = 0.0, 0
    for d, _, _ in reversed(record):
        if n and span >= need:
            break
        span += d
        n += 1
    num, chunk, a = {}, record[len(record) - n:], 0
    for b in range(1, n + 1):
        if b == n or chunk[b][1] is not chunk[a][1]:
            part = chunk[a:b]
            d = np.array([e[0] for e in part])[:, None, None]   # not BLAS: its threads spin
            for gid, row in zip(chunk[a][1], (d * np.stack([e[2] for e in part])).sum(axis=0)):
                num[gid] = num.get(gid, 0.0) + row
            a = b
    return {gid: v / span for gid, v in num.items()}

orig_push = wf.WindowFeed.push
def push(self, dt, step_id):
    fresh = self.window.pushed_at != step_id
    orig_push(self, dt, step_id)
    if fresh:
        ids, vals = terms_fast(run)
        pushed[0] += 1
        if pushed[0] % int(cross_every) == 1:
            res["crossed"] += 1
            row = {gid: j for j, gid in enumerate(ids)}
            for gid, v in terms(run).items():
                res["cross_err"] = max(res["cross_err"], float(
                    np.abs(v - vals[row[gid]]).max() / max(np.abs(v).max(), 1.0)))
        record.append((dt, ids, vals))
        del record[:-3000]
wf.WindowFeed.push = push

def screen(brk, feed, scale, mutant=None):
    brk.sigma_t, brk.sigma_c = keep[0] * scale, keep[1] * scale
    brk.refresh()
    if mutant == "mutate_bound":           # a pre-bound 20 % low
        brk.bound *= 0.8
    elif mutant == "mutate":               # an index 20 % low
        brk.mix *= 0.8
    return set(int(feed.gids[c]) for c in brk.screen(feed))

def probe(brk, feed):
    global keep
    keep = (brk.sigma_t, brk.sigma_c)
    res["states"] += 1
    E = feed.lw.reader.read(feed.lw.slots)
    res["reader_differs"] += list(E) != [M[i, j] for M in utils.bodyStressTensors()
                                         for j in range(3) for i in range(3)]
    res["spin_differs"] += list(feed.spin.omega()) != [
        O.bodies[brk.model.grains.yid[g]].state.angVel[2] for g in feed.gids]
    dt = O.dt
    means = feed.grain_means()
    sxx, syy, sxy = wf.mean_stress(means)
    refs = brute_means(dt)
    for j, gid in enumerate(feed.gids):
        ref = refs.get(int(gid), np.zeros(3))
        scale = max(np.abs(ref).max(), 1.0)
        res["mean_err"] = max(res["mean_err"], float(np.abs(
            np.array([sxx[j], syy[j], sxy[j]]) - ref).max() / scale))
    for gid in list(brk.cand):
        ref = refs.get(int(gid), np.zeros(3))
        s1, s2, _ = st.principal(ref[0:1], ref[1:2], ref[2:3])
        F = float(bk.failure_index(s1, s2, keep[0], keep[1])[0])
        if F <= 1e-6:                  # unloaded: the running sums' round-off is the value
            continue
        res["tested"] += 1
        res["f_max"] = max(res["f_max"], F)
        if gid not in screen(brk, feed, F):
            res["missed"].append([float(O.time), int(gid), F])
        if gid in screen(brk, feed, F * (1 + 1e-7)):
            res["not_tight"].append([float(O.time), int(gid), F])
        for m in MUTANTS:
            if gid not in screen(brk, feed, F, m):
                res["missed_" + m].append([float(O.time), int(gid), F])
    brk.sigma_t, brk.sigma_c = keep
    brk.refresh()

orig_check = bk.Breakage.check
calls = [0]
def check(self, feed):
    calls[0] += 1
    if self.cand and (len(self.screen(feed)) or calls[0] % int(every) == 0):
        probe(self, feed)
    out = orig_check(self, feed)
    res["breakages_seen"] += len(out)
    return out
bk.Breakage.check = check
run = Run(scene, result + ".run", boot.version())
run.execute()
res["dt_values"] = sorted(set(run.dts))
with open(result, "w") as fh:
    json.dump(res, fh)
'''


def touching_piston():
    g = load_scene(STUDY).grains
    return "piston.gap=0.0002"


@pytest.fixture(scope="module")
def probed(tmp_path_factory):
    """One probed run serves every test here (the screen, its tightness, its mutants)."""
    engine = YadeEngine()
    why = engine.unavailable()
    if why:
        pytest.fail(f"the yade engine must be available: {why}")
    result = tmp_path_factory.mktemp("screen") / "probe.json"
    cmd = ["/usr/bin/python3", "-c", SCRIPT, str(STUDY), str(result), str(PROBE_EVERY),
           str(CROSS_EVERY),
           f"duration={DURATION}", "snapshot_times=[]", touching_piston(),
           f"piston.stiffness={STIFFNESS}", "fragmentation.max_generation=3"]
    p = subprocess.run(cmd, env=engine.env(), capture_output=True, text=True, timeout=1200,
                       cwd=REPO)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(result.read_text())


def test_window_means_and_screen_on_real_states(probed):
    r = probed
    assert r["states"] >= 30 and r["tested"] >= 300, r
    assert r["breakages_seen"] >= 2 and len(r["dt_values"]) >= 3, r   # follow, set_step, K grew
    assert r["f_max"] >= 1.0                          # breaking states were probed
    # the window keeps running sums over K = tau/dt entries (up to ~900 once fragments set
    # dt): their round-off is ~K eps times the window's dynamic range
    assert r["mean_err"] <= 1e-8, r                   # the window's means are the rule's
    assert r["crossed"] >= 100 and r["cross_err"] <= 1e-12, r   # the record is README's formula
    assert r["missed"] == [], r["missed"][:10]
    assert r["not_tight"] == [], r["not_tight"][:10]
    # LwReader and the spin reader work with Debian's YADE 2023.02a, bit for bit
    assert r["reader_differs"] == 0 and r["spin_differs"] == 0, r


@pytest.mark.parametrize("mode", ["mutate", "mutate_bound"])
def test_a_screen_that_underestimates_is_caught(probed, mode):
    assert len(probed["missed_" + mode]) > 0
