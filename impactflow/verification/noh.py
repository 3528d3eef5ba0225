"""Planar Noh (1987) problem: cold ideal gas (gamma 5/3, rho = 1) moving at v = -1 onto a wall.

The wall at x = 0 is represented by symmetry: particles on [-L, L] move at
v = -v0 sign(x) and collide at the origin. Exact: a shock moving out at
D = (gamma - 1) v0 / 2 behind which rho = rho0 (gamma + 1)/(gamma - 1)
(= 4), v = 0, e = v0^2/2; ahead of it the unshocked gas. ``resolution`` is
the number of particles on [0, 1].
"""
import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import ideal_gas
from .common import finish, gas_core_physics, l1_norm
from .registry import register

DEFAULTS = dict(resolution=200, gamma=5.0 / 3.0, rho0=1.0, v0=1.0, e0=1e-6, t_end=0.6, length=1.0, evolve_h=True,
                hdx=2.0, courant=0.3, av_alpha=1.0, av_beta=2.0, kernel="cubic", conductivity=0.0,
                density="summation", grad_h=True, av_switch=True, av_alpha_min=0.1, balsara=False, courant_viscosity="maximal")


def exact(x, t, params):
    g, rho0, v0 = params["gamma"], params["rho0"], params["v0"]
    D = 0.5 * (g - 1.0) * v0
    shocked = np.abs(x) < D * t
    rho = np.where(shocked, rho0 * (g + 1.0) / (g - 1.0), rho0)
    v = np.where(shocked, 0.0, -v0 * np.sign(x))
    e = np.where(shocked, 0.5 * v0 ** 2, params["e0"])
    return rho, v, e, D * t


@register("noh", "planar 1-D Noh wall-shock problem, gamma 5/3; exact post-shock density 4", DEFAULTS)
def run(params):
    L = params["length"]
    dx = 1.0 / params["resolution"]
    n_half = int(round(L / dx))
    xr = dx * (np.arange(n_half) + 0.5)
    x = np.concatenate([-xr[::-1], xr])
    rho0 = params["rho0"]
    v = -params["v0"] * np.sign(x)
    p = Particles.create(x[:, None], v[:, None], rho0 * dx, rho0, params["e0"], params["hdx"] * dx)
    phys = Physics(dim=1, kernel=params["kernel"], courant=params["courant"],
                   av_alpha=params["av_alpha"], av_beta=params["av_beta"], conductivity=params["conductivity"],
                   **gas_core_physics(params))
    sim = Simulation(p, [ideal_gas(params["gamma"], rho0)], phys)
    sim.run(params["t_end"])
    x = sim.p.x[:, 0]
    rho_ex, v_ex, e_ex, x_shock = exact(x, sim.time, params)
    # plateau: between the wall-heating layer and the smeared shock
    band = (np.abs(x) > 0.3 * x_shock) & (np.abs(x) < 0.8 * x_shock)
    plateau = float(np.median(sim.p.rho[band])) if band.any() else np.nan
    rho_post = rho0 * (params["gamma"] + 1.0) / (params["gamma"] - 1.0)
    # measured shock: where rho crosses half-way between the plateau and rho0, x > 0
    order = np.argsort(x)
    xs, rs = x[order], sim.p.rho[order]
    half = 0.5 * (rho_post + rho0)
    pos = np.nonzero((xs[:-1] > 0) & (rs[:-1] >= half) & (rs[1:] < half))[0]
    x_meas = float(xs[pos[0]]) if pos.size else np.nan
    inside = np.abs(x) <= L - params["v0"] * params["t_end"]  # still-unperturbed ends excluded
    vol = sim.p.m[inside] / sim.p.rho[inside]
    errors = dict(
        plateau_density_error=abs(plateau - rho_post) / rho_post,
        l1_rho=l1_norm(sim.p.rho[inside], rho_ex[inside], vol),
        l1_v=l1_norm(sim.p.v[inside, 0], v_ex[inside], vol),
        shock_position_error=abs(x_meas - x_shock),
    )
    extra = dict(plateau_density=plateau, plateau_density_exact=rho_post,
                 shock_position=x_meas, shock_position_exact=x_shock)
    return finish("noh", sim, params, errors, extra, f"plateau_rho={plateau:.4f} ")
