"""Planar impact of a porous aluminium flyer on a porous basalt target (the contact stage of Raducan et al.
2019's impact in 1-D), against the impedance match of the two published epsilon-alpha Hugoniots.

1-D (uniaxial strain), strengthless: a flyer of the projectile's material (aluminium, distention
``projectile_alpha0`` = 2.7, bulk 1 000 kg/m^3; epsilon-alpha with ``projectile_eps_e0`` = 0 and
``projectile_kappa`` = 0.9) moves at ``velocity`` (m/s, 7 km/s in that study) into the target at rest
(library Tillotson basalt on a 2 650 kg/m^3 matrix, distention ``target_alpha0`` = 1.1; eps_e0 = -1.88e-7,
kappa = 0.86).  Both start adjacent at x = 0 with the same particle spacing.

The exact state: behind the two shocks the materials share the interface velocity u and the pressure P.
The target is shocked from rest by a "piston" at u, the flyer by one at velocity - u in its own frame,
so u solves P_target(u) = P_flyer(velocity - u), each side the single-shock Hugoniot of its law and
matrix (`strain_hugoniot.solve`, written from the papers independently of the engine's kernels).  This
checks the split of the impact's momentum and energy between the projectile and the target in the first
microseconds, the quantity that sets how hard the target is pushed, across a material interface with a
2.4 : 1 density contrast.

Measured: in each body the mean P, rho, alpha and velocity of the particles between 25 % and 75 % of the
way from its shock to the interface (the exact positions, u t and the shock speeds); errors relative (the
velocity's relative to u).  The flyer is long enough (``domain_factor`` times its shock's reach) that its
rear free surface's release does not reach its plateau.
"""
import math

import numpy as np
from scipy.optimize import brentq

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import get, porous
from . import strain_hugoniot
from .common import finish, gas_core_physics
from .registry import register

DEFAULTS = dict(resolution=800, velocity=7000.0, target_alpha0=1.1, target_eps_e0=-1.88e-7, target_kappa=0.86,
                target_rho_s0=2650.0, projectile_alpha0=2.7, projectile_eps_e0=0.0, projectile_kappa=0.9,
                t_end=2.0e-5, hdx=1.3, density="continuity", courant=0.3, av_alpha=1.0, av_beta=2.0,
                domain_factor=1.3, av_switch=False, av_switch_solids=False)

def impedance_match(velocity, target, flyer):
    """(u m/s, target StrainShock, flyer StrainShock): P_target(u) = P_flyer(velocity - u).

    target, flyer: (StrainLaw, eos name, eos params, matrix density kg/m^3) of `strain_hugoniot`."""
    def resid(u):
        return strain_hugoniot.solve(*target, u).P - strain_hugoniot.solve(*flyer, velocity - u).P

    us = np.linspace(0.02, 0.98, 49) * velocity
    vals = [resid(u) for u in us]
    k = next(i for i in range(len(us) - 1) if vals[i] < 0.0 <= vals[i + 1])
    u = brentq(resid, us[k], us[k + 1], xtol=1e-9, rtol=1e-12)
    return u, strain_hugoniot.solve(*target, u), strain_hugoniot.solve(*flyer, velocity - u)


@register("flyer-plate", "1-D porous aluminium flyer on porous basalt (epsilon-alpha) vs the impedance match of "
          "the published Hugoniots", DEFAULTS)
def run(params):
    V, t_end = params["velocity"], params["t_end"]
    basalt = get("basalt").strengthless(rho0=params["target_rho_s0"])
    alu = get("aluminium").strengthless()
    law_t = strain_hugoniot.StrainLaw(alpha_0=params["target_alpha0"], eps_e0=params["target_eps_e0"],
                                      kappa=params["target_kappa"])
    law_p = strain_hugoniot.StrainLaw(alpha_0=params["projectile_alpha0"], eps_e0=params["projectile_eps_e0"],
                                      kappa=params["projectile_kappa"])
    u, st, sp = impedance_match(V, (law_t, "tillotson", dict(basalt.eos_params), basalt.rho0),
                                (law_p, "tillotson", dict(alu.eos_params), alu.rho0))
    mat_t = porous(basalt, law_t.alpha_0, model="epsilon_alpha", name="porous basalt",
                   strain=dict(eps_e0=law_t.eps_e0, kappa=law_t.kappa, alpha_x=1.0, chi=1.0))
    mat_p = porous(alu, law_p.alpha_0, model="epsilon_alpha", name="porous aluminium",
                   strain=dict(eps_e0=law_p.eps_e0, kappa=law_p.kappa, alpha_x=1.0, chi=1.0))
    # exact positions at t_end: target shock, interface, flyer shock (the flyer's shock runs back at sp.U
    # relative to the unshocked flyer, which moves at V)
    x_ts, x_i, x_ps = st.U * t_end, u * t_end, (V - sp.U) * t_end
    f = params["domain_factor"]
    n_t = int(params["resolution"])
    dx = f * x_ts / n_t
    n_p = int(math.ceil(f * sp.U * t_end / dx))
    x = dx * (np.arange(-n_p, n_t) + 0.5)
    flyer = x < 0.0
    rho0 = np.where(flyer, mat_p.bulk_density, mat_t.bulk_density)
    v = np.where(flyer, V, 0.0)
    p = Particles.create(x[:, None], v[:, None], rho0 * dx, rho0, 0.0, params["hdx"] * dx,
                         mat=np.where(flyer, 1, 0).astype(np.int64))
    phys = Physics(dim=1, porosity=True, courant=params["courant"], av_alpha=params["av_alpha"],
                   av_beta=params["av_beta"], **gas_core_physics(params))
    sim = Simulation(p, [mat_t, mat_p], phys)
    sim.run(t_end)

    xs, P, rho, alpha, vel = p.x[:, 0], sim.P, p.rho, p.alpha, p.v[:, 0]
    in_t = (p.mat == 0) & (xs > x_i + 0.25 * (x_ts - x_i)) & (xs < x_i + 0.75 * (x_ts - x_i))
    in_p = (p.mat == 1) & (xs > x_ps + 0.25 * (x_i - x_ps)) & (xs < x_ps + 0.75 * (x_i - x_ps))
    if not in_t.any() or not in_p.any():
        raise RuntimeError("flyer-plate: a plateau holds no particle; increase the resolution")
    meas = {}
    for tag, k, ex in (("target", in_t, st), ("projectile", in_p, sp)):
        meas[tag] = dict(P=float(P[k].mean()), rho=float(rho[k].mean()), alpha=float(alpha[k].mean()),
                         u=float(vel[k].mean()))
        meas[tag + "_exact"] = dict(P=ex.P, rho=ex.rho, alpha=ex.alpha, u=u)
    errors = {}
    for tag in ("target", "projectile"):
        for q in ("P", "rho", "alpha", "u"):
            errors[f"{tag}_{q}_error"] = abs(meas[tag][q] - meas[tag + "_exact"][q]) / abs(meas[tag + "_exact"][q])
    # the energy split the contact stage leaves: specific internal energy behind each shock, (u_p)^2 / 2
    extra = dict(interface_velocity_exact=u, pressure_exact=st.P, target_shock_speed_exact=st.U,
                 projectile_shock_speed_exact=sp.U, target_e_exact=st.e, projectile_e_exact=sp.e,
                 particle_spacing=dx, units="SI: m, s, kg/m^3, Pa, J/kg")
    for tag in ("target", "projectile"):
        for q, val in meas[tag].items():
            extra[f"{tag}_{q}_plateau"] = val
    summary = (f"u={meas['target']['u']:.5g}/{u:.5g} P_target={meas['target']['P']:.5g}/{st.P:.5g} "
               f"P_projectile={meas['projectile']['P']:.5g}/{sp.P:.5g} "
               f"alpha_target={meas['target']['alpha']:.4g}/{st.alpha:.4g} "
               f"alpha_projectile={meas['projectile']['alpha']:.4g}/{sp.alpha:.4g} ")
    return finish("flyer-plate", sim, params, errors, extra, summary)
