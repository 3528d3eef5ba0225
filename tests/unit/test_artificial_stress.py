"""The artificial stress R_i (Monaghan 2000): closed-form 1-D/2-D against eigh; only tension counts."""
import numpy as np
import pytest

from impactflow.engine.solid import artificial_stress


@pytest.mark.parametrize("d", [1, 2, 3])
def test_artificial_stress_matches_eigendecomposition(d):
    rng = np.random.default_rng(d)
    n, eps = 500, 0.3
    S = rng.normal(size=(n, d, d))
    S = 0.5 * (S + S.transpose(0, 2, 1))
    S[:5] = 0.0  # isotropic stress: repeated eigenvalues
    P = rng.normal(size=n)
    rho = rng.uniform(0.5, 2.0, n)
    out = np.zeros((n, d, d))
    artificial_stress(P, S, None, rho, eps, out)
    for i in range(n):
        w, Q = np.linalg.eigh(S[i] - P[i] * np.eye(d))
        ref = Q @ np.diag(np.where(w > 0.0, -eps * w / rho[i] ** 2, 0.0)) @ Q.T
        np.testing.assert_allclose(out[i], ref, atol=1e-13)


def test_artificial_stress_hand_values_2d():
    out = np.zeros((3, 2, 2))
    S = np.zeros((3, 2, 2))
    S[2] = [[0.0, 1.0], [1.0, 0.0]]  # pure shear: principal +1 along (1,1)/sqrt2, -1 along (1,-1)/sqrt2
    P = np.array([-2.0, 2.0, 0.0])  # isotropic tension, isotropic compression, none
    artificial_stress(P, S, None, np.array([1.0, 1.0, 2.0]), 0.3, out)
    np.testing.assert_allclose(out[0], -0.6 * np.eye(2))
    np.testing.assert_allclose(out[1], 0.0)
    np.testing.assert_allclose(out[2], -0.3 / 4.0 * 0.5 * np.ones((2, 2)))


def test_artificial_stress_work_keeps_pair_terms_energy_conserving():
    # uniform density (so the S heating pairs exactly with the S force), stretched (P < 0),
    # random S and v: sum_i m_i (v_i . dv_i/dt + de_i/dt) = 0 to round-off, artificial stress on
    from impactflow.engine.particles import Particles
    from impactflow.engine.simulation import Physics, Simulation
    from impactflow.materials import murnaghan

    rng = np.random.default_rng(3)
    n, dp = 400, 0.05
    x = rng.random((n, 2))
    p = Particles.create(x, rng.normal(0.0, 1.0, (n, 2)), rng.uniform(0.5, 2.0, n) * dp * dp, 0.9, 0.0,
                         rng.uniform(1.3, 1.7, n) * dp)
    S = rng.normal(0.0, 0.05, (n, 2, 2))
    p.S = 0.5 * (S + S.transpose(0, 2, 1))
    mat = murnaghan(1.0, 1.0, 1.0, shear_modulus=0.5, yield_stress=1e30)
    sim = Simulation(p, [mat], Physics(dim=2, strength=True, artificial_stress=0.3, particle_spacing=dp,
                                       evolve_h=False, av_alpha=0.0, av_beta=0.0))
    sim.evaluate_rates(p)
    assert np.abs(sim.art).max() > 0.0
    power = p.m * (np.sum(p.v * sim.rates["v"], axis=1) + sim.rates["e"])
    scale = np.sum(p.m * np.abs(np.sum(p.v * sim.rates["v"], axis=1)))
    assert abs(power.sum()) < 1e-12 * scale, (power.sum(), scale)
