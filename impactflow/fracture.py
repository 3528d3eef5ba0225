"""Tensile fracture: Grady-Kipp with explicit Weibull flaws (Benz & Asphaug 1995).

``physics.md`` section 5; Benz & Asphaug (1995), Comput. Phys. Commun. 87, 253;
the reference (Jutzi & Benz) eqs. (2.9)-(2.13). SI units throughout.

``seed_flaws`` is plain Python + numpy and runs once before a run. Everything
else is a per-particle ``numba.njit(cache=True)`` kernel returning scalars
(no allocation), to be called from the engine's loops.

Per-step use for particle i (fracture on), given P_i, S_i (d x d, storage
convention of ``impactflow.strength``), D13_i = D_i^(1/3), n_act_i (state):

    D      = D13_i ** 3
    s_max  = damaged_max_principal_stress(S_i, P_i, D)   # sigma_D = (1-D) sigma
    eps    = local_strain(s_max, D, young_modulus(K, mu))
    n_act_i = update_active_flaws(n_act_i, eps, flaw_eps,
                                  flaw_start[i], flaw_start[i + 1])
    dD13dt = tensile_damage_rate(n_act_i, crack_speed(K, mu, rho_i), R_s_i)
    ... after the update of D13: D13_i = cap_damage_cbrt(D13_i, n_act_i, n_i)

The largest principal stress is that of the damage-relieved stress
sigma_D = (1 - D) sigma (reference eq. 2.11), so eps = sigma_D / ((1-D) E)
is the strain of the intact material between the cracks (Benz & Asphaug
1995). n_act is a per-particle state that never decreases (an activated flaw
stays active), which makes the cap n_act / n_i, and hence D, monotone.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = [
    "FlawTable",
    "seed_flaws",
    "seed_flaws_by_volume",
    "young_modulus",
    "max_eigenvalue_sym",
    "max_principal_stress",
    "damaged_max_principal_stress",
    "local_strain",
    "count_active_flaws",
    "update_active_flaws",
    "crack_speed",
    "tensile_damage_rate",
    "cap_damage",
    "cap_damage_cbrt",
    "damage_timestep",
    "apply_damage_to_pressure",
]


class FlawTable(NamedTuple):
    """Per-particle activation thresholds in CSR form (unpacks as a 3-tuple).

    flaw_start : int64 (n + 1) -- particle i owns flaw_eps[flaw_start[i]:flaw_start[i+1]]
    flaw_eps : float64 (total flaws) -- thresholds (strain, dimensionless),
        ascending within each particle's slice
    n_flaws_per_particle : int64 (n) -- n_i = flaw_start[i+1] - flaw_start[i] >= 1
    """

    flaw_start: np.ndarray
    flaw_eps: np.ndarray
    n_flaws_per_particle: np.ndarray


def seed_flaws(n_particles, volume, k, m, seed, n_flaws=None):
    """Distribute Weibull flaws over the particles of one material.

    n(eps) = k eps^m flaws per unit volume are active at strain eps
    (reference eq. 2.9; Benz & Asphaug 1995). Flaw j = 1, 2, ... gets the
    threshold eps_j = (j / (k V))^(1/m), so that j(eps) / V = k eps^m
    exactly, and is assigned to a uniformly random particle drawn with
    ``np.random.default_rng(seed)``.

    n_flaws defaults to max(N, round(N ln N)). With N ln N random
    assignments about one particle is still left without a flaw; following
    Benz & Asphaug (1995), each particle left unflawed then receives one
    more flaw at the next thresholds eps_{n_flaws+1}, eps_{n_flaws+2}, ...
    (the unflawed particles taken in an order drawn from the same generator,
    so the index order of particles brings no spatial bias). The total flaw
    count is therefore n_flaws plus the number of such particles, and the
    set of all thresholds is still {eps_j, j = 1..total}.

    Parameters
    ----------
    n_particles : int >= 1 -- particles of this material.
    volume : float > 0, m^3 -- the material's total volume V.
    k : float > 0, m^-3 -- Weibull coefficient (SI; beware cm^-3 tables).
    m : float > 0 -- Weibull exponent.
    seed : int -- RNG seed (record it in the run's provenance).
    n_flaws : int >= 1 or None -- flaws drawn at random before the top-up.

    Returns
    -------
    FlawTable(flaw_start, flaw_eps, n_flaws_per_particle); see FlawTable.
    Same arguments give identical arrays.
    """
    n = int(n_particles)
    if n < 1:
        raise ValueError(f"n_particles must be >= 1, got {n_particles!r}")
    if not (volume > 0.0 and np.isfinite(volume)):
        raise ValueError(f"volume must be positive and finite, got {volume!r}")
    if not (k > 0.0 and np.isfinite(k)):
        raise ValueError(f"Weibull k must be positive and finite, got {k!r}")
    if not (m > 0.0 and np.isfinite(m)):
        raise ValueError(f"Weibull m must be positive and finite, got {m!r}")
    if n_flaws is None:
        n_flaws = max(n, int(round(n * np.log(n))))
    n_flaws = int(n_flaws)
    if n_flaws < 1:
        raise ValueError(f"n_flaws must be >= 1, got {n_flaws!r}")

    rng = np.random.default_rng(seed)
    owner = rng.integers(0, n, size=n_flaws, dtype=np.int64)
    counts = np.bincount(owner, minlength=n)
    unflawed = rng.permutation(np.flatnonzero(counts == 0)).astype(np.int64)
    owner = np.concatenate([owner, unflawed])
    total = owner.size

    # eps_j = (j / (k V))^(1/m), via logs so that k V cannot overflow.
    j = np.arange(1, total + 1, dtype=np.float64)
    eps = np.exp((np.log(j) - np.log(k) - np.log(volume)) / m)

    # Thresholds rise with j, so a stable sort by owner keeps each slice sorted.
    order = np.argsort(owner, kind="stable")
    flaw_eps = np.ascontiguousarray(eps[order])
    n_per = np.bincount(owner, minlength=n).astype(np.int64)
    flaw_start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(n_per, out=flaw_start[1:])
    return FlawTable(flaw_start, flaw_eps, n_per)


def seed_flaws_by_volume(volumes, k, m, seed, flaws_per_particle=None):
    """Weibull flaws for particles of unequal volumes (graded resolution).

    The flaws of a Weibull population n(eps) = k eps^m per unit volume that fall
    in a particle of volume v_i form a Poisson process in k v_i eps^m (the same
    statistics as `seed_flaws`'s random assignment of one population over equal
    particles, Benz & Asphaug 1995): particle i gets thresholds
    eps_ij = (u_ij / (k v_i))^(1/m) with u_i1 < u_i2 < ... the arrival times of a
    unit-rate Poisson process (cumulative sums of unit exponentials).  So a small
    particle's weakest flaw is as weak as its own volume implies, whatever the
    other particles' volumes (a random assignment over the whole material would
    give a fine particle the mean particle's weakest flaw).  Every particle gets
    flaws_per_particle flaws (default max(1, round(ln N)), the mean of `seed_flaws`).

    volumes : (N,) m^3 > 0; k : m^-3; m : -; seed : RNG seed.  Returns a FlawTable.
    """
    v = np.asarray(volumes, np.float64)
    n = v.size
    if n < 1 or not np.all(v > 0.0) or not np.all(np.isfinite(v)):
        raise ValueError("volumes must be positive and finite, one per particle")
    if not (k > 0.0 and np.isfinite(k)) or not (m > 0.0 and np.isfinite(m)):
        raise ValueError(f"Weibull k and m must be positive and finite, got {k!r}, {m!r}")
    nf = int(flaws_per_particle) if flaws_per_particle is not None else max(1, int(round(np.log(n))))
    rng = np.random.default_rng(seed)
    u = np.cumsum(rng.exponential(size=(n, nf)), axis=1)
    eps = np.exp((np.log(u) - np.log(k) - np.log(v)[:, None]) / m)
    n_per = np.full(n, nf, np.int64)
    flaw_start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(n_per, out=flaw_start[1:])
    return FlawTable(flaw_start, np.ascontiguousarray(eps.reshape(-1)), n_per)


@njit(cache=True)
def young_modulus(K, mu):
    """Young's modulus E = 9 K mu / (3 K + mu), Pa (physics.md section 5).

    K : bulk modulus, Pa; mu : shear modulus, Pa. Returns 0 if 3K + mu == 0.
    """
    den = 3.0 * K + mu
    if den == 0.0:
        return 0.0
    return 9.0 * K * mu / den


@njit(cache=True)
def _max_eig_sym2(a00, a01, a11):
    # Largest root of the characteristic quadratic of [[a00, a01], [a01, a11]].
    c = 0.5 * (a00 + a11)
    h = 0.5 * (a00 - a11)
    return c + np.sqrt(h * h + a01 * a01)


@njit(cache=True)
def _max_eig_sym3_jacobi(a00, a01, a02, a11, a12, a22):
    # Cyclic Jacobi rotations on scalars (Golub & Van Loan, sec. 8.5; the
    # update of Numerical Recipes' jacobi): accurate also where the two
    # largest eigenvalues (nearly) coincide, where the characteristic
    # polynomial loses half the digits.
    for _sweep in range(50):
        off = abs(a01) + abs(a02) + abs(a12)
        if off == 0.0 or off <= 1e-18 * (abs(a00) + abs(a11) + abs(a22)):
            break
        # rotation in (0, 1)
        if a01 != 0.0:
            th = (a11 - a00) / (2.0 * a01)
            t = 1.0 / (abs(th) + np.sqrt(th * th + 1.0))
            if th < 0.0:
                t = -t
            c = 1.0 / np.sqrt(t * t + 1.0)
            s = t * c
            a00 -= t * a01
            a11 += t * a01
            a01 = 0.0
            r0 = a02
            r1 = a12
            a02 = c * r0 - s * r1
            a12 = s * r0 + c * r1
        # rotation in (0, 2)
        if a02 != 0.0:
            th = (a22 - a00) / (2.0 * a02)
            t = 1.0 / (abs(th) + np.sqrt(th * th + 1.0))
            if th < 0.0:
                t = -t
            c = 1.0 / np.sqrt(t * t + 1.0)
            s = t * c
            a00 -= t * a02
            a22 += t * a02
            a02 = 0.0
            r0 = a01
            r2 = a12
            a01 = c * r0 - s * r2
            a12 = s * r0 + c * r2
        # rotation in (1, 2)
        if a12 != 0.0:
            th = (a22 - a11) / (2.0 * a12)
            t = 1.0 / (abs(th) + np.sqrt(th * th + 1.0))
            if th < 0.0:
                t = -t
            c = 1.0 / np.sqrt(t * t + 1.0)
            s = t * c
            a11 -= t * a12
            a22 += t * a12
            a12 = 0.0
            r1 = a01
            r2 = a02
            a01 = c * r1 - s * r2
            a02 = s * r1 + c * r2
    return max(a00, max(a11, a22))


@njit(cache=True)
def _max_eig_sym3(a00, a01, a02, a11, a12, a22):
    # Trigonometric (Cardano) solution for a real symmetric 3x3 matrix
    # (Smith 1961, Commun. ACM 4, 168): with q = tr A / 3,
    # p = sqrt(tr((A - qI)^2) / 6), B = (A - qI)/p, r = det(B)/2,
    # lambda_max = q + 2 p cos(acos(r) / 3). This is accurate to round-off
    # except where the two largest eigenvalues nearly coincide (r -> -1),
    # where acos amplifies the round-off of r to O(sqrt(eps)); there the
    # Jacobi method takes over.
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    if p1 == 0.0:
        return max(a00, max(a11, a22))
    q = (a00 + a11 + a22) / 3.0
    b00 = a00 - q
    b11 = a11 - q
    b22 = a22 - q
    p = np.sqrt((b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1) / 6.0)
    b00 /= p
    b11 /= p
    b22 /= p
    b01 = a01 / p
    b02 = a02 / p
    b12 = a12 / p
    det = (b00 * (b11 * b22 - b12 * b12)
           - b01 * (b01 * b22 - b12 * b02)
           + b02 * (b01 * b12 - b11 * b02))
    r = 0.5 * det
    if r < -1.0 + 1e-4:
        return _max_eig_sym3_jacobi(a00, a01, a02, a11, a12, a22)
    if r >= 1.0:
        phi = 0.0
    else:
        phi = np.arccos(r) / 3.0
    return q + 2.0 * p * np.cos(phi)


@njit(cache=True)
def max_eigenvalue_sym(A):
    """Largest eigenvalue of a real symmetric d x d matrix, d in {1, 2, 3}.

    Closed forms: d = 2 quadratic, d = 3 trigonometric (Smith 1961), with
    cyclic Jacobi rotations where the two largest eigenvalues of a 3x3 nearly
    coincide (the closed form loses half its digits there).
    Reads the upper triangle of ``A``; no allocation, no np.linalg.
    """
    d = A.shape[0]
    if d == 1:
        return A[0, 0]
    if d == 2:
        return _max_eig_sym2(A[0, 0], A[0, 1], A[1, 1])
    return _max_eig_sym3(A[0, 0], A[0, 1], A[0, 2], A[1, 1], A[1, 2], A[2, 2])


@njit(cache=True)
def max_principal_stress(S, P):
    """Largest principal value of sigma = -P I + S (3-D), Pa; tension > 0.

    ``S`` is stored as in ``impactflow.strength`` (d = S.shape[0]), and the
    implied out-of-plane component takes part:
    d = 3: lambda_max(S) - P;
    d = 2 (plane strain): max(in-plane lambda_max of the 2x2 block,
           sigma_zz = -P - (S_xx + S_yy)), the in-plane part -P + lambda_max(S);
    d = 1 (uniaxial strain): max(sigma_xx = -P + S_xx,
           sigma_yy = sigma_zz = -P - S_xx / 2).
    (The stored d x d block alone does not fix sigma_zz, which needs P and S
    separately; hence S and P as arguments.)
    S : (d, d) Pa (read); P : pressure, Pa.
    """
    d = S.shape[0]
    if d == 1:
        return max(S[0, 0], -0.5 * S[0, 0]) - P
    if d == 2:
        lam = _max_eig_sym2(S[0, 0], S[0, 1], S[1, 1])
        szz = -(S[0, 0] + S[1, 1])
        return max(lam, szz) - P
    return _max_eig_sym3(S[0, 0], S[0, 1], S[0, 2], S[1, 1], S[1, 2], S[2, 2]) - P


@njit(cache=True)
def apply_damage_to_pressure(P, D):
    """Damage-relieved pressure: (1 - D) P where P < 0, else P; Pa.

    Damage relieves tension only (reference eq. 2.11; physics.md section 5).
    D is clipped to [0, 1].
    """
    if P < 0.0:
        f = 1.0 - D
        if f < 0.0:
            f = 0.0
        elif f > 1.0:
            f = 1.0
        return f * P
    return P


@njit(cache=True)
def damaged_max_principal_stress(S, P, D):
    """Largest principal value of sigma_D = -P_D I + (1 - D) S, Pa.

    P_D = apply_damage_to_pressure(P, D); (1 - D) clipped to [0, 1]. Since
    (1 - D) >= 0, lambda_max(sigma_D) = (1 - D) lambda_max(S) - P_D, so no
    damaged copy of S is made. This is the sigma_t,max to hand to
    ``local_strain`` (reference eq. 2.11; Benz & Asphaug 1995).
    S : (d, d) Pa (read, undamaged); P : Pa (undamaged); D : damage.
    """
    f = 1.0 - D
    if f < 0.0:
        f = 0.0
    elif f > 1.0:
        f = 1.0
    return f * max_principal_stress(S, 0.0) - apply_damage_to_pressure(P, D)


@njit(cache=True)
def local_strain(sigma_max, D, E):
    """Local tensile strain eps = max(sigma_max, 0) / ((1 - D) E), dimensionless.

    physics.md section 5 (Benz & Asphaug 1995). sigma_max is the largest
    principal value of the damage-relieved stress, Pa; E is Young's modulus,
    Pa. Compressive states (sigma_max <= 0) give 0. Where (1 - D) E <= 0
    (fully damaged, D >= 1) and sigma_max > 0 the strain is +inf: the particle
    counts as fully failed, every flaw is active (``count_active_flaws``
    returns n_i), and the cap lets D reach 1.
    """
    if not (sigma_max > 0.0):
        return 0.0
    den = (1.0 - D) * E
    if den <= 0.0:
        return np.inf
    return sigma_max / den


@njit(cache=True)
def count_active_flaws(eps_local, flaw_eps, start, stop):
    """Number of thresholds in flaw_eps[start:stop] that are <= eps_local.

    Binary search (upper bound) on the particle's ascending slice, O(log n_i).
    A NaN eps_local counts 0. Returns int.
    """
    lo = start
    hi = stop
    while lo < hi:
        mid = (lo + hi) // 2
        if flaw_eps[mid] <= eps_local:
            lo = mid + 1
        else:
            hi = mid
    return lo - start


@njit(cache=True)
def update_active_flaws(n_active_old, eps_local, flaw_eps, start, stop):
    """max(n_active_old, count_active_flaws(...)): activated flaws stay active.

    n_act is a per-particle state variable (Benz & Asphaug 1995): a crack,
    once growing, does not heal when the tension drops, so the count never
    decreases and the damage cap n_act / n_i is monotone. Returns int.
    """
    n = count_active_flaws(eps_local, flaw_eps, start, stop)
    if n_active_old > n:
        return n_active_old
    return n


@njit(cache=True)
def crack_speed(K, mu, rho):
    """Crack growth speed c_g = 0.4 c_l, c_l = sqrt((K + 4 mu / 3) / rho), m/s.

    physics.md section 5 (Benz & Asphaug 1995). K, mu : Pa; rho : kg/m^3.
    Returns 0 where rho <= 0 or K + 4 mu / 3 <= 0.
    """
    M = K + 4.0 * mu / 3.0
    if not (rho > 0.0) or not (M > 0.0):
        return 0.0
    return 0.4 * np.sqrt(M / rho)


@njit(cache=True)
def tensile_damage_rate(n_active, c_g, R_s):
    """Growth of the cube root of damage, dD^(1/3)/dt = n_act c_g / R_s, 1/s.

    Reference eq. (2.13) with n_act active flaws (physics.md section 5).
    c_g : m/s; R_s : the particle's radius, m (from h; must be > 0).
    Returns 0 for n_active <= 0, +inf for R_s <= 0 with active flaws.
    """
    if n_active <= 0:
        return 0.0
    if not (R_s > 0.0):
        return np.inf
    return n_active * c_g / R_s


@njit(cache=True)
def cap_damage(D, n_active, n_total):
    """Cap damage: max(0, min(D, n_act / n_i, 1)), dimensionless.

    physics.md section 5 (Benz & Asphaug 1995): a particle cannot be more
    damaged than the fraction of its flaws that are active. With n_act
    non-decreasing (``update_active_flaws``) and D integrated with a
    non-negative rate, the capped D is monotone in time. n_total <= 0 (no
    flaw information) clips to [0, 1] only.
    """
    cap = 1.0
    if n_total > 0:
        cap = n_active / n_total
        if cap > 1.0:
            cap = 1.0
        if cap < 0.0:
            cap = 0.0
    if D > cap:
        return cap
    if D < 0.0:
        return 0.0
    return D


@njit(cache=True)
def cap_damage_cbrt(D13, n_active, n_total):
    """The cap of ``cap_damage`` applied to the integrated variable D^(1/3).

    Returns max(0, min(D13, (n_act / n_i)^(1/3), 1)); D = result**3 then
    equals cap_damage(D13**3, n_active, n_total) up to round-off.
    """
    cap = 1.0
    if n_total > 0:
        c = n_active / n_total
        if c < 0.0:
            c = 0.0
        if c > 1.0:
            c = 1.0
        cap = np.cbrt(c)
    if D13 > cap:
        return cap
    if D13 < 0.0:
        return 0.0
    return D13


@njit(cache=True)
def damage_timestep(D13, dD13_dt, courant, floor):
    """State-variable time step for D^(1/3): C (|D13| + floor) / |dD13/dt|, s.

    physics.md section 7 (Benz & Asphaug 1995). floor is X_min for D^(1/3)
    (dimensionless); courant is C. Returns +inf where dD13/dt == 0.
    """
    rate = abs(dD13_dt)
    if rate == 0.0:
        return np.inf
    return courant * (abs(D13) + floor) / rate
