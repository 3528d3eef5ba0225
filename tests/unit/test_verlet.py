"""Verlet neighbour lists (engine.neighbours.VerletReference): reused lists hold every pair within the
support while no particle has moved more than half the skin, mirror images across the RZ axis included."""
import tomllib

import numpy as np
import pytest

from impactflow.engine.kernels import SUPPORT
from impactflow.engine.neighbours import (
    NeighbourSearch,
    VerletReference,
    brute_force_neighbours,
    moved_beyond_skin,
)
from impactflow.scene import load_scene
from impactflow.scene.setup import build
from tests.test_step_cost import SCENE


def _sets(start, idx):
    return [set(idx[start[i]:start[i + 1]].tolist()) for i in range(start.size - 1)]


@pytest.mark.parametrize("dim, periodic", [(2, False), (3, False), (3, True)])
def test_reused_list_holds_every_pair_within_support(dim, periodic):
    rng = np.random.default_rng(4)
    n, skin = 400, 0.1
    x = rng.random((n, dim))
    h = rng.uniform(0.04, 0.08, n)
    box = np.zeros(dim)
    if periodic:
        box[0] = 1.0
    ref = VerletReference(skin, n, dim)
    assert ref.update(x, h, box)  # no reference yet: build
    start, idx = NeighbourSearch().build(ref.x, ref.build_h(), box)
    ref.built = True
    lists = _sets(start, idx)
    for trial in range(5):
        # every particle moves by up to 0.99 of its half of the skin, h grows by up to a tenth of it
        grow = rng.uniform(0.0, 0.1, n) * skin * h
        allow = 0.5 * SUPPORT * (skin * h - grow)
        step = rng.normal(size=(n, dim))
        step *= (0.99 * allow * rng.uniform(0.5, 1.0, n) / np.linalg.norm(step, axis=1))[:, None]
        # pairs that move towards each other are the ones that enter the support
        x1 = x + step
        if periodic:
            x1[:, 0] %= 1.0
        h1 = h + grow
        assert moved_beyond_skin(x1, h1, ref.x, ref.h, skin, box) == 0
        assert not ref.update(x1, h1, box)  # still valid: no rebuild
        exact = brute_force_neighbours(x1, h1, box)
        missing = [(i, j) for i in range(n) for j in exact[i] if j not in lists[i]]
        assert not missing, missing[:5]
        assert sum(len(s) for s in exact) < sum(len(s) for s in lists)  # the skin's extra pairs
    # one particle beyond its half of the skin: the reference is stale, and a new one is taken
    x2 = x.copy()
    x2[7, -1] += 0.5 * SUPPORT * skin * h[7] * 1.001
    assert moved_beyond_skin(x2, h, ref.x, ref.h, skin, box) == 1
    assert ref.update(x2, h, box) and np.array_equal(ref.x, x2)
    # h grown by the whole skin with no motion is stale too
    h3 = h.copy()
    h3[3] *= 1.0 + skin
    assert moved_beyond_skin(x, h3, x, h, skin, box) == 1


def test_rz_rates_with_reused_lists_equal_fresh_lists():
    """An RZ impact (mirror images, evolving h, strength, porosity) stepped with reused lists: at the
    state reached, its rates equal those from freshly built lists (skin 0) to round-off."""
    from impactflow.engine.simulation import Simulation
    sims = []
    for skin in (0.1, 0.0):
        st = build(load_scene(tomllib.loads(SCENE), [f"physics.neighbour_skin={skin}"]))
        sims.append(Simulation(st.particles, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap))
    reused, fresh = sims
    for _ in range(40):
        reused.step()
    evaluations = reused.stats.steps + 1
    assert 0 < reused.stats.neighbour_builds < evaluations / 2  # the lists were reused
    assert reused.verlet.ghosts.size > 0  # with mirror images
    for name, a in reused.p.__dict__.items():
        if isinstance(a, np.ndarray):
            getattr(fresh.p, name)[...] = a
    reused.evaluate_rates(reused.p)
    fresh.evaluate_rates(fresh.p)
    assert fresh.verlet is None and int(reused._nbr[0][-1]) > 0
    for name, a in fresh.rates.items():
        b = reused.rates[name]
        scale = float(np.max(np.abs(a))) or 1.0
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-11 * scale, err_msg=name)
    np.testing.assert_allclose(reused.mu_max, fresh.mu_max, rtol=1e-12, atol=0)
    np.testing.assert_allclose(reused.dt_min, fresh.dt_min, rtol=1e-6)
