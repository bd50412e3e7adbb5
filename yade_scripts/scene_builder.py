"""A scene v1 as a YADE simulation: 2D discs, box walls, the piston, the engines.

Discs are spheres moving in the plane (blockedDOFs 'zXY': no z translation, rotation
about z only) whose mass rho pi r^2 T and inertia m r^2/2 are set by hand (YADE would
compute 3D sphere values). Walls are utils.wall planes: floor y = 0, left x = 0,
right x = width, and the optional piston y = y0 (velocity: kinematic, state.vel set, not
dynamic; pressure and press: a dynamic body of the given mass with only its y translation
free, driven by drive.Drive; the press's piston starts at rest, the crosshead moving from t = 0).
The walls have a material of their own (laws.Law.material(wall=True)): the grains' but
for the friction, material.wall_friction.

YADE body ids are not the output ids: walls come first (YADE ids 0..3), fragments take
fresh YADE ids. GrainTable keeps the map so that output ids follow README's convention
(initial grains 0..n-1 in scene order, then 12 new ids per breakage).
"""
import math
from dataclasses import dataclass, field

import numpy as np

from comparison import schema as sch

from .laws import Law

WALL_OUT = sch.load().output["wall_ids"]           # floor -1, left -2, right -3, piston -4
# Mass given to fixed walls and the kinematic piston (they are not dynamic: it moves nothing,
# and utils.kineticEnergy skips them). YADE's Ip2_ViscElMat_ViscElMat_ViscElPhys designs
# the dashpot of a contact for the reduced mass of its two bodies and takes the grain's own
# mass for a wall of mass 0, i.e. m/2: the wall contact would then be less damped than
# `en` says (restitution 0.40 instead of 0.30). With this mass the reduced mass is the
# grain's to 1e-9, and wall impacts have the restitution en.
WALL_MASS = 1.0e6                                  # kg


@dataclass
class GrainTable:
    """Per-grain data indexed by output id (fragments appended), and the YADE id map."""
    yid: list = field(default_factory=list)
    radius: list = field(default_factory=list)
    density: list = field(default_factory=list)
    mass: list = field(default_factory=list)
    generation: list = field(default_factory=list)
    parent: list = field(default_factory=list)
    alive: list = field(default_factory=list)
    by_yade: dict = field(default_factory=dict)

    def add(self, yid, radius, density, mass, generation, parent):
        gid = len(self.yid)
        for lst, v in ((self.yid, yid), (self.radius, radius), (self.density, density),
                       (self.mass, mass), (self.generation, generation), (self.parent, parent),
                       (self.alive, True)):
            lst.append(v)
        self.by_yade[yid] = gid
        return gid

    def kill(self, gid):
        self.alive[gid] = False
        del self.by_yade[self.yid[gid]]

    def live(self):
        """Output ids of the grains present, increasing."""
        return np.flatnonzero(np.asarray(self.alive, dtype=bool))

    def __len__(self):
        return len(self.yid)


@dataclass
class Model:
    scene: object
    law: Law
    thickness: float
    width: float
    gravity: tuple
    walls: dict                      # name -> YADE id
    wall_out: dict                   # YADE id -> output id (negative)
    piston: str | None               # None, "velocity", "pressure" or "press"
    grains: GrainTable
    material_id: int
    piston_mass: float | None = None
    press_stiffness: float | None = None

    @property
    def piston_id(self):
        return self.walls.get("piston")


def disc_mass(density, radius, thickness):
    return density * math.pi * radius * radius * thickness


def add_disc(model, x, y, r, density, generation, parent, vel=(0.0, 0.0), omega=0.0):
    """Appends one disc to O.bodies and to the grain table; returns its output id."""
    from yade import utils
    from yade.minieigenHP import Vector3
    from yade import O
    m = disc_mass(density, r, model.thickness)
    b = utils.sphere(Vector3(x, y, 0.0), r, material=model.material_id)
    b.state.blockedDOFs = "zXY"
    b.state.mass = m
    i = 0.5 * m * r * r
    b.state.inertia = Vector3(i, i, i)
    b.state.vel = Vector3(vel[0], vel[1], 0.0)
    b.state.angVel = Vector3(0.0, 0.0, omega)
    yid = O.bodies.append(b)
    return model.grains.add(yid, r, density, m, generation, parent)


def build(scene, law_params, hook_engine=None):
    """Resets YADE's scene and builds the model; returns Model."""
    from yade import utils
    import yade.wrapper as w
    from yade.minieigenHP import Vector3
    from yade import O
    O.reset()
    T, W = scene["thickness"], scene["box.width"]
    rho = scene["material.density"]
    law = Law(law_params["law"], law_params["young"], law_params["poisson"], law_params["en"],
              scene["material.friction"], rho, law_params["reference_stress"],
              scene.get("material.wall_friction"))
    mat = O.materials.append(law.material())
    wall_mat = O.materials.append(law.material(wall=True))
    walls = {}
    for name, pos, axis, sense in (("floor", 0.0, 1, 1), ("left", 0.0, 0, 1), ("right", W, 0, -1)):
        wall = utils.wall(pos, axis=axis, sense=sense, material=wall_mat)
        wall.state.mass = WALL_MASS
        walls[name] = O.bodies.append(wall)
    control, pmass, kp = None, None, None
    if scene.has("piston"):
        control = scene["piston.control"]
        p = utils.wall(scene["piston.y0"], axis=1, sense=-1, material=wall_mat)
        if control == "velocity":
            p.state.vel = Vector3(0.0, -scene["piston.velocity"], 0.0)
            p.state.mass = WALL_MASS
        else:
            pmass = scene["piston.mass"]
            p.dynamic = True
            p.state.mass = pmass
            p.state.inertia = Vector3(1.0, 1.0, 1.0)   # unused: rotations blocked
            p.state.blockedDOFs = "xzXYZ"
            if control == "press":                      # at rest: the crosshead loads it
                kp = scene["piston.stiffness"]
        walls["piston"] = O.bodies.append(p)
    wall_out = {yid: WALL_OUT[name] for name, yid in walls.items()}
    gx, gy = scene["gravity"]
    model = Model(scene, law, T, W, (gx, gy), walls, wall_out, control, GrainTable(), mat, pmass,
                  kp)
    g = scene.grains
    for x, y, r in zip(g["x"], g["y"], g["radius"]):
        add_disc(model, float(x), float(y), float(r), rho, 0, -1)
    ip2, law2 = law.functors(mat, wall_mat)
    O.engines = [
        w.ForceResetter(),
        w.InsertionSortCollider([w.Bo1_Sphere_Aabb(), w.Bo1_Wall_Aabb()], label="collider"),
        w.InteractionLoop([w.Ig2_Sphere_Sphere_ScGeom(), w.Ig2_Wall_Sphere_ScGeom()], [ip2], [law2],
                          label="interactions"),
        w.NewtonIntegrator(damping=0.0, gravity=Vector3(gx, gy, 0.0), label="newton"),
    ] + ([hook_engine] if hook_engine is not None else [])
    return model
