"""Grad-h SPH (engine.gradh) against hand-computed lattice sums, and its conservation in a run."""
import numpy as np
import pytest

from impactflow.engine.gradh import GRADH_SEARCH, gradh_density
from impactflow.engine.kernels import KERNEL_CUBIC
from impactflow.engine.neighbours import build_neighbours
from impactflow.engine.particles import Particles
from impactflow.engine.simulation import Physics, Simulation
from impactflow.materials import ideal_gas


def m4_lattice_density(h, dx, m):
    """1-D M4 cubic spline summed over an infinite lattice of spacing dx, by hand:
    rho(h) = m sum_k (2/3)/h f(|k| dx/h), f = 1 - 1.5 q^2 + 0.75 q^3 (q < 1), (2 - q)^3/4 (q < 2)."""
    total = 0.0
    for k in range(-10, 11):
        q = abs(k) * dx / h
        f = 1 - 1.5 * q * q + 0.75 * q ** 3 if q < 1 else (0.25 * (2 - q) ** 3 if q < 2 else 0.0)
        total += f
    return m * (2.0 / 3.0) / h * total


def periodic_line(n, dx):
    x = (np.arange(n) + 0.5) * dx
    return x[:, None], np.array([n * dx])


@pytest.mark.parametrize("eta", [1.2, 1.5, 2.0])
def test_uniform_lattice_solution_matches_the_hand_lattice_sum(eta):
    n, dx, m = 64, 0.01, 0.01  # rho0 = 1 kg/m^3 in 1-D
    x, box = periodic_line(n, dx)
    h = np.full(n, 0.9 * eta * dx)  # a guess 10 % short
    rho = np.zeros(n)
    omega = np.zeros(n)
    h_built = h * GRADH_SEARCH * 1.3
    start, idx = build_neighbours(x, h_built, box)
    flags = gradh_density(1, KERNEL_CUBIC, x, np.full(n, m), h, eta, box, start, idx,
                          np.arange(n), h_built, rho, omega)
    assert flags == 0
    # both equations hold: rho = the lattice sum at the solved h, and rho h = m eta
    assert np.allclose(rho * h, m * eta, rtol=1e-7)
    assert np.allclose(rho, m4_lattice_density(h[0], dx, m), rtol=1e-7)
    # Omega = 1 + (h/rho) d rho_sum/dh (1-D), by central differences of the hand sum
    d = 1e-6 * h[0]
    drho_dh = (m4_lattice_density(h[0] + d, dx, m) - m4_lattice_density(h[0] - d, dx, m)) / (2 * d)
    assert np.allclose(omega, 1.0 + h[0] / rho[0] * drho_dh, rtol=1e-6)
    if eta == 2.0:  # M4 at h = 2 dx is a partition of unity on the lattice: rho exact
        assert np.allclose(rho, 1.0, rtol=1e-9) and np.allclose(h, 2 * dx)
    if eta == 1.5:  # and 0.41 % high at h = 1.5 dx (the old Sod set-up's density bias)
        assert abs(rho[0] - 1.0041) < 2e-4  # (1.00412 at h = 1.5 dx itself; 1.00418 at the solved h)


def test_lists_too_short_are_reported_and_the_simulation_rebuilds_them():
    n, dx = 64, 0.01
    x, box = periodic_line(n, dx)
    guess = np.full(n, 0.5 * dx)  # half the solution's 2 dx (eta = 2)
    start, idx = build_neighbours(x, guess * GRADH_SEARCH, box)
    h, rho, omega = guess.copy(), np.zeros(n), np.zeros(n)
    flags = gradh_density(1, KERNEL_CUBIC, x, np.full(n, dx), h, 2.0, box, start, idx, np.arange(n),
                          guess * GRADH_SEARCH, rho, omega)
    assert 0 < flags < 1_000_000_000  # capped at the lists' reach, not converged
    p = Particles.create(x, np.zeros((n, 1)), dx, 1.0, 1.0, guess)
    sim = Simulation(p, [ideal_gas(1.4, 1.0)], Physics(dim=1, density="summation", grad_h=True, h_eta=2.0,
                                                       box=(n * dx,)))
    sim.set_summation_density()
    assert np.allclose(p.h, 2 * dx, rtol=1e-7) and np.allclose(p.rho, 1.0, rtol=1e-7)


def _blob(seed=3, n_side=12):
    """A 2-D periodic gas with a perturbed lattice and a random velocity field."""
    rng = np.random.default_rng(seed)
    dx = 1.0 / n_side
    g = (np.arange(n_side) + 0.5) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    x = np.stack([X.ravel(), Y.ravel()], axis=1) + rng.uniform(-0.15, 0.15, (n_side * n_side, 2)) * dx
    x %= 1.0
    v = rng.normal(0.0, 0.1, x.shape)
    v -= v.mean(axis=0)
    e = 1.0 + 0.3 * rng.uniform(size=x.shape[0])
    return Particles.create(x, v, dx * dx, 1.0, e, 1.3 * dx)


def test_grad_h_run_conserves_momentum_to_round_off_and_energy_to_the_integrator():
    p = _blob()
    sim = Simulation(p, [ideal_gas(5.0 / 3.0, 1.0)],
                     Physics(dim=2, density="summation", grad_h=True, h_eta=1.3, box=(1.0, 1.0), courant=0.2,
                             av_switch=True))  # the switch too: the gas problems' kernel variant
    sim.set_summation_density()
    assert np.allclose(p.rho * p.h ** 2, p.m * 1.3 ** 2, rtol=1e-7)
    _, mom0, e0 = sim.totals()
    for _ in range(100):
        sim.step()
    sim.refresh()
    _, mom1, e1 = sim.totals()
    print(f"grad-h 2-D blob, 100 steps: |dp| = {np.abs(mom1 - mom0).max():.2e}, dE/E = {abs(e1 - e0) / e0:.2e}")
    assert np.abs(mom1 - mom0).max() < 1e-13
    assert abs(e1 - e0) / e0 < 2e-4
    # h stays tied to the density
    assert np.allclose(p.rho * p.h ** 2, p.m * 1.3 ** 2, rtol=1e-6)


def test_grad_h_refuses_what_it_does_not_cover():
    p = _blob()
    with pytest.raises(ValueError, match="density = 'summation'"):
        Simulation(p, [ideal_gas(1.4, 1.0)], Physics(dim=2, grad_h=True, box=(1.0, 1.0)))
    with pytest.raises(ValueError, match="evolve_h"):
        Simulation(p, [ideal_gas(1.4, 1.0)], Physics(dim=2, density="summation", grad_h=True, evolve_h=False,
                                                     box=(1.0, 1.0)))

