"""The contact kernel: ns per contact per Gauss-Seidel sweep, per solve order and thread
count, from 10^3 to 10^6 contacts, and bytes per grain.

Scenes: triangular lattices of equal discs (radius 5 mm) resting on the floor between the
walls under a 0.1 MPa pressure piston (`lattice` below): every contact is closed from the
first step, so a sweep does the same work at every size, and 10^6 contacts cost no
settling. `dem2d bench-step --sweeps 200` times the solve (fixed sweeps, the scene's
defaults otherwise: 3 local bipotential iterations, Anderson memory 3) after a warm-up;
figure = solve seconds / (contacts x sweeps). 200 sweeps: about what a converged step of
the study takes (231 on average on the pressure twin at the default tolerance), so the
step's own work (colouring, the view's build and write-back, serial) weighs what it weighs
in a run; at 50 it was a third of two threads' time on 10^5 contacts. Variants: the
paper's sequential order on 1 thread, the coloured order on 1 and 2 threads. Memory: the
process's peak RSS (VmHWM) per grain. Every figure is the median of `plan.kernel_repeats`
runs, taken in rounds (all variants once, then again) so that a load change hits every
variant alike; the 2-thread speed-up is the median over rounds of each round's 1-thread /
2-thread figures (two runs seconds apart: the host's drift between rounds does not enter).
The lattices of `plan.memory_sizes` (10^6 grains in full mode) run once, sequential order
only, one step: the memory per grain where three variants times three repeats would cost
minutes.
"""
import math
import statistics

from .scaling import _bench_step

RADIUS = 0.005
SWEEPS = 200
VARIANTS = {                     # name: overrides
    "sequential, 1 thread": ["engine.reference.solve_order=sequential",
                             "engine.reference.threads=1"],
    "coloured, 1 thread": ["engine.reference.solve_order=coloured",
                           "engine.reference.threads=1"],
    "coloured, 2 threads": ["engine.reference.solve_order=coloured",
                            "engine.reference.threads=2"],
}
# (steps, warm-up) per lattice size: enough solve time to time, little at 10^6
STEPS = {300: (40, 5), 3000: (10, 2), 30000: (4, 1), 300000: (2, 1), 1000000: (1, 0)}


def lattice(n, where):
    """Scene and grains of a triangular lattice of about n discs (rows of m = sqrt(n)),
    alternate rows shifted by r, in a box (2m + 1) r wide; the piston on the top row."""
    m = max(2, int(round(math.sqrt(n))))
    rows = max(2, int(round(n / m)))
    r, h = RADIUS, RADIUS * math.sqrt(3.0)
    width = (2 * m + 1) * r
    csv, toml = where / f"lattice{n}.grains.csv", where / f"lattice{n}.toml"
    where.mkdir(parents=True, exist_ok=True)
    lines = [f"# triangular lattice: {rows} rows of {m} discs of radius {r} m, box {width!r} m",
             "x,y,radius"]
    top = 0.0
    for k in range(rows):
        y = r + k * h
        x0 = r if k % 2 == 0 else 2 * r
        lines += [f"{x0 + 2 * r * i!r},{y!r},{r!r}" for i in range(m)]
        top = y + r
    csv.write_text("\n".join(lines) + "\n")
    toml.write_text(
        f'# bench kernel: the lattice {csv.name} under a pressure piston on its top row\n'
        f'name = "lattice{n}"\nthickness = 0.01\ngravity = [0.0, -9.81]\n'
        f'duration = 1.0\noutput_interval = 1.0\nsnapshot_times = []\n\n'
        f'[material]\ndensity = 1000.0\nfriction = 0.2\ncompressive_strength = 5.0e6\n\n'
        f'[box]\nwidth = {width!r}\n\n'
        f'[piston]\ny0 = {top!r}\ncontrol = "pressure"\nmass = 0.01\npressure0 = 1.0e5\n\n'
        f'[grains]\nfile = "{csv.name}"\n\n[fragmentation]\nenabled = false\n')
    return toml, m * rows


def _one(scene, steps, warmup, sets, timeout):
    try:
        return _bench_step(scene, steps, warmup, sweeps=SWEEPS, sets=sets, timeout=timeout)
    except RuntimeError as e:               # one failed size or variant must not lose the rest
        return {"error": str(e)}


def _row(grains, variant, ds):
    """The kernel.csv row of one lattice and variant from its runs (medians; errors kept)."""
    ok = [d for d in ds if "error" not in d]
    row = {"grains": grains, "variant": variant, "runs": len(ok)}
    if not ok:
        row["error"] = ds[0]["error"]
        return row
    ns = [d["gs_ns_per_contact_iteration"] for d in ok]
    rss = max(d["process_rss_kb"] for d in ok)
    row.update(contacts=statistics.median(d["mean_contacts"] for d in ok),
               ns_per_contact_sweep=statistics.median(ns), ns_min=min(ns), ns_max=max(ns),
               detect_ns_per_grain=statistics.median(d["detect_ns_per_grain"] for d in ok),
               peak_rss_mb=rss / 1024, bytes_per_grain=1024 * rss / grains,
               lanes=ok[0].get("lanes"))
    return row


def _logged(ctx, row):
    ctx.log(f"kernel {row['grains']} grains, {row['variant']}: "
            + (f"{row['ns_per_contact_sweep']:.1f} ns/contact/sweep ({row['contacts']:.0f} "
               f"contacts, {row['bytes_per_grain']:.0f} bytes per grain)"
               if "error" not in row else row["error"]))
    return row


def run(ctx):
    where = ctx.out / "packings" / "kernel"
    rows, speedup = [], {}
    for n in ctx.plan.kernel_sizes:
        scene, grains = lattice(n, where)
        steps, warm = STEPS[n]
        got = {v: [] for v in VARIANTS}
        for _ in range(ctx.plan.kernel_repeats):
            for v, sets in VARIANTS.items():
                got[v].append(_one(scene, steps, warm, sets, ctx.plan.timeout))
        rows += [_logged(ctx, _row(grains, v, ds)) for v, ds in got.items()]
        ctx.csv(rows, "kernel")
        pairs = [a["gs_ns_per_contact_iteration"] / b["gs_ns_per_contact_iteration"]
                 for a, b in zip(got["coloured, 1 thread"], got["coloured, 2 threads"])
                 if "error" not in a and "error" not in b]
        if pairs:
            speedup[str(grains)] = statistics.median(pairs)
    seq = "sequential, 1 thread"
    for n in ctx.plan.memory_sizes:
        scene, grains = lattice(n, where)
        steps, warm = STEPS.get(n, (1, 0))
        rows.append(_logged(ctx, _row(grains, seq, [_one(scene, steps, warm, VARIANTS[seq],
                                                         ctx.plan.timeout)])))
        ctx.csv(rows, "kernel")
    return {"rows": rows, "thread_speedup": speedup, "sweeps": SWEEPS,
            "csv": str(ctx.csv(rows, "kernel"))}
