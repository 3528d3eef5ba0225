"""Confined (uniaxial-strain) compression of rock with pressure-dependent strength.

1-D: a piston at ``piston_velocity`` (m/s) drives into ``material`` at rest
(default basalt with the Collins et al. 2004 yield surface,
``strength_model``), no fracture, until the elastic precursor has crossed
80 % of the target.  Behind the precursor the rock is confined: the lateral
strain is zero, so the pressure rises with the axial stress and the
deviator grows until it reaches the yield surface.  Behind the plastic wave
every particle sits on the surface: sqrt(J2) = sqrt(3)/2 |S_xx| = Y(P), with P
the matrix pressure (the Collins strength bounds sqrt(J2), as in miluphcuda:
engine.solid.COLLINS_TO_VON_MISES).  Several piston speeds
(``--set piston_velocity=...``) give several confinements, so the measured
(P, sqrt(J2)) pairs trace Y(P).

The check is independent of the engine's projection: the yield value is
the Lundborg / Drucker-Prager formula evaluated here from the Collins 2004
expressions in numpy (``_yield_numpy``), not the engine's kernel.

Errors:

* ``yield_error``: the largest |sqrt(J2) - Y(P)| / Y(P) over the plastic
  plateau (the particles between 20 % and 80 % of the way from the piston
  face to the plastic wave);
* ``plastic_fraction``: the share of plateau particles on the surface
  (sqrt(J2) >= 0.98 Y), which must be 1 for the check to mean anything.

Extra attributes: the plateau's mean P, sqrt(J2) and sqrt(3 J2), and the von
Mises value sqrt(3 J2) would have had (the material's ``yield_stress``).
"""
import math

import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import get
from .common import finish, gas_core_physics
from .registry import VerificationError, register

DEFAULTS = dict(evolve_h=True, resolution=400, material="basalt", strength_model="collins", piston_velocity=100.0,
                length=0.2, hdx=1.3, piston_layers=6, courant=0.3, damage=0.0)


def _yield_numpy(P, D, m, e=0.0):
    """Collins et al. 2004 Y(P, D) [Pa] in numpy, written from the paper's expressions, with the
    melt softening (1 - e/e_melt) at specific internal energy e [J/kg] (a 1000 m/s piston heats
    basalt by 0.5 MJ/kg: 15 % softer)."""
    Y0, mu_i, YM, Yd0, mu_d = m.intact_cohesion, m.intact_friction, m.strength_limit, m.cohesion, m.friction
    Yi = Y0 + mu_i * P / (1.0 + mu_i * P / (YM - Y0))
    Yi = np.where(1.0 + mu_i * P / (YM - Y0) > 0.0, np.maximum(Yi, 0.0), 0.0)
    Yd = np.minimum(np.clip(Yd0 + mu_d * P, 0.0, YM), Yi)
    soft = 1.0 if not m.melt_energy else np.clip(1.0 - np.asarray(e) / m.melt_energy, 0.0, 1.0)
    return ((1.0 - D) * Yi + D * Yd) * soft


@register("confined-compression", "1-D piston into Collins basalt: the plastic plateau lies on Y(P)", DEFAULTS)
def run(params):
    m = get(params["material"])
    if params["strength_model"] != "collins":
        raise VerificationError("confined-compression checks the Collins surface: strength_model = 'collins'")
    mat = m.with_overrides(strength_model="collins", weibull_k=None, weibull_m=None,
                           name=f"{m.name} (collins, no fracture)")
    if params["damage"] != 0.0:
        raise VerificationError("damage must be 0 (no fracture field in this problem)")
    n, L, u_p = params["resolution"], params["length"], params["piston_velocity"]
    dx = L / n
    npist = params["piston_layers"]
    x = dx * (np.arange(-npist, n) + 0.5)
    rho0 = mat.rho0
    v = np.where(x < 0.0, u_p, 0.0)
    p = Particles.create(x[:, None], v[:, None], rho0 * dx, rho0, 0.0, params["hdx"] * dx)
    p.S = np.zeros((p.n, 1, 1))
    p.driven = x < 0.0
    K, G = mat.bulk_modulus, mat.shear_modulus
    c_l = math.sqrt((K + 4.0 * G / 3.0) / rho0)
    c_b = math.sqrt(K / rho0)
    t_end = 0.8 * L / c_l
    phys = Physics(dim=1, strength=True, courant=params["courant"], **gas_core_physics(params))
    sim = Simulation(p, [mat], phys, v_drive=v[:, None].copy())
    sim.run(t_end)

    t = ~p.driven
    xt = p.x[t, 0]
    P = sim.P[t]
    seq = 0.5 * math.sqrt(3.0) * np.abs(p.S[t, 0, 0])  # sqrt(J2) in uniaxial strain: J2 = 3/4 S_xx^2
    Y = _yield_numpy(P, 0.0, mat, p.e[t])
    # the plastic wave travels at about the bulk sound speed; the plateau sits behind it
    x_piston = u_p * t_end
    x_plastic = c_b * t_end
    lo = x_piston + 0.2 * (x_plastic - x_piston)
    hi = x_piston + 0.8 * (x_plastic - x_piston)
    plate = (xt > lo) & (xt < hi)
    if not plate.any():
        raise VerificationError("confined-compression: no plateau particles; raise the resolution")
    rel = np.abs(seq[plate] - Y[plate]) / Y[plate]
    errors = dict(yield_error=float(rel.max()),
                  plastic_fraction=float(np.mean(seq[plate] >= 0.98 * Y[plate])))
    extra = dict(plateau_pressure=float(P[plate].mean()), plateau_sqrtJ2=float(seq[plate].mean()),
                 plateau_sqrt3J2=float(math.sqrt(3.0) * seq[plate].mean()),
                 plateau_yield=float(Y[plate].mean()), von_mises_yield=float(m.yield_stress or 0.0),
                 t_end=t_end, particle_spacing=dx, units="SI: m, s, Pa")
    summary = (f"P={extra['plateau_pressure']:.4g} sqrtJ2={extra['plateau_sqrtJ2']:.4g} "
               f"Y(P)={extra['plateau_yield']:.4g} ")
    return finish("confined-compression", sim, params, errors, extra, summary)
