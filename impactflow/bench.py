"""`impactflow bench`: throughput of the engine on a 3-D, plane-strain or axisymmetric problem.

A jittered cubic lattice of N particles in a unit cube (open boundaries;
``--geometry plane``: a square lattice in the unit square, plane strain;
``--geometry rz``: the same square as the meridian plane 0 < r < 1, each
particle a ring of mass 2 pi r dx^2 rho, with the axis's mirror images):
uniform ideal gas with small random velocities (hydro), basalt with
strength and fracture shaken by random velocities (solid), or porous basalt
(alpha_0 = 1.5) with strength, fracture and the P-alpha model crushed by a
converging velocity field (porous); smoothing
length set for a mean of K neighbours within the 2h support. The first step
(JIT compile, or numba's on-disk cache load) is timed apart as compile_s.
Figures: particle-updates per second (N x steps / wall), pair interactions
per second (neighbour pairs summed over the rate evaluations / wall), wall
time per step. Prints, last, one line:

  bench physics=hydro particles=N neighbours=K steps=S wall_s=T updates_per_s=X pairs_per_s=Y compile_s=C

(with `` geometry=plane`` or `` geometry=rz`` after the physics for the 2-D cases).
"""
import json
import math
import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

BENCH_PHYSICS = ("hydro", "solid", "porous")
#: 3-D; 2-D plane strain; 2-D axisymmetric (r, z)
BENCH_GEOMETRIES = ("3d", "plane", "rz")


def bench_particles(n, neighbours, seed=0, dim=3):
    """Positions, spacing and h for n particles in [0,1]^dim with ~`neighbours` neighbours."""
    side = max(2, int(round(n ** (1.0 / dim))))
    dx = 1.0 / side
    axis = dx * (np.arange(side) + 0.5)
    g = np.meshgrid(*([axis] * dim), indexing="ij")
    x = np.stack([a.ravel() for a in g], axis=1)
    rng = np.random.default_rng(seed)
    x += rng.uniform(-0.1, 0.1, x.shape) * dx
    density = x.shape[0]  # particles per unit volume (area in 2-D)
    if dim == 3:
        h = 0.5 * (3.0 * neighbours / (4.0 * math.pi * density)) ** (1.0 / 3.0)
    else:
        h = 0.5 * math.sqrt(neighbours / (math.pi * density))
    return x, dx, h


def build_case(physics, n, neighbours, seed=0, geometry="3d"):
    from .engine.particles import Particles
    from .engine.simulation import Physics, Simulation
    from .materials import ideal_gas
    if geometry not in BENCH_GEOMETRIES:
        raise ValueError(f"bench geometry '{geometry}' is not available; allowed: {', '.join(BENCH_GEOMETRIES)}")
    dim = 3 if geometry == "3d" else 2
    x, dx, h = bench_particles(n, neighbours, seed, dim)
    # the particle volume: a cube, a square (per metre of depth) or a ring 2 pi r dx^2 (m^3)
    vol = 2.0 * math.pi * x[:, 0] * dx * dx if geometry == "rz" else dx ** dim
    kw = dict(dim=dim, evolve_h=False, geometry="rz" if geometry == "rz" else "cartesian")
    rng = np.random.default_rng(seed + 1)
    if physics == "hydro":
        v = rng.normal(0.0, 1e-3, x.shape)
        p = Particles.create(x, v, vol, 1.0, 1.0, h)
        return Simulation(p, [ideal_gas(5.0 / 3.0, 1.0)], Physics(**kw))
    if physics == "solid":
        # a 1 m basalt cube with strength and fracture, shaken by random velocities
        from .materials import get
        basalt = get("basalt")
        v = rng.normal(0.0, 1.0, x.shape)
        p = Particles.create(x, v, basalt.rho0 * vol, basalt.rho0, 0.0, h)
        return Simulation(p, [basalt], Physics(**kw, strength=True, fracture=True))
    if physics == "porous":
        # a 1 m porous-basalt cube (alpha_0 = 1.5, strength, fracture, P-alpha) crushed by
        # a converging velocity field (200 m/s at the faces: P ~ 1 GPa, above the crush onset P_e)
        from .materials import get
        mat = get("porous_basalt")
        centre = np.full(dim, 0.5)
        if geometry == "rz":
            centre[0] = 0.0  # converging on the axis's point z = 0.5
        v = -400.0 * (x - centre) + rng.normal(0.0, 1.0, x.shape)
        p = Particles.create(x, v, mat.bulk_density * vol, mat.bulk_density, 0.0, h)
        return Simulation(p, [mat], Physics(**kw, strength=True, fracture=True, porosity=True))
    raise ValueError(f"bench physics '{physics}' is not available; allowed: {', '.join(BENCH_PHYSICS)}")


def run_bench(physics, n, neighbours, steps, echo=print, geometry="3d"):
    # compile (or load) the kernels on a tiny case first: compile_s; the peak-memory baseline
    # is then taken with every kernel in memory, so the growth is the case's own arrays
    t0 = time.perf_counter()
    warm = build_case(physics, 1000, neighbours, geometry=geometry)
    warm.step()
    warm.step()
    compile_s = time.perf_counter() - t0
    del warm
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    sim = build_case(physics, n, neighbours, geometry=geometry)
    sim.step()
    pairs0 = sim.stats.pairs
    phase0 = dict(sim.stats.phase_s)
    step_walls = []
    for _ in range(steps):
        t0 = time.perf_counter()
        sim.step()
        step_walls.append(time.perf_counter() - t0)
    wall = float(np.sum(step_walls))
    phases = {k: (v - phase0[k]) / steps for k, v in sim.stats.phase_s.items()}
    pairs = sim.stats.pairs - pairs0  # one rate evaluation per step
    # the median step: this VM's load comes in bursts, and one slow step should not set the figure
    per_step = float(np.median(step_walls))
    k_mean = pairs / (steps * sim.p.n)
    updates = sim.p.n / per_step
    pairs_per_s = pairs / steps / per_step
    peak = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0) * 1024.0 / sim.p.n
    echo(f"# wall per step {per_step * 1e3:.2f} ms (median of {steps}; mean {1e3 * wall / steps:.2f} ms), "
         f"mean neighbours {k_mean:.1f}, memory {sim.p.nbytes() / sim.p.n:.0f} B/particle in particle arrays, "
         f"peak RSS growth {peak:.0f} B/particle, threads {_threads()}")
    mean_step = wall / steps
    echo("# per step (mean): " + ", ".join(f"{k} {1e3 * v:.1f} ms ({100 * v / mean_step:.0f} %)"
                                         for k, v in phases.items())
         + f", other {1e3 * (mean_step - sum(phases.values())):.1f} ms")
    echo("#case " + json.dumps(dict(step_s=per_step, mean_step_s=mean_step, phases_s=phases, peak_B_per_particle=peak,
                                    compile_s=compile_s, updates_per_s=updates, pairs_per_s=pairs_per_s,
                                    particles=sim.p.n, neighbours=k_mean, steps=steps, wall_s=wall)))
    where = "" if geometry == "3d" else f" geometry={geometry}"
    return (f"bench physics={physics}{where} particles={sim.p.n} neighbours={k_mean:.0f} steps={steps} "
            f"wall_s={wall:.4g} updates_per_s={updates:.4g} "
            f"pairs_per_s={pairs_per_s:.4g} compile_s={compile_s:.3g}")


def _threads():
    import numba
    return int(numba.get_num_threads())


SUITE_PHYSICS = ("hydro", "solid", "porous")
# the suite line's names of the per-step phases (ms): neighbour search, pair loops,
# per-particle kernels, integration
PHASE_FIELDS = {"neighbours": "search_ms", "pair_loops": "pairloop_ms", "particle_kernels": "kernels_ms",
                "integration": "integrate_ms"}
SUITE_SIZES = (10_000, 100_000, 1_000_000)
SUITE_STEPS = {10_000: 10, 100_000: 7, 1_000_000: 3}
CEILING_SCRIPT = Path(__file__).resolve().parents[2] / "shared" / "bench" / "pair_ceiling.py"


def run_case_subprocess(physics, n, neighbours, steps, threads):
    """One case in a fresh process with NUMBA_NUM_THREADS = threads (isolated peak memory)."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-m", "impactflow.cli", "bench", "--physics", physics, "--particles",
                          str(n), "--neighbours", str(neighbours), "--steps", str(steps)],
                         capture_output=True, text=True, env=env, timeout=3600)
    if out.returncode != 0:
        raise RuntimeError(f"bench case {physics} N={n} failed: {out.stderr[-500:]}")
    line = [l for l in out.stdout.splitlines() if l.startswith("#case ")][-1]
    return json.loads(line[6:])


def run_ceiling(path=None, threads=None):
    """(pairs_per_s, force_pairs_per_s) of the machine's bare numba pair loop (shared/bench), on
    `threads` threads (None: numba's default); NaN when the script is not there."""
    path = Path(path or os.environ.get("IMPACTFLOW_CEILING", CEILING_SCRIPT))
    if not path.is_file():
        return math.nan, math.nan
    env = dict(os.environ) if threads is None else dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, str(path), "--quick"], capture_output=True, text=True, timeout=3600,
                         env=env)
    pps = re.search(r"^pairs_per_s=([0-9.eE+-]+)", out.stdout, re.M)
    force = re.search(r"^force_pairs_per_s=([0-9.eE+-]+)", out.stdout, re.M)
    return (float(pps.group(1)) if pps else math.nan, float(force.group(1)) if force else math.nan)


def run_suite(neighbours=60, sizes=SUITE_SIZES, physics=SUITE_PHYSICS, echo=print):
    """Every physics x N at 2 and 1 threads, the scaling exponent, the ceiling; one line per case,
    ending with the ceiling line.

    The machine's load comes in bursts (a shared VM), so the ceiling is measured before
    every case (in its own process, like the case) and each case's figures are its median
    step; ceiling_fraction divides by the median of all the ceiling measurements, printed
    last (their spread as a comment), and ceiling_force_pairs_per_s is the one measured
    right before the case. The case lines come once every ceiling is in.
    """
    cases = []
    ceilings = []
    exponents = []
    for ph in physics:
        times = []
        for n in sizes:
            steps = SUITE_STEPS.get(n, 4)
            pps, force = run_ceiling()
            ceilings.append((pps, force))
            c2 = run_case_subprocess(ph, n, neighbours, steps, 2)
            c1 = run_case_subprocess(ph, n, neighbours, steps, 1)
            times.append((c2["particles"], c2["step_s"]))
            cases.append((ph, steps, c2, c1, force))
            echo(f"# {ph} N={c2['particles']}: {1e3 * c2['step_s']:.4g} ms per step")
        if len(times) >= 2:
            nn, tt = np.array(times).T
            expo = float(np.polyfit(np.log(nn), np.log(tt), 1)[0])
            exponents.append(f"# {ph}: cost per step ~ N^{expo:.3f} from N = {int(nn[0])} to {int(nn[-1])}")
    pps_all, force_all = (np.array(c) for c in zip(*ceilings))
    pps, force = float(np.median(pps_all)), float(np.median(force_all))
    lines = []
    for ph, steps, c2, c1, force_next in cases:
        line = (f"bench physics={ph} particles={c2['particles']} neighbours={c2['neighbours']:.0f} steps={steps} "
                f"wall_s={c2['wall_s']:.4g} updates_per_s={c2['updates_per_s']:.4g} "
                f"pairs_per_s={c2['pairs_per_s']:.4g} compile_s={c2['compile_s']:.3g} "
                f"step_ms={1e3 * c2['step_s']:.4g} peak_B_per_particle={c2['peak_B_per_particle']:.0f} "
                f"speedup_1to2_threads={c1['step_s'] / c2['step_s']:.2f} "
                f"ceiling_fraction={c2['pairs_per_s'] / force:.3f} ceiling_force_pairs_per_s={force_next:.4g} "
                + " ".join(f"{PHASE_FIELDS[k]}={1e3 * v:.4g}" for k, v in c2.get("phases_s", {}).items()))
        echo(line)
        lines.append(line)
    for e in exponents:
        echo(e)
    echo(f"# ceiling (shared/bench/pair_ceiling.py --quick), {len(ceilings)} measurements, one before each case: "
         f"force_pairs_per_s {force_all.min():.3e} .. {force_all.max():.3e}, "
         f"pairs_per_s {pps_all.min():.3e} .. {pps_all.max():.3e}")
    last = f"ceiling pairs_per_s={pps:.4g} force_pairs_per_s={force:.4g}"
    echo(last)
    return lines + [last]


CAMPAIGN_BENCH = """# impactflow bench --campaign: short 3-D impacts (the quickstart scene cut to {end_time} s),
# a 4 x 4 grid over distention and speed: two kernel variants (solid at alpha_0 = 1,
# porous solid at alpha_0 > 1), one thread per job.  A throughput benchmark: the projectile stays
# one particle (explicitly allowed) so that its figures compare with earlier runs; it is not a
# resolved impact.
[scene.target]
shape = "half-sphere"
radius = 15.0
material = "basalt"
crush_curve = "preset"
[scene.projectile]
material = "iron"
mass = 400.0
density = 5500.0
velocity = 10000.0
angle = 90.0
impact_point = [0.0, 0.0]
[scene.resolution]
target_particles = {particles}
single_particle_projectile = true
[scene.run]
dimension = 3
end_time = {end_time}
output_every = {every}
escape_velocity = 0.2
[sweep]
alpha0 = [1.0, 1.5, 2.0, 3.0]
velocity = [4000.0, 6000.0, 8000.0, 10000.0]
[execution]
workers = 1
threads_per_job = 1
"""


def run_campaign_bench(workers=2, particles=2000, end_time=0.004, echo=print):
    """The 16-job campaign on 1 worker and on `workers` workers, end to end (cluster start,
    kernel warm-up, jobs, reduction). Parallel efficiency = T_1 / (workers x T_workers); the
    job-level figure divides the summed job wall times instead of T_1. Also each job's
    first-step time (kernel load or compile plus the first output), by physics variant and
    by its order on its worker: jobs after the first of a variant must not compile.
    Returns the summary line."""
    import tempfile

    import xarray as xr

    from .campaign import _warm_up, load_campaign, sweep
    res = {}
    with tempfile.TemporaryDirectory(prefix="impactflow-campaign-bench-") as tmp:
        path = Path(tmp) / "campaign_bench.toml"
        path.write_text(CAMPAIGN_BENCH.format(particles=particles, end_time=end_time, every=end_time / 4))
        # compile (untimed) first: both timed runs then start from the same warm numba cache
        _warm_up(load_campaign(path, output=Path(tmp) / "warm"), echo)
        for w in (1, workers):
            camp = load_campaign(path, output=Path(tmp) / f"workers{w}")
            t0 = time.perf_counter()
            sweep(camp, echo=lambda s: None, workers=w, threads_per_job=1)
            wall = time.perf_counter() - t0
            jobs = []
            for job in camp.jobs:
                with xr.open_dataset(camp.job_dir(job) / "summary.nc") as ds:
                    jobs.append(dict(alpha0=job.params.get("alpha0"), wall=float(ds.attrs["wall_time_s"]),
                                     first=float(ds.attrs["first_step_s"])))
            res[w] = (wall, jobs)
            echo(f"# campaign {len(camp.jobs)} jobs on {w} worker(s): {wall:.1f} s end to end, "
                 f"jobs {sum(j['wall'] for j in jobs):.1f} s summed")
    t1, jobs1 = res[1]
    tw, jobsw = res[workers]
    eff = t1 / (workers * tw)
    eff_jobs = sum(j["wall"] for j in jobsw) / (workers * tw)
    porous = [j["first"] for j in jobsw if (j["alpha0"] or 1.0) > 1.0]
    solid = [j["first"] for j in jobsw if (j["alpha0"] or 1.0) == 1.0]
    echo(f"# first-step time per job (s), {workers} workers: solid {', '.join(f'{v:.2f}' for v in solid)}; "
         f"porous {', '.join(f'{v:.2f}' for v in porous)}")
    return (f"campaign jobs={len(jobsw)} workers={workers} wall_1_s={t1:.4g} wall_{workers}_s={tw:.4g} "
            f"efficiency={eff:.3f} job_efficiency={eff_jobs:.3f} "
            f"first_step_max_s={max(j['first'] for j in jobsw):.3g} first_step_median_s={float(np.median([j['first'] for j in jobsw])):.3g}")


#: steps taken (untimed) before `bench --scene` times any: kernel compilation or cache loading, and
#: the first buffer growth of the neighbour lists
SCENE_WARMUP_STEPS = 20


def run_scene_bench(scene_file, overrides=(), steps=200, echo=print, ceiling=True):
    """Time `steps` steps of a real impact scene (the run's set-up: particles, absorbing layer, the
    boundary's gravity support), after SCENE_WARMUP_STEPS untimed ones.

    Prints the per-step split (engine.simulation.PHASES), the time-step limiter of the timed steps
    (criterion, material, particle group: impactflow.run.StepCost), and the pair interactions per second
    against this machine's 1-thread force-loop ceiling (shared/bench/pair_ceiling.py --quick, run in
    its own process with NUMBA_NUM_THREADS=1; NaN without it or with ceiling=False). Returns the last
    line:

      bench scene=FILE particles=N steps=K step_ms=.. search_ms=.. pairloop_ms=.. kernels_ms=..
      integrate_ms=.. pairs_per_step=.. pairs_per_s=.. ceiling_force_pairs_per_s_1thread=..
      ceiling_fraction=.. dt_s=.. limiter=CRITERION:MATERIAL:GROUP threads=T
    """
    from .engine.simulation import Simulation
    from .run import StepCost
    from .scene import load_scene
    from .scene.setup import build
    scene = load_scene(scene_file, overrides)
    setup = build(scene)
    sim = Simulation(setup.particles, setup.materials, setup.physics, damping=setup.damping, h_cap=setup.h_cap)
    if setup.support_mask is not None:
        sim.support_boundary(setup.support_mask)
    t0 = time.perf_counter()
    for _ in range(SCENE_WARMUP_STEPS):
        sim.step()
    warm_s = time.perf_counter() - t0
    cost = StepCost(setup)
    cost.start(sim)
    pairs0 = sim.stats.pairs
    builds0 = sim.stats.neighbour_builds
    walls = np.empty(steps)
    for k in range(steps):
        t0 = time.perf_counter()
        rec = sim.step()
        walls[k] = time.perf_counter() - t0
        cost.on_step(sim, rec)
    vals = cost.interval(sim)
    per_step = float(np.median(walls))
    mean_step = float(np.mean(walls))
    pairs_step = (sim.stats.pairs - pairs0) / steps
    pps = pairs_step / per_step
    builds = (sim.stats.neighbour_builds - builds0) / steps
    within = _interacting_fraction(sim)
    ceil = run_ceiling(threads=1)[1] if ceiling else math.nan
    split = {k: vals[f"wall_{k}"] for k in PHASE_FIELDS}
    echo(f"# scene {scene_file}: {sim.p.n} particles, {SCENE_WARMUP_STEPS} warm-up steps {warm_s:.2f} s "
         f"(compile or cache load), {steps} timed steps to t = {sim.time:.4g} s, threads {_threads()}")
    echo(f"# wall per step {1e3 * per_step:.3f} ms (median; mean {1e3 * mean_step:.3f} ms, min "
         f"{1e3 * float(walls.min()):.3f} ms); per step (mean): "
         + ", ".join(f"{k} {1e3 * v:.3f} ms ({100 * v / mean_step:.0f} %)" for k, v in split.items())
         + f", other {1e3 * (mean_step - sum(split.values())):.3f} ms")
    pps_loops = pairs_step / split["pair_loops"] if split["pair_loops"] > 0 else math.nan
    echo(f"# neighbour lists built {builds:.3g} times per step (Verlet skin at least {sim.ph.neighbour_skin:g} h); "
         f"{100 * within:.0f} % of the list entries interact at the last step (the rest is the skin)")
    echo(f"# {pairs_step:.4g} list entries per step (RZ: mirror images included), {pps:.4g} pairs/s of the whole step; "
         f"1-thread force-loop ceiling {ceil:.4g} pairs/s: {pps / ceil:.3f} of it (the pair loops alone: "
         f"{pps_loops:.4g} pairs/s, {pps_loops / ceil:.3f})")
    echo(cost.line("(timed steps)", vals).replace("# cost output (timed steps)", "# timed steps"))
    lim = "none"
    if vals["dt_limiter"] >= 0:
        from .run import LIMITER_CRITERIA, LIMITER_GROUPS
        lim = (f"{LIMITER_CRITERIA[vals['dt_limiter']]}:{cost.names[vals['dt_limiter_material']]}:"
               f"{LIMITER_GROUPS[vals['dt_limiter_group']]}")
    return (f"bench scene={scene_file} particles={sim.p.n} steps={steps} step_ms={1e3 * per_step:.4g} "
            + " ".join(f"{PHASE_FIELDS[k]}={1e3 * v:.4g}" for k, v in split.items())
            + f" pairs_per_step={pairs_step:.4g} pairs_per_s={pps:.4g} ceiling_force_pairs_per_s_1thread={ceil:.4g} "
            f"ceiling_fraction={pps / ceil:.4g} dt_s={sim.dt:.4g} dt_mean_s={vals['dt_mean']:.4g} "
            f"limiter={lim} limiter_fraction={vals['dt_limiter_fraction']:.3f} builds_per_step={builds:.4g} "
            f"interacting_fraction={within:.3f} skin={sim.ph.neighbour_skin:g} threads={_threads()}")


def _interacting_fraction(sim):
    """Fraction of the last lists' entries within the kernel support at the present state."""
    from .engine.neighbours import pairs_within_support
    if sim._nbr is None:
        return 1.0
    start, idx = sim._nbr
    if sim.axis is not None:  # RZ or a half domain: the lists are over the mirror images too
        sim.axis.build(sim.p, sim.verlet.ghosts)
        x, h = sim.axis.x, sim.axis.h
    else:
        x, h = sim.p.x, sim.p.h
    return pairs_within_support(x, h, sim.box, start, idx) / max(int(start[-1]), 1)
