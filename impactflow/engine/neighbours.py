"""Neighbour search with cell-linked lists (sorted cell keys), parallel, variable h.

A pair (i, j), j != i, interacts when r_ij < SUPPORT * h_ij with the symmetric
h_ij = (h_i + h_j)/2, so the lists are symmetric: j in N(i) <=> i in N(j).

Cells have side CELL_FRACTION * SUPPORT * median(h); particle i gathers the candidates
within its own reach s_i = SUPPORT h_i (scanning as many cells as that
takes), and keeps j when r_ij < SUPPORT h_ij. Since SUPPORT h_ij <=
max(s_i, s_j), every interacting pair is found from at least one side; the
pairs found from one side only (a small particle next to a large one) are
added to the other side's list, so the lists come out symmetric and a few
large-h particles (hot, expanded, ejected) do not inflate every particle's
search. The occupied cells are kept as a sorted array of integer keys; a
dense key -> cell table replaces the binary search when the grid has at
most DENSE_CELLS_PER_PARTICLE cells per particle, so memory stays O(N)
whatever the spread (particles thrown far from the target fall back to the
search). Along a
periodic axis (box[d] > 0, domain [0, box[d])) cells wrap and distances use the
minimum image; open axes use the particles' bounding box.

The result is in compressed-row form: the neighbours of i are
``nbr_idx[nbr_start[i]:nbr_start[i+1]]`` (int32 indices).
"""
import numpy as np
from numba import njit, prange

from .kernels import SUPPORT

MAX_CELLS_PER_AXIS = 1 << 20  # keeps the linear cell key within int64 in 3-D
# a dense key -> cell table (int32) is used when the cell grid has at most this many
# cells per particle (<= 32 B per particle); otherwise binary search in the sorted keys
DENSE_CELLS_PER_PARTICLE = 8
# cell side as a fraction of the median support: 1/2 scans 5^3 cells of side h (3.7x the
# support volume in candidates) instead of 3^3 cells of side 2h (6.4x)
CELL_FRACTION = 0.5


@njit(cache=True)
def _cell_grid(x, h, box):
    """Cell origin, cell side and cell counts per axis."""
    n, dim = x.shape
    side_min = CELL_FRACTION * SUPPORT * np.median(h)
    origin = np.zeros(3)
    side = np.ones(3)
    ncell = np.ones(3, np.int64)
    for d in range(dim):
        if box[d] > 0.0:
            origin[d] = 0.0
            nc = max(1, int(box[d] / side_min))
            ncell[d] = nc
            side[d] = box[d] / nc
        else:
            lo = np.inf
            hi = -np.inf
            for i in range(n):
                if x[i, d] < lo:
                    lo = x[i, d]
                if x[i, d] > hi:
                    hi = x[i, d]
            origin[d] = lo
            extent = hi - lo
            s = side_min
            if extent / s > MAX_CELLS_PER_AXIS - 2:
                s = extent / (MAX_CELLS_PER_AXIS - 2)
            side[d] = s
            ncell[d] = int(extent / s) + 1
    return origin, side, ncell


@njit(cache=True, inline="always")
def _cell_coord(xv, d, origin, side, ncell, box):
    c = int(np.floor((xv - origin[d]) / side[d]))
    if box[d] > 0.0:
        c = c % ncell[d]
    elif c >= ncell[d]:
        c = ncell[d] - 1
    if c < 0:
        c = 0
    return c


@njit(cache=True, parallel=True)
def _sorted_cells(x, h, box):
    n, dim = x.shape
    origin, side, ncell = _cell_grid(x, h, box)
    coord = np.zeros((n, 3), np.int64)
    keys = np.empty(n, np.int64)
    for i in prange(n):
        k = 0
        for d in range(3):
            c = 0
            if d < dim:
                c = _cell_coord(x[i, d], d, origin, side, ncell, box)
            coord[i, d] = c
            k = k * ncell[d] + c
        keys[i] = k
    order = np.argsort(keys)
    ncells = 0
    for p in range(n):
        if p == 0 or keys[order[p]] != keys[order[p - 1]]:
            ncells += 1
    cell_keys = np.empty(ncells, np.int64)
    cell_start = np.empty(ncells + 1, np.int64)
    c = -1
    for p in range(n):
        k = keys[order[p]]
        if p == 0 or k != keys[order[p - 1]]:
            c += 1
            cell_keys[c] = k
            cell_start[c] = p
    cell_start[ncells] = n
    # positions and h in cell order: the candidate loop then reads memory in sequence
    xs = np.empty((n, 3))
    hs = np.empty(n)
    for p in prange(n):
        i = order[p]
        hs[p] = h[i]
        for d in range(3):
            xs[p, d] = x[i, d] if d < dim else 0.0
    return order, coord, side, ncell, cell_keys, cell_start, xs, hs


@njit(cache=True, inline="always")
def _find_cell(cell_keys, key):
    lo = 0
    hi = cell_keys.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if cell_keys[mid] < key:
            lo = mid + 1
        else:
            hi = mid
    if lo < cell_keys.size and cell_keys[lo] == key:
        return lo
    return -1


@njit(cache=True)
def _dense_table(cell_keys, ncell, n):
    """key -> cell index (int32, -1 empty) when the grid is small enough, else an empty array."""
    total = ncell[0] * ncell[1] * ncell[2]
    if total > DENSE_CELLS_PER_PARTICLE * max(n, 1024):
        return np.empty(0, np.int32)
    dense = np.full(total, -1, np.int32)
    for c in range(cell_keys.size):
        dense[cell_keys[c]] = c
    return dense


@njit(cache=True, inline="always")
def _axis_range(c, nc, periodic, reach_cells):
    """First offset and count of the cells to scan along one axis."""
    width = 2 * reach_cells + 1
    if periodic and nc <= width:
        return -c, nc  # every cell once (no double visits when wrapping)
    return -reach_cells, width


@njit(cache=True, inline="always")
def pair_r2(x, i, j, box, dim):
    """|x_i - x_j|^2 with the minimum image along periodic axes."""
    r2 = 0.0
    for d in range(dim):
        dd = x[i, d] - x[j, d]
        if box[d] > 0.0:
            dd -= box[d] * np.rint(dd / box[d])
        r2 += dd * dd
    return r2


@njit(cache=True, inline="always")
def _r2_sorted(x0, x1, x2, xs, q, box, dim):
    dd = x0 - xs[q, 0]
    if box[0] > 0.0:
        dd -= box[0] * np.rint(dd / box[0])
    r2 = dd * dd
    if dim > 1:
        dd = x1 - xs[q, 1]
        if box[1] > 0.0:
            dd -= box[1] * np.rint(dd / box[1])
        r2 += dd * dd
    if dim > 2:
        dd = x2 - xs[q, 2]
        if box[2] > 0.0:
            dd -= box[2] * np.rint(dd / box[2])
        r2 += dd * dd
    return r2


@njit(cache=True, parallel=True)
def _scan(x, h, box, order, coord, side, ncell, cell_keys, dense, cell_start, xs, hs, start, idx, nrev, fill):
    """Gather, for each particle i, the j with r_ij < SUPPORT h_i and r_ij < SUPPORT h_ij.

    Count pass (fill=False): start[i+1] = count, nrev[i] = how many of them
    do not find i from their own side. Fill pass: write the j into idx.
    """
    n, dim = x.shape
    for p in prange(n):
        i = order[p]
        h_i = hs[p]
        x0 = xs[p, 0]
        x1 = xs[p, 1]
        x2 = xs[p, 2]
        s_i = SUPPORT * h_i
        s_i2 = s_i * s_i
        cnt = 0
        rev = 0
        base = start[i] if fill else 0
        ra = np.int64(np.ceil(s_i / side[0]))
        o0, n0 = _axis_range(coord[i, 0], ncell[0], box[0] > 0.0, ra)
        o1, n1 = 0, 1
        o2, n2 = 0, 1
        if dim > 1:
            o1, n1 = _axis_range(coord[i, 1], ncell[1], box[1] > 0.0, np.int64(np.ceil(s_i / side[1])))
        if dim > 2:
            o2, n2 = _axis_range(coord[i, 2], ncell[2], box[2] > 0.0, np.int64(np.ceil(s_i / side[2])))
        for a in range(n0):
            c0 = coord[i, 0] + o0 + a
            if box[0] > 0.0:
                c0 = c0 % ncell[0]
            elif c0 < 0 or c0 >= ncell[0]:
                continue
            for b in range(n1):
                c1 = coord[i, 1] + o1 + b
                if dim > 1:
                    if box[1] > 0.0:
                        c1 = c1 % ncell[1]
                    elif c1 < 0 or c1 >= ncell[1]:
                        continue
                for c in range(n2):
                    c2 = coord[i, 2] + o2 + c
                    if dim > 2:
                        if box[2] > 0.0:
                            c2 = c2 % ncell[2]
                        elif c2 < 0 or c2 >= ncell[2]:
                            continue
                    key = (c0 * ncell[1] + c1) * ncell[2] + c2
                    if dense.size > 0:
                        cell = dense[key]
                    else:
                        cell = _find_cell(cell_keys, key)
                    if cell < 0:
                        continue
                    for q in range(cell_start[cell], cell_start[cell + 1]):
                        if q == p:
                            continue
                        r2 = _r2_sorted(x0, x1, x2, xs, q, box, dim)
                        if r2 >= s_i2:
                            continue
                        h_j = hs[q]
                        reach = SUPPORT * 0.5 * (h_i + h_j)
                        if r2 < reach * reach:
                            if fill:
                                idx[base + cnt] = order[q]
                            cnt += 1
                            s_j = SUPPORT * h_j
                            if r2 >= s_j * s_j:
                                rev += 1
        if not fill:
            start[i + 1] = cnt
            nrev[i] = rev


@njit(cache=True)
def build_neighbours(x, h, box):
    """Neighbour lists of all particles.

    x: (N, dim) positions (m); h: (N,) smoothing lengths (m); box: (dim,)
    periodic lengths (m), 0 for an open axis. Returns (nbr_start int64 (N+1),
    nbr_idx int32). A periodic axis must be longer than twice the support.
    """
    n = x.shape[0]
    order, coord, side, ncell, cell_keys, cell_start, xs, hs = _sorted_cells(x, h, box)
    dense = _dense_table(cell_keys, ncell, n)
    gstart = np.zeros(n + 1, np.int64)
    nrev = np.zeros(n, np.int64)
    dummy = np.empty(0, np.int32)
    _scan(x, h, box, order, coord, side, ncell, cell_keys, dense, cell_start, xs, hs, gstart, dummy, nrev, False)
    for i in range(n):
        gstart[i + 1] += gstart[i]
    gidx = np.empty(gstart[n], np.int32)
    _scan(x, h, box, order, coord, side, ncell, cell_keys, dense, cell_start, xs, hs, gstart, gidx, nrev, True)
    if nrev.sum() == 0:
        return gstart, gidx
    # add the pairs found from one side only to the other side's list
    extra = np.zeros(n, np.int64)
    for i in range(n):
        if nrev[i] == 0:
            continue
        for q in range(gstart[i], gstart[i + 1]):
            j = gidx[q]
            sj = SUPPORT * h[j]
            if pair_r2(x, i, j, box, x.shape[1]) >= sj * sj:
                extra[j] += 1
    nbr_start = np.zeros(n + 1, np.int64)
    for i in range(n):
        nbr_start[i + 1] = nbr_start[i] + (gstart[i + 1] - gstart[i]) + extra[i]
    nbr_idx = np.empty(nbr_start[n], np.int32)
    fillpos = np.empty(n, np.int64)
    for i in range(n):
        k = nbr_start[i]
        for q in range(gstart[i], gstart[i + 1]):
            nbr_idx[k] = gidx[q]
            k += 1
        fillpos[i] = k
    for i in range(n):
        if nrev[i] == 0:
            continue
        for q in range(gstart[i], gstart[i + 1]):
            j = gidx[q]
            sj = SUPPORT * h[j]
            if pair_r2(x, i, j, box, x.shape[1]) >= sj * sj:
                nbr_idx[fillpos[j]] = i
                fillpos[j] += 1
    return nbr_start, nbr_idx


def brute_force_neighbours(x, h, box):
    """Reference O(N^2) neighbour sets (numpy), for tests."""
    n, dim = x.shape
    dx = x[:, None, :] - x[None, :, :]
    for d in range(dim):
        if box[d] > 0:
            dx[..., d] -= box[d] * np.rint(dx[..., d] / box[d])
    r = np.sqrt((dx ** 2).sum(-1))
    reach = SUPPORT * 0.5 * (h[:, None] + h[None, :])
    mask = (r < reach) & ~np.eye(n, dtype=bool)
    return [set(np.nonzero(mask[i])[0].tolist()) for i in range(n)]
