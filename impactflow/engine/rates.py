"""The SPH pair loop: continuity, momentum, energy and the velocity gradients.

Benz & Asphaug (1994) form (physics.md section 2), with sigma = -P I + S:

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

Optional arrays are ``None`` when the scene does not need them; numba prunes
those branches at compile time, so a hydro-only scene compiles and runs the
hydro-only loop (physics.md section 9).
"""
import math

import numpy as np
from numba import njit, prange

from .kernels import kernel_w_dw
from .neighbours import pair_r2


@njit(cache=True, parallel=True)
def pair_rates(dim, kernel, x, v, m, rho, h, P, cs, box, nbr_start, nbr_idx,
               av_alpha, av_beta, av_eta2,
               stress, grad_corr, art_stress, art_stress_n, art_stress_dp,
               drho, dv, de, mu_max, epsdot, rot):
    """Evaluate the pair sums for every particle.

    Reads x (N,d) m, v (N,d) m/s, m kg, rho kg/m^3, h m, P Pa, cs m/s, box (d,)
    periodic lengths (0 = open), the neighbour lists, and the optional
    ``stress`` (N,d,d) Pa: the deviatoric stress as it enters the momentum
    equation (already reduced by damage and divided by distention);
    ``grad_corr`` (N,d,d): the Randles & Libersky correction applied to the
    velocity gradient; ``art_stress`` (N,d,d) m^2/s^2 Pa-per-density^2: the
    Monaghan (2000) artificial stress R_i, used with f_ij = W(r)/W(dp).
    Writes drho kg/m^3/s, dv m/s^2, de J/kg/s (with ``stress``, including the
    stress work and the artificial stress's work, see the module docstring),
    mu_max m/s (the
    largest viscous mu_ij of each particle, for the Courant condition) and,
    when given, epsdot and rot (N,d,d) 1/s.
    """
    n = x.shape[0]
    for i in prange(n):
        rho_i = rho[i]
        p_rho2_i = P[i] / (rho_i * rho_i)
        drho_i = 0.0
        de_visc_i = 0.0
        de_art_i = 0.0
        de_stress_i = 0.0
        mu_max_i = 0.0
        acc = np.zeros(3)
        dxv = np.zeros(3)
        dvv = np.zeros(3)
        grad = np.zeros(3)
        gradv = np.zeros((3, 3))
        for q in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_idx[q]
            r2 = 0.0
            vdotx = 0.0
            for d in range(dim):
                dd = x[i, d] - x[j, d]
                if box[d] > 0.0:
                    dd -= box[d] * np.rint(dd / box[d])
                dxv[d] = dd
                dvv[d] = v[i, d] - v[j, d]
                r2 += dd * dd
                vdotx += dvv[d] * dd
            r = math.sqrt(r2)
            h_ij = 0.5 * (h[i] + h[j])
            w, dw = kernel_w_dw(kernel, dim, r, h_ij)
            if r > 0.0:
                f = dw / r
            else:
                f = 0.0
            for d in range(dim):
                grad[d] = f * dxv[d]
            m_j = m[j]
            rho_j = rho[j]
            vgrad = f * vdotx
            drho_i += m_j * vgrad
            # Monaghan & Gingold (1983) artificial viscosity
            pi_ij = 0.0
            if vdotx < 0.0:
                mu_ij = h_ij * vdotx / (r2 + av_eta2 * h_ij * h_ij)
                rho_ij = 0.5 * (rho_i + rho_j)
                c_ij = 0.5 * (cs[i] + cs[j])
                pi_ij = (-av_alpha * c_ij * mu_ij + av_beta * mu_ij * mu_ij) / rho_ij
                if -mu_ij > mu_max_i:
                    mu_max_i = -mu_ij
            de_visc_i += 0.5 * m_j * pi_ij * vgrad
            iso = p_rho2_i + P[j] / (rho_j * rho_j) + pi_ij
            for d in range(dim):
                acc[d] -= m_j * iso * grad[d]
            if stress is not None:
                rho2_i = rho_i * rho_i
                rho2_j = rho_j * rho_j
                fn = 0.0
                if art_stress is not None:
                    w0, _ = kernel_w_dw(kernel, dim, art_stress_dp, h_ij)
                    if w0 > 0.0:
                        fn = (w / w0) ** art_stress_n
                for a in range(dim):
                    s = 0.0
                    s_art = 0.0
                    s_i = 0.0
                    for b in range(dim):
                        sab = stress[i, a, b] / rho2_i + stress[j, a, b] / rho2_j
                        s_i += stress[i, a, b] * grad[b]
                        if art_stress is not None:
                            rab = fn * (art_stress[i, a, b] + art_stress[j, a, b])
                            sab += rab
                            s_art += rab * grad[b]
                        s += sab * grad[b]
                    acc[a] += m_j * s
                    # stress work (S_i/rho_i^2) : m_j (v_j - v_i) (x) grad W, the exact partner of
                    # the momentum term; and the artificial stress's work (antisymmetric pair sum)
                    de_stress_i -= m_j * dvv[a] * s_i / rho2_i
                    de_art_i -= 0.5 * m_j * dvv[a] * s_art
            if epsdot is not None:
                # velocity gradient dv^a/dx^b = sum_j (m_j/rho_j)(v_j^a - v_i^a) d_b W_ij
                vol_j = m_j / rho_j
                for a in range(dim):
                    for b in range(dim):
                        gradv[a, b] -= vol_j * dvv[a] * grad[b]
        drho[i] = drho_i
        de[i] = p_rho2_i * drho_i + de_visc_i + de_art_i + de_stress_i
        mu_max[i] = mu_max_i
        for d in range(dim):
            dv[i, d] = acc[d]
        if epsdot is not None:
            if grad_corr is not None:
                # Randles & Libersky: grad v <- (grad v) L_i
                tmp = np.zeros((3, 3))
                for a in range(dim):
                    for b in range(dim):
                        s = 0.0
                        for c in range(dim):
                            s += gradv[a, c] * grad_corr[i, c, b]
                        tmp[a, b] = s
                for a in range(dim):
                    for b in range(dim):
                        gradv[a, b] = tmp[a, b]
            for a in range(dim):
                for b in range(dim):
                    epsdot[i, a, b] = 0.5 * (gradv[a, b] + gradv[b, a])
                    rot[i, a, b] = 0.5 * (gradv[a, b] - gradv[b, a])


@njit(cache=True, parallel=True)
def gradient_correction(dim, kernel, x, m, rho, h, box, nbr_start, nbr_idx, out):
    """Randles & Libersky (1996) linear correction L_i = (sum_j V_j (x_j - x_i) (x) grad_i W_ij)^-1.

    Writes out (N,d,d); falls back to the identity where the moment matrix is
    singular (isolated particles, free surfaces with few neighbours).
    """
    n = x.shape[0]
    for i in prange(n):
        M = np.zeros((dim, dim))
        for q in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_idx[q]
            r2 = 0.0
            dxv = np.zeros(3)
            for d in range(dim):
                dd = x[i, d] - x[j, d]
                if box[d] > 0.0:
                    dd -= box[d] * np.rint(dd / box[d])
                dxv[d] = dd
                r2 += dd * dd
            r = math.sqrt(r2)
            _, dw = kernel_w_dw(kernel, dim, r, 0.5 * (h[i] + h[j]))
            if r > 0.0:
                vol = m[j] / rho[j]
                for a in range(dim):
                    for b in range(dim):
                        M[a, b] -= vol * dxv[a] * (dw / r) * dxv[b]
        det = np.linalg.det(M)
        if abs(det) > 1e-6:
            Minv = np.linalg.inv(M)
            for a in range(dim):
                for b in range(dim):
                    out[i, a, b] = Minv[a, b]
        else:
            for a in range(dim):
                for b in range(dim):
                    out[i, a, b] = 1.0 if a == b else 0.0


@njit(cache=True, parallel=True)
def summation_density(dim, kernel, x, m, h, box, nbr_start, nbr_idx, out):
    """rho_i = m_i W(0, h_i) + sum_j m_j W(r_ij, h_ij) (kg/m^3), into out.

    Used to start a run from densities consistent with the particle
    distribution: the continuity equation then tracks this estimate's
    changes, so a sharp initial jump (a shock tube's interface) does not
    leave particles whose density and its rate disagree.
    """
    n = x.shape[0]
    for i in prange(n):
        w0, _ = kernel_w_dw(kernel, dim, 0.0, h[i])
        s = m[i] * w0
        for q in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_idx[q]
            r2 = pair_r2(x, i, j, box, dim)
            w, _ = kernel_w_dw(kernel, dim, math.sqrt(r2), 0.5 * (h[i] + h[j]))
            s += m[j] * w
        out[i] = s
