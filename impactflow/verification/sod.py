"""Sod (1978) shock tube: 1-D ideal gas, exact solution from the Riemann solver.

Left (rho, P, v) = (1, 1, 0), right (0.125, 0.1, 0), interface at x = 0.5 on
[0, 1], gamma = 1.4, end time 0.2, equal-mass particles. ``resolution`` is
the number of particles in [0, 1]; the tube is periodic, with a
mirror interface beyond x = 1 (errors are measured on [0, 1] only).
"""
import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import ideal_gas
from .common import finish, gas_core_physics, l1_norm
from .registry import register
from .riemann import sample

DEFAULTS = dict(resolution=400, gamma=1.4, rho_left=1.0, P_left=1.0, v_left=0.0,
                rho_right=0.125, P_right=0.1, v_right=0.0, x_interface=0.5, t_end=0.2,
                smoothing=0.0, hdx=2.0, evolve_h=True, courant=0.3, av_alpha=1.0, av_beta=2.0, kernel="cubic", conductivity=0.0,
                density="summation", grad_h=True, av_switch=True, av_alpha_min=0.1, balsara=False, courant_viscosity="maximal")


def tube(params):
    """(x1, L): the mirror interface and the periodic tube's length (m).  The mirror's shock,
    moving left, stops MARGIN short of x = 1 at t_end, and its rarefaction, moving right and
    wrapping round, stops MARGIN short of x = 0 (wave speeds from the exact solution); MARGIN is
    0.05 plus two right-hand kernel supports.  Sod: x1 = 1.40, L = 1.69 at resolution 400."""
    x0 = params["x_interface"]
    left = (params["rho_left"], params["v_left"], params["P_left"])
    right = (params["rho_right"], params["v_right"], params["P_right"])
    waves = sample(np.array([x0]), params["t_end"], x0, left, right, params["gamma"])[3]
    right_spacing = (params["rho_left"] * x0 + params["rho_right"] * (1.0 - x0)) / (
        params["resolution"] * params["rho_right"])
    margin = 0.05 + 4.0 * params["hdx"] * right_spacing
    fastest_right = max(max(waves.values()), x0) - x0
    fastest_left = x0 - min(min(waves.values()), x0)
    x1 = 1.0 + fastest_right + margin
    return x1, x1 + fastest_left + margin


def setup(params):
    """Equal-mass particles on a periodic tube [0, L): the left state on
    [0, x0) and [x1, L), the right state between, so the tube has no free ends
    and the mirror interface's waves stay outside [0, 1] until t_end (`tube`).
    The jumps are sharp by default; ``smoothing`` > 0 smooths them over that many right-hand
    spacings (a tanh profile; 1 was the default until 2026-12-17, and with equal masses it spreads
    the jump over 8 left-hand spacings: L1(rho) 0.0068 instead of 0.0027 at 800).  Particles sit at
    equal-mass steps of the profile, densities are the SPH sums and energies give each particle the
    (smoothed) pressure."""
    g = params["gamma"]
    x0 = params["x_interface"]
    rl, rr = params["rho_left"], params["rho_right"]
    mass_unit = (rl * x0 + rr * (1.0 - x0)) / params["resolution"]
    width = max(params["smoothing"] * mass_unit / rr, 1e-12)
    x1, length = tube(params)

    def blend(left, right, x):
        # left state outside (x0, x1), right state inside, both jumps smoothed
        s0 = 1.0 / (1.0 + np.exp(np.clip(-(x - x0) / width, -700, 700)))
        s1 = 1.0 / (1.0 + np.exp(np.clip((x - x1) / width, -700, 700)))
        inside = s0 * s1
        return left + (right - left) * inside

    grid = np.linspace(0.0, length, 400001)
    dens = blend(rl, rr, grid)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(grid))])
    n = int(round(cum[-1] / mass_unit))
    mass = cum[-1] / n
    x = np.interp(mass * (np.arange(n) + 0.5), cum, grid)
    rho = blend(rl, rr, x)
    P = blend(params["P_left"], params["P_right"], x)
    v = blend(params["v_left"], params["v_right"], x)
    h = params["hdx"] * mass / rho
    p = Particles.create(x[:, None], v[:, None], mass, rho, 0.0, h)
    phys = Physics(dim=1, kernel=params["kernel"], courant=params["courant"],
                   av_alpha=params["av_alpha"], av_beta=params["av_beta"], box=(length,), conductivity=params["conductivity"],
                   **gas_core_physics(params))
    sim = Simulation(p, [ideal_gas(g, rl)], phys)
    sim.set_summation_density()
    p.e[:] = P / ((g - 1.0) * p.rho)
    return sim


@register("sod", "1-D Sod shock tube, ideal gas gamma 1.4, exact Riemann solution", DEFAULTS)
def run(params):
    sim = setup(params)
    _, _, E0 = sim.totals()
    sim.run(params["t_end"])
    p = sim.p
    x = p.x[:, 0]
    inside = (x >= 0.0) & (x <= 1.0)
    left = (params["rho_left"], params["v_left"], params["P_left"])
    right = (params["rho_right"], params["v_right"], params["P_right"])
    rho_ex, v_ex, P_ex, waves = sample(x[inside], sim.time, params["x_interface"], left, right, params["gamma"])
    vol = p.m[inside] / p.rho[inside]
    _, _, E1 = sim.totals()
    # the inner 80 % of [0, 1]: the window of PySPH's Sod error (shared/bench/pysph_sod_l1.py, |x| <= 0.4
    # of its [-0.5, 0.5] tube), for the side-by-side work-precision comparison
    inner = (x[inside] >= 0.1) & (x[inside] <= 0.9)
    errors = dict(
        l1_rho=l1_norm(p.rho[inside], rho_ex, vol),
        l1_rho_inner=l1_norm(p.rho[inside][inner], rho_ex[inner], vol[inner]),
        l1_P=l1_norm(sim.P[inside], P_ex, vol),
        l1_v=l1_norm(p.v[inside, 0], v_ex, vol),
        energy_error=abs(E1 - E0) / abs(E0),
    )
    shock_exact = waves.get("shock", np.nan)
    # measured shock: steepest density drop right of the contact
    order = np.argsort(x)
    xs, rs = x[order], p.rho[order]
    right_of_contact = xs > waves["contact"]
    post = sample(np.array([shock_exact - 1e-9]), sim.time, params["x_interface"], left, right,
                  params["gamma"])[0][0]
    mid_rho = 0.5 * (post + params["rho_right"])  # half-way up the exact density jump
    crossing = np.nonzero(right_of_contact[:-1] & (rs[:-1] >= mid_rho) & (rs[1:] < mid_rho))[0]
    shock_measured = float(xs[crossing[-1]]) if crossing.size else np.nan
    errors["shock_position_error"] = abs(shock_measured - shock_exact)
    extra = dict(shock_position=shock_measured, shock_position_exact=shock_exact)
    return finish("sod", sim, params, errors, extra, f"shock_x={shock_measured:.4f} ")
