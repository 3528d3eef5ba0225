"""The P-alpha porosity model: crush curves, alpha(rho), rates, presets.

Pure scalar kernels (``@numba.njit(cache=True)``) that the engine calls per
particle, plus a small Python side that validates crush curves and builds the
per-material alpha(rho) table once, before a run.  SI units throughout
(P in Pa, rho in kg/m^3, e in J/kg, speeds in m/s).

References
----------
* Benz & Jutzi, "Collision and impact simulations including porosity" (the
  project's reference, ``shared/reference``), section 3, eqs 3.1-3.17.
* Jutzi, Benz & Michel 2008, Icarus 198, 242-255 (full derivation; porous
  aluminium test; sound-speed interpolation).
* Herrmann 1969, J. Appl. Phys. 40, 2490; Carroll & Holt 1972, J. Appl.
  Phys. 43, 759 (P-alpha model, P = P_s(alpha rho, e)/alpha).
* ``shared/design/physics.md`` section 6: the corrected forms of eq 3.11
  (f = 1 + (rho/alpha) dalpha/drho) and eq 3.16 (compaction damage rate) used
  here.

Distention alpha = rho_s/rho >= 1; alpha_0 the initial distention.

Crush curves (kind, params row)
-------------------------------
A crush curve alpha(P) is encoded as an integer ``kind`` and a float64 row so
that kernels can take it.  Rows are built (validated and rescaled to
alpha_0, see below) by :meth:`CrushCurve.kernel_row`.

``CRUSH_QUADRATIC = 0`` (reference eq 3.5), row length 3::

    [P_e, P_s, alpha_e]
    alpha = alpha_e                                       P <= P_e
          = 1 + (alpha_e - 1) (P_s - P)^2/(P_s - P_e)^2   P_e < P < P_s
          = 1                                             P >= P_s

  P_s here is the full-compaction pressure (not the matrix EOS).

``CRUSH_STEEP = 1`` (the two-segment "steep"/"real" crush curve of Jutzi and
co-workers; form as in miluphcuda's ``crushcurve_style = 1``), row length 8::

    [P_e, P_t, P_s, alpha_e, alpha_t, n1, n2, P_j]
    alpha = alpha_e                                              P <= P_e
          = (alpha_e - alpha_t) ((P_t - P)/(P_t - P_e))^n1
            + (alpha_t - 1) ((P_s - P)/(P_s - P_e))^n2 + 1       P_e < P < P_t
          = (alpha_t - 1) ((P_s - P)/(P_s - P_e))^n2 + 1         P_t <= P < P_s
          = 1                                                    P >= P_s

  Checked against miluphcuda's dalpha/dP for crushcurve_style 1 (pressure.cu,
  github.com/christophmschaefer/miluphcuda), which is the derivative of
  exactly this form times (alpha_0-1)/(alpha_e-1), i.e. miluphcuda's own
  rescaling to alpha_0 (the "scale" rule below).  P_j
  (>= P_e) is the join pressure of the "join" rescaling: alpha is held at
  alpha(P_j) for P <= P_j; P_j = P_e when no join is used.  alpha is
  continuous at P_e, P_t and P_s; dalpha/dP is continuous at P_t for n1 > 1.

``CRUSH_TABULATED = 2`` (measured alpha_m(P_m), piecewise linear), row length
1 + 2n::

    [n, P_1, ..., P_n, alpha_1, ..., alpha_n]
    alpha = alpha_1 for P <= P_1 (elastic), linear in between, alpha_n (= 1)
    for P >= P_n.

  The table is read by :func:`load_crush_csv` (columns: pressure in Pa,
  alpha), P strictly increasing, alpha non-increasing, ending at alpha = 1.
  The derivative on [P_k, P_k+1) is that segment's slope (right-sided at the
  nodes), 0 outside (P_1, P_n).

At a kink the kernels' dalpha/dP is the value on the elastic side at P_e
(0) and 0 at P >= P_s.

Rescaling when alpha_e != alpha_0 (never silent: a ``PorosityWarning`` names
the material, the rule and the new values)
----------------------------------------------------------------------------
* ``rescale="scale"`` (default; miluphcuda's rule): the excess distention is
  scaled, alpha(P) -> 1 + (alpha_0 - 1)/(alpha_e - 1) (alpha(P) - 1), so the
  curve starts at alpha_0 at the same P_e and reaches 1 at the same P_s.  For
  the quadratic curve this is exactly alpha_e := alpha_0 (the reference's eq
  3.5 as printed); for the steep curve it is alpha_e := alpha_0 and
  alpha_t := 1 + (alpha_0 - 1)(alpha_t - 1)/(alpha_e - 1); for a table every
  alpha_k - 1 is scaled.  Works for alpha_0 above or below alpha_e.
* ``rescale="join"`` (alpha_0 < alpha_e only): the material is taken as
  already compacted along the same curve; alpha = alpha_0 up to the pressure
  P_j where the original curve reaches alpha_0, and the original curve above
  (quadratic: [P_j, P_s, alpha_0], which is the same parabola; steep: P_j in
  the row; table: truncated at P_j).

alpha(rho) (reference eq 3.6, the default evolution)
----------------------------------------------------
:func:`alpha_rho_table` maps the crush curve once per material to alpha(rho)
through alpha = crush(P_s(alpha rho, 0)/alpha) (quasi-static, e = 0), solved
at each rho by a bracketed root (brentq on [1, alpha_0]).  The table runs from
rho_0 = rho_s0/alpha_0 to full compaction, with nodes uniform in rho and in
P and clustered towards full compaction; kinks (onset of crushing rho_e,
internal kinks of the curve, full compaction rho_c) are stored as duplicated
nodes with one-sided derivatives, so :func:`alpha_of_rho` and
:func:`dalpha_drho_of_rho` give exactly alpha_0 and 0 in the elastic regime
and 1 and 0 beyond full compaction.

Porous sound speed
------------------
:func:`porous_soundspeed` follows Jutzi et al. (2008): linear interpolation in
alpha between the porous elastic sound speed c_e (a material parameter, at
alpha_0) and the matrix sound speed c_s(alpha rho, e) of the EOS (at alpha = 1):
c = c_s + (alpha - 1)/(alpha_0 - 1) (c_e - c_s).  c_e <= 0 means "not given"
and returns c_s (the alpha(rho) model's own elastic speed, since
dP/drho = dP_s/drho_s at fixed alpha).

The numba disk cache does not see changes to ``impactflow.eos`` (a numba
limitation): after editing eos.py, clear the cache of this module too.
"""
from __future__ import annotations

import csv
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from .eos import pressure_derivatives, pressure_soundspeed

CRUSH_QUADRATIC = 0
CRUSH_STEEP = 1
CRUSH_TABULATED = 2

CRUSH_KINDS = {"quadratic": CRUSH_QUADRATIC, "steep": CRUSH_STEEP, "tabulated": CRUSH_TABULATED}
_CRUSH_NAMES = {v: k for k, v in CRUSH_KINDS.items()}

QUADRATIC_ROW_LENGTH = 3
STEEP_ROW_LENGTH = 8

#: floor on D^(1/3) in the compaction-damage rate, where D^(-2/3) diverges
D13_FLOOR = 1.0e-2
#: alpha_0 - 1 below this counts as non-porous (no porous damage, c = c_s)
ALPHA0_TINY = 1.0e-12


class PorosityError(ValueError):
    """Invalid porosity parameters; the message names the material and key."""


class PorosityWarning(UserWarning):
    """A crush curve was rescaled to alpha_0 (see the module docstring)."""


# ---------------------------------------------------------------------------
# crush-curve kernels
# ---------------------------------------------------------------------------


@njit(cache=True)
def _quadratic_alpha(p, P):
    P_e = p[0]
    P_s = p[1]
    alpha_e = p[2]
    if P <= P_e:
        return alpha_e
    if P >= P_s:
        return 1.0
    x = (P_s - P) / (P_s - P_e)
    return 1.0 + (alpha_e - 1.0) * x * x


@njit(cache=True)
def _quadratic_dalpha(p, P):
    P_e = p[0]
    P_s = p[1]
    alpha_e = p[2]
    if P <= P_e or P >= P_s:
        return 0.0
    d = P_s - P_e
    return -2.0 * (alpha_e - 1.0) * (P_s - P) / (d * d)


@njit(cache=True)
def _steep_alpha(p, P):
    P_e = p[0]
    P_t = p[1]
    P_s = p[2]
    alpha_e = p[3]
    alpha_t = p[4]
    n1 = p[5]
    n2 = p[6]
    P_j = p[7]
    if P < P_j:
        P = P_j
    if P <= P_e:
        return alpha_e
    if P >= P_s:
        return 1.0
    a = (alpha_t - 1.0) * ((P_s - P) / (P_s - P_e)) ** n2 + 1.0
    if P < P_t:
        a += (alpha_e - alpha_t) * ((P_t - P) / (P_t - P_e)) ** n1
    return a


@njit(cache=True)
def _steep_dalpha(p, P):
    P_e = p[0]
    P_t = p[1]
    P_s = p[2]
    alpha_e = p[3]
    alpha_t = p[4]
    n1 = p[5]
    n2 = p[6]
    P_j = p[7]
    if P <= P_e or P <= P_j or P >= P_s:
        return 0.0
    d = -(alpha_t - 1.0) * n2 * (P_s - P) ** (n2 - 1.0) / (P_s - P_e) ** n2
    if P < P_t:
        d -= (alpha_e - alpha_t) * n1 * (P_t - P) ** (n1 - 1.0) / (P_t - P_e) ** n1
    return d


@njit(cache=True)
def _table_segment(p, n, P):
    """Index k of the segment [P_k, P_k+1) holding P (P_1 <= P < P_n)."""
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if p[1 + mid] <= P:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def _table_alpha(p, P):
    n = int(p[0])
    if P <= p[1]:
        return p[1 + n]
    if P >= p[n]:
        return p[2 * n]
    k = _table_segment(p, n, P)
    P0 = p[1 + k]
    P1 = p[2 + k]
    a0 = p[1 + n + k]
    a1 = p[2 + n + k]
    return a0 + (a1 - a0) * (P - P0) / (P1 - P0)


@njit(cache=True)
def _table_dalpha(p, P):
    n = int(p[0])
    if P < p[1] or P >= p[n]:
        return 0.0
    k = _table_segment(p, n, P)
    return (p[2 + n + k] - p[1 + n + k]) / (p[2 + k] - p[1 + k])


@njit(cache=True)
def crush_alpha(kind, params, P):
    """Crush curve alpha(P) [-] (reference eq 3.5; steep; tabulated).

    ``kind`` is CRUSH_QUADRATIC / CRUSH_STEEP / CRUSH_TABULATED, ``params`` the
    row of :meth:`CrushCurve.kernel_row` (layouts in the module docstring),
    ``P`` the porous (bulk) pressure [Pa].  Unknown kind: NaN.
    """
    if kind == CRUSH_QUADRATIC:
        return _quadratic_alpha(params, P)
    elif kind == CRUSH_STEEP:
        return _steep_alpha(params, P)
    elif kind == CRUSH_TABULATED:
        return _table_alpha(params, P)
    return math.nan


@njit(cache=True)
def crush_dalpha_dP(kind, params, P):
    """Analytic d alpha/dP [1/Pa] of :func:`crush_alpha` (<= 0).

    0 in the elastic regime (P <= P_e, or P <= P_j after a join) and at
    P >= P_s; right-sided at table nodes.  Unknown kind: NaN.
    """
    if kind == CRUSH_QUADRATIC:
        return _quadratic_dalpha(params, P)
    elif kind == CRUSH_STEEP:
        return _steep_dalpha(params, P)
    elif kind == CRUSH_TABULATED:
        return _table_dalpha(params, P)
    return math.nan


# ---------------------------------------------------------------------------
# alpha(rho) table lookup (reference eq 3.6)
# ---------------------------------------------------------------------------


@njit(cache=True)
def _grid_index(rho, rho_grid):
    """Last k with rho_grid[k] <= rho, for rho_grid[0] <= rho < rho_grid[-1].

    Duplicated nodes (kinks) are never returned as the left end of a
    zero-width interval.
    """
    lo = 0
    hi = rho_grid.shape[0] - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if rho_grid[mid] <= rho:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def alpha_of_rho(rho, rho_grid, alpha_grid):
    """alpha(rho) [-] by linear interpolation in the table of alpha_rho_table.

    Below the first node (rho < rho_0, tension) gives alpha_0; at and beyond
    the last node (full compaction) gives 1.  The engine still limits the
    result with :func:`limit_distention` (alpha never grows).
    """
    n = rho_grid.shape[0]
    if rho <= rho_grid[0]:
        return alpha_grid[0]
    if rho >= rho_grid[n - 1]:
        return alpha_grid[n - 1]
    k = _grid_index(rho, rho_grid)
    r0 = rho_grid[k]
    r1 = rho_grid[k + 1]
    w = (rho - r0) / (r1 - r0)
    return alpha_grid[k] + w * (alpha_grid[k + 1] - alpha_grid[k])


@njit(cache=True)
def dalpha_drho_of_rho(rho, rho_grid, dalpha_drho_grid):
    """d alpha/d rho [m^3/kg] (<= 0) interpolated in the alpha(rho) table.

    0 in the elastic regime and beyond full compaction (one-sided values are
    stored at the duplicated kink nodes).
    """
    n = rho_grid.shape[0]
    if rho < rho_grid[0] or rho >= rho_grid[n - 1]:
        return 0.0
    if n == 1:
        return 0.0
    k = _grid_index(rho, rho_grid)
    r0 = rho_grid[k]
    r1 = rho_grid[k + 1]
    w = (rho - r0) / (r1 - r0)
    return dalpha_drho_grid[k] + w * (dalpha_drho_grid[k + 1] - dalpha_drho_grid[k])


# ---------------------------------------------------------------------------
# rates, limits, EOS, strength and damage kernels
# ---------------------------------------------------------------------------


@njit(cache=True)
def distention_rate_alpha_rho(dalpha_drho, rho_dot):
    """alpha_dot [1/s] = (d alpha/d rho) rho_dot (reference eq 3.6).

    Only compaction: returns min(alpha_dot, 0), so unloading (rho_dot < 0)
    never re-opens pores.
    """
    a_dot = dalpha_drho * rho_dot
    if a_dot < 0.0:
        return a_dot
    return 0.0


@njit(cache=True)
def distention_rate_alpha_P(alpha, rho, rho_dot, e_dot, P, dPs_drhos, dPs_de, dalpha_dP):
    """alpha_dot [1/s] from the alpha(P) form, reference eq 3.7 in full.

    alpha_dot = dalpha/dP (e_dot dPs/de + alpha rho_dot dPs/drho_s)
                / (alpha + dalpha/dP (P - rho dPs/drho_s))

    with P the porous pressure [Pa], dPs_drhos and dPs_de the matrix EOS
    derivatives at (alpha rho, e) (see :func:`porous_pressure_derivatives`)
    and dalpha_dP from :func:`crush_dalpha_dP` at P.  Only compaction:
    returns min(alpha_dot, 0).  The denominator is >= alpha for ordinary
    states (dalpha/dP <= 0, P < rho dPs/drho_s); if it is not positive the
    model has no stable solution there and 0 is returned.
    """
    denom = alpha + dalpha_dP * (P - rho * dPs_drhos)
    if not denom > 0.0:
        return 0.0
    a_dot = dalpha_dP * (e_dot * dPs_de + alpha * rho_dot * dPs_drhos) / denom
    if a_dot < 0.0:
        return a_dot
    return 0.0


@njit(cache=True)
def limit_distention(alpha_new, alpha_old, alpha_0):
    """Clip alpha to [1, min(alpha_old, alpha_0)]: compaction is irreversible."""
    hi = alpha_old if alpha_old < alpha_0 else alpha_0
    if hi < 1.0:
        hi = 1.0
    if alpha_new > hi:
        return hi
    if alpha_new < 1.0:
        return 1.0
    return alpha_new


@njit(cache=True)
def porous_pressure(kind, eos_params, rho, e, alpha):
    """P = P_s(alpha rho, e)/alpha [Pa] (reference eq 3.3, Carroll & Holt 1972).

    ``kind``/``eos_params``: the matrix EOS of impactflow.eos; rho the bulk
    (porous) density, e the specific internal energy (same in matrix and
    aggregate).  No tension clamp here (the engine applies clamp_tension).
    """
    P_s, dPdrho, dPde = pressure_derivatives(kind, eos_params, alpha * rho, e)
    return P_s / alpha


@njit(cache=True)
def porous_pressure_derivatives(kind, eos_params, rho, e, alpha):
    """(P, P_s, dPs/drho_s, dPs/de) at the matrix state (alpha rho, e).

    P = P_s/alpha is the porous pressure; the matrix derivatives are what eq
    3.7 (:func:`distention_rate_alpha_P`) needs.
    """
    P_s, dPdrho, dPde = pressure_derivatives(kind, eos_params, alpha * rho, e)
    return P_s / alpha, P_s, dPdrho, dPde


@njit(cache=True)
def porous_soundspeed(kind, eos_params, rho, e, alpha, alpha_0, c_e):
    """Porous sound speed [m/s] (Jutzi, Benz & Michel 2008).

    c = c_s + (alpha - 1)/(alpha_0 - 1) (c_e - c_s), c_s the matrix sound
    speed at (alpha rho, e) from impactflow.eos, c_e the porous elastic sound
    speed (material parameter).  The weight is clipped to [0, 1].  Returns
    c_s when alpha_0 - 1 < ALPHA0_TINY (non-porous) or c_e <= 0 (not given).
    """
    P_s, c_s = pressure_soundspeed(kind, eos_params, alpha * rho, e)
    if alpha_0 - 1.0 < ALPHA0_TINY or c_e <= 0.0:
        return c_s
    w = (alpha - 1.0) / (alpha_0 - 1.0)
    if w < 0.0:
        w = 0.0
    elif w > 1.0:
        w = 1.0
    return c_s + w * (c_e - c_s)


@njit(cache=True)
def strength_factor_f(rho, alpha, dalpha_drho):
    """f = 1 + (rho/alpha) d alpha/d rho (CORRECTED reference eq 3.11).

    f = d ln rho_s/d ln rho: 1 where alpha is constant, < 1 while pores
    collapse.  Clipped to [0, 1] (dalpha/drho <= 0 on a crush curve; miluphcuda
    clips f <= 1 in the same way).  Scales dS/dt (eq 3.12).
    """
    f = 1.0 + rho * dalpha_drho / alpha
    if f > 1.0:
        return 1.0
    if f < 0.0:
        return 0.0
    return f


@njit(cache=True)
def compaction_damage(alpha, alpha_0):
    """D = 1 - (alpha - 1)/(alpha_0 - 1) (reference eq 3.14), clipped to [0, 1].

    0 at alpha_0, 1 when fully compacted; 0 for non-porous material.
    """
    if alpha_0 - 1.0 < ALPHA0_TINY:
        return 0.0
    D = 1.0 - (alpha - 1.0) / (alpha_0 - 1.0)
    if D < 0.0:
        return 0.0
    if D > 1.0:
        return 1.0
    return D


@njit(cache=True)
def compaction_damage_rate(D, alpha_dot, alpha_0, D13_floor=D13_FLOOR):
    """d D^(1/3)/dt [1/s] from compaction (CORRECTED reference eq 3.16).

    d D^(1/3)/dt = (1/3) D^(-2/3) (-1/(alpha_0 - 1)) alpha_dot  >= 0.

    D^(-2/3) diverges at D = 0: D^(1/3) is floored at ``D13_floor``
    (default D13_FLOOR = 0.01), which under-estimates the rate only while
    D^(1/3) < D13_floor, i.e. D < 1e-6.  Returns 0 for alpha_dot >= 0 (no
    compaction), for D >= 1, and for non-porous material (alpha_0 - 1 <
    ALPHA0_TINY; a peer code produced damage there).  Added to the tensile
    rate by the engine (eq 3.17).
    """
    if alpha_0 - 1.0 < ALPHA0_TINY or not alpha_dot < 0.0 or D >= 1.0:
        return 0.0
    D13 = D ** (1.0 / 3.0) if D > 0.0 else 0.0
    if D13 < D13_floor:
        D13 = D13_floor
    return -alpha_dot / (3.0 * D13 * D13 * (alpha_0 - 1.0))


@njit(cache=True)
def distention_timestep(alpha, alpha_dot, courant, floor):
    """dt <= C (|alpha| + floor)/|alpha_dot| [s] (Benz & Asphaug 1995); inf if alpha_dot = 0."""
    if alpha_dot == 0.0:
        return math.inf
    return courant * (abs(alpha) + floor) / abs(alpha_dot)


# ---------------------------------------------------------------------------
# Python side: tables, validation, rescaling
# ---------------------------------------------------------------------------


def load_crush_csv(path):
    """Read a measured crush curve (P [Pa], alpha) from a CSV file.

    Two columns, pressure in Pa and alpha; a header line, blank lines and
    lines starting with '#' are skipped.  Rejects (PorosityError naming the
    file and the row's line number) non-numeric rows, fewer than two rows,
    alpha < 1, P not strictly increasing, alpha increasing.  Returns
    (P, alpha) float64 arrays.
    """
    path = Path(path)
    P_list, a_list, lines = [], [], []
    with open(path, newline="") as fh:
        for lineno, row in enumerate(csv.reader(fh), start=1):
            if not row or not "".join(row).strip() or row[0].strip().startswith("#"):
                continue
            try:
                if len(row) < 2:
                    raise ValueError
                P = float(row[0])
                a = float(row[1])
            except ValueError:
                if not P_list:  # header
                    continue
                raise PorosityError(f"crush-curve file {path}: row {lineno}: expected two numbers "
                                    f"(pressure [Pa], alpha), got {row!r}") from None
            P_list.append(P)
            a_list.append(a)
            lines.append(lineno)
    P = np.asarray(P_list, dtype=np.float64)
    alpha = np.asarray(a_list, dtype=np.float64)
    _check_table(P, alpha, where=f"crush-curve file {path}", rows=lines)
    return P, alpha


def _check_table(P, alpha, where, rows=None, key=None):
    """Monotonicity checks of a crush table; rows: line numbers for messages."""
    tag = f"{where}: " + (f"key '{key}': " if key else "")
    if rows is None:
        rows = list(range(1, len(P) + 1))
    if P.ndim != 1 or P.shape != alpha.shape:
        raise PorosityError(f"{tag}pressure and alpha columns must be 1-D and of equal length")
    if P.size < 2:
        raise PorosityError(f"{tag}a crush table needs at least two rows (got {P.size})")
    for i in range(P.size):
        if not (math.isfinite(P[i]) and math.isfinite(alpha[i])):
            raise PorosityError(f"{tag}row {rows[i]}: non-finite value")
        if alpha[i] < 1.0:
            raise PorosityError(f"{tag}row {rows[i]}: alpha = {alpha[i]} < 1")
    for i in range(1, P.size):
        if not P[i] > P[i - 1]:
            raise PorosityError(f"{tag}row {rows[i]}: pressure must increase strictly "
                                f"({P[i]} after {P[i - 1]})")
        if alpha[i] > alpha[i - 1]:
            raise PorosityError(f"{tag}row {rows[i]}: alpha must not increase with pressure "
                                f"({alpha[i]} after {alpha[i - 1]})")


def _is_set(x):
    return x is not None and not (isinstance(x, float) and math.isnan(x))


@dataclass(frozen=True)
class CrushCurve:
    """A crush curve alpha(P) as configured, before rescaling to alpha_0.

    kind: 'quadratic' (P_e, P_s[, alpha_e]), 'steep' (P_e, P_t, P_s, alpha_t,
    n1, n2[, alpha_e]) or 'tabulated' (table_P, table_alpha, optional
    table_source for messages; see :meth:`from_csv`).  alpha_e defaults to
    alpha_0 (the table's first alpha for 'tabulated').  rescale: 'scale' or
    'join' (module docstring).  Pressures in Pa.
    """

    kind: str
    alpha_0: float
    P_e: float | None = None
    P_s: float | None = None
    alpha_e: float | None = None
    P_t: float | None = None
    alpha_t: float | None = None
    n1: float | None = None
    n2: float | None = None
    table_P: tuple | None = None
    table_alpha: tuple | None = None
    table_source: str | None = None
    rescale: str = "scale"

    @classmethod
    def from_csv(cls, path, alpha_0, rescale="scale"):
        """A tabulated curve from :func:`load_crush_csv` (errors name the file)."""
        P, alpha = load_crush_csv(path)
        return cls("tabulated", alpha_0=float(alpha_0), table_P=tuple(P.tolist()),
                   table_alpha=tuple(alpha.tolist()), table_source=str(path), rescale=rescale)

    # -- validation --------------------------------------------------------

    def _err(self, material_name, key, msg):
        return PorosityError(f"material '{material_name}': porosity key '{key}': {msg}")

    def kind_id(self, material_name="?"):
        k = self.kind
        if isinstance(k, str) and k in CRUSH_KINDS:
            return CRUSH_KINDS[k]
        if isinstance(k, (int, np.integer)) and int(k) in _CRUSH_NAMES:
            return int(k)
        raise self._err(material_name, "kind", f"unknown crush curve {k!r}; known: {sorted(CRUSH_KINDS)}")

    def _alpha_e(self):
        if self.kind_id() == CRUSH_TABULATED:
            return float(self.table_alpha[0])
        return float(self.alpha_e) if _is_set(self.alpha_e) else float(self.alpha_0)

    def validate(self, material_name):
        """Raise PorosityError naming the material and the key on bad parameters.

        Checks: alpha_0 >= 1; P_e >= 0 and P_e < P_s; alpha_e >= 1 (and > 1
        if alpha_0 > 1 with the 'scale' rule); steep: P_e <= P_t <= P_s,
        1 <= alpha_t <= alpha_e, n1 > 0, n2 > 0 (and alpha_t = alpha_e if
        P_t = P_e); tabulated: monotone table ending at alpha = 1; rescale in
        {'scale', 'join'} and 'join' only with alpha_0 <= alpha_e.
        """
        kind = self.kind_id(material_name)
        err = lambda key, msg: self._err(material_name, key, msg)  # noqa: E731

        def num(key):
            v = getattr(self, key)
            if not _is_set(v):
                raise err(key, "missing")
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise err(key, f"not a number ({v!r})") from None
            if not math.isfinite(v):
                raise err(key, f"must be finite (got {v})")
            return v

        alpha_0 = num("alpha_0")
        if alpha_0 < 1.0:
            raise err("alpha_0", f"distention must be >= 1 (got {alpha_0})")
        if self.rescale not in ("scale", "join"):
            raise err("rescale", f"must be 'scale' or 'join' (got {self.rescale!r})")

        if kind == CRUSH_TABULATED:
            if self.table_P is None or self.table_alpha is None:
                raise err("table", "missing (table_P and table_alpha)")
            where = f"material '{material_name}'"
            if self.table_source:
                where += f" (crush-curve file {self.table_source})"
            _check_table(np.asarray(self.table_P, dtype=np.float64),
                         np.asarray(self.table_alpha, dtype=np.float64), where=where, key="table")
            if abs(self.table_alpha[-1] - 1.0) > 1e-12:
                raise err("table", f"the table must end at full compaction, alpha = 1 "
                                   f"(last row has alpha = {self.table_alpha[-1]})")
            if self.table_P[0] < 0.0:
                raise err("table", f"first pressure (the elastic limit) must be >= 0 (got {self.table_P[0]})")
            if _is_set(self.alpha_e) and float(self.alpha_e) != float(self.table_alpha[0]):
                raise err("alpha_e", "for a tabulated curve alpha_e is the table's first alpha; leave it unset")
            alpha_e = float(self.table_alpha[0])
        else:
            P_e = num("P_e")
            P_s = num("P_s")
            if P_e < 0.0:
                raise err("P_e", f"elastic limit must be >= 0 (got {P_e})")
            if P_e >= P_s:
                raise err("P_e", f"P_e = {P_e} must be below the full-compaction pressure P_s = {P_s}")
            alpha_e = self._alpha_e()
            if not (math.isfinite(alpha_e) and alpha_e >= 1.0):
                raise err("alpha_e", f"must be >= 1 (got {alpha_e})")
            if kind == CRUSH_STEEP:
                P_t = num("P_t")
                alpha_t = num("alpha_t")
                n1 = num("n1")
                n2 = num("n2")
                if not (P_e <= P_t <= P_s):
                    raise err("P_t", f"P_t = {P_t} outside [P_e, P_s] = [{P_e}, {P_s}]")
                if not (1.0 <= alpha_t <= alpha_e):
                    raise err("alpha_t", f"alpha_t = {alpha_t} outside [1, alpha_e] = [1, {alpha_e}]")
                if n1 <= 0.0:
                    raise err("n1", f"exponent must be > 0 (got {n1})")
                if n2 <= 0.0:
                    raise err("n2", f"exponent must be > 0 (got {n2})")
                if P_t == P_e and alpha_t != alpha_e:
                    raise err("alpha_t", "P_t = P_e needs alpha_t = alpha_e (alpha would jump at P_e)")
        if alpha_0 > 1.0 and alpha_e == 1.0 and self.rescale == "scale":
            raise err("alpha_e", "alpha_e = 1 cannot be scaled to alpha_0 > 1")
        if self.rescale == "join" and alpha_0 > alpha_e:
            raise err("alpha_0", f"rescale='join' needs alpha_0 <= alpha_e (alpha_0 = {alpha_0}, "
                                 f"alpha_e = {alpha_e}); use rescale='scale'")

    # -- kernel rows -------------------------------------------------------

    def _raw_row(self):
        kind = self.kind_id()
        if kind == CRUSH_QUADRATIC:
            return kind, np.array([self.P_e, self.P_s, self._alpha_e()], dtype=np.float64)
        if kind == CRUSH_STEEP:
            return kind, np.array([self.P_e, self.P_t, self.P_s, self._alpha_e(), self.alpha_t,
                                   self.n1, self.n2, self.P_e], dtype=np.float64)
        P = np.asarray(self.table_P, dtype=np.float64)
        a = np.asarray(self.table_alpha, dtype=np.float64)
        return kind, np.concatenate([[float(P.size)], P, a])

    def kernel_row(self, material_name):
        """(kind, row) for the kernels: validated, rescaled so alpha(P <= P_e) = alpha_0.

        Emits a PorosityWarning when alpha_e != alpha_0 and a rescaling is
        applied (the rule is in the module docstring; the same text is
        returned by :meth:`rescaling_note` for provenance).
        """
        kind, row, msg = self._rescaled(material_name)
        if msg:
            warnings.warn(msg, PorosityWarning, stacklevel=2)
        return kind, row

    def rescaling_note(self, material_name):
        """The rescaling applied by :meth:`kernel_row` in words ('' if none)."""
        return self._rescaled(material_name)[2]

    def _rescaled(self, material_name):
        self.validate(material_name)
        kind, row = self._raw_row()
        alpha_0 = float(self.alpha_0)
        alpha_e = self._alpha_e()
        if alpha_0 == alpha_e:
            return kind, row, ""
        s = (alpha_0 - 1.0) / (alpha_e - 1.0)
        if self.rescale == "scale":
            if kind == CRUSH_QUADRATIC:
                row[2] = alpha_0
                detail = f"alpha_e {alpha_e} -> {alpha_0}"
            elif kind == CRUSH_STEEP:
                new_t = 1.0 + s * (row[4] - 1.0)
                detail = f"alpha_e {alpha_e} -> {alpha_0}, alpha_t {row[4]} -> {new_t}"
                row[3] = alpha_0
                row[4] = new_t
            else:
                n = int(row[0])
                row[1 + n:] = 1.0 + s * (row[1 + n:] - 1.0)
                detail = f"every table alpha - 1 scaled by {s}"
        else:  # join: alpha_0 < alpha_e (validated)
            from scipy.optimize import brentq

            P_lo, P_hi = crush_limits(kind, row)[:2]
            g = lambda P: crush_alpha(kind, row, P) - alpha_0  # noqa: E731
            P_j = brentq(g, P_lo, P_hi, xtol=1e-14 * P_hi, rtol=1e-15, maxiter=500)
            if kind == CRUSH_QUADRATIC:
                row = np.array([P_j, row[1], alpha_0])
            elif kind == CRUSH_STEEP:
                row[7] = P_j
            else:
                n = int(row[0])
                P = row[1:1 + n]
                a = row[1 + n:]
                keep = P > P_j
                P = np.concatenate([[P_j], P[keep]])
                a = np.concatenate([[alpha_0], a[keep]])
                row = np.concatenate([[float(P.size)], P, a])
            detail = f"alpha = alpha_0 = {alpha_0} up to P_j = {P_j:.9g} Pa, then the original curve"
        msg = (f"material '{material_name}': crush curve ({_CRUSH_NAMES[kind]}) starts at alpha_e = "
               f"{alpha_e} but alpha_0 = {alpha_0}; rescaled by rule '{self.rescale}': {detail}")
        return kind, row, msg

    def alpha_rho_table(self, material_name, eos_kind, eos_params, rho_s0, n=2048):
        """:func:`alpha_rho_table` of this curve (after :meth:`kernel_row`)."""
        kind, row = self.kernel_row(material_name)
        return alpha_rho_table(kind, row, eos_kind, eos_params, rho_s0, n=n)


def crush_limits(kind, row):
    """(P_el, P_full, alpha_el): onset-of-crushing pressure, full compaction, alpha_0.

    P_el is where alpha starts to drop (P_e, or P_j after a join, or the
    table's first pressure); P_full where alpha reaches 1.
    """
    row = np.asarray(row, dtype=np.float64)
    if kind == CRUSH_QUADRATIC:
        return float(row[0]), float(row[1]), float(row[2])
    if kind == CRUSH_STEEP:
        P_el = max(float(row[0]), float(row[7]))
        return P_el, float(row[2]), float(crush_alpha(kind, row, P_el))
    if kind == CRUSH_TABULATED:
        n = int(row[0])
        return float(row[1]), float(row[n]), float(row[1 + n])
    raise PorosityError(f"unknown crush kind {kind}")


# ---------------------------------------------------------------------------
# alpha(rho) table (Python, once per material)
# ---------------------------------------------------------------------------


def _matrix_density(eos_kind, eos_params, P_target, rho_s0):
    """rho_s with P_s(rho_s, 0) = P_target (matrix cold curve, increasing)."""
    from scipy.optimize import brentq

    f = lambda r: pressure_derivatives(eos_kind, eos_params, r, 0.0)[0] - P_target  # noqa: E731
    f0 = f(rho_s0)
    if f0 == 0.0:
        return float(rho_s0)
    lo, hi = rho_s0, rho_s0
    for _ in range(200):
        if f0 < 0.0:
            hi = hi * 1.25
            if f(hi) >= 0.0:
                break
            lo = hi
        else:
            lo = lo * 0.8
            if f(lo) <= 0.0:
                break
            hi = lo
    else:
        raise PorosityError(f"matrix EOS never reaches P = {P_target} Pa on its cold curve")
    return brentq(f, lo, hi, xtol=1e-13 * rho_s0, rtol=1e-15, maxiter=500)


def _alpha_at_rho(kind, row, eos_kind, eos_params, rho, alpha_0):
    """Solve alpha = crush(P_s(alpha rho, 0)/alpha) on [1, alpha_0] (brentq)."""
    from scipy.optimize import brentq

    def g(a):
        P = pressure_derivatives(eos_kind, eos_params, a * rho, 0.0)[0] / a
        return a - crush_alpha(kind, row, P)

    g1 = g(1.0)
    if g1 >= 0.0:
        return 1.0
    g0 = g(alpha_0)
    if g0 <= 0.0:
        return alpha_0
    return brentq(g, 1.0, alpha_0, xtol=1e-15, rtol=1e-15, maxiter=500)


def _dalpha_drho_at(kind, row, eos_kind, eos_params, rho, alpha, side):
    """Implicit derivative of alpha(rho): alpha C' Ps'/(alpha + C' (P - rho Ps')).

    ``side`` = +1 / -1 evaluates C' just above / below P (one-sided at kinks),
    0 at P itself.
    """
    P_s, dPs, _ = pressure_derivatives(eos_kind, eos_params, alpha * rho, 0.0)
    P = P_s / alpha
    P_el, P_full = crush_limits(kind, row)[:2]
    Pc = P + side * 1e-9 * (P_full - P_el)
    C1 = crush_dalpha_dP(kind, row, Pc)
    return alpha * C1 * dPs / (alpha + C1 * (P - rho * dPs))


def _internal_kinks(kind, row, P_el, P_full):
    """Pressures strictly inside (P_el, P_full) where dalpha/dP may jump."""
    if kind == CRUSH_STEEP:
        Pk = [float(row[1])]
    elif kind == CRUSH_TABULATED:
        n = int(row[0])
        Pk = [float(p) for p in row[1:1 + n]]
    else:
        Pk = []
    return sorted(p for p in Pk if P_el < p < P_full)


def alpha_rho_table(kind, row, eos_kind, eos_params, rho_s0, n=2048):
    """Tables (rho_grid, alpha_grid, dalpha_drho_grid) of alpha(rho) (eq 3.6).

    At each node rho, alpha solves alpha = crush(P_s(alpha rho, 0)/alpha)
    (quasi-static, e = 0, reference section 3.1) with a bracketed root
    (brentq on [1, alpha_0]); dalpha/drho is the exact implicit derivative
    alpha C' Ps'/(alpha + C' (P - rho Ps')) (eq 3.7 with e_dot = 0).

    Nodes: rho_0 = rho_s0/alpha_0; then, between the onset of crushing rho_e
    (P_s(alpha_0 rho_e, 0) = alpha_0 P_el) and full compaction rho_c
    (P_s(rho_c, 0) = P_full), n/2 nodes uniform in rho, the densities of n/2
    pressures uniform in P, 48 pressures clustered geometrically towards
    P_full (where alpha(rho) turns sharply: a boundary layer of width ~1e-3
    (P_full - P_el) in which dalpha/drho drops to 0) and the curve's internal
    kinks (steep P_t, table nodes).  Kinks (rho_e, internal kinks, rho_c)
    are stored twice with left and right derivatives, so the elastic regime
    has alpha = alpha_0, dalpha/drho = 0 and full compaction alpha = 1,
    dalpha/drho = 0 exactly.

    ``kind``/``row``: a rescaled crush curve (:meth:`CrushCurve.kernel_row`);
    ``eos_kind``/``eos_params``: the matrix EOS (impactflow.eos);
    ``rho_s0``: the matrix reference density.  For alpha_0 = 1 returns one
    node (alpha = 1, dalpha/drho = 0).
    """
    row = np.ascontiguousarray(row, dtype=np.float64)
    eos_params = np.ascontiguousarray(eos_params, dtype=np.float64)
    P_el, P_full, alpha_0 = crush_limits(kind, row)
    if alpha_0 - 1.0 < ALPHA0_TINY:
        return np.array([float(rho_s0)]), np.array([1.0]), np.array([0.0])
    if n < 4:
        raise ValueError("alpha_rho_table needs n >= 4")
    rho_0 = rho_s0 / alpha_0
    rho_e = max(_matrix_density(eos_kind, eos_params, alpha_0 * P_el, rho_s0) / alpha_0, rho_0)
    rho_c = _matrix_density(eos_kind, eos_params, P_full, rho_s0)
    if not rho_c > rho_e:
        raise PorosityError(f"alpha(rho) table: full compaction density {rho_c} is not above "
                            f"the onset-of-crushing density {rho_e}")

    def rho_of_P(P):
        a = float(crush_alpha(kind, row, P))
        return _matrix_density(eos_kind, eos_params, a * P, rho_s0) / a

    dP = P_full - P_el
    P_nodes = np.concatenate([np.linspace(P_el, P_full, n // 2)[1:-1],
                              P_full - dP * np.geomspace(1e-9, 0.5, 48)])
    kinks_P = _internal_kinks(kind, row, P_el, P_full)
    kinks_rho = [rho_of_P(P) for P in kinks_P]
    rho_in = np.concatenate([np.linspace(rho_e, rho_c, n - n // 2),
                             [rho_of_P(P) for P in P_nodes if P_el < P < P_full]])
    rho_in = np.unique(rho_in[(rho_in > rho_e) & (rho_in < rho_c)])
    tol = 1e-12 * rho_c
    for rk in kinks_rho:
        rho_in = rho_in[np.abs(rho_in - rk) > tol]
    rho_in = np.unique(np.concatenate([rho_in, kinks_rho]))
    keep = np.concatenate([[True], np.diff(rho_in) > tol])
    rho_in = rho_in[keep]

    rho_nodes = [rho_0, rho_e, rho_e]
    alpha_nodes = [alpha_0, alpha_0, alpha_0]
    d_nodes = [0.0, 0.0, _dalpha_drho_at(kind, row, eos_kind, eos_params, rho_e, alpha_0, +1.0)]
    kink_set = set(kinks_rho)
    for r in rho_in:
        a = _alpha_at_rho(kind, row, eos_kind, eos_params, r, alpha_0)
        if r in kink_set:
            rho_nodes += [r, r]
            alpha_nodes += [a, a]
            d_nodes += [_dalpha_drho_at(kind, row, eos_kind, eos_params, r, a, -1.0),
                        _dalpha_drho_at(kind, row, eos_kind, eos_params, r, a, +1.0)]
        else:
            rho_nodes.append(r)
            alpha_nodes.append(a)
            d_nodes.append(_dalpha_drho_at(kind, row, eos_kind, eos_params, r, a, 0.0))
    rho_nodes += [rho_c, rho_c]
    alpha_nodes += [1.0, 1.0]
    d_nodes += [_dalpha_drho_at(kind, row, eos_kind, eos_params, rho_c, 1.0, -1.0), 0.0]
    rho_grid = np.array(rho_nodes)
    alpha_grid = np.array(alpha_nodes)
    d_grid = np.array(d_nodes)
    if rho_e == rho_0:  # no elastic regime: drop the zero-width elastic interval
        rho_grid, alpha_grid, d_grid = rho_grid[2:], alpha_grid[2:], d_grid[2:]
    return rho_grid, alpha_grid, d_grid


EVOLUTIONS = ("alpha_rho", "alpha_P")


@dataclass(frozen=True)
class Porosity:
    """The porosity of a material: its crush curve (which carries alpha_0),
    the evolution law and the porous elastic sound speed.

    evolution: 'alpha_rho' (reference eq 3.6, the default: the crush curve is
    mapped once to alpha(rho) and alpha_dot = dalpha/drho rho_dot) or
    'alpha_P' (eq 3.7, the full pressure-dependent rate).  c_e [m/s]: porous
    elastic sound speed (Jutzi et al. 2008), 0 = not given; the engine's
    signal speed is the matrix c_s(alpha rho, e) (see impactflow.engine.porous),
    c_e is kept for the 'c_e' precursor of the exact compaction solution and
    for provenance.  source: citation of the set.
    """

    crush: CrushCurve
    evolution: str = "alpha_rho"
    c_e: float = 0.0
    source: str = ""

    @property
    def alpha_0(self):
        return float(self.crush.alpha_0)

    def validate(self, material_name):
        """PorosityError naming the material and key on bad values (crush curve included)."""
        if not isinstance(self.crush, CrushCurve):
            raise PorosityError(f"material '{material_name}': porosity key 'crush': expected a CrushCurve "
                                f"(got {type(self.crush).__name__})")
        self.crush.validate(material_name)
        if self.evolution not in EVOLUTIONS:
            raise PorosityError(f"material '{material_name}': porosity key 'evolution': must be one of "
                                f"{', '.join(EVOLUTIONS)} (got {self.evolution!r})")
        try:
            c_e = float(self.c_e)
        except (TypeError, ValueError):
            raise PorosityError(f"material '{material_name}': porosity key 'c_e': not a number "
                                f"({self.c_e!r})") from None
        if not (math.isfinite(c_e) and c_e >= 0.0):
            raise PorosityError(f"material '{material_name}': porosity key 'c_e': must be >= 0 m/s "
                                f"(got {self.c_e!r})")
        return self

    def with_alpha_0(self, alpha_0):
        """The same curve and law at another initial distention (rescaled by its rule)."""
        import dataclasses as _dc
        return _dc.replace(self, crush=_dc.replace(self.crush, alpha_0=float(alpha_0)))


def preset_porosity(name):
    """The :class:`Porosity` of a POROUS_PRESETS entry."""
    pre = POROUS_PRESETS[name]
    return Porosity(crush=pre["crush"], evolution="alpha_rho", c_e=float(pre.get("c_e", 0.0)),
                    source=pre["source"])


# ---------------------------------------------------------------------------
# presets
# ---------------------------------------------------------------------------

#: Porous materials.  Each names its matrix by library name (impactflow
#: materials) and its crush curve; c_e is the porous elastic sound speed for
#: :func:`porous_soundspeed`.  Values marked ASSUMPTION are not fits.
POROUS_PRESETS = {
    "porous_aluminium": {
        "matrix": "aluminium",
        "alpha_0": 1.275,
        "crush": CrushCurve("quadratic", alpha_0=1.275, P_e=8.0e7, P_s=7.0e8),
        "c_e": 4110.0,
        "c_s": 5350.0,
        "source": "Jutzi, Benz & Michel 2008, Icarus 198, 242 (sec. 5.1, planar compaction "
                  "wave in porous aluminium): alpha_0 = 1.275, P_e = 8e7 Pa, P_s = 7e8 Pa, "
                  "quadratic crush curve, c_s = 5350 m/s, c_e = 4110 m/s.",
    },
    "pumice": {
        "matrix": "basalt",
        "alpha_0": 4.64,
        "crush": CrushCurve("steep", alpha_0=4.64, P_e=1.0e6, P_t=6.8e7, P_s=2.13e8,
                            alpha_e=4.64, alpha_t=1.90, n1=12.0, n2=3.0),
        "c_e": 1500.0,
        "source": "Steep crush curve P_e = 1 MPa, P_t = 68 MPa, P_s = 213 MPa, alpha_e = 4.64, "
                  "alpha_t = 1.90, n1 = 12, n2 = 3: the porjutzi_* example values that come "
                  "with miluphcuda's P-alpha model (its 'Basalt porous (Tillotson)' example, "
                  "matrix basalt; github.com/christophmschaefer/miluphcuda and the milupHPC "
                  "port).  Their pumice origin (the pumice fit of Jutzi et al. 2009, Icarus "
                  "201, 802) is our reading, not stated in that config and not checked "
                  "against the paper.  ASSUMPTION: alpha_0 = alpha_e = 4.64 (no rescaling; "
                  "pumice-like porosity 78 %), c_e = 1500 m/s (about half the matrix bulk "
                  "sound speed, miluphcuda's default convention for cs_porous).",
    },
    "porous_basalt": {
        "matrix": "basalt",
        "alpha_0": 1.5,
        "crush": CrushCurve("quadratic", alpha_0=1.5, P_e=2.0e8, P_s=2.0e9),
        "c_e": 1500.0,
        "source": "Quadratic crush curve P_e = 2e8 Pa, P_s = 2e9 Pa and cs_porous = 1500 m/s "
                  "from miluphcuda's examples/impact/material.cfg (porous basalt, alpha_0 = "
                  "1.25).  alpha_0 = 1.5 is one of the reference's section 4.2 values (1.1, "
                  "1.5, 3.0).  ASSUMPTION: the same P_e, P_s for every alpha_0 (campaigns "
                  "override alpha_0; the curve is rescaled with alpha_e := alpha_0).",
    },
    "porous_ice": {
        "matrix": "ice",
        "alpha_0": 1.5,
        "crush": CrushCurve("quadratic", alpha_0=1.5, P_e=1.0e6, P_s=3.0e8),
        "c_e": 1600.0,
        "source": "ASSUMPTION (no published fit used): P_e = 1 MPa (onset of pore collapse "
                  "in granular/porous cold ice, order of magnitude), P_s = 300 MPa (cold "
                  "granular ice keeps residual porosity to >~ 150 MPa, Durham, McKinnon & "
                  "Stern 2005, GRL 32, L18202), c_e = 1600 m/s (about half the matrix bulk "
                  "sound speed sqrt(A/rho0) of Tillotson ice).  alpha_0 = 1.5 is one of the "
                  "reference's section 4.1 values (1.5, 3.0).",
    },
}
