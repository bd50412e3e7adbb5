"""What drives the piston (piston.control), and the work it puts into the system.

- "velocity": a kinematic wall (state.vel set): it moves down at v whatever the force.
- "pressure": a dynamic body of mass M, y translation free, pushed by F = -p(t) W T with
  p(t) = pressure0 + pressure_rate t; gravity acts on it through NewtonIntegrator.
- "press" (the reference since 8141bb2): a dynamic body of mass M, y translation free, on a
  linear spring k whose far end, the crosshead, moves down at v from y0:
      F = k (y_c(t) - y_p) - M g_y,   y_c(t) = y0 - v t,
  the second term cancelling gravity (the press carries the piston's weight). It starts
  at the crosshead's speed, -v, spring at rest; the spring is bilateral (it can pull).
  YADE integrates it explicitly with its leapfrog: stable while dt < 2 sqrt(M/k), which
  laws.Law.critical_step takes into account (with the piston-grain contact on that mass).

The dynamic drives' force is set before each step with setPermF at the step's start time
t and, for the press, the piston's position then (the leapfrog's force at t_n). YADE's
O.forces.f includes that persistent force, so the force of the grains on the piston is
f - F. Work put in over a step (stability.Monitor's energy bound): velocity f_y v dt (the
grains' push times the imposed speed); pressure F dy; press -v F_s dt, the crosshead's
work on the spring, F_s = k (y_c - y_p) (the spring's energy and the piston's kinetic
energy are fed by it; gravity and its cancelling force do no net work).
"""


class Drive:
    def __init__(self, model):
        from yade import O
        from yade.minieigenHP import Vector3
        self._vec = Vector3
        self.kind = model.piston
        self.pid = model.piston_id
        s = model.scene
        self.width, self.thickness = model.width, model.thickness
        self.v = s["piston.velocity"] if self.kind in ("velocity", "press") else 0.0
        self.mass = model.piston_mass
        self.k = s["piston.stiffness"] if self.kind == "press" else 0.0
        self.y0 = s["piston.y0"] if self.kind is not None else None
        self.weight = -self.mass * model.gravity[1] if self.kind == "press" else 0.0
        self.p0 = s.get("piston.pressure0", 0.0)
        self.rate = s.get("piston.pressure_rate", 0.0)
        self._f, self._set = O.forces.f, O.forces.setPermF
        self._state = O.bodies[self.pid].state if self.kind is not None else None
        self.perm = 0.0                   # the persistent force set for the current step
        self.work = 0.0
        self.y_prev = self.piston_y()

    @property
    def dynamic(self):
        return self.kind in ("pressure", "press")

    def piston_y(self):
        return self._state.pos[1] if self.kind is not None else None

    def crosshead_y(self, t):
        return self.y0 - self.v * t

    def pressure_force(self, t):
        """Downward force of the pressure drive at time t (N)."""
        return (self.p0 + self.rate * t) * self.width * self.thickness

    def before_step(self, t):
        """Sets the dynamic drive's force for the step starting at t."""
        if self.kind == "pressure":
            F = -self.pressure_force(t)
        elif self.kind == "press":
            F = self.k * (self.y0 - self.v * t - self._state.pos[1]) + self.weight
        else:
            return
        self.perm = F
        self._set(self.pid, self._vec(0.0, F, 0.0))

    def after_step(self, dt):
        """Adds the work put in over the step just done."""
        if self.kind == "velocity":
            self.work += self._f(self.pid)[1] * self.v * dt
        elif self.kind == "pressure":
            y = self.piston_y()
            self.work += self.perm * (y - self.y_prev)
            self.y_prev = y
        elif self.kind == "press":
            self.work -= self.v * (self.perm - self.weight) * dt

    def piston_force(self):
        """Force of the grains on the piston over the last step, positive up (N)."""
        return self._f(self.pid)[1] - self.perm if self.kind is not None else 0.0
