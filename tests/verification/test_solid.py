"""Elastic wave speed and its convergence; the Jaumann rate in the engine (rigid rotation)."""
import numpy as np

from impactflow.engine.particles import Particles
from impactflow.engine.simulation import Physics, Simulation
from impactflow.materials import get
from impactflow.verification import run_problem


def test_elastic_wave_speed_within_2_percent_and_converging():
    errs = []
    for n in (50, 100, 200):
        r = run_problem("elastic-wave", resolution=n)
        print(r.summary)
        errs.append(r.errors["wave_speed_error"])
        ds = r.dataset
        assert {"wave_speed", "K", "mu", "rho0"} <= set(ds.attrs)
    # reference (2026-12): 0.0111, 0.0028, 0.0007 -- second order
    assert all(e < 0.02 for e in errs)
    assert errs[0] > errs[1] > errs[2]


def test_rotation_keeps_j2_and_corotates():
    r = run_problem("rotation", resolution=16)
    print(r.summary)
    assert r.errors["j2_drift"] < 1e-3  # reference: 1e-4
    assert r.errors["corotation_error"] < 1e-2  # a wrong Jaumann sign gives O(1)


def test_strengthless_scene_allocates_no_solid_fields():
    water = get("water")
    x = np.linspace(0, 1, 50)[:, None]
    p = Particles.create(x, np.zeros((50, 1)), 1.0 / 50, water.rho0, 1e3, 0.03)
    sim = Simulation(p, [water], Physics(dim=1, strength=water.has_strength, fracture=water.has_fracture))
    sim.step()
    assert p.S is None and p.D13 is None and p.alpha is None
    assert "S" not in sim.rates and not hasattr(sim, "gradv") and not hasattr(sim, "stress_scale")
    assert set(sim.fields) == {"x", "v", "rho", "e", "h"}


def test_fracture_seeds_flaws_and_damage_stays_bounded():
    basalt = get("basalt")
    n = 200
    dx = 0.01
    x = (dx * (np.arange(n) + 0.5))[:, None]
    v = np.where(x[:, 0] < 1.0, -20.0, 20.0)[:, None]  # pulled apart: tension in the middle
    p = Particles.create(x, v, basalt.rho0 * dx, basalt.rho0, 0.0, 2.0 * dx)
    sim = Simulation(p, [basalt], Physics(dim=1, strength=True, fracture=True, seed=7))
    assert np.diff(p.flaw_start).min() >= 1 and p.flaw_eps.size >= n
    sim.run(2e-5)
    D = p.D13 ** 3
    assert np.all((D >= 0) & (D <= 1))
    assert D[np.abs(x[:, 0] - 1.0) < 0.1].max() > 0.5  # fractured where it is pulled apart
    assert np.all(p.n_active <= np.diff(p.flaw_start))


def test_spall_damage_near_predicted_plane():
    r = run_problem("spall", resolution=300)
    print(r.summary)
    ds = r.dataset
    assert ds.attrs["damage_min"] >= 0.0 and ds.attrs["damage_max"] <= 1.0
    assert ds.attrs["damaged_particles"] > 5
    assert r.errors["spall_plane_error"] < 0.2  # reference: 0.019 (centroid 0.198 m vs 0.200 m)
    assert r.errors["damage_outside_zone"] < 0.5
