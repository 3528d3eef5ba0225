"""Graded resolution: shells partition the half-ball exactly, spacing grows by a bounded ratio."""
import math

import numpy as np
import pytest

from impactflow.scene.grading import count_estimate, graded_half_ball, graded_line, shell_spacings


def test_shells_end_on_the_radius_and_grow_by_the_ratio():
    edges, sp = shell_spacings(1.0, 15.0, 0.1, 1.1)
    assert edges[0] == 1.0 and edges[-1] == 15.0
    assert np.allclose(np.diff(edges), sp)
    growth = sp[1:] / sp[:-1]
    half = len(sp) // 2
    assert np.allclose(growth[:half - 1], 1.1)          # exactly geometric from the core outward
    assert sp[0] == pytest.approx(0.1 * 1.1)
    assert growth.min() > 0.99 and growth.max() < 1.1 * 1.1  # the remainder stretches the outer half only


def test_shell_spacing_is_capped():
    _, sp = shell_spacings(1.0, 30.0, 0.1, 1.2, s_max=1.0)
    assert sp.max() <= 1.0 * 1.3


@pytest.mark.parametrize("dim", [2, 3])
def test_volumes_partition_the_half_ball(dim):
    R, s, rc = 10.0, 0.25, 2.0
    x, vol, sp = graded_half_ball(dim, R, s, rc, 1.1)
    exact = (2.0 / 3.0 * math.pi * R ** 3) if dim == 3 else 0.5 * math.pi * R ** 2
    core = (2.0 / 3.0 * math.pi * rc ** 3) if dim == 3 else 0.5 * math.pi * rc ** 2
    # shells are exact; the cubic core differs from its ball by its jagged edge only
    assert abs(vol.sum() - exact) < 0.05 * core
    assert np.all(x[:, -1] < 0.0)
    r = np.sqrt(np.sum(x ** 2, axis=1))
    assert r.max() < R
    assert abs(x.shape[0] - count_estimate(dim, R, s, rc, 1.1)) < 0.05 * x.shape[0]
    # each particle's volume is about its spacing^dim (cells are near-isotropic)
    ratio = vol / sp ** dim
    assert 0.5 < ratio.min() and ratio.max() < 2.0


def test_neighbouring_spacings_differ_by_a_bounded_ratio():
    x, vol, sp = graded_half_ball(3, 8.0, 0.2, 1.5, 1.12)
    from scipy.spatial import cKDTree
    tree = cKDTree(x)
    d, j = tree.query(x, k=8)
    worst = np.max(sp[j[:, 1:]] / sp[:, None])
    assert worst < 1.12 ** 2 * 1.2


def test_graded_line_spacings():
    x, sp = graded_line(10.0, 0.1, 2.0, 1.1)
    assert np.all(np.diff(x) > 0) and x[-1] < 10.0
    assert np.allclose(sp[:20], 0.1)
    assert np.max(sp[1:] / sp[:-1]) < 1.1 * 1.1


def test_a_crater_zone_holds_its_spacing_out_to_its_radius():
    # fine core to 1 m at 0.05 m, growing by 1.15 to the zone's 0.2 m, held to 6 m, growing again to 20 m
    edges, sp = shell_spacings(1.0, 20.0, 0.05, 1.15, zone=(0.2, 6.0))
    inside = edges[1:] <= 6.0
    held = sp[inside & (sp >= 0.2 - 1e-12)]
    assert held.size >= 19 and np.allclose(held, 0.2)  # 0.2 m from about 2 m out to 6 m
    assert sp[:inside.sum()].max() <= 0.2 + 1e-12 and np.all(np.diff(sp[:inside.sum()]) >= -1e-12)
    # past 6 m it grows again by the ratio, to the boundary
    outside = sp[~inside]
    assert outside.max() > 1.0 and np.allclose(outside[2:6] / outside[1:5], 1.15)
    assert edges[-1] == 20.0 and np.allclose(np.diff(edges), sp)
    x, vol, s = graded_half_ball(2, 20.0, 0.05, 1.0, 1.15, axisymmetric=True, zone=(0.2, 6.0))
    assert abs(x.shape[0] - count_estimate(2, 20.0, 0.05, 1.0, 1.15, zone=(0.2, 6.0)) / 2) < 0.1 * x.shape[0]
    r = np.hypot(x[:, 0], x[:, 1])
    assert np.allclose(s[(r > 2.5) & (r < 5.5)], 0.2)
