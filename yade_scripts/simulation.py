"""The step loop: one YADE step at a time, the breakage hook, rows, snapshots, stability.

Why a Python loop around O.step() rather than O.run() with PyRunners: measured here, one
O.step() of the 36-body oedometer costs 9 us, O.run() 16 us per step, and a PyRunner
adds about 20 us per call (it re-parses its command string): with check_interval = 1 a
PyRunner alone would cost twice the physics. The loop calls the hook as a Python
function at the same point of the step (after NewtonIntegrator, the last engine).
`[engine.yade] hook = "pyrunner"` runs the very same hook from a PyRunner appended to
O.engines (iterPeriod = check_interval) instead; the results are identical
(tests/test_yade_runs.py checks it), only slower.

The time step is dt_safety times the critical step of laws.Law.critical_step, set at the
start and after every breakage (never inside a step: YADE adds dt to the time after the
engines ran); the stress window's K = round(stress_window/dt) follows it.

Per step: the drive's force (drive.py, at the step's start time), O.step(), the drive's
work, then the stress window's entry (window_feed.py: every step when K > 1, else only at
the steps that read it), the criterion on the window means every check_interval steps,
rows and snapshots. `hook_share` in run.json is the CPU share of the window's feed plus the
criterion and the replacement.
"""
import builtins
import math
import sys
import time as _time

from comparison.runio import RunWriter
from comparison.runio.interrupt import signal_of

from . import history as hist
from .breakage import Breakage
from .drive import Drive
from .progress import Progress
from .scene_builder import build
from .stability import FACTOR, Monitor, escaped
from .window_feed import WindowFeed

HOOK_NAME = "_yade_scripts_breakage_hook"


class BadInput(Exception):
    """A scene the validator accepts but YADE cannot run (one line; exit 2, nothing written)."""
CHECK_EVERY = 16        # steps between energy checks


def engine_params(scene):
    """The effective [engine.yade] values (defaults applied by the loader)."""
    p = {k: scene[f"engine.yade.{k}"] for k in
         ("law", "young", "poisson", "en", "dt_safety", "threads", "hook")}
    p["reference_stress"] = scene.get("material.compressive_strength", 1.0e6)
    return p


class Run:
    def __init__(self, scene, out, version, claim=None):
        self.scene, self.out, self.version, self.claim = scene, out, version, claim
        self.params = engine_params(scene)
        self.hook_seconds = 0.0
        self.dts = []

    # --- time step -------------------------------------------------------------------
    def set_dt(self):
        from yade import O
        m = self.model
        g = m.grains
        live = g.live()
        r = [g.radius[i] for i in live]
        mass = [g.mass[i] for i in live]
        dtc, parts = m.law.critical_step(r, mass, m.thickness, m.piston_mass, m.press_stiffness)
        if not math.isfinite(dtc):        # no grain left: any step will do
            dtc = self.dts[-1] / self.params["dt_safety"] if self.dts else 1e-6
        dt = self.params["dt_safety"] * dtc
        O.dt = dt
        self.dts.append(dt)
        self.critical = (dtc, min(parts, key=parts.get) if parts else "")
        if getattr(self, "feed", None) is not None:
            self.feed.window.set_step(dt)
            self.ks.append(self.feed.window.k)
        return dt

    def check_steps(self, dt):
        """duration/dt within schema [rules] max_steps (as dem2d checks its own dt)."""
        from comparison import schema as sch
        limit = sch.load().rules["max_steps"]
        want = self.scene["duration"] / dt - 0.5 if dt > 0 else math.inf
        want = float(math.ceil(want)) if math.isfinite(want) else want
        if not want <= limit:
            raise BadInput(f"{self.scene.path}: [engine.yade] dt_safety: expected at most "
                           f"{limit!r} steps (duration/dt, dt = {dt!r} s from the critical "
                           f"step), got {want!r}")

    # --- the hook -------------------------------------------------------------------------
    def feed_window(self, dt, step_id):
        t0 = _time.process_time()
        self.feed.push(dt, step_id)
        self.hook_seconds += _time.process_time() - t0

    def hook(self, t_end, dt, step_id):
        """The window's entry of the step, then the criterion on the window means."""
        t0 = _time.process_time()
        self.feed.push(dt, step_id)
        failing = self.brk.check(self.feed)
        if failing:
            if t_end + 0.5 * dt >= self.t_next:
                # a row is due: its forces and stresses are this step's, before its
                # breakages erase the parents (README; dem2d does the same)
                self.pre = hist.observe(self.model, t_end, self.feed)
            if self.brk.first is None:
                self.first_piston_force = self.feed.wall_means()["piston"]
            d_ke, d_pe = self.brk.replace(failing, t_end, self.writer)
            self.feed.broken([gid for gid, *_ in failing])
            self.monitor.on_breakage(d_ke, d_pe)
            self.broke = True
        self.hook_seconds += _time.process_time() - t0

    def _pyrunner_hook(self):
        from yade import O
        # inside O.step(): O.time is still the step's start; O.iter counts the steps done
        if O.iter % self.ci == self.ci - 1 and self.brk.cand:
            self.hook(O.time + O.dt, O.dt, O.iter + 1)
        elif self.feed.window.every_step:
            self.feed_window(O.dt, O.iter + 1)

    # --- main ---------------------------------------------------------------------------
    def execute(self):
        """Runs the scene; returns the exit status (0 ok, 3 unstable)."""
        from yade import O, utils
        import yade.wrapper as w
        scene, params = self.scene, self.params
        frag_on = bool(scene.has("fragmentation") and scene.get("fragmentation.enabled"))
        self.ci = ci = scene["fragmentation.check_interval"] if frag_on else 0
        # the window of every reported force and stress, and of the criterion (README)
        tau = scene["stress_window"]
        use_runner = frag_on and params["hook"] == "pyrunner"
        runner = None
        if use_runner:
            main = sys.modules["__main__"].__dict__
            main[HOOK_NAME] = builtins.__dict__[HOOK_NAME] = self._pyrunner_hook
            runner = w.PyRunner(command=f"{HOOK_NAME}()", iterPeriod=1, label="breakage")
        try:
            self.model = model = build(scene, params, runner)
            self.brk = brk = Breakage(model)
            self.drive = drive = Drive(model)
            self.monitor = mon = Monitor(model, drive)
            self.broke = False
            self.feed, self.ks = None, []
            dt0 = self.set_dt()
            masses = [model.grains.mass[i] for i in model.grains.live()]
            if not all(math.isfinite(m) and m > 0 for m in masses) or not math.isfinite(dt0):
                raise ArithmeticError(f"grain masses or the time step not finite and "
                                      f"positive (dt = {dt0!r} s)")
        except (ArithmeticError, ValueError) as e:     # e.g. density * thickness = inf
            raise BadInput(f"{scene.path}: YADE cannot build the scene from these values "
                           f"({type(e).__name__}: {e})") from None
        self.check_steps(dt0)
        sched = hist.Schedule(scene)
        self.feed = feed = WindowFeed(model, drive, tau, dt0)
        self.ks.append(feed.window.k)
        self.first_piston_force = None
        status, message, steps = "ok", "", 0
        pid = model.piston_id
        step = O.step
        t_next = self.t_next = sched.next_time()
        self.pre = None
        wall0, cpu0 = _time.perf_counter(), _time.process_time()
        with RunWriter(self.out, "yade", self.version, scene,
                       extra_columns=["unbalanced_force"], claim=self.claim) as writer:
            self.writer = writer
            if params["threads"] > 1:
                writer.warn(f"[engine.yade] threads = {params['threads']}: YADE runs with "
                            f"several threads are not bit-reproducible")
            every = feed.window.every_step
            prog = Progress(scene["duration"])
            try:
                while not sched.done:
                    dt = O.dt
                    drive.before_step(O.time)
                    step()
                    steps += 1
                    mon.after_step(dt)
                    t = O.time
                    if use_runner:
                        pass
                    elif ci and steps % ci == 0 and brk.cand:
                        self.hook(t, dt, steps)
                    elif every:
                        self.feed_window(dt, steps)
                    if self.broke:
                        self.broke = False
                        self.set_dt()
                        every = feed.window.every_step
                    due = t + 0.5 * dt >= t_next
                    if due or steps % CHECK_EVERY == 0:
                        why = mon.check()
                        if why:
                            status, message = "unstable", why
                            break
                    if not due:
                        continue
                    feed.push(dt, steps)               # K = 1: read now (no-op when pushed)
                    nrows, snaps = sched.take(t, dt)
                    state = hist.observe(model, t, feed)
                    solved, self.pre = self.pre or state, None

                    py = O.bodies[pid].state.pos[1] if pid is not None else None
                    why = escaped(model, state, py)
                    if why:
                        status, message = "unstable", why
                        break
                    if nrows:
                        values = hist.row(model, state, solved, brk.broken, utils.unbalancedForce(),
                                          feed)
                        for _ in range(nrows):
                            writer.history(values)
                        prog.tick(t, brk.broken)
                    for s in snaps:
                        g, c = hist.snapshot_rows(state, solved)
                        writer.snapshot(s, t, g, c)
                    t_next = self.t_next = sched.next_time()
            except BaseException as e:
                if signal_of(e) is not None:
                    writer.progress = f"after step {steps} (t = {O.time!r} s)"
                raise
            finally:
                prog.close()
            wall = _time.perf_counter() - wall0
            cpu = _time.process_time() - cpu0
            crit, osc = self.critical
            parameters = dict(params)
            parameters.pop("reference_stress")
            if params["law"] == "mindlin":
                parameters["mindlin_reference_stress"] = params["reference_stress"]
            parameters.update({
                "dt_initial": dt0, "dt_min": min(self.dts), "dt_max": max(self.dts),
                "dt_changes": len(self.dts) - 1, "critical_step_last": crit,
                "critical_oscillator_last": osc, "omp_threads": O.numThreads,
                "check_interval": ci, "hook_cpu_seconds": self.hook_seconds,
                "loop_wall_seconds": wall, "loop_cpu_seconds": cpu,
                "hook_share": self.hook_seconds / cpu if cpu > 0 else 0.0,
                "breakage_checks": brk.checks, "full_screens": brk.full_screens,
                "checks_with_failures": brk.failed_checks,
                "lw_source": feed.source(),
                "stress_window": tau,
                "window_rule": "dt-weighted mean of the newest steps spanning K dt - dt/2, "
                               "K = round(tau/dt)",
                "window_steps_initial": self.ks[0], "window_steps_min": min(self.ks),
                "window_steps_max": max(self.ks),
                "min_radius": brk.min_radius if frag_on else None,
                "max_generation": brk.max_gen if frag_on else None,
                "wall_friction": model.law.wall_friction if model.law.wall_friction is not None
                else model.law.friction,
                "press_stiffness": model.press_stiffness,
                "piston_mass": model.piston_mass,
                "first_breakage_time": brk.first[0] if brk.first else None,
                "first_breakage_id": int(brk.first[1]) if brk.first else None,
                "first_breakage_piston_stress":
                    self.first_piston_force / (model.width * model.thickness)
                    if self.first_piston_force is not None and pid is not None else None,
                "spin_source": feed.spin.source(),
                "max_kinetic_energy": mon.ke_max, "energy_bound_factor": FACTOR,
                "min_velocity_correlation": mon.r_min,
                "velocity_correlation_test": mon.osc_test,
            })
            writer.finish(status, dt=dt0, steps=steps, simulated_time=O.time,
                          failed_steps={"unstable": int(status == "unstable")},
                          message=message, parameters=parameters)
        return 0 if status == "ok" else 3
