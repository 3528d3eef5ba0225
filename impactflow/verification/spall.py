"""1-D flyer-plate spall in basalt (strength and Grady-Kipp fracture on).

A flyer of thickness a at speed v_f strikes a target of thickness b at rest
(uniaxial strain, 1 m^2 cross-section for the flaw volume). The compressive
pulse (amplitude about rho c_l v_f / 2, length 2a) reflects from the
target's free rear face as tension; the reflected head meets the incident
tail at x_s = b - a, at t = (b + a)/c_l: the predicted spall plane. Damage
must appear only where the tension exceeded the flaw thresholds, near x_s,
and stay in [0, 1].
"""
import math

import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import get
from .common import finish, gas_core_physics
from .registry import register

DEFAULTS = dict(evolve_h=True, resolution=300, material="basalt", flyer_thickness=0.1, target_thickness=0.3,
                flyer_velocity=20.0, t_factor=1.3, hdx=2.0, seed=1, av_switch=False, av_switch_solids=False, av_alpha_min=0.1,
                balsara=False, courant_viscosity="maximal")


@register("spall", "1-D flyer-plate impact in basalt: tensile fracture near the predicted spall plane", DEFAULTS)
def run(params):
    mat = get(params["material"])
    a, b = params["flyer_thickness"], params["target_thickness"]
    n = params["resolution"]
    dx = (a + b) / n
    x = -a + dx * (np.arange(n) + 0.5)
    v = np.where(x < 0.0, params["flyer_velocity"], 0.0)
    p = Particles.create(x[:, None], v[:, None], mat.rho0 * dx, mat.rho0, 0.0, params["hdx"] * dx)
    sim = Simulation(p, [mat], Physics(dim=1, strength=True, fracture=True, seed=params["seed"],
                                       **gas_core_physics(params)))
    K, mu = mat.bulk_modulus, mat.shear_modulus
    c_l = math.sqrt((K + 4.0 * mu / 3.0) / mat.rho0)
    t_spall = (b + a) / c_l
    x0 = sim.p.x[:, 0].copy()
    sim.run(params["t_factor"] * t_spall)
    D = sim.p.D13 ** 3
    x_s = b - a
    damaged = D > 0.5
    centroid = float(np.sum(D * x0) / np.sum(D)) if D.sum() > 0 else np.nan
    errors = dict(
        spall_plane_error=abs(centroid - x_s) / a,
        damage_outside_zone=float(D[np.abs(x0 - x_s) > 0.5 * a].max()) if np.any(np.abs(x0 - x_s) > 0.5 * a) else 0.0,
    )
    extra = dict(spall_plane_predicted=x_s, damage_centroid=centroid, t_spall=t_spall, c_l=c_l,
                 damaged_particles=int(damaged.sum()), damage_max=float(D.max()), damage_min=float(D.min()))
    return finish("spall", sim, params, errors, extra, f"centroid={centroid:.4f} x_s={x_s:.4f} ")
