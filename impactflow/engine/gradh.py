"""Grad-h SPH: smoothing lengths tied to the density, and the Omega correction terms.

Each particle's h and summation density solve together (Springel & Hernquist 2002, MNRAS 333,
649; Price 2012, J. Comput. Phys. 231, 759, section 3.2):

    rho_i = sum_j m_j W(r_ij, h_i)  (self term included)    and    rho_i h_i^d = m_i eta^d,

by Newton iteration on f(h) = rho_sum(h) - m_i (eta/h)^d, with
d rho_sum/dh = sum_j m_j dW/dh, dW/dh = -(d W + r dW/dr)/h.  The correction factor is
Omega_i = 1 + h_i/(d rho_i) sum_j m_j dW_ij/dh_i; `engine.rates.pair_rates` uses it in the
momentum and energy equations (with omega given).  Units: x, h m; m kg; rho kg/m^3.

The neighbour lists passed in must hold every j within 2 h_i of each i at the solved h.  The
caller builds them with GRADH_SEARCH x h and rebuilds when a solved h outgrows that
(`Simulation._gradh_density`): the lists keep pairs with r < SUPPORT GRADH_SEARCH (h_i + h_j)/2,
which covers 2 h_i' for h_i' <= GRADH_COMPLETE h_i wherever neighbouring h differ by less than
about a third.
"""
import math

from numba import njit, prange

from .kernels import kernel_w_dw
from .neighbours import pair_r2

#: the neighbour search runs with this multiple of h (pairs grow by GRADH_SEARCH^d)
GRADH_SEARCH = 1.25
#: a solved h up to this multiple of the search's h counts as covered by the lists
GRADH_COMPLETE = 1.1
#: Newton tolerance on h (relative) and iteration cap
GRADH_TOL = 1e-6
GRADH_MAX_ITER = 50


@njit(cache=True, parallel=True)
def gradh_density(dim, kernel, x, m, h, eta, box, nbr_start, nbr_idx, visit, h_built, rho, omega):
    """Solve h_i and rho_i (in place) and write Omega_i, for every particle.

    h (N,) m holds the starting guesses and receives the solution; h_built (N,) m is the h the
    neighbour lists were built for (the solution is kept within GRADH_COMPLETE x h_built: a
    particle that needs more is reported).  eta: rho h^d = m eta^d (h over the particle's size
    (m/rho)^(1/d); the verification problems' hdx).  Returns the number of particles whose
    solution would leave the lists' reach (0: all solved within it) plus, when some did not
    converge in GRADH_MAX_ITER iterations, 1e9 times that count (the caller stops).
    """
    n = x.shape[0]
    flags = 0
    for k in prange(n):
        i = visit[k]
        m_i = m[i]
        hi = h[i]
        h_top = GRADH_COMPLETE * h_built[i]
        rho_i = 0.0
        sum_dwdh = 0.0
        converged = False
        capped = False
        for it in range(GRADH_MAX_ITER):
            w0, _ = kernel_w_dw(kernel, dim, 0.0, hi)
            s = m_i * w0
            sd = -m_i * dim * w0 / hi
            for q in range(nbr_start[i], nbr_start[i + 1]):
                j = nbr_idx[q]
                r = math.sqrt(pair_r2(x, i, j, box, dim))
                w, dw = kernel_w_dw(kernel, dim, r, hi)
                s += m[j] * w
                sd -= m[j] * (dim * w + r * dw) / hi
            rho_i = s
            sum_dwdh = sd
            target = m_i * (eta / hi) ** dim
            fval = s - target
            fder = sd + dim * target / hi
            if abs(fval) <= GRADH_TOL * target:
                converged = True
                break
            step = -fval / fder if fder != 0.0 else 0.0
            # damped Newton: at most 20 % per iteration, and never past the lists' reach
            step = max(-0.2 * hi, min(0.2 * hi, step))
            h_next = hi + step
            if h_next > h_top:
                h_next = h_top
                if capped:
                    break
                capped = True
            hi = h_next
        h[i] = hi
        rho[i] = rho_i
        omega[i] = 1.0 + hi / (dim * rho_i) * sum_dwdh if rho_i > 0.0 else 1.0
        if capped and not converged:
            flags += 1
        elif not converged:
            flags += 1_000_000_000
    return flags
