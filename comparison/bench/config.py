"""What `bench --mode quick|full` runs: every grid and window in one place.

Windows (decided from the truth runs, see README "Benchmarks"): with the criterion on the
windowed stress (`stress_window`) the reference's first breakage converges in dt, at
3.06 ms in oedometer32_pressure (an impact after the packing gives way under the ramp)
and 3.62 ms in oedometer32 (the press loading it), so the work-precision runs stop at
4 ms and 4.5 ms: past the truth's first breakage and those of the default settings of
both engines near it. A run that has not broken by then is charged a lower bound.
"""
from dataclasses import dataclass, field
from pathlib import Path

from .. import schema
from ..paths import REPO

# The stepper's default Anderson memory (0 is plain Gauss-Seidel).
DEFAULT_ANDERSON = schema.load().keys["engine.reference.anderson_memory"].default

BENCH = REPO / "bench"
PRESSURE = REPO / "scenes" / "oedometer32_pressure.toml"
VELOCITY = REPO / "scenes" / "oedometer32.toml"

# The truth's refinement levels: dt halved from the default 1e-5 s.
DT_LEVELS = [1e-5 / 2 ** k for k in range(8)]          # 1e-5 ... 7.8125e-8 s
OUTPUT_INTERVAL = 1e-5                                   # s between history rows (all bench runs)


@dataclass
class SceneWindow:
    key: str             # short name used in file names and tables
    path: Path
    duration: float      # s simulated in the work-precision and truth runs
    control: str         # "pressure" or "velocity"

    def sets(self, extra=()):
        return [f"duration={self.duration!r}", "snapshot_times=[]",
                f"output_interval={OUTPUT_INTERVAL!r}", *extra]


SCENES = {
    "pressure": SceneWindow("pressure", PRESSURE, 0.004, "pressure"),
    "velocity": SceneWindow("velocity", VELOCITY, 0.0045, "velocity"),
}


@dataclass
class Plan:
    mode: str
    repeats: int = 3
    targets_repeats: int = 3         # whole default-study runs per engine (targets.py)
    # truth: dt levels x tolerances (the truth is the last level at truth_tol)
    truth_tols: tuple = (1e-4, 1e-5)
    truth_tol: float = 1e-5
    # work-precision grids
    ref_dt: tuple = ()
    ref_tol: tuple = ()
    ref_gamma: tuple = ()
    ref_anderson: tuple = (DEFAULT_ANDERSON, 0)   # the default solver, plain Gauss-Seidel
    yade_laws: tuple = ()
    yade_young: tuple = ()
    yade_dt_safety: tuple = ()
    # stability
    stab_dt_safety: tuple = ()
    stab_whole_dt_safety: tuple = ()   # default law, the whole oedometer32 study
    stab_whole_duration: float = 0.04
    stab_laws: tuple = ()
    stab_velocity_duration: float = 0.005
    stab_gamma: tuple = ()
    stab_gamma_local: tuple = (1, 3)
    stab_caps: tuple = ()
    stab_dt: tuple = ()
    stab_dt_duration: float = 0.0095
    # jam
    jam_caps: tuple = ()
    # kernel: lattice sizes (grains; about 3 contacts each) and repetitions
    kernel_sizes: tuple = ()
    kernel_repeats: int = 3
    memory_sizes: tuple = ()         # lattices run once, sequential: bytes per grain
    # scaling
    scale_sizes: tuple = ()
    scale_yade_sizes: tuple = ()
    scale_repeats: int = 3
    # siconos
    sic_tols: tuple = ()
    sic_pack: int = 1000
    sic_budget: float = 2.0          # s per solve at most (sweep caps are calibrated to it)
    sic_dense_max: int = 700         # contacts: fc2d_nsgs_dense up to this size
    sic_test_max: int = 700          # contacts: Siconos test problems up to this size
    timeout: float = 900.0
    notes: list = field(default_factory=list)


def plan(mode):
    if mode == "full":
        return Plan(
            mode="full",
            ref_dt=(1e-5, 5e-6, 2.5e-6, 1.25e-6, 6.25e-7, 3.125e-7),
            ref_tol=(1e-3, 1e-4, 1e-5),
            ref_gamma=(0.3, 0.5, 0.6),
            yade_laws=("viscoelastic", "cundall-strack", "mindlin"),
            yade_young=(1e9, 1e10, 1e11, 1e12, 1e13),
            yade_dt_safety=(0.2, 0.4, 0.8),
            stab_dt_safety=(0.1, 0.2, 0.4, 0.7, 1.0, 1.2, 1.4, 1.6, 2.0, 2.5, 3.0),
            stab_whole_dt_safety=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0),
            stab_laws=("viscoelastic", "cundall-strack", "mindlin"),
            stab_gamma=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65, 0.7, 0.8, 1.0, 1.2, 1.5),
            stab_caps=(10, 30, 100, 300, 1000, 3000, 10000),
            stab_dt=(1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3),
            jam_caps=(10, 30, 100, 300, 1000, 3000, 10000, 30000, 100000),
            kernel_sizes=(300, 3000, 30000, 300000),
            memory_sizes=(1000000,),
            scale_sizes=(100, 1000, 10000, 100000),
            scale_yade_sizes=(100, 1000, 10000, 100000),
            sic_tols=(1e-2, 1e-3, 1e-4, 1e-5, 1e-6),
            sic_pack=10000,
            sic_budget=15.0,
            sic_dense_max=2100,
            sic_test_max=10 ** 9,
        )
    if mode == "quick":
        return Plan(
            mode="quick",
            targets_repeats=1,
            truth_tols=(1e-5,),
            # 1.25e-6 between the factor-4 steps: without it the front jumped from 4.1 % to
            # 0.97 % error (pressure twin) and read 9.3x where 1.25e-6 gives 2.3 % at 0.52 s
            ref_dt=(1e-5, 2.5e-6, 1.25e-6, 6.25e-7),
            ref_tol=(1e-5,),
            ref_gamma=(0.5,),
            yade_laws=("viscoelastic",),
            yade_young=(1e10, 1e12),
            yade_dt_safety=(0.4,),
            stab_dt_safety=(0.2, 0.4, 1.0, 1.4, 2.0, 3.0),
            stab_whole_dt_safety=(0.4, 0.6),
            stab_laws=("viscoelastic",),
            stab_velocity_duration=0.002,
            stab_gamma=(0.3, 0.5, 0.6, 0.7, 1.0, 1.5),
            stab_gamma_local=(1,),
            stab_caps=(30, 100, 1000),
            stab_dt=(1e-5, 1e-4, 1e-3),
            jam_caps=(100, 1000, 10000),
            kernel_sizes=(300, 3000, 30000),
            kernel_repeats=3,
            scale_sizes=(100, 1000),
            scale_yade_sizes=(100, 1000),
            scale_repeats=3,
            sic_tols=(1e-3, 1e-4, 1e-5),
            sic_pack=1000,
            timeout=300.0,
        )
    raise ValueError(f"unknown bench mode {mode!r} (quick or full)")
