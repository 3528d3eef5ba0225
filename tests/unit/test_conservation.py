"""Linear momentum is conserved to round-off; a compressed block heats up."""
import numpy as np

from impactflow.engine.particles import Particles
from impactflow.engine.simulation import Physics, Simulation
from impactflow.materials import ideal_gas


def _cloud(n=600, dim=3, seed=5):
    rng = np.random.default_rng(seed)
    x = rng.random((n, dim))
    v = rng.normal(0.0, 1.0, (n, dim))
    m = rng.uniform(0.5, 2.0, n) / n
    rho = rng.uniform(0.8, 1.2, n)
    e = rng.uniform(0.5, 2.0, n)
    h = rng.uniform(0.08, 0.14, n)
    return Particles.create(x, v, m, rho, e, h)


def test_linear_momentum_conserved_to_round_off_in_random_cloud():
    p = _cloud()
    sim = Simulation(p, [ideal_gas(1.4)], Physics(dim=3))
    _, mom0, _ = sim.totals()
    scale = float(np.sum(p.m * np.linalg.norm(p.v, axis=1)))
    for _ in range(20):
        sim.step()
    _, mom1, _ = sim.totals()
    assert sim.stats.pairs > 20 * p.n  # interacting cloud, not a vacuous test
    assert np.max(np.abs(mom1 - mom0)) < 1e-13 * scale, (mom0, mom1)


def test_uniform_compression_heats_and_expansion_cools():
    # a converging lattice: de/dt > 0 and drho/dt > 0 at the centre; diverging: both < 0
    g = np.linspace(-1, 1, 15)
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    for sign in (-1.0, 1.0):
        p = Particles.create(x, sign * 0.1 * x, (g[1] - g[0]) ** 3, 1.0, 1.0, 1.3 * (g[1] - g[0]))
        sim = Simulation(p, [ideal_gas(5 / 3)], Physics(dim=3))
        sim.evaluate_rates(p)
        centre = np.linalg.norm(x, axis=1) < 0.3
        assert np.all(np.sign(sim.rates["e"][centre]) == -sign)
        assert np.all(np.sign(sim.rates["rho"][centre]) == -sign)


def test_the_wall_clock_cap_counts_every_earlier_run_call():
    """run.max_wall_s caps the whole run: run_scene calls Simulation.run once per output, and a
    job crawling at a collapsed time step must stop once the calls together pass the cap (it
    used to be measured per call, so a capped RZ job ran on past it)."""
    import pytest

    from impactflow.engine.simulation import SimulationError
    sim = Simulation(_cloud(n=200), [ideal_gas(1.4)], Physics(dim=3, max_wall_s=3600.0))
    sim.run(1e-4)
    assert sim.stats.wall_time_s > 0.0
    sim.ph.max_wall_s = 0.5 * sim.stats.wall_time_s  # already spent by the earlier call
    with pytest.raises(SimulationError, match="max_wall_s"):
        sim.run(2e-4)
