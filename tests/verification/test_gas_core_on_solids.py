"""The new SPH core's switchable terms on the solid, porous and impact problems (issue 17, item 4).

Grad-h needs summation density and no strength, so it stays with the gas problems; the viscosity
switch (engine.viscosity) can run anywhere and is off by default in the solid problems and impact
scenes.  With it on, the problems below keep their own tests' bounds (figures measured on the
2-core VM).  All of them are `slow`: each switch-on variant of the solid pair loop is a kernel
numba compiles on its own (10-30 s on a cold cache).

The switch is limited in solids by default (2026-12-18): alpha stays av_alpha where a particle
carries shear stress (engine.viscosity.switch_floor).  Acting there too (av_switch_solids = 1),
it breaks `spall`: with alpha_min = 0.1 the ringing behind the weak compressive pulse is no
longer damped and fractures the whole bar (damage outside the spall zone 1.0, spall-plane error
0.42; alpha_min = 0.8 still gives 0.5), and in `rings` it lets 8.6 % of the bonds break (bound
5 %; off: 0.7 %).  Limited, both keep their switch-off figures (spall 0.032 / 0.14, rings 0.73 %).
`rotation` and `elastic-wave` are unchanged by it either way.
"""
import numpy as np
import pytest

from impactflow.verification import run_problem


@pytest.mark.slow  # each compiles its own kernel variant (10-20 s on a cold cache)
def test_elastic_wave_with_the_switch():
    r = run_problem("elastic-wave", ["av_switch=1"], resolution=100)
    print(r.summary)
    assert r.errors["wave_speed_error"] < 0.02  # limited in solids: 0.0028, as off (acting there: 0.0034)


@pytest.mark.slow  # each compiles its own kernel variant (10-20 s on a cold cache)
def test_taylor_bar_with_the_switch():
    r = run_problem("taylor-bar", ["av_switch=1"], resolution=10)
    print(r.summary)
    assert r.errors["length_error"] < 0.10  # 0.0052 limited in solids, 0.013 acting there (off: 0.0062)
    assert r.errors["yield_stress_error"] < 0.10  # 0.032 limited, 0.067 acting there (off: 0.038)
    assert r.errors["energy_error"] < 1e-3


@pytest.mark.slow  # each compiles its own kernel variant (10-20 s on a cold cache)
def test_compaction_with_the_switch():
    r = run_problem("compaction", ["av_switch=1"], resolution=400)
    print(r.summary)
    for key in ("rho_plateau_error", "P_plateau_error", "alpha_plateau_error", "shock_position_error"):
        assert r.errors[key] < 0.03  # P 0.0093, shock 0.018 (off: 0.0117, 0.021)


@pytest.mark.slow  # its own kernel variant (strength, fracture and the switch)
def test_spall_with_the_switch_limited_in_solids_and_acting_there():
    limited = run_problem("spall", ["av_switch=1"], resolution=300)
    print(limited.summary)
    assert limited.errors["spall_plane_error"] < 0.2  # 0.032, as off
    assert limited.errors["damage_outside_zone"] < 0.5  # 0.14, as off
    acting = run_problem("spall", ["av_switch=1", "av_switch_solids=1"], resolution=300)
    print(acting.summary)
    # why the default limits it: the undamped ringing fractures the whole bar
    assert acting.errors["damage_outside_zone"] > 0.5  # 1.0


@pytest.mark.slow  # its own kernel variant (about 1 min run)
def test_rings_with_the_switch_limited_in_solids():
    r = run_problem("rings", ["av_switch=1"], resolution=5)
    print(r.summary)
    assert r.errors["broken_bond_fraction"] < 0.05  # 0.0073 (off: 0.007; acting in solids: 0.086)


@pytest.mark.slow  # its own kernel variant (strength, fracture and the switch)
def test_switch_alpha_one_is_the_constant_viscosity_bit_for_bit():
    from impactflow.verification import spall
    runs = []
    for switch, alpha_min in ((False, 0.1), (True, 1.0)):
        params = dict(spall.DEFAULTS, av_switch=switch, av_alpha_min=alpha_min)
        runs.append(spall.run(params).dataset)
    assert np.array_equal(runs[0]["x"].values, runs[1]["x"].values)
    assert np.array_equal(runs[0]["damage"].values, runs[1]["damage"].values)


@pytest.mark.slow  # two kernel variants, about 1 min of compilation on a cold cache
@pytest.mark.parametrize("geometry", ["3", "rz"])
def test_impact_with_the_switch_keeps_momentum_and_energy(geometry):
    from pathlib import Path

    from impactflow.engine.simulation import Simulation
    from impactflow.scene.load import load_scene
    from impactflow.scene.setup import build
    qs = Path(__file__).resolve().parents[2] / "campaigns" / "quickstart_scene.toml"
    sets = ["physics.av_switch=true", "run.dimension=" + geometry]
    if geometry == "rz":
        sets += ["resolution.projectile_cppr=4"]
    st = build(load_scene(qs, sets))
    sim = Simulation(st.particles, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap)
    axis = 1 if geometry == "rz" else 2
    _, p0, e0 = sim.totals()
    for _ in range(60):
        sim.step()
    _, p1, e1 = sim.totals_with_absorbed()
    alpha = sim.p.visc_alpha
    print(f"{geometry} impact with the switch, 60 steps to t = {sim.time:.3g} s: p_z error "
          f"{abs(p1[axis] - p0[axis]) / abs(p0[axis]):.2e}, energy error {abs(e1 - e0) / e0:.2e}, "
          f"alpha {alpha.min():.3f}-{alpha.max():.3f}")
    assert abs(p1[axis] - p0[axis]) < 1e-10 * abs(p0[axis])
    assert abs(e1 - e0) < 1e-3 * e0
    # 60 steps are a fraction of the decay time h/(0.1 c): alpha has started to fall, within its bounds
    assert 0.1 <= alpha.min() < 0.99 and alpha.max() <= 1.0
