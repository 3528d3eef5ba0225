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
search. The occupied cells are sorted by an integer key; the cells within reach are
scanned as runs along the last axis, each run one contiguous range of the
sorted particles, found from a dense key -> first-position table (counting
sort) when the grid has at most DENSE_CELLS_PER_PARTICLE cells per particle,
else by binary search in the occupied keys (argsort), so memory stays O(N)
whatever the spread (particles thrown far from the target). Along a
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
HALF_SUPPORT = 0.5 * SUPPORT
SUPPORT2 = SUPPORT * SUPPORT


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
    """Particles sorted by cell key, and the lookup from a key to its first sorted position.

    Returns order (sorted position -> particle), the grid origin, side, ncell, and either a dense table ``first`` (key -> number of particles
    with a smaller key, size n_cells + 1; counting sort) or, for a sparse grid,
    the occupied ``cell_keys`` with their ``cell_start`` (argsort), plus x and
    h in sorted order (zeros for the unused axes).
    """
    n, dim = x.shape
    origin, side, ncell = _cell_grid(x, h, box)
    keys = np.empty(n, np.int64)
    for i in prange(n):
        k = 0
        for d in range(3):
            c = 0
            if d < dim:
                c = _cell_coord(x[i, d], d, origin, side, ncell, box)
            k = k * ncell[d] + c
        keys[i] = k
    total = ncell[0] * ncell[1] * ncell[2]
    if total <= DENSE_CELLS_PER_PARTICLE * max(n, 1024):
        first = np.zeros(total + 1, np.int32)
        for i in range(n):
            first[keys[i] + 1] += 1
        for k in range(total):
            first[k + 1] += first[k]
        fill = first[:-1].copy()
        order = np.empty(n, np.int64)
        for i in range(n):
            k = keys[i]
            order[fill[k]] = i
            fill[k] += 1
        cell_keys = np.empty(0, np.int64)
        cell_start = np.empty(0, np.int64)
    else:
        first = np.empty(0, np.int32)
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
    xs = np.zeros((n, 3))
    hs = np.empty(n)
    for p in prange(n):
        i = order[p]
        hs[p] = h[i]
        for d in range(dim):
            xs[p, d] = x[i, d]
    return order, origin, side, ncell, first, cell_keys, cell_start, xs, hs


@njit(cache=True, inline="always")
def _first_position(first, cell_keys, cell_start, key):
    """Sorted position of the first particle whose cell key is >= key."""
    if first.size > 0:
        return np.int64(first[key])
    lo = 0
    hi = cell_keys.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if cell_keys[mid] < key:
            lo = mid + 1
        else:
            hi = mid
    return cell_start[lo]


@njit(cache=True, inline="always")
def _axis_range(c, nc, periodic, reach_cells):
    """First offset and count of the cells to scan along one axis."""
    width = 2 * reach_cells + 1
    if periodic and nc <= width:
        return -c, nc  # every cell once (no double visits when wrapping)
    return -reach_cells, width


@njit(cache=True, inline="always")
def _row_ranges(lo, hi, nc, periodic):
    """Cells lo..hi (unwrapped) along the row axis as up to two runs [lo1, hi1], [lo2, hi2]
    (inclusive; the second is empty, lo2 > hi2, unless a periodic row wraps)."""
    if periodic:
        if hi - lo + 1 >= nc:
            return 0, nc - 1, 1, 0
        while lo >= nc:
            lo -= nc
            hi -= nc
        while hi < 0:
            lo += nc
            hi += nc
        if lo < 0:
            return lo + nc, nc - 1, 0, hi
        if hi >= nc:
            return lo, nc - 1, 0, hi - nc
        return lo, hi, 1, 0
    return max(lo, 0), min(hi, nc - 1), 1, 0


@njit(cache=True, inline="always")
def _wrap_axis(c, nc, periodic):
    """Cell coordinate along an outer axis, wrapped (periodic) or -1 when outside (open)."""
    if periodic:
        return c % nc
    if c < 0 or c >= nc:
        return -1
    return c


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
def _r2_periodic(x0, x1, x2, xs, q, box3):
    dd = x0 - xs[q, 0]
    if box3[0] > 0.0:
        dd -= box3[0] * np.rint(dd / box3[0])
    r2 = dd * dd
    dd = x1 - xs[q, 1]
    if box3[1] > 0.0:
        dd -= box3[1] * np.rint(dd / box3[1])
    r2 += dd * dd
    dd = x2 - xs[q, 2]
    if box3[2] > 0.0:
        dd -= box3[2] * np.rint(dd / box3[2])
    return r2 + dd * dd


@njit(cache=True, parallel=True)
def _scan(dim, box3, periodic, order, origin, side, ncell, first, cell_keys, cell_start, xs, hs,
          start, idx, nrev, fill):
    """Gather, for each particle i, the j with r_ij < SUPPORT h_i and r_ij < SUPPORT h_ij.

    The cells within reach are visited as runs along the row axis (the last
    axis, contiguous in key order), so each run is one contiguous range of
    sorted particles. Count pass (fill=False): start[i+1] = count, nrev[i] =
    how many of them do not find i from their own side. Fill pass: write the
    j into idx.
    """
    n = xs.shape[0]
    row = dim - 1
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
        # cell coordinates, as the sort computed them
        k0 = _cell_coord(x0, 0, origin, side, ncell, box3)
        k1 = _cell_coord(x1, 1, origin, side, ncell, box3) if dim > 1 else 0
        k2 = _cell_coord(x2, 2, origin, side, ncell, box3) if dim > 2 else 0
        krow = k0 if dim == 1 else (k1 if dim == 2 else k2)
        oA, nA = 0, 1
        oB, nB = 0, 1
        if dim > 1:
            oA, nA = _axis_range(k0, ncell[0], box3[0] > 0.0, np.int64(np.ceil(s_i / side[0])))
        if dim > 2:
            oB, nB = _axis_range(k1, ncell[1], box3[1] > 0.0, np.int64(np.ceil(s_i / side[1])))
        reach_row = np.int64(np.ceil(s_i / side[row]))
        lo1, hi1, lo2, hi2 = _row_ranges(krow - reach_row, krow + reach_row,
                                         ncell[row], box3[row] > 0.0)
        for a in range(nA):
            cA = 0
            if dim > 1:
                cA = _wrap_axis(k0 + oA + a, ncell[0], box3[0] > 0.0)
                if cA < 0:
                    continue
            for b in range(nB):
                cB = 0
                if dim > 2:
                    cB = _wrap_axis(k1 + oB + b, ncell[1], box3[1] > 0.0)
                    if cB < 0:
                        continue
                key0 = (cA * ncell[1] + cB) * ncell[2]
                for run in range(2):
                    lo = lo1 if run == 0 else lo2
                    hi = hi1 if run == 0 else hi2
                    if lo > hi:
                        continue
                    q0 = _first_position(first, cell_keys, cell_start, key0 + lo)
                    q1 = _first_position(first, cell_keys, cell_start, key0 + hi + 1)
                    if not fill:
                        # count pass: branch-free, so the loop vectorises
                        for q in range(q0, q1):
                            if periodic:
                                r2 = _r2_periodic(x0, x1, x2, xs, q, box3)
                            else:
                                d0 = x0 - xs[q, 0]
                                d1 = x1 - xs[q, 1]
                                d2 = x2 - xs[q, 2]
                                r2 = d0 * d0 + d1 * d1 + d2 * d2
                            h_j = hs[q]
                            reach = HALF_SUPPORT * (h_i + h_j)
                            ok = (r2 < s_i2) & (r2 < reach * reach) & (q != p)
                            cnt += ok
                            rev += ok & (r2 >= SUPPORT2 * h_j * h_j)
                        continue
                    for q in range(q0, q1):
                        if periodic:
                            r2 = _r2_periodic(x0, x1, x2, xs, q, box3)
                        else:
                            d0 = x0 - xs[q, 0]
                            d1 = x1 - xs[q, 1]
                            d2 = x2 - xs[q, 2]
                            r2 = d0 * d0 + d1 * d1 + d2 * d2
                        if r2 >= s_i2 or q == p:
                            continue
                        reach = HALF_SUPPORT * (h_i + hs[q])
                        if r2 < reach * reach:
                            idx[base + cnt] = order[q]
                            cnt += 1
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
    n, dim = x.shape
    order, origin, side, ncell, first, cell_keys, cell_start, xs, hs = _sorted_cells(x, h, box)
    box3 = np.zeros(3)
    periodic = False
    for d in range(dim):
        box3[d] = box[d]
        if box[d] > 0.0:
            periodic = True
    gstart = np.zeros(n + 1, np.int64)
    nrev = np.zeros(n, np.int64)
    dummy = np.empty(0, np.int32)
    _scan(dim, box3, periodic, order, origin, side, ncell, first, cell_keys, cell_start, xs, hs,
          gstart, dummy, nrev, False)
    for i in range(n):
        gstart[i + 1] += gstart[i]
    gidx = np.empty(gstart[n], np.int32)
    _scan(dim, box3, periodic, order, origin, side, ncell, first, cell_keys, cell_start, xs, hs,
          gstart, gidx, nrev, True)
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
