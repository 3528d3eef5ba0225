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


def _m4_3d(q):
    """The M4 cubic spline in 3-D, W(q h, h) h^3 (written out here, not the engine's kernel)."""
    return np.where(q < 1, 1 - 1.5 * q ** 2 + 0.75 * q ** 3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0)) / np.pi


def test_sedov_profile_with_an_integer_ambient_density():
    """rho0 = 1 (an int) gave an integer density array, the shell's 3.8 truncated to 3."""
    r = np.array([0.2, 0.34, 0.5])
    a = sedov_exact.profile(r, 0.05, 1.0, 1, 3, 5.0 / 3.0)[0]
    b = sedov_exact.profile(r, 0.05, 1.0, 1.0, 3, 5.0 / 3.0)[0]
    assert a.dtype == np.float64 and np.array_equal(a, b) and 2.0 < a[1] < 4.0


def test_sedov_lagrangian_radius_keeps_each_shells_mass():
    """The exact map r0 -> r(t): the exact density integrated out to r holds the element's
    initial mass 4/3 pi r0^3 rho0 (an independent trapezoid over the profile); outside the
    shock nothing has moved; the map is monotonic and sends R to R."""
    t, E, rho0, g = 0.05, 1.0, 1.0, 5.0 / 3.0
    R = sedov_exact.shock_radius(E, rho0, t, 3, g)
    r0 = np.array([0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99, 1.0, 1.2]) * R
    r = sedov_exact.lagrangian_radius(r0, t, E, rho0, 3, g)
    assert np.all(np.diff(r) > 0) and r[-1] == r0[-1] and abs(r[-2] - R) < 1e-12
    for a, b in zip(r0[:-2], r[:-2]):
        s = np.linspace(0.0, b, 200001)
        rho, _, _, _ = sedov_exact.profile(s, t, E, rho0, 3, g)
        mass = 4 * np.pi * np.trapezoid(rho * s * s, s)
        assert abs(mass / (4 / 3 * np.pi * a ** 3 * rho0) - 1) < 2e-4, (a / R, b / R)
    assert 0.94 * R < r[3] < 0.945 * R  # half the swept mass (0.8^3 = 0.51) sits in the outer 6 %


def test_sedov_lagrangian_radius_follows_the_exact_velocity_field():
    """Independent of the density table: integrate dr/dt = v(r, t) of the similarity solution
    from the moment the shock reaches r0 (R(t_s) = r0) to t; the element ends at lagrangian_radius."""
    from scipy.integrate import solve_ivp
    t, E, rho0, g = 0.05, 1.0, 1.0, 5.0 / 3.0
    R = sedov_exact.shock_radius(E, rho0, t, 3, g)
    xi = sedov_exact.xi(3, g)
    for a in (0.3, 0.8, 0.95):
        r0 = a * R
        t_s = (r0 / xi) ** 2.5 * math.sqrt(rho0 / E)
        sol = solve_ivp(lambda tt, y: sedov_exact.profile(np.array([y[0] * (1 - 1e-12)]), tt, E, rho0, 3, g)[1],
                        (t_s, t), [r0], rtol=1e-10, atol=1e-12)
        r_map = sedov_exact.lagrangian_radius(np.array([r0]), t, E, rho0, 3, g)[0]
        assert abs(sol.y[0, -1] - r_map) < 2e-5 * R, (a, sol.y[0, -1] / R, r_map / R)


def test_sampled_density_of_a_lattice_and_of_its_scaled_copy():
    """Summation density with rho h^3 = m eta^3 on a cubic lattice equals rho0 times the lattice
    sum of the M4 kernel at h = eta dx (summed here directly over the lattice offsets); a lattice
    shrunk by s in every direction has rho0/s^3 (the estimate is scale-free)."""
    from impactflow.verification.common import cubic_lattice
    x, dx = cubic_lattice(0.0, 1.0, 16, 3)
    eta = 1.3
    k = np.arange(-3, 4)
    off = np.sqrt((np.stack(np.meshgrid(k, k, k, indexing="ij")) ** 2).sum(axis=0)).ravel() / eta
    lattice_sum = _m4_3d(off).sum() / eta ** 3  # sum_j W(r_j, eta dx) dx^3
    # rho h^3 = m eta^3 puts h at eta dx (rho0/rho)^(1/3), a hair above eta dx: solve it here too
    e = eta
    for _ in range(50):
        rho_l = _m4_3d(off * eta / e).sum() / e ** 3
        e = eta * rho_l ** (-1.0 / 3.0)
    rho = sedov_exact.sampled_density(x, dx ** 3, eta, "cubic", 3)
    inner = np.all(np.abs(x - 0.5) < 0.2, axis=1)  # out of reach of the free faces
    assert abs(lattice_sum - 0.997262) < 1e-6
    assert np.allclose(rho[inner], rho_l, rtol=1e-6)
    rho_s = sedov_exact.sampled_density(0.5 * x, dx ** 3, eta, "cubic", 3)
    assert np.allclose(rho_s[inner], 8 * rho_l, rtol=1e-6)


def test_sampled_density_against_brute_force_on_the_sedov_shell():
    """The exact-map Sedov particles on a 12^3 lattice (a steep shell, a hot centre where h grows
    past the first neighbour lists): every particle's density against an all-pairs sum with h
    solved by brentq."""
    from scipy.optimize import brentq

    from impactflow.verification.common import cubic_lattice
    x0, dx = cubic_lattice(-0.5, 0.5, 12, 3)
    r0 = np.sqrt((x0 ** 2).sum(axis=1))
    x = x0 * (sedov_exact.lagrangian_radius(r0, 0.05, 1.0, 1.0, 3, 5.0 / 3.0) / r0)[:, None]
    m, eta = dx ** 3, 1.3
    rho = sedov_exact.sampled_density(x, m, eta, "cubic", 3, block=500)
    D = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=-1))

    worst = 0.0
    for i in range(x.shape[0]):
        h = brentq(lambda hh: m * _m4_3d(D[i] / hh).sum() - m * eta ** 3, 1e-3, 5.0)  # rho h^3 = m eta^3
        worst = max(worst, abs(m * _m4_3d(D[i] / h).sum() / h ** 3 / rho[i] - 1))
    assert worst < 1e-5 and rho.max() > 1.2


def test_sedov_shock_radius_within_5_percent():
    r = run_problem("sedov", resolution=20)
    print(r.summary)
    assert r.errors["shock_radius_error"] < 0.05  # reference: 0.019 (grad-h + switch, the default since 2026-12-17; 0.014 before)
    ds = r.dataset
    # the density peak against the exact solution as these particles would show it (every particle
    # at its exact radius, the same summation density and bins): that reference itself peaks
    # 3.8 % inside R at 0.40 of 4 rho0, the kernel's smoothing of a shell thinner than h.
    # Reference 2026-12-18: peak density 2.1 % and peak radius 3.4 % of R from it (1.4e-3 and
    # 1.8 % at 24)
    R, R_s = ds.attrs["shock_radius_exact"], ds.attrs["sampled_exact_peak_radius"]
    assert -0.05 < R_s / R - 1 < -0.02 and 0.3 < ds.attrs["sampled_exact_peak_density_ratio"] < 0.45
    assert r.errors["peak_density_error_vs_sampled"] < 0.05
    assert r.errors["peak_radius_error_vs_sampled"] < 0.045
    assert ds.attrs["peak_radius_offset_vs_sampled"] < 0  # behind it at 20 (ahead from 32 up)
    assert ds.attrs["xi"] > 1.15 and ds.attrs["E"] == 1.0


def _kernel_smoothed_exact_sedov_peak(N, eta, t=0.05):
    """The exact 3-D Sedov density convolved with the M4 kernel, h = eta (m/rho_hat)^(1/3) solved at
    each radius (m = dx^3, dx = 1/N): no particles, no bins.  (peak radius / R - 1, peak / rho0)."""
    R = sedov_exact.shock_radius(1.0, 1.0, t, 3, 5.0 / 3.0)
    q = np.linspace(0.0, 2.0, 20001)
    wq = _m4_3d(q) * q
    F = np.concatenate([[0.0], np.cumsum(0.5 * (wq[1:] + wq[:-1]) * np.diff(q))])  # int_0^q w(s) s ds
    s = np.linspace(1e-6, 0.6, 60001)
    rho = sedov_exact.profile(s, t, 1.0, 1.0, 3, 5.0 / 3.0)[0]
    dx = 1.0 / N

    def smoothed(r, h):  # int rho(s) W(|r - s|, h) d^3s over spherical shells
        shell = (np.interp((r + s) / h, q, F, right=F[-1]) - np.interp(np.abs(r - s) / h, q, F, right=F[-1])) / (h * r * s)
        return np.trapezoid(rho * 2 * np.pi * s * s * shell, s)

    radii = np.linspace(0.9 * R, 1.0 * R, 51)
    out = []
    for r in radii:
        h = eta * dx
        for _ in range(40):
            h = 0.3 * h + 0.7 * eta * dx * smoothed(r, h) ** (-1.0 / 3.0)
        out.append(smoothed(r, h))
    k = int(np.argmax(out))
    return radii[k] / R - 1.0, out[k]


def test_the_exact_sedov_shell_seen_through_the_kernel_peaks_inside_R():
    """Two independent estimates of the exact solution as an SPH density would show it at 24^3
    (hdx 1.3): the particles moved to their exact radii and binned as the problem bins (sampled
    exact), and the continuous kernel convolution of the exact profile.  Both peak more than 3 %
    inside R at about 1.74 rho0, so a peak within 1 % of R is beyond any kernel estimate at this
    particle count.  Reference 2026-12-18: sampled -3.70 %, 1.732; convolution -4.0 %, 1.747."""
    from impactflow.verification.common import cubic_lattice
    from impactflow.verification.sedov import radial_density_peak
    N, t = 24, 0.05
    R = sedov_exact.shock_radius(1.0, 1.0, t, 3, 5.0 / 3.0)
    x0, dx = cubic_lattice(-0.5, 0.5, N, 3)
    r0 = np.sqrt((x0 ** 2).sum(axis=1))
    r = sedov_exact.lagrangian_radius(r0, t, 1.0, 1.0, 3, 5.0 / 3.0)
    rho = sedov_exact.sampled_density(x0 * (r / r0)[:, None], dx ** 3, 1.3, "cubic", 3)
    _, prof, R_peak = radial_density_peak(r, dx ** 3, rho, 0.5, 40)
    lag_c, peak_c = _kernel_smoothed_exact_sedov_peak(N, 1.3)
    print(f"sampled exact: {R_peak / R - 1:+.4f}, {prof.max():.3f}; convolution: {lag_c:+.4f}, {peak_c:.3f}")
    assert R_peak / R - 1 < -0.03 and lag_c < -0.03
    assert abs(R_peak / R - 1 - lag_c) < 0.01 and abs(prof.max() / peak_c - 1) < 0.02
    assert 1.6 < prof.max() < 1.85


@pytest.mark.slow
def test_sedov_peak_within_1_percent_of_the_sampled_exact_at_32():
    """At 32^3 the run's density peak lies within 1 % of R of the exact solution's own kernel
    estimate (sampled exact: -3.95 % of R, 1.971 rho0), and is at least as high.  Reference
    2026-12-18: 0.15 % ahead of it, 2.045 rho0; 83 s."""
    r = run_problem("sedov", resolution=32)
    print(r.summary)
    assert r.errors["peak_radius_error_vs_sampled"] < 0.01
    assert r.errors["peak_density_ratio"] >= 0.98 * r.dataset.attrs["sampled_exact_peak_density_ratio"]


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
