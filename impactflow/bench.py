"""`impactflow bench`: throughput of the engine on a 3-D problem.

A jittered cubic lattice of N particles in a unit cube (open boundaries):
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
"""
import math
import time

import numpy as np


BENCH_PHYSICS = ("hydro", "solid", "porous")


def bench_particles(n, neighbours, seed=0):
    """Positions, spacing and h for n particles in [0,1]^3 with ~`neighbours` neighbours."""
    side = max(2, int(round(n ** (1.0 / 3.0))))
    dx = 1.0 / side
    axis = dx * (np.arange(side) + 0.5)
    g = np.meshgrid(axis, axis, axis, indexing="ij")
    x = np.stack([a.ravel() for a in g], axis=1)
    rng = np.random.default_rng(seed)
    x += rng.uniform(-0.1, 0.1, x.shape) * dx
    density = x.shape[0]  # particles per unit volume
    h = 0.5 * (3.0 * neighbours / (4.0 * math.pi * density)) ** (1.0 / 3.0)
    return x, dx, h


def build_case(physics, n, neighbours, seed=0):
    from .engine.particles import Particles
    from .engine.simulation import Physics, Simulation
    from .materials import ideal_gas
    x, dx, h = bench_particles(n, neighbours, seed)
    npart = x.shape[0]
    rng = np.random.default_rng(seed + 1)
    if physics == "hydro":
        v = rng.normal(0.0, 1e-3, x.shape)
        p = Particles.create(x, v, dx ** 3, 1.0, 1.0, h)
        return Simulation(p, [ideal_gas(5.0 / 3.0, 1.0)], Physics(dim=3, evolve_h=False))
    if physics == "solid":
        # a 1 m basalt cube with strength and fracture, shaken by random velocities
        from .materials import get
        basalt = get("basalt")
        v = rng.normal(0.0, 1.0, x.shape)
        p = Particles.create(x, v, basalt.rho0 * dx ** 3, basalt.rho0, 0.0, h)
        return Simulation(p, [basalt], Physics(dim=3, evolve_h=False, strength=True, fracture=True))
    if physics == "porous":
        # a 1 m porous-basalt cube (alpha_0 = 1.5, strength, fracture, P-alpha) crushed by
        # a converging velocity field (200 m/s at the faces: P ~ 1 GPa, above the crush onset P_e)
        from .materials import get
        mat = get("porous_basalt")
        v = -400.0 * (x - 0.5) + rng.normal(0.0, 1.0, x.shape)
        p = Particles.create(x, v, mat.bulk_density * dx ** 3, mat.bulk_density, 0.0, h)
        return Simulation(p, [mat], Physics(dim=3, evolve_h=False, strength=True, fracture=True, porosity=True))
    raise ValueError(f"bench physics '{physics}' is not available; allowed: {', '.join(BENCH_PHYSICS)}")


def run_bench(physics, n, neighbours, steps, echo=print):
    sim = build_case(physics, n, neighbours)
    t0 = time.perf_counter()
    sim.step()
    first = time.perf_counter() - t0
    pairs0 = sim.stats.pairs
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - t0
    pairs = sim.stats.pairs - pairs0  # one rate evaluation per step
    per_step = wall / steps
    compile_s = max(0.0, first - 2.0 * per_step)  # first step evaluates rates twice
    k_mean = pairs / (steps * sim.p.n)
    echo(f"# wall per step {per_step * 1e3:.2f} ms, mean neighbours {k_mean:.1f}, "
         f"memory {sim.p.nbytes() / sim.p.n:.0f} B/particle in particle arrays")
    return (f"bench physics={physics} particles={sim.p.n} neighbours={k_mean:.0f} steps={steps} "
            f"wall_s={wall:.4g} updates_per_s={sim.p.n * steps / wall:.4g} "
            f"pairs_per_s={pairs / wall:.4g} compile_s={compile_s:.3g}")
