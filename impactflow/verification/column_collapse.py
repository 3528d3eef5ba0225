"""Collapse of a two-dimensional granular column under gravity (issue 15's frictional-strength check).

A column of cohesionless granular material, ``width`` L0 (m) wide and a L0 high (a = ``aspect``),
rests against a wall at x < 0 on a rough horizontal floor at z < 0, confined (lithostatic P, S =
0).  At t = 0 its right side is released: the column collapses and spreads to the right under
gravity ``gravity`` (m/s^2, along -z) until friction stops it.

Material: a soft Murnaghan solid (P = (K0/7)((rho/rho0)^7 - 1), bulk sound speed
``sound_speed``, at least ten times the free-fall speed sqrt(2 g a L0), so the flow is nearly
incompressible; shear modulus 0.6 K0, Poisson's ratio 1/4) with the Collins et al. (2004)
yield surface of a cohesionless, already damaged material: sqrt(J2) <= Y = mu P
(``friction``; the strength limit, 1 GPa, is never reached), no tension.  The wall and the floor
are ``wall_layers`` rows of particles of the same material held at rest (``p.driven``): they
push back through their pressure and hold the column's base by its own friction (a rough base).

What the result is compared with (independent of the code):

* **runout** (L_inf - L0)/L0 against Lube, Huppert, Sparks & Freundt 2005 (Phys. Rev. E 72,
  041301), two-dimensional collapses of several granular materials: (L_inf - L0)/L0 = 1.2 a for
  a < 1.8.  L_inf is the front of the deposit: the farthest column particle with at least two
  others within 1.5 spacings (so a lone particle that rolled ahead is not the front).
* **final slope** of the deposit's free surface (a least-squares line through the highest
  particle of each column of width 2 spacings, between 20 % and 80 % of the deposit's height)
  against the Coulomb friction angle the yield surface stands for.  The Collins strength bounds
  sqrt(J2) (engine.solid.COLLINS_TO_VON_MISES); in plane strain the Drucker-Prager cone
  sqrt(J2) = alpha_phi I1 with alpha_phi = tan(phi) / sqrt(9 + 12 tan^2 phi) touches
  Mohr-Coulomb's (the plane-strain match of Bui et al. 2008), and I1 = 3 P, so
  mu = 3 tan(phi) / sqrt(9 + 12 tan^2 phi), solved for phi (``friction_angle``).  arctan(mu)
  would be phi only if Y were a Coulomb shear stress on the failure plane; for mu = 0.6 it is
  31.0 degrees against the matched 39.8.
* the deposit at rest: the largest column-particle speed at the end over sqrt(g a L0).

Run for ``t_end`` in units of sqrt(a L0 / g) (Lube et al. find the flow stopped by about 3).
"""
import math

import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import murnaghan
from ..scene.lattice import lattice
from ..scene.setup import lithostatic_density
from .common import finish, gas_core_physics
from .registry import register

DEFAULTS = dict(resolution=40, aspect=0.5, width=0.2, friction=0.6, gravity=9.81, sound_speed=20.0,
                rho0=2000.0, wall_layers=3, runout_factor=3.0, t_end=8.0, hdx=1.3, courant=0.3,
                av_alpha=1.0, av_beta=2.0, av_switch=False, av_switch_solids=False, av_alpha_min=0.1, balsara=False, courant_viscosity="maximal")


def friction_angle(mu):
    """The Coulomb friction angle phi (rad) whose plane-strain Drucker-Prager match is
    sqrt(J2) = mu P: mu = 3 t / sqrt(9 + 12 t^2), t = tan(phi) (module docstring)."""
    if not 0.0 < mu < math.sqrt(0.75):
        raise ValueError(f"friction {mu} has no plane-strain Mohr-Coulomb match (needs 0 < mu < sqrt(3)/2)")
    return math.atan(math.sqrt(9.0 * mu * mu / (9.0 - 12.0 * mu * mu)))


def granular_material(params):
    """The column's material: Murnaghan, n = 7, with a cohesionless Collins yield surface."""
    rho0, c = params["rho0"], params["sound_speed"]
    K0 = rho0 * c * c
    mu = params["friction"]
    return murnaghan(K0, 7.0, rho0, name=f"granular(mu={mu:g})", shear_modulus=0.6 * K0,
                     strength_model="collins", intact_cohesion=0.0, intact_friction=mu, strength_limit=1.0e9,
                     cohesion=0.0, friction=mu)


def deposit_front(x, dx):
    """x (m) of the farthest particle with at least two others within 1.5 dx."""
    order = np.argsort(-x[:, 0])
    for k in order:
        d2 = np.sum((x - x[k]) ** 2, axis=1)
        if int(np.count_nonzero(d2 <= (1.5 * dx) ** 2)) >= 3:  # itself and two others
            return float(x[k, 0])
    return float(x[:, 0].max())


def surface_slope(x, dx, front):
    """Slope angle (rad) of the deposit's free surface: a line through the highest particle of
    each column 2 dx wide, between 20 % and 80 % of the deposit's height."""
    edges = np.arange(0.0, front + 2.0 * dx, 2.0 * dx)
    idx = np.digitize(x[:, 0], edges)
    tops = []
    for b in np.unique(idx):
        sel = idx == b
        k = np.argmax(np.where(sel, x[:, 1], -np.inf))
        tops.append((x[k, 0], x[k, 1] + 0.5 * dx))
    tops = np.array(sorted(tops))
    h_max = tops[:, 1].max()
    band = (tops[:, 1] > 0.2 * h_max) & (tops[:, 1] < 0.8 * h_max) & (tops[:, 0] > tops[np.argmax(tops[:, 1]), 0])
    if np.count_nonzero(band) < 3:
        return float("nan"), tops
    slope = np.polyfit(tops[band, 0], tops[band, 1], 1)[0]
    return float(math.atan(-slope)), tops


@register("column-collapse", "2-D granular column collapse under gravity: runout (Lube 2005) and slope", DEFAULTS)
def run(params):
    L0 = params["width"]
    H0 = params["aspect"] * L0
    dx = L0 / params["resolution"]
    g = params["gravity"]
    mat = granular_material(params)
    nw = int(params["wall_layers"])
    column = lattice("cubic", 2, dx, [0.0, 0.0], [L0, H0])
    x_end = L0 * (1.0 + params["runout_factor"] * max(params["aspect"], 0.5)) + 4.0 * dx
    floor = lattice("cubic", 2, dx, [-nw * dx, -nw * dx], [x_end, 0.0])
    wall = lattice("cubic", 2, dx, [-nw * dx, 0.0], [0.0, H0 + 2.0 * dx])
    x = np.concatenate([column, floor, wall])
    nc = len(column)
    driven = np.arange(len(x)) >= nc
    rho0 = params["rho0"]
    # lithostatic: the column's weight above each particle; the floor under the column carries it
    depth = np.where(np.arange(len(x)) < nc, H0 - x[:, 1], 0.0)
    under = (np.arange(len(x)) >= nc) & (x[:, 1] < 0.0) & (x[:, 0] < L0)
    depth[under] = H0 - x[under, 1]
    rho = lithostatic_density(mat, rho0, depth, g)
    p = Particles.create(x, np.zeros_like(x), rho * dx * dx, rho, 0.0, params["hdx"] * dx)
    p.driven = driven
    phys = Physics(dim=2, strength=True, courant=params["courant"], gravity=g, particle_spacing=dx,
                   av_alpha=params["av_alpha"], av_beta=params["av_beta"], **gas_core_physics(params))
    sim = Simulation(p, [mat], phys, v_drive=np.zeros_like(x))
    t_unit = math.sqrt(H0 / g)
    sim.run(params["t_end"] * t_unit)
    xc = sim.p.x[:nc]
    front = deposit_front(xc, dx)
    runout = (front - L0) / L0
    runout_lube = 1.2 * params["aspect"]
    slope, _ = surface_slope(xc, dx, front)
    phi = friction_angle(params["friction"])
    speed = float(np.sqrt(np.max(np.sum(sim.p.v[:nc] ** 2, axis=1))))
    errors = dict(runout_error=abs(runout - runout_lube) / runout_lube,
                  slope_error_deg=abs(math.degrees(slope - phi)),
                  final_speed_ratio=speed / math.sqrt(g * H0))
    extra = dict(runout=runout, runout_lube2005=runout_lube, front=front, slope_deg=math.degrees(slope),
                 friction_angle_deg=math.degrees(phi), arctan_friction_deg=math.degrees(math.atan(params["friction"])),
                 final_height=float(xc[:, 1].max() + 0.5 * dx), initial_height=H0, t_unit=t_unit,
                 particle_spacing=dx, units="SI: m, s, m/s; angles in degrees")
    summary = (f"runout (L-L0)/L0={runout:.3f} (Lube 2005: 1.2 a = {runout_lube:.3f}) slope={math.degrees(slope):.1f} deg "
               f"(matched phi {math.degrees(phi):.1f}, arctan mu {math.degrees(math.atan(params['friction'])):.1f}) ")
    return finish("column-collapse", sim, params, errors, extra, summary)
