"""Post-run analysis of the detection-plane crossings (``ejecta.nc``): launch position, M(>v) power law, where beta comes from.

Pure numpy functions of the crossing rows (SI: m, s, kg, m/s).  The detection plane is z = H (``ejecta_height``) above the
pre-impact surface z = 0; each row is one crossing with the velocity it had there.

- `launch_radius` (m): the launch position, back-projected from the crossing as the published iSALE studies do (Raducan
  et al. 2019, Icarus 329, 282; Luther et al. 2018, MAPS 53, 1705): along the crossing velocity, down to the pre-impact
  surface z = 0 (a straight line, or the ballistic arc when a gravity g is given).  `radial_components` gives the
  (radius, radial velocity) that it takes from 3-D rows.
- `speed_power_law`: the exponent mu of M(>v) proportional to v^(-3 mu) (Housen & Holsapple 2011, Icarus 211, 856),
  a least-squares fit of log10(M(>v)/m_p) against log10(v) over a range of cumulative mass fraction.
- `share_by_bins`: mass (kg) and beta - 1 per bin of any quantity (launch radius m, speed m/s), with each bin's share of
  the total beta - 1 = (sum over ejecta of m v_z) / (M_projectile U sin(theta)).
- `default_radius_edges` (m), `default_speed_edges` (m/s): bin edges for the two.
- `launch_distribution`: mass per launch-radius bin (kg) and dM/dx (kg/m).
- `analyse_crossings`: all of the above from one ``ejecta.nc`` (a mapping of arrays or an xarray Dataset), for the rows
  with is_ejecta == 1.
"""
import numpy as np

__all__ = [
    "analyse_crossings", "default_radius_edges", "default_speed_edges", "launch_distribution", "launch_radius",
    "radial_components", "share_by_bins", "speed_power_law",
]


def radial_components(x, y, v_x, v_y):
    """(radius m, v_radial m/s) of 3-D rows: radius = hypot(x, y), v_radial = (x v_x + y v_y) / radius.

    On the axis (radius 0), where the direction is undefined, v_radial is the horizontal speed hypot(v_x, v_y).
    """
    x, y, v_x, v_y = (np.asarray(a, float) for a in (x, y, v_x, v_y))
    radius = np.hypot(x, y)
    on_axis = radius == 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        v_radial = np.where(on_axis, np.hypot(v_x, v_y), (x * v_x + y * v_y) / np.where(on_axis, 1.0, radius))
    return radius, v_radial


def launch_radius(radius, height, v_radial, v_z, gravity=0.0):
    """Launch radius (m): where the crossing's trajectory, traced backwards, meets the pre-impact surface z = 0.

    radius (m) and height (m, the plane's height H above z = 0) of the crossing, v_radial and v_z (m/s) its velocity
    there, gravity g (m/s^2, >= 0, acting along -z).

    g = 0: the straight line back along the crossing velocity, r_0 = radius - H v_radial / v_z.

    g > 0: the ballistic arc.  Launched at t = 0 from z = 0 with vertical speed v_z0, z(t) = v_z0 t - g t^2 / 2 and
    v_z(t) = v_z0 - g t, so energy gives v_z0 = sqrt(v_z^2 + 2 g H) at the crossing (z = H, upwards); the flight
    time from launch to crossing is t = (v_z0 - v_z) / g, computed as the equal 2 H / (v_z0 + v_z) (no cancellation
    as g -> 0, where it becomes H / v_z).  The radial speed is constant, so r_0 = radius - v_radial t.

    NaN where v_z <= 0 (not moving up through the plane).  The result is signed: a negative r_0 means the path
    traced back crosses the axis (in RZ, a launch at distance |r_0| on the other side).  For 3-D rows pass
    `radial_components` (the azimuthal velocity is left out).
    """
    radius, v_radial, v_z = (np.asarray(a, float) for a in (radius, v_radial, v_z))
    height = np.asarray(height, float)
    g = float(gravity)
    if g < 0.0:
        raise ValueError(f"gravity must be >= 0 (m/s^2, acting along -z), got {gravity!r}")
    up = v_z > 0.0
    vz = np.where(up, v_z, 1.0)
    v_z0 = np.sqrt(vz * vz + 2.0 * g * height)
    t = 2.0 * height / (v_z0 + vz)
    return np.where(up, radius - v_radial * t, np.nan)


def _cumulative_mass(speed, mass):
    """(v descending m/s, M(>v) kg): for each row, the mass of all rows at least as fast (ties included)."""
    order = np.argsort(speed)[::-1]
    v = speed[order]
    m = mass[order]
    cum = np.cumsum(m)
    # ties: every row of a speed gets the mass of all rows with that speed or more (the last of its run)
    ascending = v[::-1]
    last = len(v) - np.searchsorted(ascending, v, side="left") - 1
    return v, cum[last]


def speed_power_law(speed, mass, projectile_mass, fraction=(0.05, 0.5), min_points=5, window_check=True):
    """Fit M(>v) / m_p = C v^(-3 mu) (v m/s) over the rows whose cumulative mass fraction M(>v) / M_total is in `fraction`.

    speed (m/s) and mass (kg) of the rows (rows with a non-finite or non-positive speed, or non-finite mass, are left
    out), projectile_mass m_p (kg).  M(>v) is, for each row, the mass of all rows at least as fast; M_total their sum.
    A least-squares line of log10(M(>v)/m_p) against log10(v) over the rows in range gives mu = -slope / 3,
    mu_error = (standard error of the slope) / 3 and C = 10^intercept.  The cumulative points are strongly
    correlated, so that error is far too small (about 1e-4 where the sampling error is 5e-3); with `window_check`
    mu_error is instead the larger of it and the change of mu when the window is halved or doubled
    (fraction / 2, and (2 lo, min(2 hi, 0.9))): the fit's sensitivity to its range, which dominates
    (``mu_error_kind`` says which).

    Returns a dict: ok, mu, mu_error, C, v_min and v_max (m/s, the speeds of the rows in range), fraction, n_points,
    and v, m_over_mp: the whole cumulative curve sorted by speed, descending.  ok is False, with mu, mu_error and C
    NaN, when fewer than `min_points` rows are in range or their speeds span less than a factor 1.5 (v_min and v_max
    are then those of the rows in range, NaN when there are none).
    """
    speed = np.asarray(speed, float).ravel()
    mass = np.asarray(mass, float).ravel()
    keep = np.isfinite(speed) & (speed > 0.0) & np.isfinite(mass)
    v, cum = _cumulative_mass(speed[keep], mass[keep])
    total = float(cum[-1]) if len(cum) else 0.0  # the slowest row: all the mass
    lo, hi = float(fraction[0]), float(fraction[1])
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = cum / total if total > 0.0 else np.full_like(cum, np.nan)
    sel = (frac >= lo * (1.0 - 1e-9)) & (frac <= hi * (1.0 + 1e-9))  # a bound hit exactly is in, whatever the rounding of the sums
    n = int(np.count_nonzero(sel))
    out = {"ok": False, "mu": np.nan, "mu_error": np.nan, "C": np.nan,
           "v_min": float(v[sel].min()) if n else np.nan, "v_max": float(v[sel].max()) if n else np.nan,
           "fraction": (lo, hi), "n_points": n, "v": v, "m_over_mp": cum / float(projectile_mass)}
    if n < max(int(min_points), 3) or not out["v_max"] >= 1.5 * out["v_min"]:
        return out
    x = np.log10(v[sel])
    y = np.log10(cum[sel] / float(projectile_mass))
    xm, ym = x.mean(), y.mean()
    sxx = float(np.sum((x - xm) ** 2))
    slope = float(np.sum((x - xm) * (y - ym))) / sxx
    intercept = ym - slope * xm
    residual = y - (intercept + slope * x)
    slope_error = np.sqrt(float(np.sum(residual ** 2)) / (n - 2) / sxx)
    out.update(ok=True, mu=-slope / 3.0, mu_error=slope_error / 3.0, C=float(10.0 ** intercept),
               mu_error_kind="least-squares standard error")
    if window_check:
        alt = [speed_power_law(speed, mass, projectile_mass, f, min_points, window_check=False)["mu"]
               for f in ((0.5 * lo, 0.5 * hi), (2.0 * lo, min(2.0 * hi, 0.9)))]
        spread = max((abs(a - out["mu"]) for a in alt if np.isfinite(a)), default=0.0)
        if spread > out["mu_error"]:
            out.update(mu_error=spread, mu_error_kind="change of mu with the fit window halved or doubled")
    return out


def _bin_index(values, edges):
    """(inside mask, bin index) of values in edges (ascending); the last bin includes its right edge, as np.histogram."""
    values = np.asarray(values, float)
    edges = np.asarray(edges, float)
    with np.errstate(invalid="ignore"):
        inside = np.isfinite(values) & (values >= edges[0]) & (values <= edges[-1])
    k = np.searchsorted(edges, np.where(inside, values, edges[0]), side="right") - 1
    return inside, np.clip(k, 0, len(edges) - 2)


def share_by_bins(values, mass, v_z, projectile_momentum, edges):
    """Mass and beta - 1 per bin of `values` (e.g. launch radius m, speed m/s).

    mass (kg), v_z (m/s) of the rows, projectile_momentum M U sin(theta) (kg m/s), edges ascending (the last bin
    includes its right edge).  Returns a dict: edges; mass (kg per bin); beta_minus_one (per bin, sum of m v_z /
    projectile_momentum); beta_minus_one_total (all rows); share (each bin's fraction of the total, NaN where the total
    is 0); cumulative_share (running sum of share over the bins); outside_beta_minus_one and outside_mass (rows with a
    NaN value or one outside the edges).
    """
    edges = np.asarray(edges, float)
    mass = np.asarray(mass, float).ravel()
    p = mass * np.asarray(v_z, float).ravel() / float(projectile_momentum)
    inside, k = _bin_index(np.asarray(values, float).ravel(), edges)
    nbin = len(edges) - 1
    bin_mass = np.bincount(k[inside], weights=mass[inside], minlength=nbin)
    bin_beta = np.bincount(k[inside], weights=p[inside], minlength=nbin)
    total = float(np.sum(p))
    share = bin_beta / total if total != 0.0 else np.full(nbin, np.nan)
    return {"edges": edges, "mass": bin_mass, "beta_minus_one": bin_beta, "beta_minus_one_total": total, "share": share,
            "cumulative_share": np.cumsum(share), "outside_beta_minus_one": float(np.sum(p[~inside])),
            "outside_mass": float(np.sum(mass[~inside]))}


#: the material bins of ``by_material`` (ejecta.nc's material index: 0 target, 1 projectile)
MATERIAL_EDGES = (-0.5, 0.5, 1.5)
MATERIAL_NAMES = ("target", "projectile")


def normal_velocity_name(crossings):
    """The crossings' velocity component along the surface normal: v_z in 3-D and RZ, v_y in a planar slab."""
    return "v_z" if "v_z" in crossings else "v_y"


def projectile_part(crossings, summary_attrs, angle_deg):
    """The projectile's own material's part of beta - 1 (surface normal) from one job's crossings: the sum of m v_n
    over its ejecta rows (material 1, is_ejecta 1) over M U sin(theta); v_n is v_z in 3-D and RZ, v_y in a planar
    slab.  crossings: ejecta.nc (or a mapping of its arrays); summary_attrs: summary.nc's attributes
    (projectile_mass kg, impact_speed m/s); angle_deg from the surface.  0 when none of it crossed, NaN when the
    crossings have no material column (written before it existed) or the attributes are missing."""
    normal = normal_velocity_name(crossings)
    if "material" not in crossings or normal not in crossings:
        return float("nan")
    try:
        p_n = float(summary_attrs["projectile_mass"]) * float(summary_attrs["impact_speed"]) \
            * np.sin(np.radians(float(angle_deg)))
    except (KeyError, TypeError, ValueError):
        return float("nan")
    ej = np.asarray(crossings["is_ejecta"]).ravel() == 1
    by = share_by_bins(np.asarray(crossings["material"]).ravel()[ej], np.asarray(crossings["mass"]).ravel()[ej],
                       np.asarray(crossings[normal]).ravel()[ej], p_n, MATERIAL_EDGES)
    return float(by["beta_minus_one"][1])


def default_radius_edges(crater_radius, n=8):
    """Launch-radius edges (m): n equal bins from 0 to 1.5 crater_radius (m, finite and > 0, else ValueError)."""
    try:
        rc = float(crater_radius)
    except (TypeError, ValueError):
        raise ValueError(f"crater_radius must be a finite positive length (m), got {crater_radius!r}") from None
    if not (np.isfinite(rc) and rc > 0.0):
        raise ValueError(f"crater_radius must be a finite positive length (m), got {crater_radius!r}")
    return np.linspace(0.0, 1.5 * rc, int(n) + 1)


def default_speed_edges(speed):
    """Speed edges (m/s): one per factor sqrt(10) (half decades, 10^(k/2)), spanning the finite positive speeds.

    ValueError when there is none.
    """
    speed = np.asarray(speed, float).ravel()
    speed = speed[np.isfinite(speed) & (speed > 0.0)]
    if not len(speed):
        raise ValueError("no finite positive speed to bin")
    vmin, vmax = float(speed.min()), float(speed.max())
    k_lo = int(np.floor(2.0 * np.log10(vmin)))
    k_hi = int(np.ceil(2.0 * np.log10(vmax)))
    while 10.0 ** (k_lo / 2.0) > vmin:  # guard the rounding of log10
        k_lo -= 1
    while 10.0 ** (k_hi / 2.0) < vmax:
        k_hi += 1
    k_hi = max(k_hi, k_lo + 1)
    return 10.0 ** (np.arange(k_lo, k_hi + 1) / 2.0)


def launch_distribution(launch_r, mass, edges):
    """(mass per bin kg, dM/dx kg/m) of the launch radii (m) in edges (m, ascending; NaN and outside rows left out)."""
    edges = np.asarray(edges, float)
    mass = np.asarray(mass, float).ravel()
    inside, k = _bin_index(np.asarray(launch_r, float).ravel(), edges)
    bin_mass = np.bincount(k[inside], weights=mass[inside], minlength=len(edges) - 1)
    return bin_mass, bin_mass / np.diff(edges)


def _field(ds, name):
    return np.asarray(ds[name], dtype=float).ravel()


def _has(ds, *names):
    return all(name in ds for name in names)


def _height(ds):
    if "ejecta_height" in ds:
        return float(np.asarray(ds["ejecta_height"]))
    attrs = getattr(ds, "attrs", None)
    if attrs is not None and "ejecta_height" in attrs:
        return float(attrs["ejecta_height"])
    if hasattr(ds, "ejecta_height"):
        return float(ds.ejecta_height)
    raise KeyError("ejecta_height: give the detection plane's height (m) as a key or attribute")


def crossing_radial(ds):
    """('rz' or '3d', radius m, v_radial m/s) of every crossing row of `ds` (ejecta.nc or a mapping of its arrays):
    r and v_r in RZ; from x, y, v_x, v_y in 3-D (`radial_components`).  KeyError with neither."""
    if _has(ds, "r", "v_r"):
        return "rz", _field(ds, "r"), _field(ds, "v_r")
    if _has(ds, "x", "y", "v_x", "v_y"):
        return ("3d",) + radial_components(_field(ds, "x"), _field(ds, "y"), _field(ds, "v_x"), _field(ds, "v_y"))
    raise KeyError("the crossings need r, v_r (RZ) or x, y, v_x, v_y (3-D)")


def analyse_crossings(ds_like, projectile_mass, impact_speed, impact_angle_deg=90.0, gravity=0.0, crater_radius=None,
                      fraction=(0.05, 0.5)):
    """The analysis of one run's crossings (the ``ejecta.nc`` names), restricted to the ejecta rows (is_ejecta == 1).

    ds_like: a mapping of arrays or an xarray Dataset with time, mass, speed, is_ejecta and, in RZ, r, v_r, z, v_z or,
    in 3-D, x, y, z, v_x, v_y, v_z; ejecta_height (m) a key or attribute.  projectile_mass M (kg), impact_speed U (m/s),
    impact_angle_deg theta from the surface (90 vertical), gravity g (m/s^2) for the back-projection, crater_radius
    (m) for the launch-radius bins (default_radius_edges; None: 8 equal bins from 0 to the 99th percentile of the
    launch radius), fraction: the cumulative-mass range of the power-law fit.

    Returns a dict: geometry ('rz' or '3d'), ejecta_height (m), projectile_momentum M U sin(theta) (kg m/s),
    launch_radius (m, per ejecta row: the distance |r_0| of `launch_radius`), mass (kg), speed and v_z (m/s) of the
    ejecta rows, ejecta_mass (kg), beta_minus_one (total), power_law (`speed_power_law`), by_radius and by_speed
    (`share_by_bins`), by_material (`share_by_bins` over MATERIAL_EDGES: the target's and the projectile's own
    material; None without a material column), launch_distribution (dict: edges m, mass kg, dM_dx kg/m).
    """
    ds = ds_like
    height = _height(ds)
    geometry, radius, v_radial = crossing_radial(ds)
    mass, v_z = _field(ds, "mass"), _field(ds, "v_z")
    if "speed" in ds:
        speed = _field(ds, "speed")
    elif geometry == "rz":
        speed = np.hypot(v_radial, v_z)
    else:
        speed = np.sqrt(_field(ds, "v_x") ** 2 + _field(ds, "v_y") ** 2 + v_z ** 2)
    sel = np.asarray(ds["is_ejecta"]).ravel() == 1 if "is_ejecta" in ds else np.ones(len(mass), bool)
    material = _field(ds, "material") if "material" in ds else None
    radius, v_radial, mass, v_z, speed = (a[sel] for a in (radius, v_radial, mass, v_z, speed))

    p_proj = float(projectile_mass) * float(impact_speed) * np.sin(np.radians(float(impact_angle_deg)))
    r0 = np.abs(launch_radius(radius, height, v_radial, v_z, gravity))

    if crater_radius is not None:
        r_edges = default_radius_edges(crater_radius)
    else:
        finite = r0[np.isfinite(r0)]
        top = float(np.percentile(finite, 99.0)) if len(finite) else np.nan
        r_edges = np.linspace(0.0, top, 9) if np.isfinite(top) and top > 0.0 else np.array([0.0, np.inf])
    positive = np.isfinite(speed) & (speed > 0.0)
    v_edges = default_speed_edges(speed) if np.any(positive) else np.array([0.0, np.inf])
    dist_mass, dist_dmdx = launch_distribution(r0, mass, r_edges)
    return {
        "geometry": geometry, "ejecta_height": height, "projectile_momentum": p_proj,
        "launch_radius": r0, "mass": mass, "speed": speed, "v_z": v_z,
        "ejecta_mass": float(np.sum(mass)), "beta_minus_one": float(np.sum(mass * v_z)) / p_proj,
        "power_law": speed_power_law(speed, mass, projectile_mass, fraction=fraction),
        "by_radius": share_by_bins(r0, mass, v_z, p_proj, r_edges),
        "by_speed": share_by_bins(speed, mass, v_z, p_proj, v_edges),
        "by_material": (None if material is None else share_by_bins(material[sel], mass, v_z, p_proj, MATERIAL_EDGES)),
        "launch_distribution": {"edges": r_edges, "mass": dist_mass, "dM_dx": dist_dmdx},
    }
