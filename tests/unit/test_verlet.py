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
    speed_skin,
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
        assert moved_beyond_skin(x1, h1, ref.x, ref.h, ref.s, box) == 0
        assert not ref.update(x1, h1, box)  # still valid: no rebuild
        exact = brute_force_neighbours(x1, h1, box)
        missing = [(i, j) for i in range(n) for j in exact[i] if j not in lists[i]]
        assert not missing, missing[:5]
        assert sum(len(s) for s in exact) < sum(len(s) for s in lists)  # the skin's extra pairs
    # one particle beyond its half of the skin: the reference is stale, and a new one is taken
    x2 = x.copy()
    x2[7, -1] += 0.5 * SUPPORT * skin * h[7] * 1.001
    assert moved_beyond_skin(x2, h, ref.x, ref.h, ref.s, box) == 1
    assert ref.update(x2, h, box) and np.array_equal(ref.x, x2)
    # h grown by the whole skin with no motion is stale too
    h3 = h.copy()
    h3[3] *= 1.0 + skin
    assert moved_beyond_skin(x, h3, x, h, np.full(n, skin), box) == 1


def test_speed_skin_by_hand():
    """h = 0.1 m, dt = 1e-6 s, 8 steps: a particle at 1 km/s travels 8 mm, (SUPPORT/2) s h = 8 mm gives
    s = 0.08 / (SUPPORT/2) (below the least skin 0.1 for the cubic kernel's SUPPORT 2: 0.1); at 10 km/s
    0.8 / (SUPPORT/2); at 100 km/s capped at SKIN_MAX (2); at rest the least skin; no dt (the first step):
    uniform."""
    from impactflow.engine.neighbours import SKIN_MAX
    assert SKIN_MAX == 2.0
    h = np.full(4, 0.1)
    v = np.array([[1e3, 0.0], [0.0, 1e4], [1e5, 0.0], [0.0, 0.0]])
    s = speed_skin(0.1, h, v, 1e-6)
    half = SUPPORT / 2
    np.testing.assert_allclose(s, [max(0.1, 0.08 / half), max(0.1, min(2.0, 0.8 / half)), 2.0, 0.1])
    assert speed_skin(0.1, h, v, 1e-6, skin_max=1.0)[2] == 1.0
    assert np.array_equal(speed_skin(0.1, h, v, None), np.full(4, 0.1))
    assert np.array_equal(speed_skin(0.1, h, v, 1e-6, travel_steps=0), np.full(4, 0.1))


@pytest.mark.parametrize("dim", [2, 3])
def test_lists_with_speed_skins_hold_every_pair_within_support(dim):
    """A cloud where a tenth of the particles move fast: the reference gives them wide skins, and while
    each moves up to 0.99 of its own half-skin the lists hold every pair within the support; the fast ones
    last travel_steps steps at their speed where the least skin would last less than one."""
    rng = np.random.default_rng(7)
    n, skin, dt = 300, 0.1, 1e-6
    x = rng.random((n, dim))
    h = rng.uniform(0.05, 0.09, n)
    v = rng.normal(size=(n, dim)) * 10.0
    fast = rng.random(n) < 0.1
    v[fast] *= 1000.0   # ~10 km/s: 1 cm per step, h ~ 7 cm
    box = np.zeros(dim)
    ref = VerletReference(skin, n, dim)
    assert ref.update(x, h, box, v, dt)
    assert np.all(ref.s[fast] > skin) and np.all(ref.s[~fast] == skin)
    start, idx = NeighbourSearch().build(ref.x, ref.build_h(), box)
    ref.built = True
    lists = _sets(start, idx)
    # each particle moves along its velocity for 0.99 of its own half-skin
    allow = 0.5 * SUPPORT * ref.s * h
    x1 = x + v / np.linalg.norm(v, axis=1)[:, None] * (0.99 * allow)[:, None]
    assert not ref.update(x1, h, box, v, dt)
    exact = brute_force_neighbours(x1, h, box)
    missing = [(i, j) for i in range(n) for j in exact[i] if j not in lists[i]]
    assert not missing, missing[:5]
    steps_lasting = allow[fast] / (np.linalg.norm(v[fast], axis=1) * dt)
    assert np.all(steps_lasting >= 7.99) or np.all(ref.s[fast][steps_lasting < 7.99] == 2.0)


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
