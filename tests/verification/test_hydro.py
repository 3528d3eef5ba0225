"""Sod, Noh and Sedov against their analytic solutions (error bounds, convergence order).

Each test prints its error and run time. Reference values measured on the
2-core CI machine are kept next to the bounds.
"""
import math

import numpy as np
import pytest

from impactflow.verification import run_problem, sedov_exact


def test_sod_l1_bounds_and_order():
    """The default core (summation density, grad-h with rho h = 2 m, the viscosity switch)."""
    res = {}
    for n in (200, 400, 800):
        r = run_problem("sod", resolution=n)
        print(r.summary)
        res[n] = r.errors["l1_rho"]
        # reference (2026-12-17): 0.0120 at 200, 0.00519 at 400, 0.00273 at 800 (the old core, continuity
        # density at h = 1.5 dx with the jump smoothed over one right-hand spacing: 0.0258, 0.0153, 0.0099)
        assert r.errors["l1_rho"] < {200: 0.014, 400: 0.006, 800: 0.0032}[n]
        # total energy conserved: relative drift bounded (2.1e-5, 1.0e-5, 5.8e-6: the sharp start's
        # first steps; the integrator is not exactly conservative)
        assert r.errors["energy_error"] < 5e-5
        assert r.errors["shock_position_error"] < 0.005
    order = math.log(res[200] / res[800]) / math.log(4.0)
    print(f"sod observed order 200-800: {order:.3f}")
    assert order >= 0.9  # measured 1.21 (200-400), 0.93 (400-800)


def test_sod_star_state_is_exact_away_from_the_waves():
    """The error floor of the old core: continuity density kept a 4 % pressure jump across the
    contact (v* 1.1 % low at every resolution) and M4 at h = 1.5 dx summed to 1.0041 rho.  With
    summation density and h = 2 dx both are gone: the plateaux are within 0.3 % (measured at 800,
    star left: v - v* = +1.3e-3, rho/rho* - 1 = -1.5e-3, the sharp start's ringing; star right
    v - v* = -1.3e-3; the left state below 1e-4; the old core: v - v* = -1.05e-2 throughout the star
    region)."""
    from impactflow.verification.riemann import sample
    r = run_problem("sod", resolution=800)
    ds = r.dataset
    x, rho, v = ds["x"].values, ds["rho"].values, ds["v_x"].values
    left, right = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    rho_ex, v_ex, _, waves = sample(x, ds.attrs["time"], 0.5, left, right, 1.4)
    star_left = (x > waves["rarefaction_tail"] + 0.04) & (x < waves["contact"] - 0.04)
    star_right = (x > waves["contact"] + 0.03) & (x < waves["shock"] - 0.03)
    undisturbed = x < waves["rarefaction_head"] - 0.05
    for name, band in (("star left", star_left), ("star right", star_right), ("left state", undisturbed)):
        dv = float(np.mean(v[band] - v_ex[band]))
        drho = float(np.mean(rho[band] / rho_ex[band] - 1.0))
        print(f"sod 800 {name}: mean v - v_exact {dv:+.2e}, mean rho/rho_exact - 1 {drho:+.2e}")
        assert abs(dv) < 3e-3 and abs(drho) < 3e-3


@pytest.mark.slow
def test_sod_ladder_order_to_3200():
    """400-3200 (about 45 s): order >= 0.9.  Measured 2026-12-17: 0.00519, 0.00273, 0.00131, 0.00068
    (order 0.98); the old core 0.0153, 0.0099, 0.0078, 0.0070."""
    from impactflow.verification.convergence import run_ladder
    ds = run_ladder("sod", [400, 800, 1600, 3200], echo=print)
    assert ds.attrs["observed_order"] >= 0.9


def test_sedov_xi_matches_literature():
    assert abs(sedov_exact.xi(3, 5.0 / 3.0) - 1.1517) < 2e-4
    assert abs(sedov_exact.xi(3, 1.4) - 1.033) < 1e-3


def test_sedov_shock_radius_within_5_percent():
    r = run_problem("sedov", resolution=20)
    print(r.summary)
    assert r.errors["shock_radius_error"] < 0.05  # reference: 0.019 (grad-h + switch, the default since 2026-12-17; 0.014 before)
    ds = r.dataset
    assert ds.attrs["xi"] > 1.15 and ds.attrs["E"] == 1.0


def test_noh_plateau_within_1_percent_of_4_with_evolving_h():
    """Grad-h: h evolves with the density (the default); reference 2026-12-17: 4.0002 at 200,
    3.9893 at 100.  Evolving h without grad-h (continuity density, dh/dt) reached 4.32."""
    for n in (100, 200):
        r = run_problem("noh", resolution=n)
        print(r.summary)
        assert abs(r.dataset.attrs["plateau_density"] - 4.0) < 0.04
        assert r.errors["shock_position_error"] < 0.01


def test_noh_plateau_of_the_old_fixed_h_core():
    r = run_problem("noh", ["evolve_h=0", "density=continuity", "grad_h=0", "av_switch=0", "hdx=1.5"],
                    resolution=200)
    print(r.summary)
    assert abs(r.dataset.attrs["plateau_density"] - 4.0) < 0.04  # reference: 4.0024
