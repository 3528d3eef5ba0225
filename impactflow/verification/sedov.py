"""Sedov-Taylor point blast (3-D by default, 2-D with dim=2), ideal gas gamma 5/3, E = 1, rho0 = 1.

geometry=rz runs the 3-D blast axisymmetrically (engine.axis): a lattice of ring particles on
r in (0, L/2), z in (-L/2, L/2), ``resolution`` per L along z; compared with the 3-D solution.

A cubic lattice of ``resolution`` particles per axis on [-L/2, L/2]^d; the
blast energy is given to the particles within 2h of the origin, weighted by
the kernel. The shock radius is compared with R = xi (E t^2/rho0)^(1/(d+2)),
xi from the self-similar solution (`sedov_exact`, 1.1517 in 3-D for 5/3);
the measured radius is the mean of the radial density profile's peak
(which lags the shock by about h) and its steepest descent outside the
peak (which leads it); both are written as attributes too.

The density peak is also compared with the exact solution as this run's particles would
show it (cartesian, summation density; `sampled=0` skips it): each initial particle moved to its exact Lagrangian radius
(`sedov_exact.lagrangian_radius`), the summation density with rho h^d = m hdx^d
(`sedov_exact.sampled_density`), the same bins.  That reference itself peaks inside R and
below 4 rho0 (3.7 % inside, 1.73 rho0 at 24^3): a kernel estimate of a shell thinner than h.
It is what a run that reproduced the exact solution would show, not a bound on what a scheme
can show (from 32^3 up the run's peak lies ahead of it and higher).
"""
import logging

import numpy as np

from ..engine.kernels import KERNEL_NAMES, kernel_w
from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import ideal_gas
from . import sedov_exact
from .common import cubic_lattice, finish, gas_core_physics, l1_norm, ring_lattice
from .registry import register

log = logging.getLogger(__name__)

DEFAULTS = dict(resolution=24, dim=3, gamma=5.0 / 3.0, E=1.0, rho0=1.0, e0=1e-8, t_end=0.05, box=1.0,
                hdx=1.3, density="summation", courant=0.3, av_alpha=1.0, av_beta=2.0, kernel="cubic", bins=40,
                geometry="cartesian", conductivity=0.0, grad_h=None, av_switch=None, av_alpha_min=0.1, balsara=False, courant_viscosity="maximal",
                sampled=True)


@register("sedov", "Sedov-Taylor point blast (3-D, 2-D with dim=2, or 3-D in RZ with geometry=rz), gamma 5/3, "
          "E = 1, rho0 = 1", DEFAULTS)
def run(params):
    from .registry import VerificationError
    rz = params["geometry"] == "rz"
    if params["geometry"] not in ("cartesian", "rz"):
        raise VerificationError(f"problem 'sedov': geometry must be 'cartesian' or 'rz' (got {params['geometry']!r})")
    dim = 3 if rz else params["dim"]
    if dim not in (2, 3):
        raise VerificationError(f"problem 'sedov': dim must be 2 or 3 (got {dim})")
    L = params["box"]
    rho0 = params["rho0"]
    if rz:
        # rings: r in (0, L/2), z in (-L/2, L/2), the 3-D lattice's spacing
        dx = L / params["resolution"]
        x, vol = ring_lattice(dx, params["resolution"] // 2, -0.5 * L, params["resolution"])
        m = rho0 * vol
    else:
        x, dx = cubic_lattice(-0.5 * L, 0.5 * L, params["resolution"], dim)
        m = np.full(x.shape[0], rho0 * dx ** dim)
    n = x.shape[0]
    h = params["hdx"] * dx
    r = np.sqrt((x ** 2).sum(axis=1))
    w = np.array([kernel_w(KERNEL_NAMES[params["kernel"]], dim, ri, h) for ri in r])
    e = np.full(n, params["e0"])
    e += params["E"] * w / np.sum(m * w)
    x0, r0 = x.copy(), np.sqrt((x ** 2).sum(axis=1))
    p = Particles.create(x, np.zeros((n, x.shape[1])), m, rho0, e, h)
    core = dict(params)
    # auto: on in cartesian geometry; in RZ grad-h has no form yet, and the switch moved the RZ radius
    # from 3.0 % to 4.5 % at resolution 96 (energy error 2.3e-2 -> 1.2e-3), so it stays a choice there
    for key in ("grad_h", "av_switch"):
        if core[key] is None:
            core[key] = not rz
    phys = Physics(dim=x.shape[1], kernel=params["kernel"], courant=params["courant"],
                   av_alpha=params["av_alpha"], av_beta=params["av_beta"], geometry=params["geometry"],
                   conductivity=params["conductivity"], **gas_core_physics(core))
    sim = Simulation(p, [ideal_gas(params["gamma"], rho0)], phys)
    _, mom0, energy0 = sim.totals()
    sim.run(params["t_end"])
    _, mom1, energy1 = sim.totals()
    r = np.sqrt((sim.p.x ** 2).sum(axis=1))
    rho_ex, v_ex, P_ex, R_exact = sedov_exact.profile(r, sim.time, params["E"], rho0, dim, params["gamma"])
    centres, prof, R_peak = radial_density_peak(r, sim.p.m, sim.p.rho, 0.5 * L, params["bins"])
    k = int(np.argmax(prof))
    # the shock is where the smeared front is steepest (the centre of a
    # kernel-smoothed jump; the density peak lags it by about h)
    slope = np.diff(prof) / np.diff(centres)  # at the bin edges between centres
    mids = 0.5 * (centres[1:] + centres[:-1])
    b = k + int(np.argmin(slope[k:]))
    R_meas = parabola_vertex(mids, slope, b) if b > k else mids[b]
    R_steep = R_meas
    # at these resolutions the peak lags the shock by about as much as the
    # steepest point leads it; the reported radius is their mean (both are
    # written out, so the estimator can be judged)
    R_meas = 0.5 * (R_peak + R_steep)
    inside = r < 0.5 * L
    vol = sim.p.m[inside] / sim.p.rho[inside]
    vr = (sim.p.v * sim.p.x).sum(axis=1) / np.maximum(r, 1e-300)
    # near the axis against the equator (rz): the shock's spherical symmetry
    if rz:
        ax = sim.p.x[:, 0] < 2.0 * dx
        eq = np.abs(sim.p.x[:, 1]) < 2.0 * dx
        r_axis = float(r[ax][np.argmax(sim.p.rho[ax])])
        r_equator = float(r[eq][np.argmax(sim.p.rho[eq])])
    errors = dict(
        shock_radius_error=abs(R_meas - R_exact) / R_exact,
        l1_rho=l1_norm(sim.p.rho[inside], rho_ex[inside], vol),
        l1_v=l1_norm(vr[inside], v_ex[inside], vol),
        peak_density_ratio=float(prof.max() / (rho0 * (params["gamma"] + 1) / (params["gamma"] - 1))),
    )
    extra = dict(shock_radius=float(R_meas), shock_radius_exact=float(R_exact), density_peak_radius=float(R_peak), steepest_front_radius=float(R_steep),
                 xi=sedov_exact.xi(dim, params["gamma"]))
    errors["density_peak_radius_error"] = abs(R_peak - R_exact) / R_exact
    if params["sampled"] and not rz and params["density"] == "summation":
        # the exact solution as a run that reproduced it would show it: each particle moved to its
        # exact Lagrangian radius, the summation density with rho h^d = m hdx^d, the same bins.
        # Not a bound on what a scheme can show; a kernel-smoothed estimate of the thin shell peaks
        # inside R and below 4 rho0 even with every particle in its exact place.  (With grad_h=0
        # the run's h follows dh/dt rather than rho h^d = m hdx^d: the reference is approximate.)
        try:
            r_s = sedov_exact.lagrangian_radius(r0, sim.time, params["E"], rho0, dim, params["gamma"])
            x_s = x0 * (r_s / np.maximum(r0, 1e-300))[:, None]
            rho_s = sedov_exact.sampled_density(x_s, m, params["hdx"], params["kernel"], dim)
        except (ValueError, RuntimeError, MemoryError) as exc:  # the run's own results still count
            log.warning("sedov: no sampled-exact reference (%s)", exc)
        else:
            _, prof_s, R_peak_s = radial_density_peak(r_s, m, rho_s, 0.5 * L, params["bins"])
            errors["peak_radius_error_vs_sampled"] = abs(R_peak - R_peak_s) / R_exact
            errors["peak_density_error_vs_sampled"] = abs(prof.max() - prof_s.max()) / prof_s.max()
            extra.update(sampled_exact_peak_radius=float(R_peak_s),
                         peak_radius_offset_vs_sampled=float((R_peak - R_peak_s) / R_exact),
                         sampled_exact_peak_density_ratio=float(prof_s.max() / (rho0 * (params["gamma"] + 1) / (params["gamma"] - 1))))
    errors["energy_error"] = abs(energy1 - energy0) / energy0
    if rz:
        errors["axis_asymmetry"] = abs(r_axis - r_equator) / R_exact
        extra.update(peak_radius_axis=r_axis, peak_radius_equator=r_equator)
    return finish("sedov", sim, params, errors, extra, f"R={R_meas:.4f} R_exact={R_exact:.4f} ")


def radial_density_peak(r, m, rho, r_max, bins):
    """Mass-weighted mean density in `bins` equal shells on [0, r_max] (kg/m^3), the shells'
    centres (m), and the profile's peak radius (m) from a parabola through the highest shell
    and its neighbours."""
    edges = np.linspace(0.0, r_max, bins + 1)
    idx = np.digitize(r, edges) - 1
    ok = (idx >= 0) & (idx < bins)
    m = np.broadcast_to(m, r.shape)
    mass_bin = np.bincount(idx[ok], weights=m[ok], minlength=bins)
    rho_bin = np.bincount(idx[ok], weights=(m * rho)[ok], minlength=bins)
    prof = np.where(mass_bin > 0, rho_bin / np.maximum(mass_bin, 1e-300), 0.0)
    centres = 0.5 * (edges[1:] + edges[:-1])
    return centres, prof, float(parabola_vertex(centres, prof, int(np.argmax(prof))))


def parabola_vertex(x, y, j):
    """Abscissa of the vertex of the parabola through (x, y) at j - 1, j, j + 1 on the uniform grid
    x; x[j] at either end of the grid or where the three points are collinear."""
    if not 0 < j < len(y) - 1:
        return x[j]
    y0, y1, y2 = y[j - 1], y[j], y[j + 1]
    den = y0 - 2 * y1 + y2
    return x[j] + 0.5 * (y0 - y2) / den * (x[1] - x[0]) if den != 0 else x[j]
