"""Spherical Noh (1987) problem in axisymmetric (r, z) geometry: cold ideal gas (gamma 5/3,
rho0 = 1) converging on the origin at speed v0 = 1.

Exact (Noh 1987, J. Comput. Phys. 72, 78): a shock moves out at D = (gamma - 1) v0 / 2 (1/3 for
5/3); behind it the gas is at rest at rho0 ((gamma + 1)/(gamma - 1))^3 (= 64), e = v0^2/2; ahead of
it the gas still converges, rho = rho0 (1 + v0 t / R)^2, with R the distance to the origin.

Set-up: ring particles on a square lattice of spacing 1/``resolution`` over the half disc
R < ``radius`` of the meridian plane (r > 0), masses 2 pi r dx^2 rho0 (engine.axis).  Measured:
the median density of the shocked plateau, the particles with R between 0.3 and 0.8 of the exact
shock radius (inside 0.3 the "wall heating" of every Lagrangian scheme lowers the density); its
error on the axis (r < 2 dx) and off it separately, since the origin lies on the axis; the
relative L1 error of the pre-shock density (R > 1.5 R_shock, compressed by convergence alone);
the L1 density error (over rho_post) of the region the outer boundary has not reached; and the
energy error.
"""
import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import ideal_gas
from .common import finish, gas_core_physics, l1_norm, ring_lattice
from .registry import register

#: evolving h at resolution 100 (R_shock = 20 spacings at t_end) is the set-up that meets issue 16's 5 %:
#: plateau 63.77 of 64, 62.50 on the axis (2026-12-17, with the 0.25 h axis floor of engine.axis);
#: at 50, 57.5; fixed h gives 42 at 50
DEFAULTS = dict(resolution=100, gamma=5.0 / 3.0, rho0=1.0, v0=1.0, e0=1e-6, t_end=0.6, radius=1.0, evolve_h=True,
                hdx=1.3, courant=0.3, av_alpha=1.0, av_beta=2.0, kernel="cubic", conductivity=0.0)


def exact(R, t, params):
    """Density (kg/m^3), radial velocity (m/s) and the shock radius (m) of the spherical Noh problem."""
    g, rho0, v0 = params["gamma"], params["rho0"], params["v0"]
    R_shock = 0.5 * (g - 1.0) * v0 * t
    shocked = R < R_shock
    rho = np.where(shocked, rho0 * ((g + 1.0) / (g - 1.0)) ** 3,
                   rho0 * (1.0 + v0 * t / np.maximum(R, 1e-300)) ** 2)
    v = np.where(shocked, 0.0, -v0)
    return rho, v, R_shock


@register("noh-rz", "spherical Noh implosion in RZ (axisymmetric), gamma 5/3; exact post-shock density 64", DEFAULTS)
def run(params):
    dx = 1.0 / params["resolution"]
    L = params["radius"]
    n = int(round(L / dx))
    x, vol = ring_lattice(dx, n, -n * dx, 2 * n)
    inside = np.hypot(x[:, 0], x[:, 1]) < L
    x, vol = x[inside], vol[inside]
    R0 = np.hypot(x[:, 0], x[:, 1])
    rho0, v0 = params["rho0"], params["v0"]
    v = -v0 * x / R0[:, None]
    m = rho0 * vol
    p = Particles.create(x, v, m, rho0, params["e0"], params["hdx"] * dx)
    phys = Physics(dim=2, geometry="rz", kernel=params["kernel"], courant=params["courant"],
                   av_alpha=params["av_alpha"], av_beta=params["av_beta"], conductivity=params["conductivity"],
                   **gas_core_physics(params))
    sim = Simulation(p, [ideal_gas(params["gamma"], rho0)], phys)
    _, _, energy0 = sim.totals()
    sim.run(params["t_end"])
    _, _, energy1 = sim.totals()
    R = np.hypot(sim.p.x[:, 0], sim.p.x[:, 1])
    rho_ex, v_ex, R_shock = exact(R, sim.time, params)
    rho_post = rho0 * ((params["gamma"] + 1.0) / (params["gamma"] - 1.0)) ** 3
    band = (R > 0.3 * R_shock) & (R < 0.8 * R_shock)
    on_axis = sim.p.x[:, 0] < 2.0 * dx

    def plateau(sel):
        return float(np.median(sim.p.rho[sel])) if sel.any() else np.nan

    rho_plateau = plateau(band)
    rho_axis, rho_off = plateau(band & on_axis), plateau(band & ~on_axis)
    # the outer edge is a free surface of cold gas: the region it has not reached, R0 - v0 t > 2 dx
    inside = R < L - v0 * sim.time - 2.0 * dx
    vol = sim.p.m[inside] / sim.p.rho[inside]  # ring volumes: the 3-D L1
    # ahead of the shock the convergence alone compresses the gas: rho0 (1 + v0 t / R)^2 there tests the
    # hoop term of the continuity equation (-rho v_r / r) and the planar part together
    pre = inside & (R > 1.5 * R_shock)
    errors = dict(
        preshock_density_error=l1_norm(sim.p.rho[pre], rho_ex[pre], sim.p.m[pre] / sim.p.rho[pre])
        / l1_norm(rho_ex[pre], 0.0, sim.p.m[pre] / sim.p.rho[pre]),
        plateau_density_error=abs(rho_plateau - rho_post) / rho_post,
        plateau_density_error_axis=abs(rho_axis - rho_post) / rho_post,
        plateau_density_error_off_axis=abs(rho_off - rho_post) / rho_post,
        l1_rho=l1_norm(sim.p.rho[inside], rho_ex[inside], vol) / rho_post,
        energy_error=abs(energy1 - energy0) / energy0,
    )
    extra = dict(plateau_density=rho_plateau, plateau_density_axis=rho_axis, plateau_density_off_axis=rho_off,
                 plateau_density_exact=rho_post, shock_radius_exact=float(R_shock))
    return finish("noh-rz", sim, params, errors, extra,
                  f"rho_plateau={rho_plateau:.2f} (axis {rho_axis:.2f}, off axis {rho_off:.2f}, exact {rho_post:.0f}) ")
