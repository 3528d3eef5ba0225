"""The SPH pair loop: continuity, momentum, energy and the velocity gradients.

Benz & Asphaug (1994) form (docs/physics.md section 2), with sigma = -P I + S:

  d rho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij
  d v_i/dt   = sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2 - Pi_ij I
                          + R_ij f_ij^n) . grad_i W_ij
  d e_i/dt   = (P_i/rho_i^2) sum_j m_j (v_i - v_j) . grad_i W_ij
               + 1/2 sum_j m_j Pi_ij (v_i - v_j) . grad_i W_ij
               - 1/2 sum_j m_j f_ij^n (v_i - v_j) . R_ij . grad_i W_ij
               + (S_i / rho_i^2) : sum_j m_j (v_j - v_i) (x) grad_i W_ij   (with strength)

R_ij = R_i + R_j is the Monaghan (2000) artificial stress with
f_ij = W(r_ij)/W(dp); its energy term is the work of its force, with the
opposite sign, so kinetic + internal energy is conserved with it as without.

The stress work is S_i : epsdot_i / rho_i with the uncorrected velocity
gradient weighted m_j/rho_i (not m_j/rho_j): that pair sum is exactly the
work of the momentum equation's S_i/rho_i^2 + S_j/rho_j^2 term, so total
energy is conserved to round-off; the Randles & Libersky correction (when
on) is applied only to the strain and rotation rates that drive Hooke's law.

W_ij = W(r_ij, h_ij), h_ij = (h_i + h_j)/2. Pi_ij is the Monaghan & Gingold
(1983) artificial viscosity. The loop is a gather over each particle's
neighbour list (no atomics); every pair term is evaluated from both sides
with exactly antisymmetric arithmetic, so linear momentum is conserved to
round-off.

The pair loop's scalar physics switches travel as one small record, `PairPhysics` (build it with
`pair_physics`, which fixes the field types, so that every scene reuses the one compiled loop); the
particle state, the neighbour lists and the outputs as three tuples.  Optional arrays are keyword
arguments, ``None`` when the scene does not need them; numba prunes those branches at compile time, so
a hydro-only scene compiles and runs the hydro-only loop (docs/physics.md section 9).
"""
import math
from collections import namedtuple

import numpy as np
from numba import njit, prange

from .kernels import kernel_w_dw
from .neighbours import SUPPORT2, pair_r2


@njit(cache=True, inline="always")
def _vec3(a, i, dim):
    """Row i of an (N, dim) array as three scalars (zeros for the unused axes)."""
    a1 = a[i, 1] if dim > 1 else 0.0
    a2 = a[i, 2] if dim > 2 else 0.0
    return a[i, 0], a1, a2


@njit(cache=True, inline="always")
def _ten3(t, i, dim, scale):
    """scale x t[i] of an (N, dim, dim) array as nine scalars, row by row (zeros outside dim)."""
    t01 = t02 = t10 = t11 = t12 = t20 = t21 = t22 = 0.0
    t00 = t[i, 0, 0] * scale
    if dim > 1:
        t01 = t[i, 0, 1] * scale
        t10 = t[i, 1, 0] * scale
        t11 = t[i, 1, 1] * scale
    if dim > 2:
        t02 = t[i, 0, 2] * scale
        t12 = t[i, 1, 2] * scale
        t20 = t[i, 2, 0] * scale
        t21 = t[i, 2, 1] * scale
        t22 = t[i, 2, 2] * scale
    return t00, t01, t02, t10, t11, t12, t20, t21, t22


@njit(cache=True, inline="always")
def _min_image(dd, length):
    if length > 0.0:
        dd -= length * np.rint(dd / length)
    return dd


#: The pair loop's scalar switches: dim (1-3), kernel (engine.kernels.KERNEL_NAMES), the Monaghan & Gingold
#: viscosity's av_alpha and av_beta and its eta^2 (av_eta2, -), the artificial stress's exponent n
#: (art_stress_n, -) and its reference spacing dp (art_stress_dp, m), and the artificial conductivity's
#: alpha_u (cond_alpha, -; 0: off)
PairPhysics = namedtuple("PairPhysics", ["dim", "kernel", "av_alpha", "av_beta", "av_eta2", "art_stress_n",
                                         "art_stress_dp", "cond_alpha"])


def pair_physics(dim, kernel, av_alpha, av_beta, av_eta2, art_stress_n=0.0, art_stress_dp=0.0, cond_alpha=0.0):
    """The `PairPhysics` record with fixed field types (two ints, six floats): one compiled loop for all."""
    return PairPhysics(int(dim), int(kernel), float(av_alpha), float(av_beta), float(av_eta2),
                       float(art_stress_n), float(art_stress_dp), float(cond_alpha))


@njit(cache=True, parallel=True)
def pair_rates(sw, state, lists, out, stress=None, stress_scale=None, grad_corr=None, art_stress=None,
               gradv=None, ring=None, ring_grad=None, drho_area=None, energy=None, mat=None, omega=None,
               visc_alpha=None, balsara=None, visc_c=None):
    """Evaluate the pair sums for every particle.

    ``sw``: the `PairPhysics` record.  ``state`` = (x, v, m, rho, h, P, cs): x (N,d) m, v (N,d) m/s,
    m kg, rho kg/m^3, h m, P Pa, cs m/s.  ``lists`` = (box, nbr_start, nbr_idx, visit): box (d,)
    periodic lengths (0 = open), the neighbour lists and the visiting order.  ``out`` = (drho, dv, de,
    mu_max), written.  And the optional
    ``stress`` (N,d,d) Pa, the deviatoric stress S, with ``stress_scale`` (N,):
    the momentum equation sees stress_scale S ((1 - D)/alpha, damage and
    distention; None = 1);
    ``grad_corr`` (N,d,d): the Randles & Libersky correction applied to the
    velocity gradient; ``art_stress`` (N,d,d) m^2/s^2 Pa-per-density^2: the
    Monaghan (2000) artificial stress R_i, used with f_ij = W(r)/W(dp).
    Writes drho kg/m^3/s, dv m/s^2, de J/kg/s (with ``stress``, including the
    stress work and the artificial stress's work, see the module docstring),
    mu_max m/s (the largest viscous mu_ij of each particle, for the Courant
    condition) and, when given, the velocity gradient gradv (N,d,d) 1/s,
    gradv[i, a, b] = dv^a/dx^b (gradient-corrected when grad_corr is given).

    Particles are visited in the order ``visit`` (the neighbour search's cell
    order): consecutive particles then share most neighbours, whose data stay
    in cache whatever the particles' index order.  Only the particles in
    ``visit`` are written: the mirror images of `engine.axis` are neighbours
    only, and their visit order leaves them out.

    Vectors and tensors are held in scalar locals (three and nine components,
    zeros outside dim): no allocation per particle or per pair.

    Axisymmetric runs (`engine.axis`) pass ``ring`` (N,) = 2 pi r (m) with ring masses m: every
    pair term then uses m_j / ring_ij, ring_ij = (ring_i + ring_j)/2 (the conservative mean-ring
    form of `engine.axis`), drho is that form's sum (the energy equation's partner), and two
    more outputs are written: ``drho_area`` (N,), the planar divergence sum with the area
    masses m_j/ring_j (the continuity equation's planar part), and ``ring_grad`` (N,),
    sum_j 2 m_j/(rho_j ring_ij) dW/dr_i (1/r away from the axis; it also carries the pair
    sum's zeroth-moment error, so that the hoop force it builds cancels the pair sum's radial
    force exactly for a uniform state); the velocity gradient uses the areas m_j/(rho_j ring_j).

    Artificial conductivity (Price 2008, J. Comput. Phys. 227, 10040, eq. 28), when ``energy``
    (N,) J/kg, ``mat`` (N,) and ``cond_alpha`` > 0 are given: de_i/dt gains
    sum_j alpha_u m_j v_sig (e_i - e_j) / rho_ij dW/dr (dW/dr <= 0: heat flows from hot to
    cold) with the pressure-based signal speed v_sig = sqrt(|P_i - P_j| / rho_ij), rho_ij the
    mean density.  The pair sum is antisymmetric, so the total energy is unchanged.  Only pairs
    of one material conduct: across an interface (iron on basalt) e differs by the materials'
    energy scales at equal pressure, and heat flow there would move the contact.

    Grad-h SPH (Springel & Hernquist 2002; Price 2012, J. Comput. Phys. 231, 759, eqs. 34-37),
    when ``omega`` (N,) is given (h and rho from `engine.gradh`, hydro only): the pressure force
    uses each side's own kernel, -sum_j m_j (P_i/(Omega_i rho_i^2) grad W(h_i)
    + P_j/(Omega_j rho_j^2) grad W(h_j)), drho is the time derivative of the summation density,
    (1/Omega_i) sum_j m_j v_ij . grad W(h_i), and de = P_i/rho_i^2 drho (so energy stays exactly
    conserved); viscosity and conductivity use the mean of the two kernel gradients.

    Viscosity switch (Morris & Monaghan 1997, `engine.viscosity`), when ``visc_alpha`` (N,) is
    given: Pi_ij uses alpha_ij = (alpha_i + alpha_j)/2 and beta_ij = av_beta alpha_ij/av_alpha;
    ``balsara`` (N,) multiplies Pi_ij by (f_i + f_j)/2 (Balsara 1995 shear limiter).  ``visc_c`` (N,),
    when given, is written with the largest linear-viscosity speed alpha_ij f_ij c_ij (m/s) over each
    particle's approaching pairs, the effective alpha_AV c of the Courant criterion
    (`stepping.hydro_timesteps`; 0 where no pair approaches).
    """
    dim, kernel = sw.dim, sw.kernel
    av_alpha, av_beta, av_eta2 = sw.av_alpha, sw.av_beta, sw.av_eta2
    art_stress_n, art_stress_dp, cond_alpha = sw.art_stress_n, sw.art_stress_dp, sw.cond_alpha
    x, v, m, rho, h, P, cs = state
    box, nbr_start, nbr_idx, visit = lists
    drho, dv, de, mu_max = out
    n = visit.shape[0]  # the particles visited (a subset: the others' outputs are left as they are)
    b0 = box[0]
    b1 = box[1] if dim > 1 else 0.0
    b2 = box[2] if dim > 2 else 0.0
    periodic = b0 > 0.0 or b1 > 0.0 or b2 > 0.0
    conduct = energy is not None and cond_alpha > 0.0
    for k in prange(n):
        i = visit[k]
        rho_i = rho[i]
        h_i = h[i]
        cs_i = cs[i]
        ring_i = 1.0 if ring is None else ring[i]
        p_rho2_i = P[i] / (rho_i * rho_i)
        # the pressure force's P_i/rho_i^2 (with grad-h: over Omega_i; the energy keeps p_rho2_i)
        force_i = p_rho2_i if omega is None else p_rho2_i / omega[i]
        av_a_i = av_alpha if visc_alpha is None else visc_alpha[i]
        bal_i = 1.0 if balsara is None else balsara[i]
        drho_area_i = 0.0
        ring_grad_i = 0.0
        ring_zero_i = 0.0
        xi0, xi1, xi2 = _vec3(x, i, dim)
        vi0, vi1, vi2 = _vec3(v, i, dim)
        drho_i = 0.0
        de_visc_i = 0.0
        de_art_i = 0.0
        de_stress_i = 0.0
        de_cond_i = 0.0
        mu_max_i = 0.0
        visc_c_i = 0.0
        acc0 = acc1 = acc2 = 0.0
        # velocity gradient dv^a/dx^b, row a
        g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
        # S_i / rho_i^2 and the artificial stress R_i
        s00 = s01 = s02 = s10 = s11 = s12 = s20 = s21 = s22 = 0.0
        r00 = r01 = r02 = r10 = r11 = r12 = r20 = r21 = r22 = 0.0
        if stress is not None:
            sc_i = 1.0 if stress_scale is None else stress_scale[i]
            s00, s01, s02, s10, s11, s12, s20, s21, s22 = _ten3(stress, i, dim, sc_i / (rho_i * rho_i))
            if art_stress is not None:
                r00, r01, r02, r10, r11, r12, r20, r21, r22 = _ten3(art_stress, i, dim, 1.0)
        for q in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_idx[q]
            xj0, xj1, xj2 = _vec3(x, j, dim)
            dx0 = xi0 - xj0
            dx1 = xi1 - xj1
            dx2 = xi2 - xj2
            if periodic:
                dx0 = _min_image(dx0, b0)
                dx1 = _min_image(dx1, b1)
                dx2 = _min_image(dx2, b2)
            r2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
            h_ij = 0.5 * (h_i + h[j])
            if omega is None and r2 >= SUPPORT2 * h_ij * h_ij:
                # a pair of the Verlet skin (engine.neighbours.VerletReference), beyond the support: no
                # kernel term, and it must not enter mu_max (the Courant criterion) either
                continue
            vj0, vj1, vj2 = _vec3(v, j, dim)
            dv0 = vi0 - vj0
            dv1 = vi1 - vj1
            dv2 = vi2 - vj2
            vdotx = dv0 * dx0 + dv1 * dx1 + dv2 * dx2
            r = math.sqrt(r2)
            if omega is None:
                w, dw = kernel_w_dw(kernel, dim, r, h_ij)
                f = dw / r if r > 0.0 else 0.0
                f_i = f
                f_j = f
            else:
                # grad-h: each side's own kernel; the mean gradient for viscosity and conduction
                _, dw_i = kernel_w_dw(kernel, dim, r, h_i)
                _, dw_j = kernel_w_dw(kernel, dim, r, h[j])
                dw = 0.5 * (dw_i + dw_j)
                w = 0.0
                f_i = dw_i / r if r > 0.0 else 0.0
                f_j = dw_j / r if r > 0.0 else 0.0
                f = 0.5 * (f_i + f_j)
            gr0 = f * dx0
            gr1 = f * dx1
            gr2 = f * dx2
            m_j = m[j]
            rho_j = rho[j]
            ring_j = 1.0
            if ring is not None:
                # the ring form: the pair's mass per radian-metre, m_j over the mean ring 2 pi r_ij
                ring_j = ring[j]
                m_j = m[j] / (0.5 * (ring_i + ring_j))
                drho_area_i += (m[j] / ring_j) * f * vdotx
                # the ring part, and the planar zeroth moment (area masses m_j/ring_j) apart
                ring_grad_i += 2.0 * ((m_j - m[j] / ring_j) / rho_j) * gr0
                ring_zero_i += 2.0 * (m[j] / (ring_j * rho_j)) * gr0
            vgrad = f * vdotx
            drho_i += m_j * (vgrad if omega is None else f_i * vdotx)
            # Monaghan & Gingold (1983) artificial viscosity
            pi_ij = 0.0
            if vdotx < 0.0:
                mu_ij = h_ij * vdotx / (r2 + av_eta2 * h_ij * h_ij)
                rho_ij = 0.5 * (rho_i + rho_j)
                c_ij = 0.5 * (cs_i + cs[j])
                if visc_alpha is None:
                    a_ij = av_alpha
                    pi_ij = (-av_alpha * c_ij * mu_ij + av_beta * mu_ij * mu_ij) / rho_ij
                else:
                    a_ij = 0.5 * (av_a_i + visc_alpha[j])
                    pi_ij = a_ij * (-c_ij * mu_ij + (av_beta / av_alpha) * mu_ij * mu_ij) / rho_ij
                if balsara is not None:
                    bal_ij = 0.5 * (bal_i + balsara[j])
                    pi_ij *= bal_ij
                    a_ij *= bal_ij
                if -mu_ij > mu_max_i:
                    mu_max_i = -mu_ij
                if a_ij * c_ij > visc_c_i:
                    visc_c_i = a_ij * c_ij
            de_visc_i += 0.5 * m_j * pi_ij * vgrad
            if conduct:
                if mat[i] == mat[j]:
                    rho_c = 0.5 * (rho_i + rho_j)
                    vsig_u = math.sqrt(abs(P[i] - P[j]) / rho_c)
                    de_cond_i += cond_alpha * m_j * vsig_u * (energy[i] - energy[j]) / rho_c * dw
            if omega is None:
                iso = m_j * (p_rho2_i + P[j] / (rho_j * rho_j) + pi_ij)
                acc0 -= iso * gr0
                acc1 -= iso * gr1
                acc2 -= iso * gr2
            else:
                # m_j (P_i/(Omega_i rho_i^2) f_i + P_j/(Omega_j rho_j^2) f_j + Pi_ij f) dx
                iso = m_j * (force_i * f_i + P[j] / (rho_j * rho_j * omega[j]) * f_j + pi_ij * f)
                acc0 -= iso * dx0
                acc1 -= iso * dx1
                acc2 -= iso * dx2
            if stress is not None:
                sc_j = 1.0 if stress_scale is None else stress_scale[j]
                t00, t01, t02, t10, t11, t12, t20, t21, t22 = _ten3(stress, j, dim, sc_j / (rho_j * rho_j))
                # (S_i/rho_i^2 + S_j/rho_j^2) . grad W
                a0 = (s00 + t00) * gr0 + (s01 + t01) * gr1 + (s02 + t02) * gr2
                a1 = (s10 + t10) * gr0 + (s11 + t11) * gr1 + (s12 + t12) * gr2
                a2 = (s20 + t20) * gr0 + (s21 + t21) * gr1 + (s22 + t22) * gr2
                if art_stress is not None:
                    w0, _ = kernel_w_dw(kernel, dim, art_stress_dp, h_ij)
                    fn = (w / w0) ** art_stress_n if w0 > 0.0 else 0.0
                    u00, u01, u02, u10, u11, u12, u20, u21, u22 = _ten3(art_stress, j, dim, 1.0)
                    ar0 = fn * ((r00 + u00) * gr0 + (r01 + u01) * gr1 + (r02 + u02) * gr2)
                    ar1 = fn * ((r10 + u10) * gr0 + (r11 + u11) * gr1 + (r12 + u12) * gr2)
                    ar2 = fn * ((r20 + u20) * gr0 + (r21 + u21) * gr1 + (r22 + u22) * gr2)
                    a0 += ar0
                    a1 += ar1
                    a2 += ar2
                    # the artificial stress's work (antisymmetric pair sum)
                    de_art_i -= 0.5 * m_j * (dv0 * ar0 + dv1 * ar1 + dv2 * ar2)
                acc0 += m_j * a0
                acc1 += m_j * a1
                acc2 += m_j * a2
                # stress work (S_i/rho_i^2) : m_j (v_j - v_i) (x) grad W, the exact partner
                # of the momentum term
                si0 = s00 * gr0 + s01 * gr1 + s02 * gr2
                si1 = s10 * gr0 + s11 * gr1 + s12 * gr2
                si2 = s20 * gr0 + s21 * gr1 + s22 * gr2
                de_stress_i -= m_j * (dv0 * si0 + dv1 * si1 + dv2 * si2)
            if gradv is not None:
                # velocity gradient dv^a/dx^b = sum_j (m_j/rho_j)(v_j^a - v_i^a) d_b W_ij
                vol_j = m[j] / (rho_j * ring_j)
                c0 = vol_j * dv0
                c1 = vol_j * dv1
                c2 = vol_j * dv2
                g00 -= c0 * gr0
                g01 -= c0 * gr1
                g02 -= c0 * gr2
                g10 -= c1 * gr0
                g11 -= c1 * gr1
                g12 -= c1 * gr2
                g20 -= c2 * gr0
                g21 -= c2 * gr1
                g22 -= c2 * gr2
        if omega is not None:
            drho_i /= omega[i]
        drho[i] = drho_i
        if ring is not None:
            drho_area[i] = drho_area_i
            # the zeroth moment cancels the pair sum's own radial error where the axis's mirror
            # images complete the kernel (r <= h); from 2 h out it is left to the pair sum, where
            # at a free surface it is the surface's traction (engine.axis)
            w_axis = min(1.0, max(0.0, 3.0 - xi0 / h_i))
            ring_grad[i] = ring_grad_i + w_axis * ring_zero_i
        de[i] = p_rho2_i * drho_i + de_visc_i + de_art_i + de_stress_i + de_cond_i
        mu_max[i] = mu_max_i
        if visc_c is not None:
            visc_c[i] = visc_c_i
        dv[i, 0] = acc0
        if dim > 1:
            dv[i, 1] = acc1
        if dim > 2:
            dv[i, 2] = acc2
        if gradv is not None:
            if grad_corr is not None:
                # Randles & Libersky: grad v <- (grad v) L_i
                l00, l01, l02, l10, l11, l12, l20, l21, l22 = _ten3(grad_corr, i, dim, 1.0)
                g00, g01, g02 = (g00 * l00 + g01 * l10 + g02 * l20, g00 * l01 + g01 * l11 + g02 * l21,
                                 g00 * l02 + g01 * l12 + g02 * l22)
                g10, g11, g12 = (g10 * l00 + g11 * l10 + g12 * l20, g10 * l01 + g11 * l11 + g12 * l21,
                                 g10 * l02 + g11 * l12 + g12 * l22)
                g20, g21, g22 = (g20 * l00 + g21 * l10 + g22 * l20, g20 * l01 + g21 * l11 + g22 * l21,
                                 g20 * l02 + g21 * l12 + g22 * l22)
            _store_tensor(gradv, i, dim, g00, g01, g02, g10, g11, g12, g20, g21, g22)


@njit(cache=True, inline="always")
def _store_tensor(t, i, dim, t00, t01, t02, t10, t11, t12, t20, t21, t22):
    """Nine scalars (row by row) into t[i] (the dim x dim block)."""
    t[i, 0, 0] = t00
    if dim > 1:
        t[i, 0, 1] = t01
        t[i, 1, 0] = t10
        t[i, 1, 1] = t11
    if dim > 2:
        t[i, 0, 2] = t02
        t[i, 1, 2] = t12
        t[i, 2, 0] = t20
        t[i, 2, 1] = t21
        t[i, 2, 2] = t22


@njit(cache=True, parallel=True)
def gradient_correction(dim, kernel, x, m, rho, h, box, nbr_start, nbr_idx, out, visit):
    """Randles & Libersky (1996) linear correction L_i = (sum_j V_j (x_j - x_i) (x) grad_i W_ij)^-1.

    Writes out (N,d,d); falls back to the identity where the moment matrix is
    singular (isolated particles, free surfaces with few neighbours).
    """
    n = visit.shape[0]  # the particles visited (a subset: the others' outputs are left as they are)
    b0 = box[0]
    b1 = box[1] if dim > 1 else 0.0
    b2 = box[2] if dim > 2 else 0.0
    for k in prange(n):
        i = visit[k]  # cell order, see pair_rates
        xi0, xi1, xi2 = _vec3(x, i, dim)
        h_i = h[i]
        m00 = m01 = m02 = m10 = m11 = m12 = m20 = m21 = m22 = 0.0
        for q in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_idx[q]
            xj0, xj1, xj2 = _vec3(x, j, dim)
            d0 = _min_image(xi0 - xj0, b0)
            d1 = _min_image(xi1 - xj1, b1)
            d2 = _min_image(xi2 - xj2, b2)
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            _, dw = kernel_w_dw(kernel, dim, r, 0.5 * (h_i + h[j]))
            if r > 0.0:
                c = (m[j] / rho[j]) * (dw / r)
                m00 -= c * d0 * d0
                m01 -= c * d0 * d1
                m02 -= c * d0 * d2
                m10 -= c * d1 * d0
                m11 -= c * d1 * d1
                m12 -= c * d1 * d2
                m20 -= c * d2 * d0
                m21 -= c * d2 * d1
                m22 -= c * d2 * d2
        if dim == 1:
            det = m00
        elif dim == 2:
            det = m00 * m11 - m01 * m10
        else:
            det = (m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20)
                   + m02 * (m10 * m21 - m11 * m20))
        for a in range(dim):
            for b in range(dim):
                out[i, a, b] = 1.0 if a == b else 0.0
        if not abs(det) > 1e-6:  # singular (or NaN): the identity
            continue
        if dim == 1:
            out[i, 0, 0] = 1.0 / m00
        elif dim == 2:
            out[i, 0, 0] = m11 / det
            out[i, 0, 1] = -m01 / det
            out[i, 1, 0] = -m10 / det
            out[i, 1, 1] = m00 / det
        else:
            out[i, 0, 0] = (m11 * m22 - m12 * m21) / det
            out[i, 0, 1] = (m02 * m21 - m01 * m22) / det
            out[i, 0, 2] = (m01 * m12 - m02 * m11) / det
            out[i, 1, 0] = (m12 * m20 - m10 * m22) / det
            out[i, 1, 1] = (m00 * m22 - m02 * m20) / det
            out[i, 1, 2] = (m02 * m10 - m00 * m12) / det
            out[i, 2, 0] = (m10 * m21 - m11 * m20) / det
            out[i, 2, 1] = (m01 * m20 - m00 * m21) / det
            out[i, 2, 2] = (m00 * m11 - m01 * m10) / det


@njit(cache=True, parallel=True)
def summation_density(dim, kernel, x, m, h, box, nbr_start, nbr_idx, out, visit):
    """rho_i = m_i W(0, h_i) + sum_j m_j W(r_ij, h_ij) (kg/m^3), into out.

    Used to start a run from densities consistent with the particle
    distribution: the continuity equation then tracks this estimate's
    changes, so a sharp initial jump (a shock tube's interface) does not
    leave particles whose density and its rate disagree.
    """
    n = visit.shape[0]  # the particles visited (a subset: the others' outputs are left as they are)
    for k in prange(n):
        i = visit[k]  # cell order, see pair_rates
        w0, _ = kernel_w_dw(kernel, dim, 0.0, h[i])
        s = m[i] * w0
        for q in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_idx[q]
            r2 = pair_r2(x, i, j, box, dim)
            w, _ = kernel_w_dw(kernel, dim, math.sqrt(r2), 0.5 * (h[i] + h[j]))
            s += m[j] * w
        out[i] = s
