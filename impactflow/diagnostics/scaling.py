"""Point-source scaling estimates of the crater radius and of beta - 1 (docs/scaling.md).

SI units throughout: masses in kg, lengths in m, speeds in m/s, densities in
kg/m^3, stresses in Pa, accelerations in m/s^2.  The projectile has mass m,
radius a, bulk density delta and the normal component U of its impact speed
(for an oblique impact the caller passes U sin(elevation)); the target has bulk
density rho, strength Y and gravity g.  Everything here is the point-source
(coupling-parameter) theory of Housen & Holsapple 2011 ("HH2011", Icarus 211,
856-875), with the momentum-transfer form of Holsapple & Housen 2012 (Icarus
221, 875) and Cheng et al. 2016 (PSS 121, 27):

* launch speed at launch position x (distance from the impact point, on the
  pre-impact surface), for n1 a <= x <= n2 R (0 elsewhere)::

      v(x) = C1 U [(x/a) (rho/delta)^nu]^(-1/mu) (1 - x/(n2 R))^p

* mass launched inside x::

      M(<x) = k rho (x^3 - (n1 a)^3),   0 for x < n1 a

* transient crater radius R at the pre-impact surface (not the final, rim or
  apparent radius)::

      strength: R (rho/m)^(1/3) = H2 (rho/delta)^((1-3 nu)/3) [Y/(rho U^2)]^(-mu/2)
      gravity:  R (rho/m)^(1/3) = H1 (rho/delta)^((2+mu-6 nu)/(3(2+mu))) [g a/U^2]^(-mu/(2+mu))

  A class uses the regimes it has constants for (H2: strength, H1: gravity);
  with both, the smaller radius wins (that regime stops the growth first).

* momentum transfer: the vertical momentum of the ejecta launched at
  ``launch_angle_deg`` above the horizontal (45 degrees by default), of those
  launched between n1 a and n2 R with v(x) >= v_min::

      beta - 1 = (1/(m U)) integral_{n1 a}^{n2 R} v(x) sin(angle) [v(x) >= v_min] 3 k rho x^2 dx

  integrated numerically (:func:`beta_minus_one`).  Without the
  (1 - x/(n2 R))^p factor and the v_min cut it has the closed form
  (:func:`beta_minus_one_closed_form`, mu != 1/3)::

      beta - 1 = sin(angle) 3 k rho C1 a^(1/mu) (rho/delta)^(-nu/mu)
                 [x_max^(3-1/mu) - (n1 a)^(3-1/mu)] / ((3 - 1/mu) m)

  so that in the strength regime, with R ~ U^mu, beta - 1 ~ U^(3 mu - 1)
  (Holsapple & Housen 2012) once x_max = n2 R >> n1 a.

The constants (:data:`SCALING_CLASSES`) are HH2011 Table 3 as transcribed for
this project.  ``checked`` names the constants of each class that were
cross-checked against an independent source (a third-party code carrying the
same table); nu = 0.4 for every class was cross-checked as well.  The
constants not cross-checked (all of glass_microspheres; n1, n2 and p of every
class; C1 and k of sand_fly_ash and perlite_sand; H1 of water; H2 of rock)
should be verified against HH2011 Table 3 before any use in a publication.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz

_HH2011 = "Housen & Holsapple 2011, Icarus 211, 856, Table 3"
_THIRD = " (third-party code)"


@dataclass(frozen=True)
class ScalingClass:
    """One target class of HH2011 Table 3 (dimensionless constants).

    mu, nu: the coupling exponents; C1, k: the launch speed and launched mass
    constants; H1 (gravity) and H2 (strength): the crater radius constants,
    None where the table gives none; n1 a and n2 R: the inner and outer edges
    of the launch zone; p: the exponent of the crater-rim truncation.
    ``checked`` names the constants cross-checked in an independent source.
    """

    name: str
    description: str
    mu: float
    nu: float
    C1: float
    k: float
    H1: float | None
    H2: float | None
    n1: float
    n2: float
    p: float
    source: str
    checked: str


def _cls(name, description, mu, nu, C1, k, H1, H2, n1, n2, p, checked):
    return ScalingClass(name, description, mu, nu, C1, k, H1, H2, n1, n2, p, _HH2011, checked)


SCALING_CLASSES: dict[str, ScalingClass] = {c.name: c for c in (
    _cls("water", "water (gravity regime)", 0.55, 0.4, 1.5, 0.2, 0.68, None, 1.2, 1.5, 0.5, "mu, C1, k" + _THIRD),
    _cls("rock", "rock, non-porous (strength regime)", 0.55, 0.4, 1.5, 0.3, None, 1.1, 1.2, 1.0, 0.5, "mu, C1, k" + _THIRD),
    _cls("sand", "dry sand (gravity regime)", 0.41, 0.4, 0.55, 0.3, 0.59, None, 1.2, 1.3, 0.3, "mu, C1, k, H1" + _THIRD),
    _cls("glass_microspheres", "glass micro-spheres (gravity regime)", 0.45, 0.4, 1.0, 0.5, 0.8, None, 1.2, 1.3, 0.3, "none"),
    _cls("sand_fly_ash", "sand / fly ash, about 45 % porosity, cohesive (strength regime)",
         0.40, 0.4, 0.55, 0.3, None, 0.4, 1.2, 1.0, 0.3, "mu, H2" + _THIRD),
    _cls("perlite_sand", "perlite / sand, about 70 % porosity, cohesive (strength regime)",
         0.35, 0.4, 0.6, 0.32, None, 0.81, 1.2, 1.0, 0.2, "mu, H2" + _THIRD),
)}


def scaling_class(name: str) -> ScalingClass:
    """The entry ``name`` of :data:`SCALING_CLASSES`; KeyError listing the allowed names otherwise."""
    try:
        return SCALING_CLASSES[name]
    except KeyError:
        raise KeyError(f"unknown scaling class {name!r}; allowed: {', '.join(SCALING_CLASSES)}") from None


def _positive(**values):
    for key, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{key} must be finite and > 0, got {value!r}")


def crater_radius(cls: ScalingClass, m, a, delta, rho, U, Y, g) -> tuple[float, str]:
    """(R in m, regime 'strength' or 'gravity'): the transient crater radius at the pre-impact surface.

    m (kg), a (m), delta (kg/m^3): the projectile; rho (kg/m^3), Y (Pa), g (m/s^2): the target;
    U (m/s): the normal component of the impact speed.  The regimes are those the class has
    constants for (H2: strength, H1: gravity); with both, the smaller radius.  ValueError where the
    regime's input (Y or g) is not > 0.
    """
    _positive(m=m, a=a, delta=delta, rho=rho, U=U)
    scale = (m / rho) ** (1.0 / 3.0)
    mu, nu = cls.mu, cls.nu
    radii = {}
    if cls.H2 is not None and Y > 0:
        radii["strength"] = scale * cls.H2 * (rho / delta) ** ((1.0 - 3.0 * nu) / 3.0) * (Y / (rho * U**2)) ** (-mu / 2.0)
    if cls.H1 is not None and g > 0:
        radii["gravity"] = (scale * cls.H1 * (rho / delta) ** ((2.0 + mu - 6.0 * nu) / (3.0 * (2.0 + mu)))
                            * (g * a / U**2) ** (-mu / (2.0 + mu)))
    if not radii:
        if cls.H1 is None and cls.H2 is None:
            raise ValueError(f"scaling class {cls.name!r} has neither H1 (gravity) nor H2 (strength)")
        need = [f"Y > 0 (strength, H2 = {cls.H2})" if cls.H2 is not None else None,
                f"g > 0 (gravity, H1 = {cls.H1})" if cls.H1 is not None else None]
        raise ValueError(f"crater radius for class {cls.name!r} needs {' or '.join(s for s in need if s)}; got Y = {Y!r}, g = {g!r}")
    regime = min(radii, key=radii.get)
    return float(radii[regime]), regime


def launch_speed(cls: ScalingClass, x, a, delta, rho, U, R):
    """v(x) (m/s) at launch position x (m, scalar or array) for a crater of radius R (m).

    HH2011: C1 U [(x/a)(rho/delta)^nu]^(-1/mu) (1 - x/(n2 R))^p on n1 a <= x <= n2 R, 0 elsewhere.
    """
    x = np.asarray(x, dtype=float)
    inside = (x >= cls.n1 * a) & (x <= cls.n2 * R)
    xs = np.where(inside, x, cls.n1 * a)  # a harmless value outside, masked below
    trunc = np.clip(1.0 - xs / (cls.n2 * R), 0.0, None) ** cls.p if cls.p != 0 else 1.0
    v = cls.C1 * U * ((xs / a) * (rho / delta) ** cls.nu) ** (-1.0 / cls.mu) * trunc
    v = np.where(inside, v, 0.0)
    return float(v) if v.ndim == 0 else v


def launched_mass_inside(cls: ScalingClass, x, a, rho):
    """M(<x) (kg) = k rho (x^3 - (n1 a)^3), clipped at 0 for x < n1 a; x in m, scalar or array."""
    x = np.asarray(x, dtype=float)
    M = cls.k * rho * np.clip(x**3 - (cls.n1 * a) ** 3, 0.0, None)
    return float(M) if M.ndim == 0 else M


def _zone(cls, a, R):
    x0, x1 = cls.n1 * a, cls.n2 * R
    if not x1 > x0:
        raise ValueError(f"the launch zone is empty: n2 R = {x1:.4g} m <= n1 a = {x0:.4g} m "
                         f"(the crater is smaller than the launch zone's inner edge; class {cls.name!r})")
    return x0, x1


def _position_of_speed(cls, v, a, delta, rho, U, R, iterations=200):
    """x (m) with v(x) = v on the valid range (v monotone decreasing there), by bisection in ln x.

    x = n1 a for v >= v(n1 a), x = n2 R for v <= 0.
    """
    x0, x1 = _zone(cls, a, R)
    v = np.asarray(v, dtype=float)
    lo = np.full(v.shape, math.log(x0))
    hi = np.full(v.shape, math.log(x1))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        faster = launch_speed(cls, np.exp(mid), a, delta, rho, U, R) >= v
        lo = np.where(faster, mid, lo)
        hi = np.where(faster, hi, mid)
        if np.all(hi - lo < 1e-13):
            break
    x = np.exp(0.5 * (lo + hi))
    x = np.where(v >= launch_speed(cls, x0, a, delta, rho, U, R), x0, x)
    return np.where(v <= 0, x1, x)


def cumulative_mass_faster(cls: ScalingClass, v, m, a, delta, rho, U, R):
    """M(>v) (kg): the mass launched with speed >= v (m/s, scalar or array) for a crater of radius R (m).

    The mass M(<x(v)) inside the position x(v) where v(x) = v; 0 above v(n1 a), the whole launch
    zone's mass M(<n2 R) for v <= 0.  m (kg) is not needed by the formula and is checked only.
    """
    _positive(m=m, a=a, delta=delta, rho=rho, U=U, R=R)
    M = launched_mass_inside(cls, _position_of_speed(cls, v, a, delta, rho, U, R), a, rho)
    M = np.asarray(M)
    return float(M) if M.ndim == 0 else M


def beta_minus_one(cls: ScalingClass, m, a, delta, rho, U, Y, g, v_min=0.0, launch_angle_deg=45.0, n=4000) -> dict:
    """beta - 1 from the vertical momentum of the ejecta with v >= v_min (m/s), launched at launch_angle_deg.

    (1/(m U)) integral over n1 a <= x <= n2 R of v(x) sin(angle) [v(x) >= v_min] 3 k rho x^2 dx,
    by the trapezoid rule on n geometric points in x from n1 a to the position where v(x) = v_min
    (n2 R for v_min <= 0).  Inputs as for :func:`crater_radius`.  Returns a dict: beta_minus_one,
    crater_radius (m), regime, ejecta_mass (kg, launched with v >= v_min), x_min and x_max (m, the
    integration range), and the inputs used.
    """
    R, regime = crater_radius(cls, m, a, delta, rho, U, Y, g)
    x0, _ = _zone(cls, a, R)
    if n < 2:
        raise ValueError(f"n must be >= 2, got {n!r}")
    x_cut = float(_position_of_speed(cls, v_min, a, delta, rho, U, R))
    if x_cut > x0:
        x = np.geomspace(x0, x_cut, int(n))
        x[-1] = x_cut
        dMdx = 3.0 * cls.k * rho * x**2
        p_ej = math.sin(math.radians(launch_angle_deg)) * float(_trapezoid(launch_speed(cls, x, a, delta, rho, U, R) * dMdx, x))
    else:
        p_ej = 0.0
    return {
        "beta_minus_one": p_ej / (m * U),
        "crater_radius": R,
        "regime": regime,
        "ejecta_mass": float(launched_mass_inside(cls, x_cut, a, rho)),
        "x_min": x0,
        "x_max": x_cut,
        "scaling_class": cls.name,
        "m": m, "a": a, "delta": delta, "rho": rho, "U": U, "Y": Y, "g": g,
        "v_min": v_min, "launch_angle_deg": launch_angle_deg, "n": int(n),
    }


def beta_minus_one_closed_form(cls: ScalingClass, m, a, delta, rho, U, x_max, launch_angle_deg=45.0) -> float:
    """beta - 1 of the ejecta from n1 a to x_max (m), without the (1 - x/(n2 R))^p truncation or a v_min cut.

    sin(angle) 3 k rho C1 a^(1/mu) (rho/delta)^(-nu/mu) [x_max^(3-1/mu) - (n1 a)^(3-1/mu)] / ((3 - 1/mu) m);
    for mu = 1/3 the bracket over (3 - 1/mu) is ln(x_max/(n1 a)).  U (m/s) cancels; it is checked only.
    """
    _positive(m=m, a=a, delta=delta, rho=rho, U=U, x_max=x_max)
    x0 = cls.n1 * a
    e = 3.0 - 1.0 / cls.mu
    integral = math.log(x_max / x0) if abs(e) < 1e-12 else (x_max**e - x0**e) / e
    pre = 3.0 * cls.k * rho * cls.C1 * a ** (1.0 / cls.mu) * (rho / delta) ** (-cls.nu / cls.mu)
    return math.sin(math.radians(launch_angle_deg)) * pre * integral / m
