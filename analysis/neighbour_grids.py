"""The neighbour search on one cell grid against two (engine.neighbours.use_second_grid), on the inputs a real run
hands it: the scene's particles after STEPS steps (3-D: with the half domain's mirror images and the Verlet skins).

    python3 analysis/neighbour_grids.py SCENE.toml STEPS [TABLE.KEY=VALUE ...]

Prints one line: the particle count, the median grid's cells (dense table or binary search), the row ratio that
the rule reads (the large-reach particles' rows of the median grid over the others'), the rule's choice, and the
build time on one grid and on two (best of 3, ms).  Run it with NUMBA_NUM_THREADS=1 for the figures of
docs/performance.md.
"""
import sys
import time

import numpy as np

from impactflow.engine import neighbours as nb
from impactflow.engine.simulation import Simulation
from impactflow.scene import load_scene
from impactflow.scene.setup import build

_build = nb.NeighbourSearch.build


def _best_of_3(x, h, box, second_grid):
    saved = nb.COARSE_ROW_RATIO, nb.COARSE_ROW_RATIO_SPARSE
    nb.COARSE_ROW_RATIO = nb.COARSE_ROW_RATIO_SPARSE = 0.0 if second_grid else np.inf
    try:
        search = nb.NeighbourSearch()
        _build(search, x, h, box)  # compile, size the buffers
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            _build(search, x, h, box)
            times.append(time.perf_counter() - t0)
        return min(times)
    finally:
        nb.COARSE_ROW_RATIO, nb.COARSE_ROW_RATIO_SPARSE = saved


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    scene_file, steps, sets = argv[0], int(argv[1]), argv[2:]
    inputs = []

    def spy(self, x, h, box):
        inputs.append((x.copy(), h.copy(), box.copy()))
        return _build(self, x, h, box)

    setup = build(load_scene(scene_file, sets))
    sim = Simulation(setup.particles, setup.materials, setup.physics, damping=setup.damping, h_cap=setup.h_cap)
    if setup.support_mask is not None:
        sim.support_boundary(setup.support_mask)
    nb.NeighbourSearch.build = spy
    try:
        for _ in range(steps):
            sim.step()
    finally:
        nb.NeighbourSearch.build = _build
    x, h, box = inputs[-1]
    n = len(h)
    _, side, ncell = nb._cell_grid(x, h, box)
    dense = nb._is_dense(ncell, n)
    big, rows_big, rows_small = nb.reach_rows(h, float(side.min()))
    choice = "two grids" if big.any() and nb.use_second_grid(rows_big, rows_small, dense) else "one grid"
    one, two = _best_of_3(x, h, box, False), _best_of_3(x, h, box, True)
    print(f"{scene_file} {' '.join(sets)}: {n} particles, {int(np.prod(ncell))} cells "
          f"({'dense table' if dense else 'binary search'}), row ratio {rows_big / max(rows_small, 1.0):.1f}, "
          f"rule: {choice}; one grid {one * 1e3:.1f} ms, two grids {two * 1e3:.1f} ms")


if __name__ == "__main__":
    main(sys.argv[1:])
