"""The breakage screen is conservative on real YADE states (yade_scripts.breakage).

A YADE run of the oedometer (piston touching, breakage on) is probed every PROBE_EVERY-th
check and at every check whose screen flags a grain. For each candidate with README's
index F > 0 there (from its interactions and omega, stress.stress_from_contacts), both
strengths are scaled by F so that the grain sits exactly at failure, and the screen is run
on each of its paths (the Love-Weber sums read by LwReader, the same from
bodyStressTensors(), stage -1 included in both; the candidate's own contacts): it must flag
the grain. Every stage is homogeneous in 1/strength, so a bound below F anywhere leaves the
grain unflagged. LwReader's buffer must equal bodyStressTensors() bit for bit, the direct
path must clear the grain with strengths 1e-7 above (it computes F itself, to round-off),
and the same probes with the screen's coefficients shrunk by 20 % must miss grains.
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

SCRIPT = r'''
import json, math, sys
import numpy as np
from yade_scripts import boot
from comparison.scene import load_scene
scene_file, result, mode, every, *sets = sys.argv[1:]
scene = load_scene(scene_file, sets)
boot.import_yade(1)
from yade import O, utils
from yade_scripts import breakage as bk, stress as st
from yade_scripts.simulation import Run
SHRINK = 0.8 if mode == "mutate" else 1.0
res = {"states": 0, "tested": 0, "missed": [], "not_tight": [], "compressed": 0,
       "other": 0, "f_max": 0.0, "branch_excess": -1.0, "reader_differs": 0, "no_reader": 0}

def exact(brk, gid):
    """README's F of a grain from its interactions; tr + |M|_F of M = sum b (x) f; the
    largest (|b| - r - |vel| dt) / r over its contacts (stage -1's |b| <= r + v dt)."""
    g = brk.model.grains
    b = O.bodies[g.yid[gid]]
    p, v, r = b.state.pos, b.state.vel, g.radius[gid]
    reach = r + math.hypot(v[0], v[1]) * O.dt
    pts, frc, br = [], [], -1.0
    for I in b.intrs():
        c, f = I.geom.contactPoint, I.phys.normalForce + I.phys.shearForce
        s = -1.0 if I.id1 == b.id else 1.0
        pts.append((c[0], c[1]))
        frc.append((s * f[0], s * f[1]))
        br = max(br, (math.hypot(c[0] - p[0], c[1] - p[1]) - reach) / r)
    k = len(pts)
    pts, frc = np.array(pts).reshape(k, 2), np.array(frc).reshape(k, 2)
    M = (pts - [p[0], p[1]]).T @ frc
    sxx, syy, sxy = st.stress_from_contacts(
        np.array([[p[0], p[1]]]), [r], [g.mass[gid]], [b.state.angVel[2]],
        brk.model.thickness, np.zeros(k, dtype=np.int64), pts, frc)
    s1, s2, _ = st.principal(sxx, syy, sxy)
    F = float(bk.failure_index(s1, s2, keep[1], keep[2])[0])       # the scene's strengths
    return F, float(np.trace(M) + np.linalg.norm(M)), br

def screen(brk, path, scale):
    """The screen's flags at strengths scaled by `scale`, on one path: "reader" (LwReader),
    "public" (bodyStressTensors) or "direct" (the candidates' own contacts)."""
    brk.sigma_t, brk.sigma_c = keep[1] * scale, keep[2] * scale
    bk.DIRECT_SLOTS = 0 if path == "direct" else 10 ** 9
    brk.refresh()
    brk.reader = keep[5] if path == "reader" else None
    if SHRINK != 1.0:                  # a screen that underestimates F by 20 %
        brk.c_Smax *= SHRINK
        brk.c_Sv *= SHRINK
        brk.c_Kmax *= SHRINK
        brk.c_Ccmax *= SHRINK
        brk.l_Ct = [c * SHRINK for c in brk.l_Ct]
        brk.l_Cc = [c * SHRINK for c in brk.l_Cc]
        brk.sigma_t, brk.sigma_c = brk.sigma_t / SHRINK, brk.sigma_c / SHRINK   # direct
    brk.wait = 0
    return set(brk.screen())

def probe(brk):
    global keep
    keep = (bk.DIRECT_SLOTS, brk.sigma_t, brk.sigma_c, brk.wait, brk.skipped, brk.reader)
    res["states"] += 1
    if brk.reader is None:                          # LwReader unavailable: public path only
        res["no_reader"] += 1
    else:
        E = brk.reader.read(brk.slots)
        res["reader_differs"] += list(E) != [M[i, j] for M in utils.bodyStressTensors()
                                             for j in range(3) for i in range(3)]
    for gid in list(brk.cand):
        F, tn, br = exact(brk, gid)
        res["branch_excess"] = max(res["branch_excess"], br)
        if F <= 1e-12:
            continue
        res["tested"] += 1
        res["compressed" if tn <= 0 else "other"] += 1
        res["f_max"] = max(res["f_max"], F)
        for path in ("reader", "public", "direct") if keep[5] else ("public", "direct"):
            if gid not in screen(brk, path, F):
                res["missed"].append([float(O.time), int(gid), path, F])
        # the direct path computes F itself, omega^2 term included
        if SHRINK == 1.0 and gid in screen(brk, "direct", F * (1 + 1e-7)):
            res["not_tight"].append([float(O.time), int(gid), F])
    bk.DIRECT_SLOTS, brk.sigma_t, brk.sigma_c = keep[:3]
    brk.refresh()
    brk.wait, brk.skipped, brk.reader = keep[3], keep[4], keep[5]

orig = bk.Breakage.check
calls = [0]
def check(self):
    calls[0] += 1
    if self.cand:
        w, s = self.wait, self.skipped
        flagged = self.screen()
        self.wait, self.skipped = w, s
        if flagged or calls[0] % int(every) == 0:
            probe(self)
    return orig(self)
bk.Breakage.check = check
Run(scene, result + ".run", boot.version()).execute()
with open(result, "w") as fh:
    json.dump(res, fh)
'''


def touching_piston():
    g = load_scene(STUDY).grains
    return f"piston.y0={float(np.max(g['y'] + g['radius'])) + 2e-4!r}"


def probe_run(tmp_path, mode, duration, every):
    engine = YadeEngine()
    why = engine.unavailable()
    if why:
        pytest.fail(f"the yade engine must be available: {why}")
    result = tmp_path / f"{mode}.json"
    cmd = ["/usr/bin/python3", "-c", SCRIPT, str(STUDY), str(result), mode, str(every),
           f"duration={duration}", "snapshot_times=[]", touching_piston()]
    p = subprocess.run(cmd, env=engine.env(), capture_output=True, text=True, timeout=900,
                       cwd=REPO)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(result.read_text())


def test_screen_flags_every_grain_at_failure_on_real_states(tmp_path):
    r = probe_run(tmp_path, "check", 0.012, PROBE_EVERY)
    assert r["states"] >= 50 and r["tested"] >= 1000, r
    assert r["f_max"] >= 1.0                          # breaking states were probed
    assert r["compressed"] >= 100 and r["other"] >= 100, r   # both branches of the bounds
    assert r["missed"] == [], r["missed"][:10]
    assert r["not_tight"] == [], r["not_tight"][:10]
    assert r["branch_excess"] <= 1e-12                # stage -1's |b| <= r + v dt
    # LwReader works with Debian's YADE 2023.02a and is bodyStressTensors() bit for bit
    assert r["no_reader"] == 0 and r["reader_differs"] == 0, r


def test_a_screen_that_underestimates_is_caught(tmp_path):
    r = probe_run(tmp_path, "mutate", 0.002, 50)
    assert r["tested"] >= 100
    missed = r["missed"]
    assert {path for _, _, path, _ in missed} == {"reader", "public", "direct"}, missed[:10]
