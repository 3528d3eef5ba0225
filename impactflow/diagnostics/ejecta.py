"""Ejecta and momentum transfer (docs/physics.md section 8): the detection surface, beta, M(>v).

Pure functions of particle arrays (SI).  Conventions: the target surface
normal is +z (the last axis); the projectile arrives along the unit vector
``direction`` (downwards, d_z < 0) with momentum p_proj = M v_imp.

Ejecta are material that leaves the target (`EjectaDetector`), as
momentum-transfer studies with other hydrocodes count them (e.g. Raducan et
al. 2019, Icarus 329, 282, with iSALE; Stickle et al. 2020 with CTH and
Spheral): a detection surface a height H (``run.ejecta_height``) above the
pre-impact surface -- the plane z = H for half-space-like targets (half-sphere,
box), the sphere |x - c| = R + H for a sphere -- and each particle of any
material is recorded (mass, position, velocity, time) the first time it
crosses it moving outward, having been below it before (so a projectile that
starts above the plane is not counted on its way in).  A crossing is ejecta
when its speed |v| is at least the escape speed v_esc.

- beta = 1 + p_ej,z / p_proj,n with p_ej,z = sum over crossed ejecta of m v_z
  (at crossing) and p_proj,n = M v_imp sin(theta), the projectile's momentum
  along -z; beta_along_impact = 1 + p_ej.u / (M v_imp) with u = -direction;
  beta_ejecta_direction (Cheng et al. 2023, Nature 616, 457, the DART
  definition M dv = m U + m (beta - 1)(E.U) E with E the unit vector of the
  net ejecta momentum) = 1 + |p_ej|^2 / (M (-p_ej.U)).  Nothing crossed gives
  beta = 1 exactly.
- M(>v): crossed ejecta mass with crossing speed >= v on a fixed logarithmic
  grid (`EJECTA_VELOCITY_GRID`, m/s).
- beta settling (`beta_change_over_last_fraction`): (beta(t) - beta((1 - f) t)) / beta(t), the
  relative change of beta over the last fraction f of the run so far (f = 1/5: the criterion of
  Raducan et al. 2019 set-up, campaigns/porosity_cohesion.toml), from the crossing times.
- beta_instantaneous (the reference's "potentially ejected" criterion, kept
  as a separate diagnostic only): 1 + sum m v_z / p_proj,n over particles
  with v_z >= v_esc *now*, wherever they are.  It counts rebound and
  boundary reflections below the surface and is not a momentum transfer.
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


class EjectaDetector:
    """Records the particles that leave the target through the ejecta detection surface.

    shape: 'plane' (z = height, m) or 'sphere' (|x - centre| = radius + height).
    `update(x, v, m, t)` after every step; state per particle: 0 above the surface
    and not yet below it, 1 below, 2 crossed.  Crossings (index, time s, mass kg,
    position m, velocity m/s) accumulate in order.
    """

    BELOW, CROSSED = 1, 2

    def __init__(self, n, dim, height, shape="plane", centre=None, radius=0.0):
        self.height = float(height)
        self.shape = shape
        self.centre = np.zeros(dim) if centre is None else np.asarray(centre, float)
        self.radius = float(radius)
        self.state = np.zeros(n, np.int8)
        self.index = np.zeros(0, np.int64)
        self.time = np.zeros(0)
        self.mass = np.zeros(0)
        self.position = np.zeros((0, dim))
        self.velocity = np.zeros((0, dim))

    def _level(self, x, v):
        """(height above the pre-impact surface, outward velocity) per particle."""
        if self.shape == "plane":
            return x[:, -1], v[:, -1]
        r = x - self.centre
        dist = np.sqrt(np.sum(r * r, axis=1))
        return dist - self.radius, np.sum(r * v, axis=1) / np.maximum(dist, 1e-300)

    def below(self, x, v):
        """Boolean mask of the particles below the detection surface now (positions x m, velocities v m/s)."""
        return self._level(x, v)[0] < self.height

    def update(self, x, v, m, t):
        """Mark particles below the surface; record the first outward crossings. Returns how many crossed."""
        level, vout = self._level(x, v)
        below = level < self.height
        st = self.state
        st[(st == 0) & below] = self.BELOW
        new = np.nonzero((st == self.BELOW) & ~below & (vout > 0.0))[0]
        if new.size:
            st[new] = self.CROSSED
            self.index = np.concatenate([self.index, new])
            self.time = np.concatenate([self.time, np.full(new.size, float(t))])
            self.mass = np.concatenate([self.mass, m[new]])
            self.position = np.concatenate([self.position, x[new]])
            self.velocity = np.concatenate([self.velocity, v[new]])
        return int(new.size)

    @property
    def gone(self):
        return self.state == self.CROSSED

    def ejecta(self, v_esc):
        """Mask over the crossings: speed at crossing >= v_esc (m/s)."""
        return np.sqrt(np.sum(self.velocity ** 2, axis=1)) >= v_esc

    def momentum(self, v_esc):
        """Net momentum (kg m/s) of the crossed ejecta, at crossing."""
        ej = self.ejecta(v_esc)
        return np.sum(self.mass[ej, None] * self.velocity[ej], axis=0) if ej.any() else np.zeros(self.velocity.shape[1])

    def state_arrays(self):
        return dict(state=self.state, index=self.index, time=self.time, mass=self.mass,
                    position=self.position, velocity=self.velocity)

    def restore(self, arrays):
        for k in ("state", "index", "time", "mass", "position", "velocity"):
            setattr(self, k, np.array(arrays[k]))


def crossing_momentum_transfer(p_ej, projectile_mass, impact_velocity):
    """(beta, beta_along_impact, beta_ejecta_direction) from the crossed ejecta's net momentum p_ej (kg m/s).

    projectile_mass kg, impact_velocity (d,) m/s (downwards).
    """
    U = np.asarray(impact_velocity, float)
    speed = float(np.linalg.norm(U))
    p_normal = projectile_mass * (-U[-1])
    beta = 1.0 + float(p_ej[-1]) / p_normal
    beta_u = 1.0 + float(np.dot(p_ej, -U / speed)) / (projectile_mass * speed)
    along = -float(np.dot(p_ej, U))
    p2 = float(np.dot(p_ej, p_ej))
    beta_e = 1.0 + p2 / (projectile_mass * along) if along > 0.0 else (1.0 if p2 == 0.0 else float("nan"))
    return beta, beta_u, beta_e


def crossing_cumulative_mass(mass, speed, grid=EJECTA_VELOCITY_GRID):
    """M(>v) (kg) on the velocity grid: crossed mass with crossing speed >= each grid value."""
    order = np.argsort(speed)
    vs = speed[order]
    cum = np.concatenate([np.cumsum(mass[order][::-1])[::-1], [0.0]])
    return cum[np.searchsorted(vs, grid, side="left")]


#: the part of the run over which beta's settling is measured (the last fifth)
SETTLING_FRACTION = 0.2


def beta_change_over_last_fraction(cross_time, mass, v_normal, speed, v_esc, p_normal, t,
                                   fraction=SETTLING_FRACTION):
    """(beta(t), beta((1 - fraction) t), their relative change (beta(t) - beta_earlier) / beta(t)).

    cross_time (s), mass (kg), v_normal (m/s, the velocity component along the surface normal +z)
    and speed (m/s) of the crossings; v_esc m/s; p_normal the projectile's momentum along -z
    (kg m/s); t (s) the time now.  beta at a time counts the ejecta crossed up to it (inclusive).
    """
    ej = np.asarray(speed) >= v_esc
    ct = np.asarray(cross_time)[ej]
    pz = np.asarray(mass)[ej] * np.asarray(v_normal)[ej]
    beta_now = 1.0 + float(np.sum(pz[ct <= t])) / p_normal
    beta_then = 1.0 + float(np.sum(pz[ct <= (1.0 - fraction) * t])) / p_normal
    return beta_now, beta_then, (beta_now - beta_then) / beta_now


def beta_settled(beta_then, change, tolerance):
    """True when beta has settled: some ejecta had crossed before the last fraction of the run
    (beta_then > 1, so that a run is not 'settled' before its ejecta arrive) and the relative
    change over it is below tolerance (a fraction, e.g. 0.01)."""
    return bool(tolerance > 0.0 and beta_then > 1.0 and abs(change) < tolerance)
