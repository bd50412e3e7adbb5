"""The three stock contact laws, and the critical time step of each for 2D discs.

`[engine.yade] law`:
- "viscoelastic": ViscElMat + Ip2_ViscElMat_ViscElMat_ViscElPhys + Law2_ScGeom_ViscElPhys_Basic.
  kn = E r_eq-style (E r for equal discs and for disc-wall), ks = poisson * kn, and a
  normal dashpot that YADE solves so that a binary impact has the restitution en
  (Schwager & Poeschel's formula with the no-tension cut-off, so en = 0.01 needs an
  over-damped dashpot, zeta = 4.8).
- "cundall-strack": FrictMat + Ip2_FrictMat_FrictMat_FrictPhys + Law2_ScGeom_FrictPhys_CundallStrack.
  Same kn, ks; elastic (no dissipation but Coulomb slip).
- "mindlin": FrictMat + Ip2_FrictMat_FrictMat_MindlinPhys(en) + Law2_ScGeom_MindlinPhys_Mindlin.
  3D Hertz-Mindlin with the true Poisson ratio; en gives Tsuji's nonlinear damping.

Critical step (`critical_step`). YADE's PWaveTimeStep() = min r sqrt(rho/E) assumes 3D
spheres; our discs weigh rho pi r^2 T, i.e. 0.75 T/r times a sphere, up to 8x more for
the smallest fragments at T = 10 mm, so it would waste a factor 2.5-8 in steps. We use
the stability limit of YADE's leapfrog (velocity of the dashpot lagged half a step) on
the stiffest two-body contact oscillator the grains can form:

    dt_c = 2 (sqrt(1 + zeta^2) - zeta) / omega,   omega^2 = k / m_eff

(the classic bound for the central-difference scheme with viscous damping, which the
lagged-velocity leapfrog shares; zeta = 0 gives 2/omega). Oscillators considered, for
every grain: the pair with an equal grain (m_eff = m/2; for a pair of unequal grains
omega is lower than for the smaller one's equal pair), the grain on a fixed wall
(m_eff = m), the grain under a dynamic piston (pressure: m_eff = m m_p / (m + m_p);
press: the piston of mass M on its spring k and on the grain, the larger root of
M m w^4 - (M kn + m (k + kn)) w^2 + k kn = 0, which is kn/m_eff at k = 0, and the press
alone, w^2 = k/M), and the tangential-rotational mode of each (discs: inverse mass 3/m_eff,
stiffness ks). The
coordination (several contacts on one grain) lowers the true limit below this one-contact
value, by about 1/sqrt(z/2) in a dense packing: `dt_safety` (a fraction of dt_c) covers
it. dt_c is recomputed after every breakage: the smallest fragment governs.

Wall friction (material.wall_friction, absent: material.friction): the walls get a material
of their own, the same but for its friction angle, and each law's Ip2 functor a
`frictAngle` MatchMaker naming the grain-wall pair (all three Ip2 of YADE 2023.02a have
it; pairs it does not name keep YADE's default, the smaller angle: grain-grain is
material.friction). tests/test_yade_press_friction.py checks it per law on a sliding disc.
"""
import math

import numpy as np

LAWS = ("viscoelastic", "cundall-strack", "mindlin")


def restitution_from_damping(zeta):
    """Normal restitution of a linear spring-dashpot with no-tension cut-off (YADE's
    get_en_from_cn, after Schwager & Poeschel 2007), as a function of zeta = c/(2 sqrt(k m))."""
    beta, w0 = zeta, 1.0
    if beta < w0 / math.sqrt(2):
        w = math.sqrt(w0 * w0 - beta * beta)
        return math.exp(-beta / w * (math.pi - math.atan(2 * beta * w / (w * w - beta * beta))))
    if beta < w0:
        w = math.sqrt(w0 * w0 - beta * beta)
        return math.exp(-beta / w * math.atan(-2 * beta * w / (w * w - beta * beta)))
    if beta == w0:
        beta += 1e-9
    W = math.sqrt(beta * beta - w0 * w0)
    return math.exp(-beta / W * math.log((beta + W) / (beta - W)))


def viscoelastic_zeta(en):
    """Damping ratio YADE's Ip2_ViscElMat_ViscElMat_ViscElPhys gives the pair it designs for
    (bisection on restitution_from_damping; en = 1 -> 0)."""
    if en >= 1.0:
        return 0.0
    lo, hi = 1e-12, 1e3
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if restitution_from_damping(mid) > en:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def tsuji_zeta(en):
    """Damping ratio of Law2_ScGeom_MindlinPhys_Mindlin with Ip2's en (Tsuji 1992):
    cn = alpha sqrt(m) uN^(1/4), zeta = cn / (2 sqrt(m kn_tangent)) = sqrt(5/6) (-ln en)/sqrt(ln^2 en + pi^2)."""
    if en >= 1.0:
        return 0.0
    le = math.log(en)
    return math.sqrt(5.0 / 6.0) * (-le) / math.sqrt(le * le + math.pi ** 2)


def oscillator_step(k, m_eff, zeta):
    """Stability limit of the explicit scheme on k, m_eff with damping ratio zeta (arrays)."""
    omega = np.sqrt(np.asarray(k, dtype=float) / np.asarray(m_eff, dtype=float))
    z = np.asarray(zeta, dtype=float)
    return 2.0 * (np.sqrt(1.0 + z * z) - z) / omega


class Law:
    """One stock law: the YADE material and functors, and its critical step."""

    def __init__(self, name, young, poisson, en, friction, density, reference_stress,
                 wall_friction=None):
        if name not in LAWS:
            raise ValueError(f"unknown law {name!r}")
        self.name, self.young, self.poisson, self.en = name, young, poisson, en
        self.friction, self.density = friction, density
        self.wall_friction = wall_friction          # None: the walls' friction is `friction`
        # mindlin only: Hertz stiffness is taken at the overlap where a grain carries a
        # contact force of reference_stress * (2 r T) (the breaking stress if known).
        self.reference_stress = reference_stress

    # --- YADE objects -----------------------------------------------------------------
    def material(self, wall=False):
        """The grains' material, or (wall=True) the walls': the same but its friction."""
        import yade.wrapper as w
        mu = self.wall_friction if wall and self.wall_friction is not None else self.friction
        phi, label = math.atan(mu), "walls" if wall else "grains"
        if self.name == "viscoelastic":
            # en and et both finite selects YADE's (young, poisson, en) branch: cs = 0.
            return w.ViscElMat(young=self.young, poisson=self.poisson, en=self.en, et=1.0,
                               frictionAngle=phi, density=self.density, label=label)
        return w.FrictMat(young=self.young, poisson=self.poisson, frictionAngle=phi,
                          density=self.density, label=label)

    def functors(self, grain_mat=None, wall_mat=None):
        """(Ip2, Law2) instances; with wall_friction, Ip2's frictAngle names the grain-wall
        pair of material ids (grain_mat, wall_mat)."""
        import yade.wrapper as w
        if self.name == "viscoelastic":
            ip2, law2 = w.Ip2_ViscElMat_ViscElMat_ViscElPhys(), w.Law2_ScGeom_ViscElPhys_Basic()
        elif self.name == "cundall-strack":
            ip2, law2 = w.Ip2_FrictMat_FrictMat_FrictPhys(), w.Law2_ScGeom_FrictPhys_CundallStrack()
        else:
            ip2, law2 = w.Ip2_FrictMat_FrictMat_MindlinPhys(), w.Law2_ScGeom_MindlinPhys_Mindlin()
            if self.en < 1.0:
                ip2.en = w.MatchMaker(algo="val", val=self.en)
        if self.wall_friction is not None and grain_mat is not None:
            # every pair named: YADE 2023.02a's ViscElMat Ip2 gives the MatchMaker no
            # material values to fall back on (grain-grain pairs aborted the run)
            g, wf = math.atan(self.friction), math.atan(self.wall_friction)
            ip2.frictAngle = w.MatchMaker(
                matches=((grain_mat, grain_mat, g), (grain_mat, wall_mat, wf),
                         (wall_mat, wall_mat, wf)), algo="min")
        return ip2, law2

    # --- stiffness and damping of the oscillators ----------------------------------------
    def _pair_kn(self, r, wall, thickness):
        """Normal (tangent) stiffness of grain r with an equal grain, or with a wall."""
        E, nu = self.young, self.poisson
        if self.name in ("viscoelastic", "cundall-strack"):
            return E * r                                   # 2E r * 2E r / (2E r + 2E r)
        # Hertz: E* = E / (2 (1 - nu^2)), R* = r/2 (YADE's wall 'radius' is the sphere's)
        Es, Rs = E / (2.0 * (1.0 - nu * nu)), 0.5 * r
        F = self.reference_stress * 2.0 * r * thickness
        kno = 4.0 / 3.0 * Es * np.sqrt(Rs)
        return 1.5 * kno ** (2.0 / 3.0) * F ** (1.0 / 3.0)   # dF/d(delta) at F

    def _ks_ratio(self):
        if self.name in ("viscoelastic", "cundall-strack"):
            return self.poisson
        nu = self.poisson                      # Mindlin: ks/kn = 2 (1 - nu) / (2 - nu)
        return 2.0 * (1.0 - nu) / (2.0 - nu)

    def critical_step(self, radius, mass, thickness, piston_mass=None, press_stiffness=None):
        """(dt_c, {oscillator: its step}) over every grain; see the module docstring.
        piston_mass: a dynamic piston's mass; press_stiffness: the press's spring on it."""
        r = np.asarray(radius, dtype=float)
        m = np.asarray(mass, dtype=float)
        if len(r) == 0:
            return math.inf, {}
        kn = self._pair_kn(r, False, thickness)
        ks = self._ks_ratio() * kn
        if self.name == "viscoelastic":
            z = viscoelastic_zeta(self.en)
            # YADE designs cn for the pair's reduced mass: m/2 for an equal pair, m for a
            # wall (scene_builder gives walls a huge mass), m m_p/(m + m_p) for the piston.
            zeta_pair = zeta_wall = zeta_piston = z
            zeta_t = 0.0
        elif self.name == "mindlin":
            z = tsuji_zeta(self.en)
            zeta_pair = zeta_wall = zeta_piston = z
            zeta_t = z * math.sqrt(3.0 * kn.mean() / ks.mean()) if ks.mean() > 0 else 0.0
        else:
            zeta_pair = zeta_wall = zeta_piston = zeta_t = 0.0
        steps = {
            "pair normal": oscillator_step(kn, m / 2, zeta_pair),
            "wall normal": oscillator_step(kn, m, zeta_wall),
            "pair tangential": oscillator_step(3.0 * ks, m / 2, zeta_t),
            "wall tangential": oscillator_step(3.0 * ks, m, zeta_t),
        }
        if piston_mass and press_stiffness:
            M, k = piston_mass, press_stiffness
            tr = (k + kn) / M + kn / m
            w2 = 0.5 * (tr + np.sqrt(np.maximum(tr * tr - 4.0 * k * kn / (M * m), 0.0)))
            steps["piston normal"] = oscillator_step(w2, 1.0, zeta_piston)
            steps["press spring"] = oscillator_step(k, M, 0.0)
        elif piston_mass:
            me = m * piston_mass / (m + piston_mass)
            steps["piston normal"] = oscillator_step(kn, me, zeta_piston)
        mins = {k: float(np.min(v)) for k, v in steps.items()}
        return min(mins.values()), mins
