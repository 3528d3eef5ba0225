"""Absorbing outer boundaries: a damping (sponge) layer with a smoothly ramped drag.

A target's outer boundary (everything but its free top surface) should let
outgoing waves leave, so that reflections from it do not come back into the
momentum and ejecta measurement.  impactflow uses a damping layer of
thickness L inside the boundary in which the momentum equation gains a drag

    dv/dt = ... - sigma(d) v,   sigma(d) = sigma_max (1 - d/L)^2  for d < L, else 0,

with d the particle's initial distance from the absorbing boundary (the
layer is Lagrangian: a particle keeps its sigma), sigma_max = strength c_l / L
and c_l the material's longitudinal sound speed.  The quadratic ramp is the
"sponge" of Israeli & Orszag (1981, J. Comput. Phys. 41, 115).

What the layer does, and the defaults (set by the plane-pulse problem
``absorbing-boundary`` of impactflow.verification.absorbing; W is the pulse's
full width at half maximum, dx the spacing at the boundary):

* A layer thick against the wave is *not* the good choice here.  A plane
  elastic pulse carries most of its content at wavelengths >= W, and for
  these the layer acts as a whole, a lumped mass with a dashpot of
  coefficient int rho sigma dx = rho c_l strength/3 per unit area: it
  absorbs when that matches the impedance rho c_l (strength ~ 3, the viscous
  boundary of Lysmer & Kuhlemeyer 1969, J. Eng. Mech. Div. ASCE 95, 859) and
  reflects in proportion to its mass, ~ k L / 2.  Layers 0.6 W thick or more
  (6-16 dx at W = 10 dx, up to 64 dx at W = 40 dx) reflected at least 7.6 %
  of a compressive pulse and 14 % of a zero-mean one at the best of the
  strengths tried (1 to 20); a staggered finite-difference solution of the
  same damped wave equation (no SPH) agrees: a quadratic sponge needs
  L ~ 3 W for 5 % on a zero-mean pulse (12 % on a compressive one).
* So the layer is thin: DEFAULT_LAYERS = 2 spacings and DEFAULT_STRENGTH =
  3.25, for which the discrete drag, particles at d = dx/2 and 3 dx/2,
  sum_i m_i sigma_i = rho dx sigma_max (9/16 + 1/16) = 0.3125 strength rho c_l
  = 1.016 rho c_l, matches the impedance.  Measured reflection at hdx = 1.3
  (the scenes' default), compressive pulse: 1.5 %, 1.1 %, 0.9 %, 0.7 % for
  W = 5, 10, 20, 40 dx (0.4-1.3 % without artificial viscosity; zero-mean
  pulse 0.6-1.6 %); a free end reads 0.82 and 0.89 at W = 10 and 20 dx (0.93
  and 1.01 without viscosity, which damps the pulse on its way back to the
  probe); energy (kinetic + internal + absorbed) kept to 5e-4 (6e-3 without
  viscosity at W = 10 dx).  Thicker layers at the same strength: 3 layers
  1.5-3.8 % (2.1-6.4 % without viscosity), 4 layers 2.5-6.7 %, 8 layers
  (strength 3) 10-13 %.  The minimum is sharp in strength: 2 layers give
  4 % at 3.0, 2.7 % at 3.1, 1.3-1.7 % at 3.4 and 7-9 % at 4 (zero-mean pulse).
* The guarantee (reflection <= 5 %; measured <= 1.6 %) holds for plane
  longitudinal waves at normal incidence with W >= 5 dx (pulses at least
  2.5 layer thicknesses wide), at hdx = 1.3.  The best thickness grows with
  h: at hdx = 2 two layers reflect 6-9 %, three or four (strength 3-3.25)
  1.6-3.7 %, so take layers ~ 1.5 hdx (2 at hdx = 1.3, 3 at hdx = 2).  Not
  covered: oblique incidence, shear waves (a drag matched to rho c_l is too
  strong a dashpot for a shear wave, which it reflects by about
  (c_l - c_s)/(c_l + c_s)) and curved fronts near the source.
* The drag is explicit: the predictor-corrector is stable for it while
  sigma_max dt < 1, i.e. strength C hdx / (2.2 layers) < 1 with the default
  viscosity where the layer's spacing sets dt (0.29 at C = 0.3); where the
  boundary spacing is coarser than the spacing that sets dt the margin is
  larger.

The drag removes momentum and kinetic energy from the particles: `damp`
returns what it took (rates, kg m/s^2 and W), which the run loop integrates
so that the conservation diagnostics stay meaningful (the absorbed amounts
are what left through the boundary).
"""
import numpy as np
from numba import njit

from .boundary_defaults import DEFAULT_LAYERS, DEFAULT_STRENGTH  # noqa: F401  (re-exported)


def damping_profile(distance, thickness, sigma_max):
    """sigma (1/s) of particles at `distance` (m) inside the absorbing boundary of a layer `thickness` (m) thick.

    sigma_max (1/s) at the boundary, falling quadratically to 0 at the layer's inner edge.
    """
    d = np.asarray(distance, float)
    s = np.where(d < thickness, sigma_max * (1.0 - np.clip(d, 0.0, thickness) / thickness) ** 2, 0.0)
    return np.ascontiguousarray(s)


@njit(cache=True)
def damp(sigma, m, v, dv, absorbed_p, absorbed_power):
    """dv -= sigma v for every particle; absorbed_p (d,) gets the momentum rate removed
    (kg m s^-2) and absorbed_power[0] the kinetic energy rate removed (W)."""
    n, d = v.shape
    for k in range(d):
        absorbed_p[k] = 0.0
    absorbed_power[0] = 0.0
    for i in range(n):
        s = sigma[i]
        if s == 0.0:
            continue
        for k in range(d):
            f = s * v[i, k]
            dv[i, k] -= f
            absorbed_p[k] += m[i] * f
            absorbed_power[0] += m[i] * f * v[i, k]

