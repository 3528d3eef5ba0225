"""Per-particle kernels of the time step: EOS update, time-step criteria, state updates.

These are the small loops the integrator composes around the pair loop
(`rates.pair_rates`). Each one reads and writes plain arrays.
"""
import math

import numpy as np
from numba import njit, prange

from ..physics import eos as eos_mod

# time-step criteria, in the column order of the per-particle dt table
CRITERIA = ("courant", "force", "energy", "density", "stress", "damage", "distention")
N_CRITERIA = len(CRITERIA)
CRIT_COURANT, CRIT_FORCE, CRIT_ENERGY, CRIT_DENSITY, CRIT_STRESS, CRIT_DAMAGE, CRIT_DISTENTION = range(N_CRITERIA)


#: a solid expanded below this fraction of its reference density rho0 carries no tension (P < 0 -> 0).
#: Melosh (1989, Impact Cratering, App. II) cuts the Tillotson pressure of cold expanded states
#: below rho/rho0 = 0.8 (the same cut is miluphcuda's per-material ``rho_limit``): there the
#: rock or metal has come apart.  Without it a solid without fracture (an iron projectile) that
#: an impact spreads to a few % of rho0 keeps GPa tensions, which the SPH sums amplify by the
#: density ratio to its neighbours (the RZ quickstart at cppr 2: an iron ring at 47 kg/m^3 and
#: -1 GPa kicked from 1 to 3.5 km/s in one step).
TENSION_DENSITY_LIMIT = 0.8


@njit(cache=True, parallel=True)
def update_eos(mat, eos_kind, eos_params, tension_rho_min, rho, e, alpha, D13, P, cs, rho_ref=None):
    """P and cs from the material's EOS for every particle.

    ``rho_ref`` (kg/m^3 per particle, the late stage's soft EOS: engine.late_stage): a material whose
    row is Murnaghan is then linear about each particle's reference (matrix) density,
    P_s = c^2 (rho_s - rho_ref) with c^2 = K0/rho0 of the row, cs = c.

    Porous particles (``alpha`` given) use P = P_s(alpha rho, e)/alpha (eq 3.3)
    with the matrix sound speed.  No material carries tension where its (matrix)
    density alpha rho is below tension_rho_min[k] (kg/m^3): +inf for strengthless
    materials (fluids, P >= 0 always), TENSION_DENSITY_LIMIT rho0 for solids (an
    expanded solid has come apart: Melosh 1989, App. II).  With fracture (``D13``
    given) tensile pressure is reduced by (1 - D) (Benz & Asphaug 1995).
    """
    n = rho.shape[0]
    for i in prange(n):
        k = mat[i]
        a = 1.0 if alpha is None else alpha[i]
        rho_s = a * rho[i]
        if rho_ref is not None and eos_kind[k] == eos_mod.EOS_MURNAGHAN:
            p, c = eos_mod.linear_about(eos_params[k][1] / eos_params[k][0], rho_s, rho_ref[i])
        else:
            p, c = eos_mod.pressure_soundspeed(eos_kind[k], eos_params[k], rho_s, e[i])
        if alpha is not None:
            p = p / a
        if p < 0.0 and rho_s < tension_rho_min[k]:
            p = 0.0
        if D13 is not None:
            if p < 0.0:
                d = D13[i] * D13[i] * D13[i]
                p *= 1.0 - d
        P[i] = p
        cs[i] = c


# the largest dt limit stored (s): the limits are float32, and a criterion that does not
# bind (zero sound speed, C h / 1e-300) must stay finite there, as it is in float64
DT_CAP = 1.0e38


@njit(cache=True, inline="always")
def limit_dt(dt_min, dt_crit, i, value, crit):
    """Lower particle i's dt limit to value (s) if it is smaller, recording the criterion."""
    if value < dt_min[i]:
        dt_min[i] = value
        dt_crit[i] = crit


@njit(cache=True, parallel=True)
def hydro_timesteps(dim, h, cs, mu_max, dv, e, de, rho, drho, av_alpha, av_beta,
                    courant, e_floor, driven, dt_min, dt_crit, rho_floor=0.0, visc_c=None):
    """Per-particle dt limits (s) of docs/physics.md section 7: the first criteria of a rate
    evaluation, so they set dt_min (and dt_crit, the limiting criterion's index into
    CRITERIA); the strength, damage and distention kernels then lower it.

    Courant: C h / (c + 1.2 (alpha_AV c + beta_AV mu_max)), or, with ``visc_c`` (m/s, from
    `rates.pair_rates`: the largest alpha_ij f_ij c_ij of the particle's approaching pairs, the
    viscosity switch's and Balsara's effective linear term), C h / (c + 1.2 (visc_c + beta_AV mu_max)):
    in smooth flow, where the switch has lowered alpha, the step pays c, not 2.2 c; force:
    C sqrt(h/|a|); energy and density: C (|X| + X_floor)/|dX/dt| (rho_floor, kg/m^3, is
    the density's X_min: without it an isolated, expanding particle whose density falls
    towards zero stops the run).
    Prescribed-velocity particles do not limit the force criterion.
    """
    n = h.shape[0]
    for i in prange(n):
        linear = av_alpha * cs[i] if visc_c is None else visc_c[i]
        dt_min[i] = min(courant * h[i] / (cs[i] + 1.2 * (linear + av_beta * mu_max[i]) + 1e-300), DT_CAP)
        dt_crit[i] = CRIT_COURANT
        a2 = 0.0
        for d in range(dim):
            a2 += dv[i, d] * dv[i, d]
        a = math.sqrt(a2)
        if a > 0.0 and (driven is None or not driven[i]):
            limit_dt(dt_min, dt_crit, i, courant * math.sqrt(h[i] / a), CRIT_FORCE)
        if de[i] != 0.0:
            limit_dt(dt_min, dt_crit, i, courant * (abs(e[i]) + e_floor) / abs(de[i]), CRIT_ENERGY)
        if drho[i] != 0.0:
            limit_dt(dt_min, dt_crit, i, courant * (rho[i] + rho_floor) / abs(drho[i]), CRIT_DENSITY)


MIN_CHUNKS = 64


@njit(cache=True, parallel=True)
def min_timestep(dt_min, dt_crit):
    """Smallest dt over particles: (dt s, criterion index, particle); a parallel
    reduction over chunks (no atomics), ties to the lowest particle index."""
    n = dt_min.shape[0]
    nchunk = min(MIN_CHUNKS, max(n, 1))
    best = np.full(nchunk, np.inf)
    where = np.full(nchunk, -1, np.int64)
    for c in prange(nchunk):
        lo = c * n // nchunk
        hi = (c + 1) * n // nchunk
        b = np.inf
        w = -1
        for i in range(lo, hi):
            if dt_min[i] < b:
                b = dt_min[i]
                w = i
        best[c] = b
        where[c] = w
    dt = np.inf
    part = -1
    for c in range(nchunk):
        if best[c] < dt:
            dt = best[c]
            part = where[c]
    crit = dt_crit[part] if part >= 0 else 0
    return dt, crit, part


@njit(cache=True, parallel=True)
def axpy(out, y, a, f):
    """out = y + a f over flat arrays."""
    for k in prange(out.size):
        out[k] = y[k] + a * f[k]


@njit(cache=True, parallel=True)
def smoothing_length_rate(dim, h, rho, drho, out):
    """dh/dt = -(h/d)(1/rho) d rho/dt (docs/physics.md section 2)."""
    for i in prange(h.shape[0]):
        out[i] = -(h[i] / dim) * drho[i] / rho[i]


@njit(cache=True, parallel=True)
def clamp_each(a, lo, hi):
    """a[i] into [lo, hi[i]] (per-element upper bound)."""
    for i in prange(a.shape[0]):
        if a[i] < lo:
            a[i] = lo
        elif a[i] > hi[i]:
            a[i] = hi[i]


@njit(cache=True, parallel=True)
def clamp_array(a, lo, hi):
    for i in prange(a.shape[0]):
        if a[i] < lo:
            a[i] = lo
        elif a[i] > hi:
            a[i] = hi


@njit(cache=True, parallel=True)
def wrap_periodic(x, box):
    n, dim = x.shape
    for i in prange(n):
        for d in range(dim):
            if box[d] > 0.0:
                x[i, d] -= box[d] * math.floor(x[i, d] / box[d])


@njit(cache=True, parallel=True)
def hold_driven(driven, v_drive, v, dv):
    """Prescribed-velocity particles: v = v_drive, no acceleration."""
    n, dim = v.shape
    for i in prange(n):
        if driven[i]:
            for d in range(dim):
                v[i, d] = v_drive[i, d]
                dv[i, d] = 0.0


@njit(cache=True)
def first_nonfinite(a):
    """Index of the first non-finite entry of a flat array, or -1."""
    for k in range(a.size):
        if not np.isfinite(a[k]):
            return k
    return -1


@njit(cache=True, parallel=True)
def conserved_totals(m, v, e):
    """Total mass (kg), momentum (kg m/s, per axis) and energy (J: kinetic + internal)."""
    n, dim = v.shape
    mass = 0.0
    energy = 0.0
    for i in prange(n):
        v2 = 0.0
        for d in range(dim):
            v2 += v[i, d] * v[i, d]
        mass += m[i]
        energy += m[i] * (0.5 * v2 + e[i])
    mom = np.zeros(dim)
    for d in range(dim):
        s = 0.0
        for i in prange(n):
            s += m[i] * v[i, d]
        mom[d] = s
    return mass, mom, energy
