"""Axisymmetric (RZ) geometry: particles in (r, z), r >= 0, each standing for a ring.

Each particle carries its ring's mass m (kg) and the physical density rho.  The
pair loop (`engine.rates.pair_rates` with ``ring`` = 2 pi r) is the conservative
ring form of Brookshaw (2003) and Garcia-Senz, Relano, Cabezon & Bravo (2009,
MNRAS 392, 346): with eta = 2 pi r rho and the line stress 2 pi r sigma,

  dv_i/dt = sum_j m_j (sigma_i/(rho_i^2 ring_i) + sigma_j/(rho_j^2 ring_j) - Pi_ij) . grad W_ij
            - sigma_tt,i G_i / (rho_i^2 ring_i) e_r
  de_i/dt = (sigma_i/(rho_i^2 ring_i)) : sum_j m_j (v_j - v_i) (x) grad W_ij + (viscous heating)
            + sigma_tt,i v_r,i G_i / (rho_i^2 ring_i)

where ring = 2 pi r and G_i is a discrete 1/r, the pair loop's ``ring_grad``
(`engine.rates.pair_rates`): the ring part 2 sum_j V_j dW_ij/dr_i (ring_j/ring_ij - 1),
V_j = m_j/(rho_j ring_j) the planar volume, plus, within 3 h of the axis (fully
within 2 h), the planar zeroth moment 2 sum_j V_j dW_ij/dr_i.  The pair terms
carry sigma . e_r / (rho r) (the hoop parts of div sigma); the G term is the
remaining -sigma_tt/(rho r) of the radial equation.  Near the axis the hoop force
is built from the same discrete sum as the pair term it completes, so a uniform
pressure gives no force there; away from it the zeroth moment stays with the pair
sum, where at a free surface it is the surface traction.  (Until 2026-12-17 G
carried the zeroth moment everywhere: at an outer free surface G r = -35 instead of
about 1, which cancelled the radial push of a pressurised surface, and, with strength,
multiplied sigma_rr - sigma_tt by 35/r: an RZ Taylor bar blew up, a 5 m/s impact
throwing surface rings out at 104 m/s.  Now the surface rings get exactly the
plane-strain push, and the RZ Taylor bar is within 0.03 % of Taylor 1948.)  Because
the hoop force is radial and paired with its own work term, the z momentum
sum_i m_i v_z and the total energy sum_i m_i (e + v^2/2) are conserved to
round-off, mirror images included.

The density and the strain rates use the planar (area-mass) operators, which
are consistent on the axis (Petschek & Libersky 1993, J. Comput. Phys. 109, 76):

  d rho/dt = sum_j (m_j/ring_j) v_ij . grad W_ij - rho v_r / r
  L (r, z block) from the areas m_j/(rho_j ring_j);  L_tt = v_r / r

The deviator is a full 3 x 3 tensor (r, z, theta) with S_rt = S_zt = 0;
tracelessness is over all three components.  h is the planar spacing:
dh/dt = -(h/2) (planar d rho/dt) / rho.

The axis r = 0 is a reflecting boundary: every particle within reach of the
axis is mirrored (r -> -r, v_r -> -v_r, S_rz -> -S_rz, mass and ring 2 pi |r|
unchanged), so the sums see the even extension of rho, P, S_rr, S_zz, S_tt and
the odd one of v_r and S_rz.  A particle that ends a step at r < 0 is
reflected back.

The same image machinery (`MirrorExtension`) serves the 3-D half domain (``physics.symmetry =
'mirror_y'``): only the particles with y >= 0 are simulated, the sums see their mirror images
across the plane y = 0 (y -> -y, v_y -> -v_y, S_xy -> -S_xy, S_yz -> -S_yz; mass, the scalars and
the diagonal of S unchanged), without ring factors or hoop terms.  A particle that ends a step at
y < 0 is reflected back, its S_xy and S_yz flipped with v_y.  Pair terms are antisymmetric and an
image's force is the mirror of its original's, so p_x, p_z and the total energy of the half are
conserved to round-off, and the whole body's p_y is zero.

G is dropped (taken as 0) where it is negative for a particle moving towards the axis
(v_r < 0).  The continuum factor is positive; the discrete sum goes negative where a compressed
particle by the axis has sparse outer neighbours, and then the hoop stress of a pressure P > 0
pulls the inward-moving particle on towards the axis, compressing it further: a positive
feedback.  The porous quickstart in RZ (alpha_0 = 3, cppr 4) collapsed that way (basalt at
r = 0.03 m moving inwards at 1.5 km/s, 2.9 rho0, 150 GPa; time step 1.5e-9 s at 0.77 ms).
With the limiter it runs (cppr 4 to 1.3 ms at energy error 1.1e-3).  Dropping every
negative G (also for v_r > 0) made the Sedov blast in RZ worse (axis asymmetry 0.17 at
resolution 48 against 0.017); the limiter leaves 24 / 48 unchanged and lowers the
asymmetry at 96 from 0.19 to 0.042 (energy error 1.5e-3 -> 2.3e-2).  Uniform states (G > 0)
are unchanged, and the force and its work share one factor, so the semi-discrete p_z and
total energy stay conserved.

The radius in 1/r and 2 pi r is floored at a fraction of h: R_FLOOR_FRACTION = 0.05 with
summation density, R_FLOOR_FRACTION_CONTINUITY = 0.25 with continuity density.  With continuity
density a ring that drifts onto the axis compresses itself: its -rho v_r/r grows without bound
while its area mass m/(2 pi r) grows in every neighbour's sum.  In the spherical Noh problem at
resolution 100 with evolving h (2026-12-17) two rings reached r = 1.8e-4 (0.05 h) at 5 times the
plateau density, and the pair beside them was thrown apart to zero density (time step -> 0 at
t = 0.395).  With the floor at 0.25 h the run completes: plateau 63.8 of 64.  A lattice's first
column (r = dx/2 = 0.38 h at h = 1.3 dx) stays above the floor.  With summation density rho is
re-summed each evaluation, nothing runs away, and the larger floor costs accuracy: the RZ Sedov
blast's energy error rose from 1.3e-3 to 5.6e-2 with it, so summation keeps 0.05 h.
"""
import math

import numpy as np
from numba import njit, prange

from .kernels import SUPPORT

TWO_PI = 2.0 * math.pi
#: the radius used in 1/r and in mu = m/(2 pi r) is at least this fraction of h (m): with summation
#: density R_FLOOR_FRACTION, with continuity density R_FLOOR_FRACTION_CONTINUITY (module docstring)
R_FLOOR_FRACTION = 0.05
R_FLOOR_FRACTION_CONTINUITY = 0.25


def ghost_indices(x, h, axis=0):
    """Indices of the particles whose mirror image across the plane x[axis] = 0 some particle can reach.

    The neighbour search keeps a pair when its distance is below SUPPORT/2 (h_i + h_j);
    particle i and the mirror of j are r_i + r_j apart (r = x[:, axis] >= 0: the radius in RZ, y in
    a 3-D half domain), so j is needed exactly when
    r_j - (SUPPORT/2) h_j < max_i ((SUPPORT/2) h_i - r_i)."""
    half = 0.5 * SUPPORT
    r = x[:, axis]
    slack = float(np.max(half * h - r)) if r.size else 0.0
    return np.nonzero(r - half * h < slack)[0]


def mirror_positions(x, g, axis, out):
    """out[:n] = x, out[n:] = the mirror images of the particles g across x[axis] = 0 (m); returns out."""
    n = x.shape[0]
    out[:n] = x
    out[n:] = x[g]
    out[n:, axis] *= -1.0
    return out


@njit(cache=True, parallel=True)
def ring_factors(x, h, floor_fraction, out):
    """out = 2 pi max(|r|, floor_fraction h) (m)."""
    for i in prange(x.shape[0]):
        out[i] = TWO_PI * max(abs(x[i, 0]), floor_fraction * h[i])


@njit(cache=True, parallel=True)
def hoop_terms(x, v, rho, h, P, S, scale, drho_area, ring_grad, drho, dv, de, gradv, dh, floor_fraction):
    """Complete the pair loop's ring-form rates of the real particles (module docstring).

    x, v (N,2) (r, z) m and m/s; rho kg/m^3; P Pa; S (N,3,3) Pa with [2,2] = S_tt, or None;
    scale (N,) the momentum stress scale or None; drho_area (N,) and ring_grad (N,) from the
    pair loop.  Adds the hoop force to dv and its work to de, writes the continuity rate into
    drho, L_tt = v_r/r into gradv (N,3,3) when given, and the planar h rate into dh when given;
    r is floored at floor_fraction h."""
    for i in prange(x.shape[0]):
        r = max(x[i, 0], floor_fraction * h[i])
        vr = v[i, 0]
        rho_i = rho[i]
        sig_tt = -P[i]
        if S is not None:
            sig_tt += (1.0 if scale is None else scale[i]) * S[i, 2, 2]
        # G >= 0: a negative discrete 1/r (a compressed particle by the axis whose outer neighbours
        # are sparse) would turn the hoop stress into a pull towards the axis (module docstring)
        g = ring_grad[i]
        if g < 0.0 and vr < 0.0:
            g = 0.0
        a_g = sig_tt * g / rho_i
        dv[i, 0] -= a_g
        de[i] += a_g * vr
        d_rho = drho_area[i] - rho_i * vr / r
        drho[i] = d_rho
        if dh is not None:
            dh[i] = -0.5 * h[i] * drho_area[i] / rho_i
        if gradv is not None:
            gradv[i, 2, 2] = vr / r


@njit(cache=True, parallel=True)
def reflect_at_plane(x, v, axis, S=None):
    """Particles that ended a step at x[axis] < 0 are reflected back (x_a -> -x_a, v_a -> -v_a and, when S
    (N,3,3) is given, its components S_ab, S_ba (b != a, b < x.shape[1]) flipped: the mirror image's state)."""
    d = x.shape[1]
    for i in prange(x.shape[0]):
        if x[i, axis] < 0.0:
            x[i, axis] = -x[i, axis]
            v[i, axis] = -v[i, axis]
            if S is not None:
                for b in range(d):
                    if b != axis:
                        S[i, axis, b] = -S[i, axis, b]
                        S[i, b, axis] = -S[i, b, axis]


class MirrorExtension:
    """The real particles plus their mirror images across the plane x[axis] = 0, for one rate evaluation.

    RZ: axis 0 (r), dim 2, ``ring`` on (ring factors 2 pi |r|, area masses m / ring); a 3-D half domain
    (physics.symmetry = 'mirror_y'): axis 1 (y), dim 3, no ring (mu = m).  An image has its original's
    mass, scalars and diagonal stress; its position, velocity and the stress components S_ab, S_ba
    (b != a) change sign along the axis.  Buffers are kept between evaluations and regrown only when
    the ghost count grows."""

    def __init__(self, floor_fraction=R_FLOOR_FRACTION, axis=0, dim=2, ring=True):
        self.n_ext = -1
        self.floor_fraction = floor_fraction  # of h: the least radius in 2 pi r and 1/r (ring only)
        self.axis, self.dim, self.use_ring = int(axis), int(dim), bool(ring)

    def build(self, p, ghosts=None):
        """Positions, velocities, h and (area) masses of the extended set; returns self.

        ghosts: the indices of the mirrored particles (None: those some particle can reach now,
        `ghost_indices`; reused neighbour lists pass the set they were built with)."""
        n, d, a = p.n, self.dim, self.axis
        g = ghost_indices(p.x, p.h, a) if ghosts is None else ghosts
        self.g = g
        ne = n + g.size
        if ne > self.n_ext:
            cap = int(1.1 * ne) + 16
            self._x = np.empty((cap, d))
            self._v = np.empty((cap, d))
            self._h = np.empty(cap)
            self._mu = np.empty(cap)
            self._m = np.empty(cap)
            self._ring = np.empty(cap)
            self._drho_area = np.empty(cap)
            self._ring_grad = np.empty(cap)
            self._rho = np.empty(cap)
            self._e = np.empty(cap)
            self._mat = np.empty(cap, np.int64)
            self._visc_alpha = np.empty(cap)
            self._balsara = np.empty(cap)
            self._P = np.empty(cap)
            self._cs = np.empty(cap)
            self._scale = np.empty(cap)
            self._S = np.empty((cap, 3, 3))
            self._art = np.zeros((cap, 3, 3))
            self._drho = np.empty(cap)
            self._dv = np.empty((cap, d))
            self._de = np.empty(cap)
            self._mu_max = np.empty(cap)
            self._visc_c = np.empty(cap)
            self._gradv = np.zeros((cap, d, d))
            self._corr = np.zeros((cap, d, d))
            self.n_ext = cap
        self.ne = ne
        x = self.x = mirror_positions(p.x, g, a, self._x[:ne])
        self.v = mirror_positions(p.v, g, a, self._v[:ne])
        self.h = self._h[:ne]
        self.h[:n] = p.h
        self.h[n:] = p.h[g]
        self.m = self._m[:ne]
        self.m[:n] = p.m
        self.m[n:] = p.m[g]
        if self.use_ring:
            self.ring = self._ring[:ne]
            ring_factors(x, self.h, self.floor_fraction, self.ring)
            self.mu = self._mu[:ne]
            np.divide(self.m, self.ring, out=self.mu)
            self.drho_area = self._drho_area[:ne]
            self.ring_grad = self._ring_grad[:ne]
        else:  # cartesian images: the masses themselves, no ring outputs
            self.ring = self.drho_area = self.ring_grad = None
            self.mu = self.m
        self.drho = self._drho[:ne]
        self.dv = self._dv[:ne]
        self.de = self._de[:ne]
        self.mu_max = self._mu_max[:ne]
        self.visc_c = self._visc_c[:ne]
        self.gradv = self._gradv[:ne]
        self.corr = self._corr[:ne]
        self.rho = self._rho[:ne]
        return self

    def fill_state(self, p, P, cs, scale, conduction=False, balsara=None):
        """rho, P, cs, the stress scale, S (mirrored: S_ab, S_ba -> -S_ab, -S_ba for b != axis) and the
        viscosity switch's alpha (when the particles carry one) of the extended set, and e and the material
        with ``conduction`` (the artificial conductivity's inputs; else None)."""
        n, g = p.n, self.g
        self.rho[:n] = p.rho
        self.rho[n:] = p.rho[g]
        self.e = self.mat = None
        if conduction:
            self.e = self._e[:self.ne]
            self.e[:n] = p.e
            self.e[n:] = p.e[g]
            self.mat = self._mat[:self.ne]
            self.mat[:n] = p.mat
            self.mat[n:] = p.mat[g]
        self.visc_alpha = None
        if p.visc_alpha is not None:  # the viscosity switch's alpha (engine.viscosity)
            self.visc_alpha = self._visc_alpha[:self.ne]
            self.visc_alpha[:n] = p.visc_alpha
            self.visc_alpha[n:] = p.visc_alpha[g]
        self.balsara = None
        if balsara is not None:  # Balsara's shear limiter f_i (engine.viscosity): a scalar, mirrored as is
            self.balsara = self._balsara[:self.ne]
            self.balsara[:n] = balsara
            self.balsara[n:] = balsara[g]
        self.P = self._P[:self.ne]
        self.P[:n] = P
        self.P[n:] = P[g]
        self.cs = self._cs[:self.ne]
        self.cs[:n] = cs
        self.cs[n:] = cs[g]
        self.scale = None
        if scale is not None:
            self.scale = self._scale[:self.ne]
            self.scale[:n] = scale
            self.scale[n:] = scale[g]
        self.S = None
        if p.S is not None:
            S = self.S = self._S[:self.ne]
            S[:n] = p.S
            S[n:] = p.S[g]
            a = self.axis
            for b in range(self.dim):
                if b != a:
                    S[n:, a, b] *= -1.0
                    S[n:, b, a] *= -1.0
        return self

    def art_buffer(self):
        """The extended set's artificial-stress array (ne, 3, 3), filled by the caller."""
        return self._art[:self.ne]
