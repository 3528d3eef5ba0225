"""Artificial-viscosity switch: a per-particle alpha that rises in shocks and decays behind them.

Morris & Monaghan (1997, J. Comput. Phys. 136, 41), with the source of Rosswog, Davies,
Thielemann & Piran (2000), which keeps alpha below alpha_max:

    d alpha_i/dt = -(alpha_i - alpha_floor_i) / tau_i + max(-div v_i, 0) (alpha_max - alpha_i),
    tau_i = h_i / (decay c_i),

alpha_floor_i is alpha_min, except in particles that carry shear stress when the switch is
limited in solids (the default, `Physics.av_switch_solids` False): there it is alpha_max, so
intact solids keep the constant viscosity.  Measured reason (docs/physics.md section 2): with
alpha decaying behind a weak elastic pulse the undamped ringing breaks the spall bar (damage
outside the spall plane 1.0 against the bound 0.5, even with alpha_min = 0.8) and the rings
(8.6 % broken bonds against 5 %).  Fluids, melt and fully damaged von Mises rock, which carry
no deviator, get the switch (`switch_floor`).

with div v_i = -(d rho_i/dt)/rho_i (the continuity sum; 1/s).  alpha is a time-integrated
particle field (`Particles.visc_alpha`), and `engine.rates.pair_rates` uses
alpha_ij = (alpha_i + alpha_j)/2 with beta_ij = beta alpha_ij/alpha_max.

Balsara (1995, J. Comput. Phys. 121, 357) shear limiter: f_i = |div v| / (|div v| + |curl v|
+ BALSARA_EPS c_i/h_i), from the velocity gradient of the previous rate evaluation (half a step
old: the pair loop that computes it is the one that applies the factor).  In 1-D there is no
curl and f is 1 wherever the flow is compressed faster than BALSARA_EPS c/h.
"""
import math

from numba import njit, prange

from .solid import damage_removed_stress

#: Balsara's noise floor, in units of c/h
BALSARA_EPS = 1e-4


@njit(cache=True, parallel=True)
def switch_rates(h, cs, rho, drho, visc_alpha, alpha_floor, alpha_max, decay, out):
    """d alpha/dt (1/s) of every particle into out; alpha_floor (N,) the level each decays to
    (see the module docstring)."""
    for i in prange(h.shape[0]):
        compression = drho[i] / rho[i]  # = -div v (1/s)
        source = compression * (alpha_max - visc_alpha[i]) if compression > 0.0 else 0.0
        out[i] = source - (visc_alpha[i] - alpha_floor[i]) * decay * cs[i] / h[i]


@njit(cache=True, parallel=True)
def switch_floor(mat, mu, e_melt, strength_kind, e, D13, alpha_min, alpha_max, out):
    """The switch's floor per particle into out: alpha_max where the particle carries shear
    stress (its material has a shear modulus mu > 0 (Pa), it is below its melt energy e_melt
    (J/kg), and damage has not removed its deviator: `solid.damage_removed_stress`, the rule the
    stress time-step criterion uses), alpha_min elsewhere.  D13 (N,) D^(1/3) or None."""
    for i in prange(mat.shape[0]):
        k = mat[i]
        carries = mu[k] > 0.0 and e[i] < e_melt[k] and not damage_removed_stress(strength_kind[k], D13, i)
        out[i] = alpha_max if carries else alpha_min


@njit(cache=True, parallel=True)
def balsara_factors(dim, gradv, cs, h, out):
    """Balsara's f_i in [0, 1] from gradv[i, a, b] = dv^a/dx^b (1/s), into out."""
    for i in prange(h.shape[0]):
        div = 0.0
        for a in range(dim):
            div += gradv[i, a, a]
        curl2 = 0.0
        if dim > 1:
            c = gradv[i, 1, 0] - gradv[i, 0, 1]
            curl2 += c * c
        if dim > 2:
            c = gradv[i, 2, 1] - gradv[i, 1, 2]
            curl2 += c * c
            c = gradv[i, 0, 2] - gradv[i, 2, 0]
            curl2 += c * c
        ad = abs(div)
        out[i] = ad / (ad + math.sqrt(curl2) + BALSARA_EPS * cs[i] / h[i])
