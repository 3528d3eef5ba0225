"""Absorbing outer boundaries: the damping layer's drag and profile, its reflection of a plane elastic
pulse (against a free end's), and the reflection by a graded-resolution zone."""
import math
import time

import numpy as np
import pytest

from impactflow.engine.boundary import DEFAULT_LAYERS, DEFAULT_STRENGTH, damp, damping_profile
from impactflow.engine.particles import Particles
from impactflow.engine.simulation import Physics, Simulation
from impactflow.materials import murnaghan
from impactflow.verification import run_problem


def _run(name, **overrides):
    t0 = time.perf_counter()
    r = run_problem(name, overrides)
    print(r.summary, f"(test wall {time.perf_counter() - t0:.1f} s)")
    return r


def test_damping_profile_hand_values():
    d = np.array([-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0])
    s = damping_profile(d, 2.0, 10.0)  # sigma_max (1 - d/2)^2 inside the layer, 0 beyond it
    np.testing.assert_allclose(s, [10.0, 10.0, 5.625, 2.5, 0.625, 0.0, 0.0], rtol=0, atol=1e-14)
    assert s.flags.c_contiguous and s.dtype == np.float64


def test_damp_subtracts_sigma_v_and_reports_what_it_took():
    sigma = np.array([2.0, 0.0, 0.5])
    m = np.array([1.0, 3.0, 2.0])
    v = np.array([[1.0, -2.0], [5.0, 5.0], [-4.0, 2.0]])
    dv = np.array([[0.1, 0.1], [0.2, 0.3], [0.0, 0.0]])
    absorbed_p = np.array([7.0, 7.0])  # stale values: damp must overwrite them
    absorbed_power = np.array([7.0])
    damp(sigma, m, v, dv, absorbed_p, absorbed_power)
    # sigma v = (2, -4), (0, 0), (-2, 1)
    np.testing.assert_allclose(dv, [[-1.9, 4.1], [0.2, 0.3], [2.0, -1.0]], rtol=0, atol=1e-14)
    # m sigma v summed: 1 (2, -4) + 2 (-2, 1) = (-2, -2); m sigma |v|^2: 1 x 2 x 5 + 2 x 0.5 x 20 = 30
    np.testing.assert_allclose(absorbed_p, [-2.0, -2.0], rtol=0, atol=1e-14)
    assert absorbed_power[0] == pytest.approx(30.0, abs=1e-13)


def test_uniformly_damped_bar_decays_and_keeps_totals_with_absorbed():
    n, dx, sig = 20, 0.05, 0.7
    mat = murnaghan(1.0, 1.0, 1.0)
    x = dx * (np.arange(n) + 0.5)
    p = Particles.create(x[:, None], np.full((n, 1), 0.01), dx, 1.0, 0.0, 1.3 * dx)
    sim = Simulation(p, [mat], Physics(dim=1, evolve_h=False), damping=np.full(n, sig))
    _, mom0, e0 = sim.totals_with_absorbed()
    sim.run(1.0)
    assert np.allclose(p.v[:, 0], 0.01 * math.exp(-sig * sim.time), rtol=1e-4)
    _, mom, e = sim.totals_with_absorbed()
    assert mom[0] == pytest.approx(mom0[0], rel=1e-12)
    assert e == pytest.approx(e0, rel=1e-4)
    assert sim.absorbed_energy == pytest.approx(e0 * (1.0 - math.exp(-2.0 * sig * sim.time)), rel=1e-4)


@pytest.mark.parametrize("resolution", [10, 20])
def test_absorbing_layer_reflects_at_most_5_percent(resolution):
    r = _run("absorbing-boundary", resolution=resolution, boundary="absorbing")
    assert r.dataset.attrs["layers"] == DEFAULT_LAYERS and r.dataset.attrs["strength"] == DEFAULT_STRENGTH
    # reference (2.0 layers, strength 3.25, hdx 1.3): 0.011 (W = 10 dx), 0.009 (W = 20 dx);
    # without artificial viscosity 0.008, 0.006
    assert r.errors["reflection"] <= 0.05
    assert r.errors["energy_error"] < 2e-3  # reference: 1.6e-4, 9e-5
    assert r.extra["absorbed_energy"] > 1.5 * r.extra["initial_energy"]  # kinetic + strain energy left


def test_absorbing_layer_without_artificial_viscosity():
    """The layer's figure is not an artefact of the viscosity damping the reflected pulse on its way back."""
    r = _run("absorbing-boundary", resolution=10, av_alpha=0.0, av_beta=0.0)
    assert r.errors["reflection"] <= 0.05  # reference 0.008 (the free end reads 0.93 this way)


def test_free_end_reflects_the_pulse():
    r = _run("absorbing-boundary", resolution=20, boundary="free")
    assert r.errors["reflection"] >= 0.8  # reference 0.89 (0.1 lost to the artificial viscosity on the way)
    assert r.errors["energy_error"] < 1e-3  # reference 1.2e-4
    assert r.extra["absorbed_energy"] == 0.0


@pytest.mark.parametrize("ratio", [1.05, 1.1])
def test_graded_zone_reflects_at_most_2_percent(ratio):
    r = _run("graded-zone", ratio=ratio)
    # reference (W = 20 fine spacings, grading up to 4 fine spacings): 0.006 (1.05), 0.008 (1.1)
    assert r.errors["reflection"] <= 0.02
    assert r.extra["end_reflection"] <= 0.05  # the far layer in the coarse zone (reference 0.008, 0.009)
    assert r.errors["energy_error"] < 1e-3  # reference 4e-5, 6e-5


def test_figures_are_written(tmp_path):
    for name, kw in (("absorbing-boundary", dict(resolution=5)), ("graded-zone", dict(resolution=5))):
        path = tmp_path / f"{name}.png"
        _run(name, figure=str(path), **kw)
        assert path.stat().st_size > 10_000
