"""Self-similar Sedov-Taylor point blast in 1, 2 or 3 dimensions (ideal gas, strong shock).

With R(t) = xi (E t^2/rho0)^(1/(d+2)) and lambda = r/R, write v = R' U(lambda),
rho = rho0 G(lambda), P = rho0 R'^2 Pi(lambda). The Euler equations become
three ODEs linear in U', G', Pi' (d = 1, 2, 3, nu = d - 1, delta = 2/(d+2)):

  (U - lam) G' + G (U' + nu U/lam) = 0
  (delta - 1)/delta U + (U - lam) U' + Pi'/G = 0
  2 (delta - 1)/delta + (U - lam)(Pi'/Pi - gamma G'/G) = 0

integrated inward from the strong-shock jump U = 2/(g+1), G = (g+1)/(g-1),
Pi = 2/(g+1) at lam = 1. Energy conservation E = int (rho v^2/2 + P/(g-1)) dV
fixes xi = (delta^2 I)^(-1/(d+2)), I = S_d int_0^1 (G U^2/2 + Pi/(g-1)) lam^nu dlam.
(3-D, gamma = 5/3 gives xi = 1.1517, the value the issue quotes.)
"""
import math
from functools import lru_cache

import numpy as np
from scipy.integrate import solve_ivp

SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}


@lru_cache(maxsize=16)
def _profile(dim, gamma, lam_min=1e-4):
    nu = dim - 1
    delta = 2.0 / (dim + 2)
    g = gamma

    def rhs(lam, y):
        U, G, Pi = y
        w = U - lam
        # unknowns (U', G', Pi'); rows: continuity, momentum, entropy
        A = np.array([[G, w, 0.0],
                      [w, 0.0, 1.0 / G],
                      [0.0, -g * w / G, w / Pi]])
        b = np.array([-nu * G * U / lam, -(delta - 1.0) / delta * U, -2.0 * (delta - 1.0) / delta])
        return np.linalg.solve(A, b)

    y0 = [2.0 / (g + 1.0), (g + 1.0) / (g - 1.0), 2.0 / (g + 1.0)]
    lam = np.concatenate([np.linspace(1.0, 0.2, 400), np.geomspace(0.2, lam_min, 200)[1:]])
    sol = solve_ivp(rhs, (1.0, lam_min), y0, t_eval=lam, method="LSODA", rtol=1e-10, atol=1e-12)
    U, G, Pi = sol.y
    lam = sol.t
    integrand = (0.5 * G * U ** 2 + Pi / (g - 1.0)) * lam ** nu
    I = SURFACE[dim] * -np.trapezoid(integrand, lam)
    xi = (delta ** 2 * I) ** (-1.0 / (dim + 2))
    return lam[::-1].copy(), U[::-1].copy(), G[::-1].copy(), Pi[::-1].copy(), xi


def xi(dim, gamma):
    """The Sedov constant xi of R = xi (E t^2/rho0)^(1/(d+2))."""
    return _profile(dim, float(gamma))[4]


def shock_radius(E, rho0, t, dim, gamma):
    return xi(dim, gamma) * (E * t * t / rho0) ** (1.0 / (dim + 2))


def profile(r, t, E, rho0, dim, gamma):
    """Exact rho, v (radial), P at radii r and time t (ambient: rho0, v = P = 0)."""
    lam_t, U, G, Pi, xi_ = _profile(dim, float(gamma))
    R = xi_ * (E * t * t / rho0) ** (1.0 / (dim + 2))
    Rdot = 2.0 / (dim + 2) * R / t
    lam = np.asarray(r, float) / R
    inside = lam < 1.0
    rho = np.full(lam.shape, float(rho0))
    v = np.zeros(lam.shape)
    P = np.zeros(lam.shape)
    li = np.clip(lam[inside], lam_t[0], 1.0)
    rho[inside] = rho0 * np.interp(li, lam_t, G)
    v[inside] = Rdot * np.interp(li, lam_t, U)
    P[inside] = rho0 * Rdot ** 2 * np.interp(li, lam_t, Pi)
    return rho, v, P, R


def lagrangian_radius(r0, t, E, rho0, dim, gamma):
    """Radius at time t (m) of the fluid element that started at radius r0 (m).

    Mass is conserved shell by shell: the element keeps its initial enclosed mass,
    S_d/d r0^d rho0 = int_0^r rho(s) S_d s^(d-1) ds; outside the shock it has not moved.
    """
    lam_t, _, G, _, xi_ = _profile(dim, float(gamma))
    R = xi_ * (E * t * t / rho0) ** (1.0 / (dim + 2))
    lam = np.concatenate([[0.0], lam_t])
    Gl = np.concatenate([[G[0]], G])
    # enclosed mass in units of rho0 R^d / d: d int_0^lam G l^(d-1) dl (equal to 1 at the shock)
    f = Gl * lam ** (dim - 1)
    m_enc = dim * np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(lam))])
    m_enc = np.maximum.accumulate(m_enc)  # LSODA's G dips to -3e-15 near the centre
    m_enc /= m_enc[-1]  # the quadrature's 6e-5 defect (3-D), spread over the profile
    r0 = np.asarray(r0, float)
    lam0 = r0 / R
    out = r0.copy()
    inside = lam0 < 1.0
    out[inside] = R * np.interp(lam0[inside] ** dim, m_enc, lam)
    return out


def sampled_density(x, m, eta, kernel, dim, block=2048):
    """SPH summation density (kg/m^d) of particles at x (n, dim) with masses m (kg), h solved
    from rho h^d = m eta^d per particle (the gather sum, self included): the density estimate a
    run would report if its particles stood exactly at x.  Independent of the engine's loops
    (scipy's k-d tree; the kernel tabulated from engine.kernels).  In the gather form each
    particle's h depends only on the positions, so particles are solved `block` at a time and
    memory stays bounded by one block's neighbour lists."""
    from scipy.spatial import cKDTree

    from ..engine.kernels import KERNEL_NAMES, SUPPORT, kernel_w
    code = KERNEL_NAMES[kernel]
    q = np.linspace(0.0, SUPPORT, 40001)  # linear interpolation good to 1e-7
    w_unit = np.array([kernel_w(code, dim, qi, 1.0) for qi in q])  # W(q, h = 1)
    n = x.shape[0]
    m = np.broadcast_to(np.asarray(m, float), (n,)).copy()
    tree = cKDTree(x)
    nearest, _ = tree.query(x, k=2)
    if np.any(nearest[:, 1] <= 0.0):
        raise ValueError("sampled_density: two particles at the same position")
    rho = np.empty(n)
    for lo in range(0, n, block):
        idx = np.arange(lo, min(lo + block, n))
        h = eta * nearest[idx, 1]  # a lattice spacing's worth to start from
        reach = np.zeros(idx.size)
        for _ in range(200):
            if np.any(h > reach):  # (re)build the block's neighbour lists with room to grow
                reach = 2.0 * h
                lists = tree.query_ball_point(x[idx], SUPPORT * reach)
                counts = np.array([len(nb) for nb in lists])
                i = np.repeat(np.arange(idx.size), counts)
                j = np.concatenate([np.asarray(nb, dtype=np.int64) for nb in lists])
                d = np.sqrt(((x[idx[i]] - x[j]) ** 2).sum(axis=1))
            w = np.interp(d / h[i], q, w_unit, right=0.0) / h[i] ** dim
            rho_b = np.bincount(i, weights=m[j] * w, minlength=idx.size)
            h_new = eta * (m[idx] / rho_b) ** (1.0 / dim)
            if np.max(np.abs(h_new - h) / h) < 1e-6:
                break
            # the plain fixed point h <- eta (m/rho)^(1/d) converges where rho barely depends on h;
            # damped, it also settles in the shell, where rho falls steeply with h
            h = 0.7 * h_new + 0.3 * h
        else:
            raise RuntimeError("sampled_density: h did not converge in 200 iterations")
        rho[idx] = rho_b
    return rho
