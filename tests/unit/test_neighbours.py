"""The cell-list neighbour search equals brute force, with variable h, open and periodic axes."""
import numpy as np
import pytest

from impactflow.engine.neighbours import brute_force_neighbours, build_neighbours


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_neighbours_equal_brute_force(dim, periodic):
    rng = np.random.default_rng(10 * dim + periodic)
    n = 500
    x = rng.random((n, dim))
    spacing = n ** (-1.0 / dim)
    h = rng.uniform(0.5, 2.0, n) * spacing  # strongly variable h
    box = np.full(dim, 1.0 if periodic else 0.0)
    start, idx = build_neighbours(x, h, box)
    ref = brute_force_neighbours(x, h, box)
    total = 0
    for i in range(n):
        found = idx[start[i]:start[i + 1]].tolist()
        assert len(found) == len(set(found)), "duplicate neighbour"
        assert set(found) == ref[i], f"particle {i}"
        total += len(found)
    assert total > 2 * n  # the test is not vacuous


def test_neighbours_symmetric_and_spread_bounded():
    rng = np.random.default_rng(3)
    x = rng.random((300, 3))
    x[:5] *= 1e9  # a few particles thrown very far away: no dense grid of that size
    h = np.full(300, 0.05)
    start, idx = build_neighbours(x, h, np.zeros(3))
    pairs = {(i, int(j)) for i in range(300) for j in idx[start[i]:start[i + 1]]}
    assert all((j, i) in pairs for i, j in pairs)
    ref = brute_force_neighbours(x, h, np.zeros(3))
    assert all(set(idx[start[i]:start[i + 1]].tolist()) == ref[i] for i in range(300))


def test_dense_table_over_a_spread_grid_matches_brute_force():
    # ejecta thrown tens of target sizes away: far more cells than 8 per particle, but under
    # DENSE_CELLS_ALWAYS, so the dense key table serves (deep_impact.toml at 10 ms: 2.4x faster builds)
    from impactflow.engine.neighbours import DENSE_CELLS_ALWAYS, DENSE_CELLS_PER_PARTICLE, _cell_grid
    rng = np.random.default_rng(5)
    x = rng.random((400, 3))
    x[:4] *= 12.0
    h = rng.uniform(0.03, 0.09, 400)
    _, _, ncell = _cell_grid(x, h, np.zeros(3))
    cells = int(np.prod(ncell))
    assert DENSE_CELLS_PER_PARTICLE * 400 < cells <= DENSE_CELLS_ALWAYS  # the case the rule changed
    start, idx = build_neighbours(x, h, np.zeros(3))
    ref = brute_force_neighbours(x, h, np.zeros(3))
    assert all(sorted(idx[start[i]:start[i + 1]].tolist()) == sorted(ref[i]) for i in range(400))
    assert idx.size > 2 * 400


def test_periodic_small_box_no_double_counting():
    # a box only a little longer than twice the support: each cell visited once
    rng = np.random.default_rng(4)
    x = rng.random((200, 2)) * np.array([1.0, 0.45])
    h = np.full(200, 0.1)
    box = np.array([1.0, 0.45])
    start, idx = build_neighbours(x, h, box)
    ref = brute_force_neighbours(x, h, box)
    for i in range(200):
        found = idx[start[i]:start[i + 1]].tolist()
        assert sorted(found) == sorted(ref[i])


def test_reused_search_buffers_give_fresh_results():
    # one NeighbourSearch across builds whose size, h spread, grid (dense or sparse) and
    # periodicity change: its kept buffers never leak a previous build's lists
    from impactflow.engine.neighbours import NeighbourSearch
    search = NeighbourSearch()
    rng = np.random.default_rng(7)
    for n, spread, far, periodic in [(300, 1.0, False, False), (300, 3.0, False, True),
                                     (200, 2.0, True, False), (400, 1.0, False, False)]:
        x = rng.random((n, 3))
        if far:
            x[:3] *= 1e8
        h = rng.uniform(1.0, spread, n) * 0.5 * n ** (-1.0 / 3.0) * 2.0
        box = np.full(3, 1.0 if periodic else 0.0)
        start, idx = search.build(x, h, box)
        ref = brute_force_neighbours(x, h, box)
        assert start.size == n + 1 and idx.size == start[-1]
        for i in range(n):
            assert sorted(idx[start[i]:start[i + 1]].tolist()) == sorted(ref[i]), (n, spread, i)


@pytest.mark.parametrize("bad", [np.nan, np.inf, 0.0, -1.0])
def test_bad_smoothing_length_or_position_stops_with_the_particle_named(bad):
    # a non-finite or non-positive h (or position) must not reach the cell arithmetic: a NaN h
    # once looped for ever on a periodic row; now the search names the particle
    x = np.linspace(0.05, 0.95, 10)[:, None]
    h = np.full(10, 0.1)
    h[3] = bad
    with pytest.raises(ValueError, match="particle 3"):
        build_neighbours(x, h, np.array([1.0]))
    h[3] = 0.1
    x[7, 0] = np.nan
    with pytest.raises(ValueError, match="particle 7"):
        build_neighbours(x, h, np.array([0.0]))


def test_huge_smoothing_length_scans_each_cell_once():
    # h far beyond the box: the reach is capped at the grid, every other particle is found once
    rng = np.random.default_rng(9)
    x = rng.random((50, 2))
    h = np.full(50, 0.05)
    h[0] = 1e200
    for box in (np.zeros(2), np.array([1.0, 1.0])):
        start, idx = build_neighbours(x, h, box)
        ref = brute_force_neighbours(x, h, box)
        for i in range(50):
            assert sorted(idx[start[i]:start[i + 1]].tolist()) == sorted(ref[i])


@pytest.mark.parametrize("periodic", [False, True])
def test_graded_3d_lists_with_two_cell_levels_equal_brute_force(periodic):
    """A graded 3-D cloud: most particles fine, a shell of particles with h 5-30x larger, which scan the
    second, coarser grid (neighbours.COARSE_REACH_CELLS); the lists are still exactly brute force's."""
    from impactflow.engine.neighbours import COARSE_REACH_CELLS, SUPPORT, _cell_grid
    rng = np.random.default_rng(7 + periodic)
    fine = rng.random((1500, 3)) * 0.5 + 0.25
    outer = rng.random((300, 3))
    x = np.concatenate([fine, outer])
    h = np.concatenate([np.full(1500, 0.02), rng.uniform(0.1, 0.6, 300)])
    box = np.full(3, 1.0 if periodic else 0.0)
    _, side, _ = _cell_grid(x, h, box)
    assert np.sum(SUPPORT * h > COARSE_REACH_CELLS * side.min()) >= 250  # the second level is used
    start, idx = build_neighbours(x, h, box)
    ref = brute_force_neighbours(x, h, box)
    for i in range(x.shape[0]):
        found = idx[start[i]:start[i + 1]].tolist()
        assert len(found) == len(set(found)), "duplicate neighbour"
        assert set(found) == ref[i], f"particle {i}"
    assert idx.size > 10 * x.shape[0]


def test_second_grid_rule_by_hand():
    from impactflow.engine.neighbours import COARSE_ROW_RATIO, COARSE_ROW_RATIO_SPARSE, use_second_grid
    assert (COARSE_ROW_RATIO, COARSE_ROW_RATIO_SPARSE) == (35.0, 12.0)
    # 34x the small particles' rows: one grid where it is dense, two where it is searched by bisection
    assert not use_second_grid(34.0e4, 1.0e4, dense=True)
    assert use_second_grid(34.0e4, 1.0e4, dense=False)
    assert use_second_grid(36.0e4, 1.0e4, dense=True)
    assert not use_second_grid(11.0e4, 1.0e4, dense=False)


def test_sparse_median_grid_takes_the_second_grid_and_equals_brute_force():
    """A median grid too large for the dense table (fine particles 1e-3 m apart in a 1 m cloud) and large-reach
    particles with 12-35x the small ones' rows: the second grid serves them, and the lists are brute force's."""
    from impactflow.engine.neighbours import COARSE_REACH_CELLS, SUPPORT, NeighbourSearch, _cell_grid, _is_dense
    rng = np.random.default_rng(3)
    fine = rng.random((1500, 3)) * 0.04 + 0.48
    outer = rng.random((90, 3))
    x = np.concatenate([fine, outer, [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]])
    h = np.concatenate([np.full(1500, 0.002), rng.uniform(0.03, 0.05, 90), [0.002, 0.002]])
    box = np.zeros(3)
    _, side, ncell = _cell_grid(x, h, box)
    assert not _is_dense(ncell, len(h))
    big = SUPPORT * h > COARSE_REACH_CELLS * side.min()
    rows = (2.0 * np.ceil(SUPPORT * h / side.min()) + 1.0) ** 2
    assert 12.0 < rows[big].sum() / rows[~big].sum() < 35.0
    search = NeighbourSearch()
    start, idx = search.build(x, h, box)
    assert search.level.any()  # the second grid was used
    ref = brute_force_neighbours(x, h, box)
    for i in range(x.shape[0]):
        assert sorted(idx[start[i]:start[i + 1]].tolist()) == sorted(ref[i]), f"particle {i}"
