"""Absorbing outer boundaries: a damping (sponge) layer with a smoothly ramped drag.

A target's outer boundary (everything but its free top surface) should let
outgoing waves leave, so that reflections from it do not come back into the
momentum and ejecta measurement.  impactflow uses a damping layer of
thickness L inside the boundary in which the momentum equation gains a drag

    dv/dt = ... - sigma(d) v,   sigma(d) = sigma_max (1 - d/L)^2  for d < L, else 0,

with d the particle's initial distance from the absorbing boundary (the
layer is Lagrangian: a particle keeps its sigma).  The quadratic ramp is the
"sponge" or absorbing layer of Israeli & Orszag (1981, J. Comput. Phys. 41,
115), used for SPH and particle codes as a non-reflecting boundary: a smooth
ramp reflects little because sigma changes slowly on the scale of a
wavelength, and sigma_max ~ a few c / L damps the wave before it reaches the
layer's outer edge and comes back.  sigma_max = strength * c_l / L with c_l
the material's longitudinal sound speed; the defaults (`DEFAULT_LAYERS`,
`DEFAULT_STRENGTH`) are set by the plane-pulse test
(impactflow.verification.absorbing).

The drag removes momentum and kinetic energy from the particles: `damp`
returns what it took (rates, kg m/s^2 and W), which the run loop integrates
so that the conservation diagnostics stay meaningful (the absorbed amounts
are what left through the boundary).
"""
import numpy as np
from numba import njit

#: layer thickness in local particle spacings (at the boundary)
DEFAULT_LAYERS = 2.0
#: sigma_max L / c_l
DEFAULT_STRENGTH = 3.25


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

