"""Point-source scaling (impactflow.diagnostics.scaling) against hand-computed numbers and independent
derivations: a strength-regime radius worked out by hand, the numerical beta - 1 against its closed form,
the U^(3 mu - 1) law of Holsapple & Housen 2012, the v^(-3 mu) power law of M(>v), the regime choice."""
import dataclasses
import math

import numpy as np
import pytest

from impactflow.diagnostics import scaling as sc

# quickstart-like inputs: 310 kg, a = 0.42 m, water-density projectile, 7 km/s, rho = 2650 / 1.1
M, A, DELTA, RHO, U, Y, G = 310.0, 0.42, 998.6, 2409.0, 7000.0, 1e5, 5e-5


def wide(cls):
    """The class without the rim truncation (p = 0) and with a launch zone out to 1000 crater radii."""
    return dataclasses.replace(cls, p=0.0, n2=1e3)


def test_rock_strength_radius_by_hand():
    # m / rho = 310 / 2409 = 0.1286841013; its cube root = 0.5048646519 m
    # rho / delta = 2409 / 998.6 = 2.412377328; exponent (1 - 3 nu)/3 = (1 - 1.2)/3 = -0.0666667 -> 0.9429825384
    # Y / (rho U^2) = 1e5 / (2409 * 4.9e7) = 1e5 / 1.18041e11 = 8.471632738e-7; exponent -mu/2 = -0.275 -> 46.75295247
    # R = 0.5048646519 * H2 (1.1) * 0.9429825384 * 46.75295247 = 24.48388565 m
    R, regime = sc.crater_radius(sc.scaling_class("rock"), M, A, DELTA, RHO, U, Y, G)
    assert regime == "strength"
    assert R == pytest.approx(24.48388565, rel=1e-9), f"R = {R!r} m, hand value 24.48388565 m"


def test_launch_speed_and_mass_zero_outside_the_zone():
    cls = sc.scaling_class("rock")
    R = 10.0
    x = np.array([0.1, cls.n1 * A, 1.0, cls.n2 * R, 2 * cls.n2 * R])
    v = sc.launch_speed(cls, x, A, DELTA, RHO, U, R)
    assert np.all(np.isfinite(v)), v
    assert v[0] == 0.0 and v[3] == 0.0 and v[4] == 0.0, v
    # at x = n1 a: C1 U (n1 (rho/delta)^nu)^(-1/mu), (1 - n1 a/(n2 R))^p; rock: 1.5 * 7000 * (1.2 * 2.4124^0.4)^(-1/0.55)
    expect = 1.5 * 7000 * (1.2 * 2.412377328**0.4) ** (-1 / 0.55) * (1 - 1.2 * 0.42 / 10.0) ** 0.5
    assert v[1] == pytest.approx(expect, rel=1e-8), (v[1], expect)
    assert sc.launched_mass_inside(cls, 0.1, A, RHO) == 0.0
    assert sc.launched_mass_inside(cls, 2.0, A, RHO) == pytest.approx(0.3 * 2409 * (8 - 0.504**3), rel=1e-12)


@pytest.mark.parametrize("name", ["rock", "perlite_sand"])  # mu = 0.55 and mu = 0.35
def test_numerical_beta_matches_closed_form(name):
    cls = wide(sc.scaling_class(name))
    res = sc.beta_minus_one(cls, M, A, DELTA, RHO, U, Y, G, v_min=0.0)
    closed = sc.beta_minus_one_closed_form(cls, M, A, DELTA, RHO, U, x_max=cls.n2 * res["crater_radius"])
    assert res["beta_minus_one"] == pytest.approx(closed, rel=5e-3), f"{name}: numerical {res['beta_minus_one']:.6g}, closed {closed:.6g}"


def test_closed_form_against_direct_quadrature():
    # an independent check of the closed form: the integral of v(x) 3 k rho x^2 by plain midpoint sums in ln x
    cls = wide(sc.scaling_class("sand_fly_ash"))
    x0, x1 = cls.n1 * A, 50.0
    t = np.linspace(math.log(x0), math.log(x1), 200001)
    tm = 0.5 * (t[1:] + t[:-1])
    x = np.exp(tm)
    v = cls.C1 * U * (x / A * (RHO / DELTA) ** cls.nu) ** (-1 / cls.mu)
    p = math.sin(math.radians(45)) * np.sum(v * 3 * cls.k * RHO * x**3 * np.diff(t))
    closed = sc.beta_minus_one_closed_form(cls, M, A, DELTA, RHO, U, x_max=x1)
    assert closed == pytest.approx(p / (M * U), rel=1e-6)


@pytest.mark.parametrize("name", ["rock", "sand_fly_ash"])
def test_beta_scales_as_U_to_3mu_minus_1_in_the_strength_regime(name):
    cls = dataclasses.replace(sc.scaling_class(name), p=0.0, n2=1e4)
    b1 = sc.beta_minus_one(cls, M, A, DELTA, RHO, U, Y, G)
    b2 = sc.beta_minus_one(cls, M, A, DELTA, RHO, 2 * U, Y, G)
    assert b1["regime"] == b2["regime"] == "strength"
    ratio = b2["beta_minus_one"] / b1["beta_minus_one"]
    expect = 2.0 ** (3 * cls.mu - 1)
    assert ratio == pytest.approx(expect, rel=1e-2), f"{name}: beta-1(2U)/beta-1(U) = {ratio:.5f}, 2^(3 mu - 1) = {expect:.5f}"


@pytest.mark.parametrize("name", ["rock", "sand", "perlite_sand"])
def test_cumulative_mass_is_a_power_law_in_v(name):
    cls = wide(sc.scaling_class(name))
    R, _ = sc.crater_radius(cls, M, A, DELTA, RHO, U, Y, G)
    # speeds at x = 10 n1 a and x = 100 n1 a, well inside n1 a .. n2 R
    x = np.array([10, 100]) * cls.n1 * A
    assert x[-1] < 0.1 * cls.n2 * R
    v = sc.launch_speed(cls, x, A, DELTA, RHO, U, R)
    Mf = sc.cumulative_mass_faster(cls, v, M, A, DELTA, RHO, U, R)
    slope = math.log(Mf[1] / Mf[0]) / math.log(v[1] / v[0])
    assert slope == pytest.approx(-3 * cls.mu, rel=1e-2), f"{name}: d ln M / d ln v = {slope:.5f}, -3 mu = {-3 * cls.mu:.5f}"
    # and M(>v) is the mass inside the position of that speed
    assert Mf == pytest.approx(sc.launched_mass_inside(cls, x, A, RHO), rel=1e-9)


def test_cumulative_mass_limits():
    cls = sc.scaling_class("sand_fly_ash")
    R, _ = sc.crater_radius(cls, M, A, DELTA, RHO, U, Y, G)
    vmax = sc.launch_speed(cls, cls.n1 * A, A, DELTA, RHO, U, R)
    Mf = sc.cumulative_mass_faster(cls, np.array([2 * vmax, vmax, 0.0]), M, A, DELTA, RHO, U, R)
    assert Mf[0] == 0.0 and Mf[1] == 0.0, Mf
    assert Mf[2] == pytest.approx(sc.launched_mass_inside(cls, cls.n2 * R, A, RHO), rel=1e-12)


def test_regime_inputs_and_choice():
    with pytest.raises(ValueError, match="g > 0"):
        sc.crater_radius(sc.scaling_class("sand"), M, A, DELTA, RHO, U, Y, 0.0)
    with pytest.raises(ValueError, match="Y > 0"):
        sc.crater_radius(sc.scaling_class("rock"), M, A, DELTA, RHO, U, 0.0, G)
    # a class with both: the smaller radius's regime
    both = dataclasses.replace(sc.scaling_class("rock"), H1=0.68)
    Rs, _ = sc.crater_radius(sc.scaling_class("rock"), M, A, DELTA, RHO, U, Y, G)
    Rg, _ = sc.crater_radius(dataclasses.replace(both, H2=None), M, A, DELTA, RHO, U, Y, G)
    assert Rs < Rg, (Rs, Rg)  # 100 kPa on an asteroid: strength limits the growth
    assert sc.crater_radius(both, M, A, DELTA, RHO, U, Y, G) == (Rs, "strength")
    R, regime = sc.crater_radius(both, M, A, DELTA, RHO, U, 1e-6, G)  # almost no strength: gravity limits it
    assert regime == "gravity" and R == pytest.approx(Rg, rel=1e-12)
    assert sc.crater_radius(both, M, A, DELTA, RHO, U, 0.0, G) == (Rg, "gravity")


def test_empty_launch_zone_raises():
    tiny = dataclasses.replace(sc.scaling_class("rock"), H2=1e-3)
    with pytest.raises(ValueError, match="launch zone"):
        sc.beta_minus_one(tiny, M, A, DELTA, RHO, U, Y, G)


def test_v_min_cut():
    cls = sc.scaling_class("sand_fly_ash")
    full = sc.beta_minus_one(cls, M, A, DELTA, RHO, U, Y, G, v_min=0.0)
    cut = sc.beta_minus_one(cls, M, A, DELTA, RHO, U, Y, G, v_min=10.0)
    assert 0 < cut["beta_minus_one"] < full["beta_minus_one"]
    assert cut["ejecta_mass"] == pytest.approx(sc.cumulative_mass_faster(cls, 10.0, M, A, DELTA, RHO, U, cut["crater_radius"]), rel=1e-12)
    none = sc.beta_minus_one(cls, M, A, DELTA, RHO, U, Y, G, v_min=1e9)
    assert none["beta_minus_one"] == 0.0 and none["ejecta_mass"] == 0.0


@pytest.mark.parametrize("name", list(sc.SCALING_CLASSES))
def test_every_class_is_sane(name):
    cls = sc.SCALING_CLASSES[name]
    assert cls.name == name and sc.scaling_class(name) is cls
    assert 0.3 < cls.mu < 0.7, cls.mu
    assert cls.nu == 0.4, cls.nu
    assert 0 < cls.C1 < 3 and 0 < cls.k < 1, (cls.C1, cls.k)
    assert cls.H1 is not None or cls.H2 is not None
    assert all(h is None or 0 < h < 2 for h in (cls.H1, cls.H2)), (cls.H1, cls.H2)
    assert 1 <= cls.n1 <= 2 and 0.5 <= cls.n2 <= 2 and 0 <= cls.p <= 1, (cls.n1, cls.n2, cls.p)
    assert "Housen & Holsapple 2011" in cls.source and cls.checked
    res = sc.beta_minus_one(cls, M, A, DELTA, RHO, U, Y, G, v_min=0.1)
    assert math.isfinite(res["beta_minus_one"]) and res["beta_minus_one"] > 0, res
    assert res["ejecta_mass"] > 0, res
    assert cls.n2 * res["crater_radius"] > cls.n1 * A, res
    assert res["regime"] == ("strength" if cls.H2 is not None else "gravity")


def test_unknown_class_lists_the_names():
    with pytest.raises(KeyError) as exc:
        sc.scaling_class("nope")
    msg = str(exc.value)
    assert "nope" in msg and all(name in msg for name in sc.SCALING_CLASSES), msg
