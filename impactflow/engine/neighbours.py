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
sort) when the grid has at most DENSE_CELLS_PER_PARTICLE cells per particle
or DENSE_CELLS_ALWAYS cells in all, else by binary search in the occupied keys (argsort), so memory stays O(N)
whatever the spread (particles thrown far from the target). Along a
periodic axis (box[d] > 0, domain [0, box[d])) cells wrap and distances use the
minimum image; open axes use the particles' bounding box.

The result is in compressed-row form: the neighbours of i are
``nbr_idx[nbr_start[i]:nbr_start[i+1]]`` (int32 indices).
"""
import numpy as np
from numba import get_thread_id, njit, prange

from .kernels import SUPPORT

MAX_CELLS_PER_AXIS = 1 << 20  # keeps the linear cell key within int64 in 3-D
# a dense key -> cell table (int32) is used when the cell grid has at most this many
# cells per particle (<= 32 B per particle), or at most DENSE_CELLS_ALWAYS cells in all;
# otherwise binary search in the sorted keys
DENSE_CELLS_PER_PARTICLE = 8
# up to 2^22 cells (a 16 MiB table) the dense table is used whatever the particle count: a graded
# 3-D target with ejecta thrown far (deep_impact.toml at 10 ms: 8.5e3 particles in 8.6e5 cells,
# 100 per particle) paid a binary search per scanned run, 105 ms a build against 45 ms dense
DENSE_CELLS_ALWAYS = 1 << 22
# cell side as a fraction of the median support: 1/2 scans 5^3 cells of side h (3.7x the
# support volume in candidates) instead of 3^3 cells of side 2h (6.4x)
CELL_FRACTION = 0.5
# two cell levels (3-D): a particle whose reach spans more than this many cells of the median grid scans a
# second, coarser grid instead (cells of CELL_FRACTION x SUPPORT x the median h of those particles).  In a
# graded 3-D target the fine zone holds most particles, so the median grid is fine, and each coarse particle
# (h up to 30x larger) scanned (2 x 60 + 1)^2 rows of it: deep_impact.toml at cppr 4 (12 097 particles) spent
# 1 s per build, 93 % of its step, against 35 ms for the pair loops (2026-12-25: 547 -> 97-112 ms per step).
# The second grid is used only where those particles' rows of the median grid outnumber the others'
# COARSE_ROW_RATIO times: deep_impact.toml at t = 0 has a ratio of 11 at cppr 2, where the second grid cost
# 8 % more per step (35.8-36.8 -> 39.3-39.7 ms), 28 at cppr 2.83 (56.6 -> 59.3 ms), 46 at cppr 4 (547 -> 97-116 ms)
# Where the median grid is too large for the dense table (binary search per scanned row, about 3x a dense row's
# cost), the second grid pays at a lower ratio: the oblique scene (campaigns/oblique_scene.toml) at cppr 5.66 in
# 3-D, mirrored (44 089 particles, 1.1e7 cells), has a ratio of 34 and took 1 627 ms per build on the median grid
# against 296 ms on two (2026-12-25, 1 thread; the search was 386 of 575 ms per step)
COARSE_REACH_CELLS = 2
COARSE_ROW_RATIO = 35.0
COARSE_ROW_RATIO_SPARSE = 12.0
HALF_SUPPORT = 0.5 * SUPPORT
# slots past the lists' end where the branch-free fill pass drops rejected candidates
# (one per thread, thread id modulo this)
SPARE_SLOTS = 64
SUPPORT2 = SUPPORT * SUPPORT


@njit(cache=True)
def _cell_grid(x, h, box):
    """Cell origin, cell side and cell counts per axis."""
    return _grid_of_side(x, box, CELL_FRACTION * SUPPORT * np.median(h))


@njit(cache=True)
def _grid_of_side(x, box, side_min):
    """Cell origin, cell side and cell counts per axis for cells of side side_min (m; larger where the
    extent would need more than MAX_CELLS_PER_AXIS)."""
    n, dim = x.shape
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
def _cell_keys(x, box, origin, side, ncell, keys):
    """Linear cell key of every particle into keys (int64)."""
    n, dim = x.shape
    for i in prange(n):
        k = 0
        for d in range(3):
            c = 0
            if d < dim:
                c = _cell_coord(x[i, d], d, origin, side, ncell, box)
            k = k * ncell[d] + c
        keys[i] = k


@njit(cache=True)
def _counting_sort(keys, first, order):
    """Dense grid: first[k] = number of particles with a smaller key (first has n_cells + 1
    entries), order = particles by key (stable)."""
    n = keys.size
    first[:] = 0
    for i in range(n):
        first[keys[i] + 1] += 1
    for k in range(first.size - 1):
        first[k + 1] += first[k]
    for i in range(n):
        k = keys[i]
        order[first[k]] = i
        first[k] += 1
    # first[k] now holds the end of cell k: shift back to the starts
    for k in range(first.size - 1, 0, -1):
        first[k] = first[k - 1]
    first[0] = 0


@njit(cache=True)
def _sparse_sort(keys, order):
    """Sparse grid: order by argsort, and the occupied cells' keys with their first positions."""
    n = keys.size
    order[:] = np.argsort(keys)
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
    return cell_keys, cell_start


@njit(cache=True, parallel=True)
def _gather_sorted(x, h, order, xs, hs):
    """Positions and h in cell order (zeros on the unused axes): the candidate loop then
    reads memory in sequence."""
    n, dim = x.shape
    for p in prange(n):
        i = order[p]
        hs[p] = h[i]
        for d in range(3):
            xs[p, d] = x[i, d] if d < dim else 0.0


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
def _reach_cells(s, side, nc):
    """Cells within reach s of a cell along an axis of nc cells of side `side`, at most nc
    (a huge h then scans the whole axis once, and the cell arithmetic cannot overflow)."""
    r = s / side
    if r >= nc:
        return nc
    return np.int64(np.ceil(r))


@njit(cache=True)
def first_bad_particle(x, h):
    """Index of the first particle with a non-finite position or a smoothing length that
    is not finite and positive, or -1."""
    n, dim = x.shape
    for i in range(n):
        if not (h[i] > 0.0 and h[i] < np.inf):
            return i
        for d in range(dim):
            if not np.isfinite(x[i, d]):
                return i
    return -1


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


@njit(cache=True, inline="always")
def _candidate(periodic, x0, x1, x2, xs, hs, q, p, h_i, s_i2, box3):
    """Sorted particle q against particle p at (x0, x1, x2) with h_i: (kept, one-sided).

    Kept when q != p, r < SUPPORT h_i (p's own reach, s_i2 = its square) and
    r < SUPPORT h_ij; one-sided when q would not find p from its own side
    (r >= SUPPORT h_q). Branch-free, so that both scan passes vectorise and
    agree exactly on what they keep.
    """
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
    return ok, r2 >= SUPPORT2 * h_j * h_j


@njit(cache=True, parallel=True)
def _scan(dim, box3, periodic, order, origin, side, ncell, first, cell_keys, cell_start, xs, hs,
          level, query_level, start, idx, nrev, fill):
    """Gather, for each particle i with level[i] == query_level, the j with r_ij < SUPPORT h_i and
    r_ij < SUPPORT h_ij (the other particles' lists are left to the scan of their own level's grid).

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
        if level[i] != query_level:
            continue
        h_i = hs[p]
        x0 = xs[p, 0]
        x1 = xs[p, 1]
        x2 = xs[p, 2]
        s_i = SUPPORT * h_i
        s_i2 = s_i * s_i
        cnt = 0
        rev = 0
        base = start[i] if fill else 0
        limit = start[i + 1] if fill else 0
        spare = idx.size - 1 - get_thread_id() % SPARE_SLOTS if fill else 0
        # cell coordinates, as the sort computed them
        k0 = _cell_coord(x0, 0, origin, side, ncell, box3)
        k1 = _cell_coord(x1, 1, origin, side, ncell, box3) if dim > 1 else 0
        k2 = _cell_coord(x2, 2, origin, side, ncell, box3) if dim > 2 else 0
        krow = k0 if dim == 1 else (k1 if dim == 2 else k2)
        oA, nA = 0, 1
        oB, nB = 0, 1
        if dim > 1:
            oA, nA = _axis_range(k0, ncell[0], box3[0] > 0.0, _reach_cells(s_i, side[0], ncell[0]))
        if dim > 2:
            oB, nB = _axis_range(k1, ncell[1], box3[1] > 0.0, _reach_cells(s_i, side[1], ncell[1]))
        reach_row = _reach_cells(s_i, side[row], ncell[row])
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
                            ok, one_sided = _candidate(periodic, x0, x1, x2, xs, hs, q, p, h_i, s_i2, box3)
                            cnt += ok
                            rev += ok & one_sided
                        continue
                    # fill pass: branch-free too, each candidate written at the list's end
                    # and kept when it qualifies; the list's own slots are exactly its
                    # count, so the one slot past the end is the thread's spare slot
                    for q in range(q0, q1):
                        ok, _ = _candidate(periodic, x0, x1, x2, xs, hs, q, p, h_i, s_i2, box3)
                        pos = base + cnt
                        if pos >= limit:
                            pos = spare
                        idx[pos] = order[q]
                        cnt += ok
        if not fill:
            start[i + 1] = cnt
            nrev[i] = rev


@njit(cache=True, inline="always")
def _misses(x, h, box, dim, j, i):
    """Particle j's own scan (reach SUPPORT h_j) does not reach particle i."""
    return pair_r2(x, i, j, box, dim) >= SUPPORT2 * h[j] * h[j]


@njit(cache=True)
def _add_one_sided_pairs(x, h, box, start, idx, nrev, extra, own):
    """Make the lists symmetric in place: the pairs that only the smaller-h side found
    are appended to the other side's list.

    start/idx hold each particle's own finds (compact CSR, idx with room for sum(nrev)
    more entries). extra and own are scratch (int64, N). Returns the new total.
    """
    n, dim = x.shape
    extra[:] = 0
    for i in range(n):
        if nrev[i] == 0:
            continue
        for q in range(start[i], start[i + 1]):
            j = idx[q]
            if _misses(x, h, box, dim, j, i):
                extra[j] += 1
    # new start of i = old start + extras of all particles before i; move lists backwards
    # (destinations never lie below their sources) and keep each own count
    shift = 0
    for i in range(n):
        e = extra[i]
        extra[i] = shift
        shift += e
    total = start[n] + shift
    old_end = start[n]
    for i in range(n - 1, -1, -1):
        old_start = start[i]
        cnt = old_end - old_start
        new_start = old_start + extra[i]
        if extra[i] > 0:
            for k in range(cnt - 1, -1, -1):
                idx[new_start + k] = idx[old_start + k]
        own[i] = cnt
        old_end = old_start
        start[i] = new_start
    start[n] = total
    for i in range(n):
        extra[i] = start[i] + own[i]  # next free slot of i's list
    for i in range(n):
        if nrev[i] == 0:
            continue
        for q in range(start[i], start[i] + own[i]):
            j = idx[q]
            if _misses(x, h, box, dim, j, i):
                idx[extra[j]] = i
                extra[j] += 1
    return total


@njit(cache=True, parallel=True)
def _count_total(start, nrev):
    """Prefix-sum the counts in start[1:] into CSR starts; returns sum(nrev)."""
    n = nrev.size
    for i in range(n):
        start[i + 1] += start[i]
    r = 0
    for i in prange(n):
        r += nrev[i]
    return r


def _is_dense(ncell, n):
    """Whether a grid of ncell cells (per axis) for n particles gets the dense key -> cell table."""
    return int(ncell[0] * ncell[1] * ncell[2]) <= max(DENSE_CELLS_PER_PARTICLE * n, DENSE_CELLS_ALWAYS)


def reach_rows(h, side):
    """The large-reach particles of a grid of cell side `side` (m): (mask of those whose reach SUPPORT h spans more
    than COARSE_REACH_CELLS cells, their rows of the grid scanned, the other particles' rows), a particle scanning
    (2 ceil(SUPPORT h / side) + 1)^2 rows."""
    big = SUPPORT * h > COARSE_REACH_CELLS * side
    rows = (2.0 * np.ceil(SUPPORT * h / side) + 1.0) ** 2
    return big, float(rows[big].sum()), float(rows[~big].sum())


def use_second_grid(rows_big, rows_small, dense):
    """Whether the large-reach particles scan a second, coarser grid: their rows of the median grid (rows_big)
    outnumber the others' (rows_small) more than COARSE_ROW_RATIO times, or COARSE_ROW_RATIO_SPARSE times where the
    median grid is searched by binary search (dense False), each row then costing about 3x."""
    return rows_big > (COARSE_ROW_RATIO if dense else COARSE_ROW_RATIO_SPARSE) * rows_small


class NeighbourSearch:
    """Neighbour lists rebuilt at every rate evaluation into buffers kept between builds.

    No allocation per step once the buffers have grown to the run's size (the list
    buffer keeps LIST_SLACK spare room), and so no heap churn: a run's peak memory is
    its state plus one list. `build` returns (nbr_start int64 (N+1), nbr_idx int32);
    both are views into the buffers, valid until the next build.
    """

    LIST_SLACK = 1.02

    def __init__(self):
        self._n = -1
        self._first = np.zeros(1, np.int32)
        self._idx = np.zeros(0, np.int32)

    def _ensure_coarse(self, n):
        """The second (coarse) grid's sort buffers."""
        if getattr(self, "_n_coarse", -1) != n:
            self._n_coarse = n
            self.order_c = np.empty(n, np.int64)
            self.xs_c = np.zeros((n, 3))
            self.hs_c = np.empty(n)
            self.keys_c = self.hs_c.view(np.int64)
            self._first_c = np.zeros(1, np.int32)

    def _sorted_grid(self, x, h, box, origin, side, ncell, keys, order, xs, hs, first_buf):
        """Sort the particles into the cell grid (origin, side, ncell): (first, cell_keys, cell_start, first
        buffer), and x, h gathered in cell order into xs, hs (keys lives in hs's memory)."""
        n = x.shape[0]
        _cell_keys(x, box, origin, side, ncell, keys)
        total_cells = int(ncell[0] * ncell[1] * ncell[2])
        if _is_dense(ncell, n):
            if first_buf.size < total_cells + 1:
                first_buf = np.empty(int(1.25 * total_cells) + 1, np.int32)
            first = first_buf[:total_cells + 1]
            _counting_sort(keys, first, order)
            cell_keys = np.empty(0, np.int64)
            cell_start = np.empty(0, np.int64)
        else:
            first = np.empty(0, np.int32)
            cell_keys, cell_start = _sparse_sort(keys, order)
        _gather_sorted(x, h, order, xs, hs)
        return first, cell_keys, cell_start, first_buf

    def _ensure(self, n):
        if n != self._n:
            self._n = n
            self.level = np.zeros(n, np.int8)
            self.order = np.empty(n, np.int64)
            self.xs = np.zeros((n, 3))
            self.hs = np.empty(n)
            # the cell keys live in hs's memory: they are dead once the particles are sorted,
            # before hs is filled (and hs is dead again after the scan: scratch for the fix-up)
            self.keys = self.hs.view(np.int64)
            self.start = np.zeros(n + 1, np.int64)
            self.nrev = np.zeros(n, np.int32)

    def build(self, x, h, box):
        """Lists of all particles: x (N, dim) m, h (N,) m, box (dim,) periodic lengths (m, 0 = open)."""
        n, dim = x.shape
        bad = first_bad_particle(x, h)
        if bad >= 0:
            # the cell arithmetic needs finite positions and h > 0: stop with the particle named
            raise ValueError(f"neighbour search: particle {bad} has x = {x[bad].tolist()} m, h = {h[bad]!r} m "
                             f"(positions must be finite and h finite and > 0)")
        self._ensure(n)
        origin, side, ncell = _cell_grid(x, h, box)
        # 3-D: the particles whose reach spans more than COARSE_REACH_CELLS cells scan a coarser grid
        level = self.level
        coarse = None
        if dim == 3:
            big, rows_big, rows_small = reach_rows(h, float(side.min()))
            level[:] = big
            # only where their rows of the median grid outnumber the others' enough (use_second_grid)
            if big.any() and not use_second_grid(rows_big, rows_small, _is_dense(ncell, n)):
                level[:] = 0
            if level.any():
                self._ensure_coarse(n)
                side_c = CELL_FRACTION * SUPPORT * float(np.median(h[level.view(np.bool_)]))
                coarse = _grid_of_side(x, box, side_c)
        else:
            level[:] = 0
        first, cell_keys, cell_start, self._first = self._sorted_grid(
            x, h, box, origin, side, ncell, self.keys, self.order, self.xs, self.hs, self._first)
        box3 = np.zeros(3)
        box3[:dim] = box
        periodic = bool(np.any(box3 > 0.0))
        start = self.start
        start[0] = 0
        grids = [(dim, box3, periodic, self.order, origin, side, ncell, first, cell_keys, cell_start,
                  self.xs, self.hs, level, 0)]
        if coarse is not None:
            first_c, keys_c, start_c, self._first_c = self._sorted_grid(
                x, h, box, *coarse, self.keys_c, self.order_c, self.xs_c, self.hs_c, self._first_c)
            grids.append((dim, box3, periodic, self.order_c, *coarse, first_c, keys_c, start_c,
                          self.xs_c, self.hs_c, level, 1))
        for args in grids:
            _scan(*args, start, self._idx, self.nrev, False)
        n_rev = int(_count_total(start, self.nrev))
        need = int(start[n]) + n_rev + SPARE_SLOTS  # + the fill pass's spare slots
        if self._idx.size < need:
            # 2 % room at first; a list that keeps growing (compression) grows by 10 % steps,
            # not by a reallocation at every build
            grown = 1.1 * self._idx.size if self._idx.size else 0.0
            self._idx = np.empty(int(max(self.LIST_SLACK * need, grown)), np.int32)
        for args in grids:
            _scan(*args, start, self._idx, self.nrev, True)
        total = int(start[n])
        if n_rev > 0:
            # keys (hs's memory) and xs are dead after the scan: scratch for the symmetrising
            # pass (order is kept: the pair loops visit particles in cell order)
            total = _add_one_sided_pairs(x, h, box, start, self._idx, self.nrev, self.keys,
                                         self.xs.reshape(-1).view(np.int64)[:n])
        return start, self._idx[:total]


@njit(cache=True, parallel=True)
def moved_beyond_skin(x, h, x_ref, h_ref, skin, box):
    """How many particles have used up their half of the Verlet skin since the lists were built.

    Lists built with h_b,k = (1 + skin_k) h_ref,k hold every pair with r_ref < (SUPPORT/2) (h_b,i + h_b,j).
    They still hold every pair with r < SUPPORT h_ij while each particle k keeps
    |x_k - x_ref,k| + (SUPPORT/2) max(0, h_k - h_ref,k) < (SUPPORT/2) skin_k h_ref,k:
    summed over i and j, by the triangle inequality (minimum image along periodic axes).
    x, x_ref (N, dim) m; h, h_ref (N,) m; skin (N,) each particle's skin, a fraction of its h; box (dim,) m.
    A non-finite entry counts.
    """
    n, dim = x.shape
    bad = 0
    for i in prange(n):
        d2 = 0.0
        for d in range(dim):
            dd = x[i, d] - x_ref[i, d]
            if box[d] > 0.0:
                dd -= box[d] * np.rint(dd / box[d])
            d2 += dd * dd
        grow = h[i] - h_ref[i]
        if not grow > 0.0:
            grow = 0.0
        allow = HALF_SUPPORT * (skin[i] * h_ref[i] - grow)
        if not (allow > 0.0 and d2 < allow * allow):
            bad += 1
    return bad


#: a particle's skin lasts about this many steps at its speed at the build (VerletReference, `travel_steps`)
SKIN_TRAVEL_STEPS = 8
#: the largest skin a particle's speed gives it, a fraction of its h (the lists of a fast particle reach
#: at most (1 + this) times its support).  Measured (docs/performance.md): 2 takes 1.4-1.6x the steps of 1 per
#: wall second in Deep Impact's jet phase at cppr 4, 4 fewer again; 0.5 fewer still
SKIN_MAX = 2.0


def speed_skin(skin, h, v, dt, travel_steps=SKIN_TRAVEL_STEPS, skin_max=SKIN_MAX):
    """Each particle's skin (a fraction of its h, m): at least ``skin``, and wide enough for it to travel
    ``travel_steps`` steps of dt (s) at its speed |v| (m/s) before it has used up its half,
    (SUPPORT/2) skin_k h_k >= travel_steps |v_k| dt, up to ``skin_max`` (never below ``skin``).  Without
    it one fast particle (an ejecta jet at km/s crosses the uniform skin in a step or two) rebuilt every
    list at nearly every step: Deep Impact at cppr 4, 1 265 builds in 1 425 steps, the search 281 of 321
    ms per step."""
    if v is None or not dt or travel_steps <= 0:
        return np.full(h.shape, skin)
    speed = np.sqrt(np.sum(v * v, axis=1))
    with np.errstate(divide="ignore", invalid="ignore"):
        need = travel_steps * speed * dt / (HALF_SUPPORT * h)
    need = np.where(np.isfinite(need), need, skin)
    return np.clip(need, skin, max(skin, skin_max))


class VerletReference:
    """The state (x_ref, h_ref, each particle's skin; RZ: the mirrored particles) the reused neighbour
    lists were built for.

    skin: the least skin, a fraction of h; a particle moving fast at the build gets a wider one
    (`speed_skin`: ``travel_steps`` steps at its speed, up to SKIN_MAX; travel_steps 0: the same skin for
    every particle).  The lists reach (SUPPORT/2) (h_b,i + h_b,j), h_b = (1 + skin_k) h_ref.
    `update(x, h, box, v, dt)` takes a new reference when a particle has used up its half of its skin
    (`moved_beyond_skin`) and says when the lists must be built; they are always built from the
    reference, so a restart that restores it (`restore`) rebuilds the lists the uninterrupted run had.
    """

    def __init__(self, skin, n, dim, travel_steps=SKIN_TRAVEL_STEPS):
        self.skin = float(skin)
        self.travel_steps = int(travel_steps)
        self.x = np.zeros((n, dim))
        self.h = np.zeros(n)
        self.s = np.full(n, self.skin)  # each particle's skin at the reference, a fraction of h
        self.h_build = np.zeros(n)
        self.valid = False   # a reference is recorded
        self.built = False   # the lists in the search's buffers are this reference's
        self.ghosts = None   # RZ: indices of the mirrored particles
        self.restored = False  # the reference is a restart's: its lists rebuilt, not a new build

    def update(self, x, h, box, v=None, dt=0.0):
        """Make the reference valid for the state (x, h; velocities v m/s and the step dt s set the new
        reference's skins): a new one when there is none or a particle has used up its half of its
        skin; returns True when the lists must be (re)built from the reference (a new one, or a
        restart's restored one not built yet)."""
        if not self.valid or moved_beyond_skin(x, h, self.x, self.h, self.s, box) > 0:
            self.set(x, h, speed_skin(self.skin, h, v, dt, self.travel_steps))
            self.restored = False
        return not self.built

    def restore(self, x, h, s=None):
        """A restart's saved reference (s: its skins; None, a restart written before they were saved:
        the least skin): the next lists are built from it (as the uninterrupted run had them), and that
        rebuild is not counted as a build (RunStats.neighbour_builds stays the same)."""
        self.set(x, h, None if s is None else np.asarray(s, float))
        self.restored = True

    def set(self, x, h, s=None):
        """Record (x, h) and the skins s (None: the least skin) as the reference; its lists are still
        to be built."""
        self.x[...] = x
        self.h[...] = h
        self.s[...] = self.skin if s is None else s
        self.valid = True
        self.built = False

    def build_h(self):
        """(1 + skin_k) h_ref,k, the smoothing lengths the lists are built with (m)."""
        np.multiply(self.h, 1.0 + self.s, out=self.h_build)
        return self.h_build


@njit(cache=True, parallel=True)
def pairs_within_support(x, h, box, start, idx):
    """How many list entries (i, j) have r_ij < SUPPORT h_ij now: the pairs that interact, of a list
    that may hold a Verlet skin's more (a diagnostic, not for the step)."""
    n, dim = x.shape
    cnt = 0
    for i in prange(n):
        for q in range(start[i], start[i + 1]):
            j = idx[q]
            reach = HALF_SUPPORT * (h[i] + h[j])
            if pair_r2(x, i, j, box, dim) < reach * reach:
                cnt += 1
    return cnt


def build_neighbours(x, h, box):
    """Neighbour lists of all particles (fresh buffers; see `NeighbourSearch` to reuse them).

    x: (N, dim) positions (m); h: (N,) smoothing lengths (m); box: (dim,)
    periodic lengths (m), 0 for an open axis. Returns (nbr_start int64 (N+1),
    nbr_idx int32). A periodic axis must be longer than twice the support.
    """
    return NeighbourSearch().build(x, h, box)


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
