"""Coarsening late in a run: groups of neighbouring particles merge into one (docs/physics.md 7d).

The early stage of an impact needs many particles per projectile radius (the shock, the fast ejecta
launched within a few radii); the late stage, the crater's growth over metres, does not.  iSALE-2D ran
40 cells per projectile radius for 1.5 ms and then regridded to 5 (Raducan et al. 2019).  Here the fine
particles merge, once, at a chosen time: each particle's Lagrangian cell (its initial position x0 binned
on a grid of ``factor`` x the finest initial spacing of its material, aligned with the fine lattice)
names its group, and each group of two or more becomes one particle.  The merged state conserves, per
group exactly (to round-off):

- mass m = sum m_k, and the momentum: v = sum m_k v_k / m (RZ: p_z; a ring's radial momentum is zero);
- the total energy: e = sum m_k (e_k + v_k^2/2) / m - v^2/2 (the kinetic energy of the members' motion
  relative to their centre of mass becomes heat; the run log gives it);
- the volume: rho = m / sum (m_k / rho_k), and the matrix volume: alpha = V / sum (V_k / alpha_k);
- the damage volume: D = sum V_k D_k / V (D13 = D^(1/3)), the flaws: the union of the members' flaws
  (ascending), with the sum of their active counts;
- the position is the centre of mass (RZ: mass-weighted r, so sum m_k r_k is kept), the deviator the
  mass-weighted mean, h = (sum h_k^d)^(1/d) (the area, d = 2 in RZ and plane strain, or volume it stands
  for), the viscosity switch's alpha the members' largest.

What is left as it is: particles that have crossed the ejecta surface or are above it, particles of the
absorbing layer or the supported boundary, prescribed (driven) particles, particles whose initial spacing
is already at least SPACING_SHARE x the new cell (the outer, coarser shells), and the members of a group
that has come apart (a member farther than COMPACT_RADIUS merged smoothing lengths from the group's centre
of mass) unless a second pass (`proximity_groups`) finds them together in a cell of their present positions
(a particle still alone then joins the nearest group within a cell: `attach_singles`):
at 10 ms the crater's lining has been sheared out of its Lagrangian cells (porosity_cohesion at cppr 16, fine
zone 4 radii: 1 296 of its fine particles, against 163 groups merged) but is still a continuum.  The functions
here are pure numpy; `engine.simulation.Simulation.merge_particles` applies them.
"""
from __future__ import annotations

import math

import numpy as np

#: a particle joins the coarsening where its initial spacing is below this share of the new cell
SPACING_SHARE = 0.75
#: a group merges only while every member is within this many merged smoothing lengths of its centre of mass
COMPACT_RADIUS = 1.0
#: the coarsening factors allowed (new cell / finest spacing)
FACTORS = (2, 4, 8)


def lattice_groups(x0, spacing0, mat, eligible, factor):
    """Group label per particle (int64; -1: not merged) from the Lagrangian cells of the initial positions
    ``x0`` (N, d) m: per material, cells of factor x s_min (s_min the smallest initial spacing ``spacing0``
    (N,) m of the material), aligned with its fine lattice (points at origin + (i + 1/2) s_min on every axis,
    the last axis counted down from the top layer).  Only ``eligible`` particles whose initial spacing is
    below SPACING_SHARE x the cell join; a cell with a single such particle is not a group."""
    if factor not in FACTORS:
        raise ValueError(f"coarsening factor must be one of {FACTORS} (got {factor!r})")
    x0 = np.asarray(x0, float)
    n = x0.shape[0]
    labels = np.full(n, -1, np.int64)
    next_label = 0
    for k in np.unique(mat):
        of_mat = mat == k
        s = float(spacing0[of_mat].min())
        cell = factor * s
        idx = np.flatnonzero(of_mat & eligible & (spacing0 < SPACING_SHARE * cell))
        if idx.size < 2:
            continue
        finest = np.flatnonzero(of_mat & (spacing0 <= s * (1.0 + 1e-9)))
        origin = x0[finest].min(axis=0) - 0.5 * s
        origin[-1] = x0[finest, -1].max() + 0.5 * s  # the top layer sits s/2 below the top
        if x0.shape[1] == 3:
            # y = 0 a cell boundary: a half domain mirrored in y = 0 (physics.symmetry) and the whole body then
            # merge the same groups, none across the mirror plane (3-D lattices sit at y = (k + 1/2) s)
            origin[1] = cell * math.floor(origin[1] / cell + 1e-9)
        next_label = _label_cells(np.floor((x0[idx] - origin) / cell).astype(np.int64), idx, labels, next_label)
    return labels


def _label_cells(key, idx, labels, next_label):
    """Label the particles ``idx`` by their cell ``key`` (M, d) ints, in place: each cell with two or more members
    is a group, numbered densely from next_label.  Returns the next free label."""
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    grouped = counts[inverse] >= 2
    cells = np.flatnonzero(counts >= 2)
    renumber = np.full(counts.size, -1, np.int64)
    renumber[cells] = next_label + np.arange(cells.size)
    labels[idx[grouped]] = renumber[inverse[grouped]]
    return next_label + cells.size


def proximity_groups(x, spacing0, mat, eligible, factor, labels):
    """``labels`` extended by a second, Eulerian pass: the ``eligible`` particles still unmerged (label -1, initial
    spacing below SPACING_SHARE x the cell) grouped by their *present* positions ``x`` (N, d) m, per material, on
    cells of factor x the material's finest initial spacing (the origin at 0: RZ's axis and the surface).  This
    merges what the flow has sheared out of its Lagrangian cells but keeps together (a crater's lining, the
    projectile's liner); a cell with a single such particle is not a group.  Members of one cell are within a
    cell diagonal of each other."""
    labels = np.array(labels, np.int64)
    next_label = group_count(labels)
    for k in np.unique(mat):
        of_mat = mat == k
        cell = factor * float(spacing0[of_mat].min())
        idx = np.flatnonzero(of_mat & eligible & (labels < 0) & (spacing0 < SPACING_SHARE * cell))
        if idx.size < 2:
            continue
        next_label = _label_cells(np.floor(x[idx] / cell).astype(np.int64), idx, labels, next_label)
    return labels


def attach_singles(x, m, spacing0, mat, eligible, factor, labels):
    """``labels`` with each ``eligible`` particle still alone after both passes (label -1, initial spacing below
    SPACING_SHARE x the cell) added to the group of its material whose centre of mass (positions x m, masses
    m kg) is nearest, if that lies within one cell (factor x the material's finest initial spacing).  A fine
    particle left alone keeps its fine smoothing length and with it the fine time step for the rest of the run
    (the projectile's liner at cppr 16 kept the step at 7.4e-7 s, a third of a cppr-4 run's)."""
    labels = np.array(labels, np.int64)
    sel = labels >= 0
    if not sel.any():
        return labels
    mass = group_sums(labels, m)
    centre = group_sums(labels, m[:, None] * x) / mass[:, None]
    g_mat = np.full(mass.size, -1, np.int64)
    g_mat[labels[sel]] = mat[sel]
    for k in np.unique(mat):
        of_mat = mat == k
        cell = factor * float(spacing0[of_mat].min())
        lone = np.flatnonzero(of_mat & eligible & (labels < 0) & (spacing0 < SPACING_SHARE * cell))
        groups = np.flatnonzero(g_mat == k)
        if lone.size == 0 or groups.size == 0:
            continue
        for a in range(0, lone.size, 256):
            i = lone[a:a + 256]
            d2 = np.sum((x[i, None, :] - centre[None, groups, :]) ** 2, axis=2)
            j = np.argmin(d2, axis=1)
            near = d2[np.arange(i.size), j] <= cell * cell
            labels[i[near]] = groups[j[near]]
    return labels


def group_count(labels):
    """How many groups ``labels`` (0..G-1 per particle, -1: none) name: G."""
    return int(labels.max()) + 1 if labels.size and labels.max() >= 0 else 0


def group_sums(labels, values):
    """Per group (labels 0..G-1, -1 ignored): the sum of ``values`` (N,) or (N, k) over the members."""
    sel = labels >= 0
    g = group_count(labels)
    values = np.asarray(values, float)
    if values.ndim == 1:
        return np.bincount(labels[sel], weights=values[sel], minlength=g)
    flat = values[sel].reshape(int(sel.sum()), -1)
    out = np.stack([np.bincount(labels[sel], weights=flat[:, j], minlength=g) for j in range(flat.shape[1])],
                   axis=1)
    return out.reshape((g,) + values.shape[1:])


def split_loose_groups(labels, x, m, h, dim):
    """``labels`` with the groups that have come apart set to -1 (their members stay as they are): a group
    whose member lies farther than COMPACT_RADIUS x its merged h = (sum h_k^dim)^(1/dim) from the group's
    centre of mass (positions x m, masses m kg).  Returns (labels, how many groups were split)."""
    labels = np.array(labels, np.int64)
    sel = labels >= 0
    if not sel.any():
        return labels, 0
    mass = group_sums(labels, m)
    centre = group_sums(labels, m[:, None] * x) / mass[:, None]
    h_new = group_sums(labels, h ** dim) ** (1.0 / dim)
    dist = np.full(labels.size, 0.0)
    dist[sel] = np.sqrt(np.sum((x[sel] - centre[labels[sel]]) ** 2, axis=1)) / h_new[labels[sel]]
    loose = np.zeros(mass.size, bool)
    np.logical_or.at(loose, labels[sel], dist[sel] > COMPACT_RADIUS)
    labels[sel & loose[np.maximum(labels, 0)]] = -1
    # renumber densely
    kept = np.unique(labels[labels >= 0])
    renumber = np.full(mass.size, -1, np.int64)
    renumber[kept] = np.arange(kept.size)
    labels[labels >= 0] = renumber[labels[labels >= 0]]
    return labels, int(loose.sum())


def representatives(labels):
    """(rep, keep): per group the index of its first member (the slot the merged particle takes), and the
    sorted indices of the particles that remain (those not merged and each group's representative)."""
    n = labels.size
    sel = labels >= 0
    g = group_count(labels)
    rep = np.full(g, n, np.int64)
    np.minimum.at(rep, labels[sel], np.flatnonzero(sel))
    keep = np.sort(np.concatenate([np.flatnonzero(~sel), rep]))
    return rep, keep


def merged_state(labels, x, v, m, rho, e, h, dim, S=None, D13=None, alpha=None, visc_alpha=None):
    """The merged particle of every group (labels 0..G-1), as a dict of per-group arrays: x, v, m, rho, e,
    h and, where given, S, D13, alpha, visc_alpha; and ``heat`` (J, per group), the kinetic energy of the
    members' motion relative to their centre of mass that went into internal energy.  SI units; the rules
    are the module's."""
    mass = group_sums(labels, m)
    out = {"m": mass}
    out["x"] = group_sums(labels, m[:, None] * x) / mass[:, None]
    mom = group_sums(labels, m[:, None] * v)
    out["v"] = mom / mass[:, None]
    ke = group_sums(labels, 0.5 * m * np.sum(v * v, axis=1))
    ke_cm = 0.5 * mass * np.sum(out["v"] ** 2, axis=1)
    out["heat"] = np.maximum(ke - ke_cm, 0.0)
    out["e"] = (group_sums(labels, m * e) + ke - ke_cm) / mass
    vol_k = m / rho
    vol = group_sums(labels, vol_k)
    out["rho"] = mass / vol
    out["h"] = group_sums(labels, h ** dim) ** (1.0 / dim)
    if S is not None:
        out["S"] = group_sums(labels, m[:, None, None] * S) / mass[:, None, None]
    if D13 is not None:
        out["D13"] = np.cbrt(np.clip(group_sums(labels, vol_k * D13 ** 3) / vol, 0.0, 1.0))
    if alpha is not None:
        out["alpha"] = np.maximum(vol / group_sums(labels, vol_k / alpha), 1.0)
    if visc_alpha is not None:
        va = np.full(mass.size, -np.inf)
        sel = labels >= 0
        np.maximum.at(va, labels[sel], visc_alpha[sel])
        out["visc_alpha"] = va
    return out


def merged_flaws(labels, rep, flaw_start, flaw_eps, n_active):
    """The flaws (CSR over the N old particles) with each group's flaws moved to its representative,
    ascending, and the active counts summed there (the other members are left with none):
    (flaw_start, flaw_eps, n_active)."""
    n = labels.size
    counts = np.diff(flaw_start)
    owner = np.arange(n)
    sel = labels >= 0
    owner[sel] = rep[labels[sel]]
    flaw_owner = np.repeat(owner, counts)
    order = np.lexsort((flaw_eps, flaw_owner))
    new_eps = np.ascontiguousarray(flaw_eps[order])
    new_counts = np.bincount(flaw_owner, minlength=n)
    new_start = np.zeros(n + 1, flaw_start.dtype)
    np.cumsum(new_counts, out=new_start[1:])
    new_active = np.zeros(n, np.int64)
    np.add.at(new_active, owner, np.asarray(n_active, np.int64))
    new_active = np.minimum(new_active, new_counts).astype(np.asarray(n_active).dtype)
    return new_start, new_eps, new_active
