"""Colliding elastic rings (Gray, Monaghan & Swift 2001): the artificial stress keeps them whole.

With eps = 0.3 the rings bounce apart intact with kinetic + internal energy
conserved; with eps = 0 the tensile instability tears them (broken lattice
bonds, clumped particles, fragments) and they do not separate. Resolution 5
(particles across the ring width, dp = 0.2, 1096 particles): ~20 s + ~15 s
on one core.
"""
import math

import pytest

from impactflow.verification import run_problem


def _check(resolution):
    r = run_problem("rings", resolution=resolution)
    print(r.summary)
    a = r.dataset.attrs
    # reference (resolution 5 / 10): energy_error 2.2e-5 (conservative stress work), broken 0.007 / 0.029,
    # v_left_final -0.040 / -0.045, separation t = 164 / 140, 2 bodies
    assert r.errors["energy_error"] < 2e-4
    assert r.errors["broken_bond_fraction"] < 0.05
    assert a["clumped_fraction"] < 0.01
    assert a["fragments"] == 2  # the two rings, whole
    assert a["v_left_final"] < -0.5 * a["speed"]  # bounced: the left ring moves left
    assert 10.0 < a["contact_time"] < 20.0
    assert math.isfinite(a["separation_time"]) and a["separation_time"] < a["t_end"]

    r0 = run_problem("rings", {"artificial_stress": 0.0}, resolution=resolution)
    print(r0.summary)
    a0 = r0.dataset.attrs
    # reference (5 / 10): broken 0.15 / 0.16, clumped 0.19 / 0.19, 10 / 10 fragments, still in
    # contact at t_end (energy_error 2.2e-5)
    assert r0.errors["broken_bond_fraction"] > 0.08
    assert r0.errors["broken_bond_fraction"] > 3.0 * r.errors["broken_bond_fraction"]
    assert a0["clumped_fraction"] > 0.1
    assert a0["fragments"] >= 4
    assert math.isnan(a0["separation_time"])
    assert a0["v_left_final"] > -0.25 * a0["speed"]  # no real bounce


@pytest.mark.slow  # 40 s; the artificial stress is off in every shipped scene (tests/unit/test_artificial_stress.py covers it)
def test_rings_bounce_intact_with_artificial_stress_and_tear_without():
    _check(5)


@pytest.mark.slow
def test_rings_at_the_papers_spacing():
    _check(10)  # dp = 0.1, 4392 particles: ~6 min on one core
