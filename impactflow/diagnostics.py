"""Impact diagnostics (physics.md section 8): ejecta, momentum transfer, crater, conservation.

Pure functions of particle arrays (SI).  Conventions: the target surface
normal is +z (the last axis); the projectile arrives along the unit vector
``direction`` (downwards, d_z < 0) with momentum p_proj = M v_imp.

- Ejecta ("potentially ejected", the reference's criterion): particles of
  any material with v_z >= v_esc.
- beta = 1 + p_ej,z / p_proj,n with p_ej,z = sum_ej m v_z and p_proj,n =
  M v_imp sin(theta), the projectile's momentum along -z;
  beta_along_impact = 1 + p_ej.u / (M v_imp) with u = -direction.
  Nothing escaping gives beta = 1 exactly.
- M(>v): mass of particles with v_z >= v on a fixed logarithmic grid
  (`EJECTA_VELOCITY_GRID`, m/s).
- Crater: the surface profile z_s(r) = highest remaining (not ejected)
  target particle in rings of width dx around the impact point; depth =
  -z_s(0) - dx/2 (0 for the undisturbed lattice, whose top layer is at
  -dx/2); radius = the first ring beyond the deepest one whose surface is
  back within one spacing of the original level (z_s >= -dx); both 0 until
  the depth exceeds dx/2.
"""
import numpy as np

#: the fixed ejecta-velocity grid of M(>v), m/s (0.01 m/s to 10 km/s, 10 points per decade)
EJECTA_VELOCITY_GRID = np.logspace(-2.0, 4.0, 61)


def ejecta_mask(v, v_esc):
    """Particles with v_z >= v_esc (m/s)."""
    return v[:, -1] >= v_esc


def momentum_transfer(m, v, v_esc, projectile_momentum, direction):
    """(beta, beta_along_impact) of the current state.

    m kg, v (N,d) m/s, v_esc m/s, projectile_momentum = M v_imp (kg m/s,
    > 0), direction: unit vector of the incoming path.
    """
    ej = ejecta_mask(v, v_esc)
    d = np.asarray(direction, float)
    p_normal = projectile_momentum * (-d[-1])
    p_ej_z = float(np.sum(m[ej] * v[ej, -1]))
    p_ej_u = float(np.sum(m[ej] * (v[ej] @ (-d))))
    return 1.0 + p_ej_z / p_normal, 1.0 + p_ej_u / projectile_momentum


def ejecta_mass(m, v, v_esc):
    """Mass (kg) with v_z >= v_esc."""
    return float(np.sum(m[ejecta_mask(v, v_esc)]))


def cumulative_ejecta_mass(m, v, grid=EJECTA_VELOCITY_GRID):
    """M(>v) (kg) on the velocity grid: mass with v_z >= each grid value."""
    vz = v[:, -1]
    order = np.argsort(vz)
    vs = vz[order]
    cum = np.concatenate([np.cumsum(m[order][::-1])[::-1], [0.0]])  # mass with v_z >= vs[k]
    k = np.searchsorted(vs, grid, side="left")
    return cum[k]


def crater(x, v, is_target, v_esc, dx, impact_point):
    """(depth, radius) in m of the crater around impact_point (on z = 0)."""
    keep = is_target & (v[:, -1] < v_esc)
    xs = x[keep]
    if xs.shape[0] == 0:
        return 0.0, 0.0
    dim = x.shape[1]
    r = np.sqrt(np.sum((xs[:, :dim - 1] - impact_point[:dim - 1]) ** 2, axis=1))
    ring = (r / dx).astype(np.int64)
    nring = int(ring.max()) + 1
    z_s = np.full(nring, -np.inf)
    np.maximum.at(z_s, ring, xs[:, -1])
    occupied = np.isfinite(z_s)
    if not occupied[0]:
        return 0.0, 0.0
    depth = max(0.0, -z_s[0] - 0.5 * dx)
    if depth <= 0.5 * dx:
        return depth, 0.0
    deepest = int(np.argmin(np.where(occupied, z_s, np.inf)[: max(1, nring // 2)]))
    for k in range(deepest, nring):
        if occupied[k] and z_s[k] >= -dx:
            return depth, (k + 0.5) * dx
    return depth, (nring - 0.5) * dx


def conservation_errors(initial, current):
    """Relative errors of (mass, momentum, energy) between two `Simulation.totals()` tuples.

    Momentum error is |P - P0| / max(|P0|, 1e-300) (vector norm); energy
    error |E - E0| / |E0|.
    """
    m0, p0, e0 = initial
    m1, p1, e1 = current
    mass = abs(m1 - m0) / m0
    mom = float(np.linalg.norm(np.asarray(p1) - np.asarray(p0)) / max(np.linalg.norm(p0), 1e-300))
    energy = abs(e1 - e0) / max(abs(e0), 1e-300)
    return mass, mom, energy
