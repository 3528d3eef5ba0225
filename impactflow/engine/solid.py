"""Per-particle solid-mechanics steps around the pair loop (strength and fracture).

Composes the pure kernels of `impactflow.physics.strength` and `impactflow.physics.fracture`:

- `momentum_stress_scale`: the factor of the deviatoric stress as it enters
  the momentum equation, (1 - D) S / alpha (damage relieves it, Benz & Asphaug 1995;
  porous material carries S/alpha, reference eq 3.13);
- `artificial_stress`: Monaghan (2000) / Gray, Monaghan & Swift (2001) R_i
  from the principal stresses in tension, -eps sigma'_a / rho^2;
- `solid_rates`: dS/dt (Hooke + Jaumann, times the porous factor f of eq
  3.12), the active-flaw count and d D^(1/3)/dt (tensile, plus the
  compaction rate of corrected eq 3.16 for porous material, eq 3.17), and
  the stress and damage dt criteria;
- `solid_project`: radial return onto the material's yield surface (von
  Mises, or the pressure- and damage-dependent Collins et al. 2004 surface),
  with melt softening, and the damage cap, after each update.

Porous material: S is the matrix deviatoric stress (yield is that of the
matrix); see `impactflow.engine.porous`.

Per-material arrays (index = material id): shear modulus mu (Pa), bulk
modulus K (Pa), yield stress Y0 (Pa), melt energy (J/kg, inf = none).
"""
import math

import numpy as np
from numba import njit, prange

from ..physics import fracture, porosity, strength
from ..physics.strength import STRENGTH_COLLINS
from .porous import cap_total_damage
from .stepping import CRIT_DAMAGE, CRIT_STRESS, TENSION_DENSITY_LIMIT, limit_dt

# X_min of the state-variable dt criteria (Benz & Asphaug 1995): the yield
# stress for S (S may change by about C Y per step: with X_min = 1e-2 Y the
# criterion held hypervelocity impacts to 1e-3 of the Courant step while
# radial return capped S anyway), and of D^(1/3) for damage. Fully damaged
# von Mises particles carry no stress and do not limit the step through S; fully damaged
# Collins rock keeps its frictional strength Y_d and does.
STRESS_FLOOR_FRACTION = 1.0
# particles on the yield surface (sqrt(3 J2) >= this fraction of Y) limit the step by the part of
# dS the radial return keeps (`strength.plastic_stress_rate_norm`: dS less its outward part along
# S), not by |dS|: the return bounds the outward part anyway, and the full |dS| of the fast, hot,
# fractured ejecta held 3-D impacts to ~1e-2 of Courant.  (Until 2026-12-17 plastic particles
# were exempt from the criterion altogether: nothing bounded the rotation of S on the surface.)
PLASTIC_FRACTION = 0.99
DAMAGE_FLOOR = 0.1
# The Collins et al. (2004) strength Y(P, D) bounds sqrt(J2), as miluphcuda uses it (plasticity.cu,
# COLLINS_PRESSURE_DEPENDENT_YIELD_STRENGTH: "drucker prager like -> compare to sqrt(J2)"); the
# material library's Collins sets come from miluphcuda's and iSALE-style inputs (basalt, granite,
# Raducan et al. 2019's rubble).  iSALE's own source was not read here.  The engine's single radial return bounds sqrt(3 J2) (the von Mises
# form, docs/physics.md section 6), so a Collins material's yield enters it as sqrt(3) Y.  Until
# 2026-12-17 it entered as Y: every Collins material was sqrt(3) too weak in shear against the
# codes its parameters come from.
COLLINS_TO_VON_MISES = math.sqrt(3.0)

#: a solid whose matrix density has fallen below this fraction of rho0 has come apart: no deviatoric stress
#: (`came_apart`), as no tension below the same fraction (engine.stepping.TENSION_DENSITY_LIMIT)
STRENGTH_DENSITY_LIMIT = TENSION_DENSITY_LIMIT


@njit(cache=True, inline="always")
def damage_removed_stress(kind, D13, i):
    """True when particle i is fully damaged (D13 (N,) D^(1/3), or None) in a model whose damage
    relieves S (von Mises): it carries no deviator.  Fully damaged Collins rock keeps Y_d."""
    return D13 is not None and D13[i] >= 1.0 and kind != STRENGTH_COLLINS


@njit(cache=True, inline="always")
def material_yield(kind, Y0, row, e_melt, e, P, D):
    """The melt-softened yield stress [Pa] on sqrt(3 J2) of one particle: von Mises Y0 (1 - e/e_melt),
    or sqrt(3) x the Collins et al. (2004) surface Y(P, D) (1 - e/e_melt), which bounds sqrt(J2)
    (COLLINS_TO_VON_MISES), at matrix pressure P [Pa] and damage D."""
    if kind == STRENGTH_COLLINS:
        return COLLINS_TO_VON_MISES * strength.yield_stress(strength.collins_yield(P, D, row), e, e_melt)
    return strength.yield_stress(Y0, e, e_melt)


@njit(cache=True, parallel=True)
def momentum_stress_scale(D13, alpha, out, mat, damage_relieves_stress):
    """out = (1 - D) / alpha: the factor that turns S into the stress of the momentum
    equation, (1 - D) S / alpha; D = 0 without a damage field, alpha = 1 without porosity.
    Materials whose damage acts through the yield surface (damage_relieves_stress[k] = 0,
    the Collins model) get 1/alpha: their S is already bounded by the damaged strength.
    A scalar per particle (the pair loop scales S_j itself) instead of a second tensor."""
    for i in prange(out.shape[0]):
        f = 1.0
        if D13 is not None and damage_relieves_stress[mat[i]] != 0:
            f = strength.damage_strength_factor(D13[i] * D13[i] * D13[i])
        if alpha is not None:
            f /= alpha[i]
        out[i] = f


@njit(cache=True, parallel=True)
def artificial_stress(P, S, scale, rho, eps, out):
    """Monaghan (2000) artificial stress R_i (N,d,d), Pa / (kg/m^3)^2.

    Principal stresses sigma'_a of sigma = -P I + scale S (stored block; scale
    per particle from `momentum_stress_scale`, None = 1); where
    sigma'_a > 0 (tension), R'_a = -eps sigma'_a / rho^2, else 0; R rotated back.
    In 1-D and 2-D the eigen-decomposition is in closed form (a LAPACK call
    per particle costs more than the pair loop at these sizes); 3-D uses eigh.
    """
    n, d, _ = S.shape
    for i in prange(n):
        c = -eps / (rho[i] * rho[i])
        f = 1.0 if scale is None else scale[i]
        if d == 1:
            s = f * S[i, 0, 0] - P[i]
            out[i, 0, 0] = c * s if s > 0.0 else 0.0
        elif d == 2:
            sxx = f * S[i, 0, 0] - P[i]
            syy = f * S[i, 1, 1] - P[i]
            sxy = 0.5 * f * (S[i, 0, 1] + S[i, 1, 0])
            mean = 0.5 * (sxx + syy)
            half = 0.5 * (sxx - syy)
            rad = math.sqrt(half * half + sxy * sxy)
            w1 = mean + rad
            w2 = mean - rad
            if w2 > 0.0:  # both principal stresses tensile: R = c sigma
                out[i, 0, 0] = c * sxx
                out[i, 1, 1] = c * syy
                out[i, 0, 1] = c * sxy
                out[i, 1, 0] = c * sxy
            elif w1 > 0.0:  # one tensile: R = c w1 q1 q1^T, q1 q1^T = (sigma - w2 I)/(w1 - w2)
                g = c * w1 / (w1 - w2)
                out[i, 0, 0] = g * (sxx - w2)
                out[i, 1, 1] = g * (syy - w2)
                out[i, 0, 1] = g * sxy
                out[i, 1, 0] = g * sxy
            else:
                out[i, 0, 0] = 0.0
                out[i, 1, 1] = 0.0
                out[i, 0, 1] = 0.0
                out[i, 1, 0] = 0.0
        else:
            sig = np.empty((d, d))
            for a in range(d):
                for b in range(d):
                    sig[a, b] = f * S[i, a, b]
                sig[a, a] -= P[i]
            w, Q = np.linalg.eigh(sig)
            for a in range(d):
                for b in range(d):
                    s = 0.0
                    for k in range(d):
                        if w[k] > 0.0:
                            s += Q[a, k] * (c * w[k]) * Q[b, k]
                    out[i, a, b] = s


@njit(cache=True, inline="always")
def came_apart(rho, alpha, i, rho_min):
    """True where particle i's matrix density alpha rho (kg/m^3) is below rho_min, its material's
    `STRENGTH_DENSITY_LIMIT` x rho0: a solid expanded that far has come apart and carries no deviatoric
    stress, as it carries no tension (engine.stepping.TENSION_DENSITY_LIMIT, the same density).  Without
    this, debris dispersed to the density floor (10 kg/m^3, at 0.4 % of rho0) kept its 10 kPa cohesion
    as S, and S/rho^2 in the momentum equation, 6e4 times a dense neighbour's, made its acceleration
    flip from step to step: ten such particles carried 97 % of the integrator's energy error in the
    3-D switch-and-Balsara runs (docs/resolution.md section 13)."""
    a = 1.0 if alpha is None else alpha[i]
    return a * rho[i] < rho_min


@njit(cache=True, parallel=True)
def solid_rates(mat, mu, K, Y0, e_melt, strength_kind, yield_rows, e, rho, h, P, S, gradv, dS, f_porous,
                D13, n_active, flaw_start, flaw_eps, dD13, alpha, dalpha, alpha_0,
                courant, dt_min, dt_crit, strength_rho_min):
    """Strength and fracture rates of every particle.

    gradv (N,d,d) 1/s is the velocity gradient of `rates.pair_rates`.
    e (J/kg) and e_melt (per material) give the melt-softened yield stress
    for the plastic test of the stress criterion.  Writes dS (N,d,d) Pa/s, times f_porous (eq 3.12) when given (the
    S_mom : epsdot / rho heating is added to de by `rates.pair_rates`, from
    the uncorrected velocity gradient, so that total energy is conserved with
    the gradient correction on too); with
    fracture (D13 given) updates n_active (monotone) and writes dD13 (1/s):
    the tensile rate n_act c_g / R_s (c_g = 0.4 c_l, R_s = h) plus, with
    porosity (alpha, dalpha and per-material alpha_0 given), the compaction
    rate of corrected eq 3.16; lowers dt_min/dt_crit by the stress and
    damage criteria (the damage criterion sees the tensile rate only: the
    compaction rate diverges as D -> 0 and is bounded by the distention
    criterion and the damage cap instead).  A particle that has come apart (matrix density below
    ``strength_rho_min`` of its material, kg/m^3: `came_apart`) gets dS = 0.
    """
    n, d, _ = S.shape
    for i in prange(n):
        k = mat[i]
        if came_apart(rho, alpha, i, strength_rho_min[k]):
            for a in range(d):
                for b in range(d):
                    dS[i, a, b] = 0.0
            if D13 is not None:
                dD13[i] = 0.0
            continue
        strength.deviatoric_stress_rate_from_gradient(S[i], gradv[i], mu[k], dS[i])
        if f_porous is not None:
            fi = f_porous[i]
            for a in range(d):
                for b in range(d):
                    dS[i, a, b] *= fi
        s_abs = 0.0
        ds_abs = 0.0
        for a in range(d):
            for b in range(d):
                s_abs += S[i, a, b] * S[i, a, b]
                ds_abs += dS[i, a, b] * dS[i, a, b]
        D_i = 0.0 if D13 is None else D13[i] * D13[i] * D13[i]
        P_m = P[i] if alpha is None else alpha[i] * P[i]  # the matrix pressure
        Y = material_yield(strength_kind[k], Y0[k], yield_rows[k], e_melt[k], e[i], P_m, D_i)
        plastic = math.sqrt(3.0 * strength.second_invariant(S[i])) >= PLASTIC_FRACTION * Y
        if plastic:  # on the surface the return removes dS's outward part: what is left is integrated
            ds_norm = strength.plastic_stress_rate_norm(S[i], dS[i])
        else:
            ds_norm = math.sqrt(ds_abs)
        carries_stress = not damage_removed_stress(strength_kind[k], D13, i)
        if ds_norm > 0.0 and carries_stress:
            floor = STRESS_FLOOR_FRACTION * Y0[k] if Y0[k] > 0.0 else STRESS_FLOOR_FRACTION * mu[k]
            limit_dt(dt_min, dt_crit, i, courant * (math.sqrt(s_abs) + floor) / ds_norm, CRIT_STRESS)
        if D13 is not None:
            dD13[i] = 0.0
            D = D13[i] * D13[i] * D13[i]
            if flaw_start[i + 1] > flaw_start[i] and mu[k] > 0.0:
                # the matrix stress (S is the matrix deviator; alpha P the matrix pressure), with
                # the pressure relieved once (by the EOS step) and matrix moduli and density
                smax = fracture.relieved_max_principal_stress(S[i], P_m, D)
                E = fracture.young_modulus(K[k], mu[k])
                eps = fracture.local_strain(smax, D, E)
                n_active[i] = fracture.update_active_flaws(n_active[i], eps, flaw_eps,
                                                           flaw_start[i], flaw_start[i + 1])
                if n_active[i] > 0 and D13[i] < 1.0:
                    rho_m = rho[i] if alpha is None else alpha[i] * rho[i]
                    cg = fracture.crack_speed(K[k], mu[k], rho_m)
                    dD13[i] = fracture.tensile_damage_rate(n_active[i], cg, h[i])
                    limit_dt(dt_min, dt_crit, i, fracture.damage_timestep(D13[i], dD13[i], courant, DAMAGE_FLOOR),
                             CRIT_DAMAGE)
            if alpha is not None:
                dD13[i] += porosity.compaction_damage_rate(D, dalpha[i], alpha_0[k])


@njit(cache=True, parallel=True)
def solid_project(mat, Y0, e_melt, strength_kind, yield_rows, P, e, S, D13, n_active, flaw_start, alpha, alpha_0,
                  rho, strength_rho_min):
    """After an update: S radially returned onto the yield surface (`material_yield`: von Mises
    with Y = Y0 (1 - e/e_melt), or Collins at the matrix pressure of the last rate evaluation, P
    [Pa] bulk, and the damage before this projection), S = 0 where the particle has come apart
    (`came_apart`); D^(1/3) capped by (n_act/n_i)^(1/3) and 1, or, with porosity (alpha given),
    by `porous.cap_total_damage`."""
    n = S.shape[0]
    for i in prange(n):
        k = mat[i]
        D_i = 0.0 if D13 is None else D13[i] * D13[i] * D13[i]
        P_m = P[i] if alpha is None else alpha[i] * P[i]
        if came_apart(rho, alpha, i, strength_rho_min[k]):
            Y = 0.0
        else:
            Y = material_yield(strength_kind[k], Y0[k], yield_rows[k], e_melt[k], e[i], P_m, D_i)
        strength.radial_return(S[i], Y)
        if D13 is not None:
            if alpha is not None:
                D13[i] = cap_total_damage(D13[i], n_active[i], flaw_start[i + 1] - flaw_start[i], alpha[i],
                                          alpha_0[k])
            else:
                D13[i] = fracture.cap_damage_cbrt(D13[i], n_active[i], flaw_start[i + 1] - flaw_start[i])
