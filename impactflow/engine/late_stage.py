"""The late stage's soft equation of state: fewer, longer steps once the shock has decayed.

After the shock, the flow that grows a crater in a weak target is slow (1-100 m/s) and nearly
incompressible; its speed is set by strength, friction and inertia, not by the elastic sound speed
(several km/s) that sets the Courant step.  In stages, every material then becomes linear,
P_s = c^2 (rho_s - rho_ref), for a much lower sound speed c (the weakly compressible SPH of
Monaghan 1994; miluphcuda's FAST_INTEGRATION_SCHEME after Raducan & Jutzi 2022 switches to a
linear EOS for this problem too), with bulk modulus K = rho0 c^2 at the matrix density rho0.  What happens at a stage (docs/physics.md, "Late stage"):

- the pressure is continuous: rho_ref is each particle's own, chosen so that the new EOS gives
  the pressure it has now (with its distention and damage);
- the deviatoric stress S is kept (the flow stays on its yield surface) and the shear modulus is
  scaled with K (the Poisson ratio is kept), so the elastic strain jumps, not the stress;
- distention is frozen (no compaction or its damage after the first stage: the crush curve
  belongs to the real moduli, and the rule below admits a stage only where no porous particle
  is at or above its crush pressure), and so is fracture (a soft K would turn a stress into a
  larger strain and activate flaws that the real rock would not);
- the absorbing layer's drag is scaled with the wave speed (its dashpot stays matched to rho c);
- mass, momentum and energy are continuous (no field jumps), and each stage is logged.

Admissibility rule (:func:`required_sound_speed`): c >= FACTOR x max(v_flow, sqrt(sigma/rho)),
with FACTOR = 10, v_flow the fastest particle below the ejecta detection surface and sigma the
largest of |P| and the von Mises stress sqrt(3 J2) there: the Mach number stays below 0.1 and the
elastic strain of any stress present below 1 % (density errors below about 1 %).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..physics.porosity import CRUSH_QUADRATIC, CRUSH_STEEP, CRUSH_TABULATED

#: c >= FACTOR x the flow speed and x sqrt(stress/rho): Mach <= 0.1, elastic strains <= 1 %
FACTOR = 10.0
#: the lowest sound speed of any stage (m/s) where physics.soft_eos_sound_speed is unset
DEFAULT_SOUND_SPEED = 100.0
#: a new stage only when it lowers the sound speed by at least this factor (each stage is logged,
#: and a stage that changes little is not worth a rebuilt EOS)
MIN_STAGE_RATIO = 2.0


@njit(cache=True, parallel=True)
def soft_reference_density(mat, c2, rho, alpha, P, D13, rho_zero, tension_rho_min, rho_ref):
    """rho_ref (kg/m^3) per particle such that the linear EOS c2[mat] = c^2 (m^2/s^2) gives the present
    pressure P (Pa): rho_ref = rho_s - alpha P_raw / c^2 with rho_s = alpha rho the matrix density and
    P_raw = P / (1 - D^3) where damage relieved tension (engine.stepping.update_eos).

    A particle whose pressure is zero because its tension was cut (matrix density below
    ``tension_rho_min`` of its material) or fully relieved (D = 1) gets rho_ref = max(rho_s, rho_zero):
    its material's zero-pressure matrix density (kg/m^3, the EOS's rho0), as under the real EOS.  Any
    rho_ref >= rho_s keeps its pressure at zero now; rho_s itself would make the expanded debris stiff
    from its present, far-expanded state on: a particle at 10 kg/m^3 recompressed to 25 kg/m^3 would
    push with c^2 x 15 kg/m^3 (2.5 MPa at c = 410 m/s) where the real EOS gives zero, and such
    particles, re-entering the crater's flow, gained 1e-2 of the impact energy in the switch-and-Balsara
    3-D runs (docs/resolution.md section 13)."""
    n = rho.shape[0]
    for i in prange(n):
        k = mat[i]
        a = 1.0 if alpha is None else alpha[i]
        rho_s = a * rho[i]
        p = P[i]
        relieved = False
        if D13 is not None:
            d = D13[i] * D13[i] * D13[i]
            if p < 0.0:
                p = p / (1.0 - d) if d < 1.0 else 0.0
            relieved = d >= 1.0
        if p == 0.0 and (rho_s < tension_rho_min[k] or relieved):
            rho_ref[i] = max(rho_s, rho_zero[k])
        else:
            rho_ref[i] = rho_s - a * p / c2[k]


def stress_speed(P, S, rho):
    """sqrt(sigma/rho) per particle (m/s): sigma = max(|P|, sqrt(3 J2)) (Pa), J2 = S:S/2."""
    sigma = np.abs(P)
    if S is not None:
        j2 = 0.5 * np.einsum("nij,nij->n", S, S)
        sigma = np.maximum(sigma, np.sqrt(3.0 * j2))
    return np.sqrt(sigma / np.maximum(rho, 1e-300))


def required_sound_speed(v, P, S, rho, below):
    """The admissibility rule: (c_required m/s, v_flow m/s, stress speed m/s) over the particles
    ``below`` the ejecta detection surface (a boolean mask); c_required = FACTOR x max of the two."""
    if not np.any(below):
        return 0.0, 0.0, 0.0
    v_flow = float(np.sqrt((v[below] ** 2).sum(axis=1)).max())
    s = float(stress_speed(P[below], None if S is None else S[below], rho[below]).max())
    return FACTOR * max(v_flow, s), v_flow, s


def crush_onset(alpha_0, crush_kind, crush_rows):
    """Per material, the pressure (Pa) at which its crush curve starts to compact: P_e (quadratic and
    steep rows), P_1 (a tabulated curve); +inf for a material without porosity and for an epsilon-alpha
    material, whose compaction is counted by its rate (:func:`compacting_by_strain`)."""
    out = np.full(len(alpha_0), np.inf)
    for k in range(len(alpha_0)):
        if alpha_0[k] > 1.0:
            if crush_kind[k] in (CRUSH_QUADRATIC, CRUSH_STEEP):
                out[k] = crush_rows[k, 0]
            elif crush_kind[k] == CRUSH_TABULATED:
                out[k] = crush_rows[k, 1]

    return out


#: an epsilon-alpha particle counts as compacting while its distention falls faster than this share of its
#: range (alpha_0 - 1) per elapsed time t: a rate that would move alpha by 0.1 % of the range over the
#: run's own age
STRAIN_COMPACTION_SHARE = 1.0e-3


def compacting_by_strain(alpha_rate, alpha, mat, alpha_0, is_strain, t):
    """How many particles of epsilon-alpha materials (``is_strain`` per material) are compacting at t (s):
    alpha_dot < -STRAIN_COMPACTION_SHARE (alpha_0 - 1)/t.  The law compacts on strain, not above a
    pressure: a static particle under a residual stress above the law's tiny elastic limit (3.5 kPa for
    the study's basalt) does not compact, and a pressure rule would wait for ever."""
    if alpha is None or alpha_rate is None or not np.any(is_strain):
        return 0
    a0 = alpha_0[mat]
    limit = STRAIN_COMPACTION_SHARE * (a0 - 1.0) / max(t, 1e-30)
    return int(np.count_nonzero(is_strain[mat] & (alpha > 1.0) & (alpha_rate < -limit)))


def compacting(alpha, P, mat, crush_onset):
    """How many porous particles (alpha > 1) are at or above their material's crush pressure P_e
    (``crush_onset`` Pa per material): a stage freezes distention, so it waits while any is."""
    if alpha is None:
        return 0
    return int(np.count_nonzero((alpha > 1.0) & (P >= crush_onset[mat])))


def stage_speed(c_now, c_required, c_floor):
    """The sound speed (m/s) of the next stage, or None: max(c_required, c_floor) when that is at
    least MIN_STAGE_RATIO below the present c_now."""
    c_new = max(c_required, c_floor)
    if not (c_new > 0.0 and math.isfinite(c_new)) or c_new * MIN_STAGE_RATIO > c_now:
        return None
    return c_new
