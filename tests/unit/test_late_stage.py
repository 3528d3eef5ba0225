"""The late stage's soft EOS (engine/late_stage.py, issue 29): kernels against hand values, the switch's
continuity (pressure, momentum, energy), what it freezes and scales, and its admissibility rule."""
import numpy as np
import pytest

from impactflow.engine import late_stage
from impactflow.physics.eos import EOS_MURNAGHAN, linear_about


def test_linear_eos_about_a_reference_density_hand_values():
    # c = 100 m/s: P = c^2 (rho - rho_ref) = 1e4 x 10 = 1e5 Pa; cs = c whatever the density
    P, cs = linear_about(1.0e4, 2000.0, 1990.0)
    assert P == pytest.approx(1.0e5, rel=1e-14) and cs == pytest.approx(100.0, rel=1e-14)
    P, cs = linear_about(9.0e4, 150.0, 160.0)  # an expanded state: tension -9e5 Pa, still c = 300 m/s
    assert P == pytest.approx(-9.0e5, rel=1e-14) and cs == pytest.approx(300.0, rel=1e-14)


def test_reference_density_matches_the_present_pressure_hand_values():
    """rho_ref = alpha rho - alpha P_raw / c^2, P_raw = P/(1 - D^3) in tension (damage relieved it)."""
    mat = np.array([0, 0, 1, 1], np.int64)
    c2 = np.array([1.0e4, 4.0e4])
    rho = np.array([2000.0, 2000.0, 2700.0, 2700.0])
    alpha = np.array([1.3, 1.3, 1.0, 1.0])
    P = np.array([1.0e5, -1.0e5, 0.0, 4.0e6])
    D13 = np.array([0.0, 0.5, 0.0, 0.0])
    out = np.empty(4)
    late_stage.soft_reference_density(mat, c2, rho, alpha, P, D13, np.array([2650.0, 2700.0]),
                                      np.array([2120.0, 2160.0]), out)
    assert out[0] == pytest.approx(2600.0 - 1.3 * 1.0e5 / 1.0e4, rel=1e-14)          # 2587
    assert out[1] == pytest.approx(2600.0 + 1.3 * (1.0e5 / 0.875) / 1.0e4, rel=1e-14)  # 2614.857...
    assert out[2] == 2700.0 and out[3] == pytest.approx(2700.0 - 100.0, rel=1e-14)


def test_cut_or_relieved_particles_keep_their_materials_zero_pressure_density_hand_values():
    """A particle at zero pressure because its tension was cut (matrix density below the material's
    tension_rho_min) or fully relieved (D = 1) gets rho_ref = max(rho_s, rho0), not rho_s; an uncut
    particle at zero pressure keeps rho_ref = rho_s."""
    mat = np.array([0, 0, 0, 0, 1], np.int64)
    c2 = np.array([1.0e4, 1.0e4])
    rho = np.array([10.0, 2000.0, 2500.0, 2800.0, 500.0])
    alpha = np.array([1.0, 1.0, 1.0, 1.0, 2.0])
    P = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    D13 = np.array([0.5, 1.0, 0.5, 1.0, 0.0])
    out = np.empty(5)
    late_stage.soft_reference_density(mat, c2, rho, alpha, P, D13, np.array([2650.0, 2700.0]),
                                      np.array([2120.0, 2160.0]), out)
    assert out[0] == 2650.0   # cut: 10 < 0.8 x 2650
    assert out[1] == 2650.0   # relieved (D = 1) below rho0
    assert out[2] == 2500.0   # zero pressure, neither cut nor relieved: the present density
    assert out[3] == 2800.0   # relieved above rho0: max(rho_s, rho0) = rho_s
    assert out[4] == 2700.0   # porous: rho_s = alpha rho = 1000 < 0.8 x 2700, cut


def test_recompressed_debris_stays_at_zero_pressure_as_under_the_real_eos():
    """The switch's continuity is not enough: debris expanded to 1 % of its density must not push when
    recompressed.  Against the real (Tillotson) EOS of the same material: along a recompression from the
    expanded state to rho0 the soft EOS is never positive where the real EOS is not, and zero wherever the
    real pressure is cut.  (With rho_ref = rho_s, the rule before, it pushed from the first kg/m^3 on.)"""
    from impactflow.engine.stepping import TENSION_DENSITY_LIMIT, update_eos
    from impactflow.materials import library
    from impactflow.physics.eos import EOS_MURNAGHAN, pack
    mat_obj = library.get("basalt_rubble")
    kind, row = pack(mat_obj)
    rho0 = row[0]
    cut = np.array([TENSION_DENSITY_LIMIT * rho0])
    c = 400.0
    rho_ref = np.empty(1)
    late_stage.soft_reference_density(np.zeros(1, np.int64), np.array([c * c]), np.array([0.01 * rho0]), None,
                                      np.zeros(1), None, np.array([rho0]), cut, rho_ref)
    path = np.linspace(0.01, 1.0, 100) * rho0
    n = path.size
    mat = np.zeros(n, np.int64)
    P_real, P_soft, cs = np.empty(n), np.empty(n), np.empty(n)
    update_eos(mat, np.array([kind]), row[None, :], cut, path, np.zeros(n), None, None, P_real, cs)
    soft_row = np.zeros_like(row)[None, :]
    soft_row[0, :3] = [rho0, rho0 * c * c, 1.0]
    update_eos(mat, np.array([EOS_MURNAGHAN]), soft_row, cut, path, np.zeros(n), None, None, P_soft, cs,
               np.full(n, rho_ref[0]))
    assert np.all(P_soft[P_real <= 0.0] <= 0.0)
    assert np.all(P_soft[P_real == 0.0] == 0.0)
    # by hand, without the engine's Tillotson: rho_ref = rho0, so P = c^2 (rho - rho0) between the cut and rho0
    # (tension, as a cold solid below its reference density) and zero below the cut
    assert rho_ref[0] == rho0
    below, between = path < cut[0], (path >= cut[0]) & (path <= rho0)
    assert np.all(P_soft[below] == 0.0)
    np.testing.assert_allclose(P_soft[between], c * c * (path[between] - rho0), rtol=1e-12, atol=1e-6)


def test_the_engine_eos_with_reference_densities_gives_back_the_pressure():
    """update_eos with rho_ref: a Murnaghan row becomes P_s = c^2 (rho_s - rho_ref), P = P_s/alpha, and the
    damage and tension rules apply after it, as for every EOS."""
    from impactflow.engine.stepping import update_eos
    mat = np.array([0, 0], np.int64)
    kind = np.array([EOS_MURNAGHAN], np.int64)
    row = np.zeros((1, 12))
    row[0, :3] = [2650.0, 2650.0 * 1.0e4, 1.0]  # c^2 = K/rho0 = 1e4
    rho = np.array([2000.0, 2000.0])
    alpha = np.array([1.3, 1.3])
    rho_ref = np.array([2587.0, 2614.857142857143])
    D13 = np.array([0.0, 0.5])
    P, cs = np.empty(2), np.empty(2)
    update_eos(mat, kind, row, np.array([0.0]), rho, np.zeros(2), alpha, D13, P, cs, rho_ref)
    assert P[0] == pytest.approx(1.0e5, rel=1e-12) and P[1] == pytest.approx(-1.0e5, rel=1e-9)
    np.testing.assert_allclose(cs, 100.0, rtol=1e-14)


def test_the_admissibility_rule_hand_values():
    v = np.array([[3.0, 4.0], [0.0, 30.0], [1.0, 0.0]])
    P = np.array([0.0, 1.0e3, 4.0e4])
    S = np.zeros((3, 3, 3))
    S[0, 0, 0], S[0, 1, 1] = 1.0e5, -1.0e5  # J2 = (1e10 + 1e10)/2 = 1e10: sqrt(3 J2) = 1.732e5 Pa
    rho = np.array([1000.0, 1000.0, 1000.0])
    below = np.array([True, False, True])  # the 30 m/s particle is above the ejecta surface
    c, v_flow, s = late_stage.required_sound_speed(v, P, S, rho, below)
    assert v_flow == pytest.approx(5.0) and s == pytest.approx(np.sqrt(np.sqrt(3.0) * 1.0e5 / 1000.0))
    assert c == pytest.approx(10.0 * s)  # 10 x max(5, 13.16) m/s
    assert late_stage.stage_speed(4000.0, 131.6, 100.0) == 131.6
    assert late_stage.stage_speed(4000.0, 50.0, 100.0) == 100.0      # the floor
    assert late_stage.stage_speed(150.0, 50.0, 100.0) is None         # less than 2x lower: no stage
    assert late_stage.stage_speed(4000.0, 2500.0, 100.0) is None


def test_crush_onset_and_compaction_count():
    from impactflow.physics.porosity import CRUSH_QUADRATIC, CRUSH_STEEP, CRUSH_TABULATED
    rows = np.zeros((4, 8))
    rows[0, :3] = [1.0e6, 1.0e8, 1.5]
    rows[1, :3] = [2.0e6, 5.0e6, 3.0e8]
    rows[2, :5] = [2, 3.0e6, 9.0e6, 1.4, 1.0]
    onset = late_stage.crush_onset(np.array([1.5, 2.0, 1.4, 1.0]),
                                   np.array([CRUSH_QUADRATIC, CRUSH_STEEP, CRUSH_TABULATED, 0]), rows)
    assert list(onset[:3]) == [1.0e6, 2.0e6, 3.0e6] and onset[3] == np.inf
    alpha = np.array([1.5, 1.2, 1.0, 1.4])
    P = np.array([2.0e6, 1.0e5, 5.0e6, 3.0e6])
    assert late_stage.compacting(alpha, P, np.array([0, 0, 0, 2]), onset) == 2  # alpha = 1 is not porous


def _impact_sim(t_end=4.0e-3):
    """The porosity_cohesion job (alpha_0 = 1.3, 1 kPa) at 2 particles per projectile radius, run to t_end."""
    from impactflow.engine.simulation import Simulation
    from impactflow.scene import load_scene
    from impactflow.scene.setup import build
    sc = load_scene("campaigns/porosity_cohesion_scene.toml",
                    ["target.alpha0=1.3", "target.cohesion=1000.0", "resolution.projectile_cppr=2.0"])
    st = build(sc)
    sim = Simulation(st.particles, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap)
    sim.support_boundary(st.support_mask)
    sim.run(t_end)
    return sim


def test_a_stage_keeps_pressure_momentum_and_energy_and_freezes_what_it_says():
    sim = _impact_sim()
    p, mt = sim.p, sim.mt
    P0, v0, S0 = sim.P.copy(), p.v.copy(), p.S.copy()
    mu0, K0, damp0 = mt.mu.copy(), mt.K.copy(), sim.damping.copy()
    totals0 = sim.totals_with_absorbed()
    rec = sim.soften(300.0)
    # continuous: the pressure (to round-off of the reference densities), velocities, stresses, totals
    assert rec["pressure_jump_max"] <= 1e-12 * np.abs(P0).max()
    np.testing.assert_allclose(sim.P, P0, rtol=0, atol=1e-12 * np.abs(P0).max())
    assert np.array_equal(p.v, v0) and np.array_equal(p.S, S0)
    totals1 = sim.totals_with_absorbed()
    assert totals1[0] == totals0[0] and np.array_equal(totals1[1], totals0[1]) and totals1[2] == totals0[2]
    # every material linear at c = 300 m/s: K = rho0 c^2, the shear modulus scaled with K, cs = c everywhere
    assert all(k == EOS_MURNAGHAN for k in mt.eos_kind)
    np.testing.assert_allclose(mt.K, mt.eos_params[:, 0] * 300.0 ** 2, rtol=1e-14)
    np.testing.assert_allclose(mt.mu, mu0 * mt.K / K0, rtol=1e-14)
    np.testing.assert_allclose(sim.cs, 300.0, rtol=1e-12)
    # the absorbing layer's drag follows the wave speed, sqrt(K_new/K_old) of its material
    np.testing.assert_allclose(sim.damping, damp0 * np.sqrt(mt.K[0] / K0[0]), rtol=1e-12)
    # distention and damage are frozen from here on
    alpha0, D0 = p.alpha.copy(), p.D13.copy()
    steps0 = sim.stats.steps
    sim.run(sim.time + 1.0e-3)
    assert sim.stats.steps - steps0 > 5
    assert np.array_equal(p.alpha, alpha0) and np.array_equal(p.D13, D0)
    assert np.isfinite(sim.P).all() and sim.porosity_frozen and sim.damage_frozen


def test_bad_soft_eos_input_is_refused_before_any_compute():
    from impactflow.scene import SceneError, load_scene
    scene = "campaigns/porosity_cohesion_scene.toml"
    with pytest.raises(SceneError, match=r"physics.soft_eos_sound_speed = 5 m/s is too low .* >= 10 x sqrt"):
        load_scene(scene, ["physics.soft_eos_start=0.05", "physics.soft_eos_sound_speed=5"])
    with pytest.raises(SceneError, match="physics.soft_eos_start = 0.001 s is not after the impact"):
        load_scene(scene, ["physics.soft_eos_start=0.001", "projectile.start_height=15.0"])
    # the porous projectile (310 kg, alpha_0 2.7, aluminium 2700 kg/m^3) has radius 0.3024 x 2.7^(1/3) = 0.4211 m:
    # from 1 m up at 7 km/s it touches at (1 - 0.4211)/7000 = 8.27e-5 s
    with pytest.raises(SceneError, match=r"contact at t = 8.2\d*e-05 s"):
        load_scene(scene, ["physics.soft_eos_start=8.0e-5", "projectile.start_height=1.0"])
    load_scene(scene, ["physics.soft_eos_start=8.6e-5", "projectile.start_height=1.0"])
    with pytest.raises(SceneError, match="physics.soft_eos_start"):
        load_scene(scene, ["physics.soft_eos_start=-1"])
    with pytest.raises(SceneError, match="given without physics.soft_eos_start"):
        load_scene(scene, ["physics.soft_eos_sound_speed=200"])


def test_a_run_logs_its_stages_and_a_restart_across_one_reproduces_it(tmp_path):
    """run_scene at each output: a stage where the rule allows it, logged and kept in summary.nc, with
    fewer steps after it; a run stopped after a stage and restarted from its restart file is the
    uninterrupted run, bit for bit (the stages are re-applied from the restart file)."""
    import json

    import xarray as xr

    from impactflow.run import run_scene
    from impactflow.scene import load_scene
    sc = load_scene("campaigns/porosity_cohesion_scene.toml",
                    ["target.alpha0=1.3", "target.cohesion=1000.0", "resolution.projectile_cppr=2.0",
                     "run.end_time=0.02", "run.output_every=0.005", "physics.soft_eos_start=0.01"])
    whole = run_scene(sc, tmp_path / "whole")
    log = (tmp_path / "whole" / "log.txt").read_text()
    assert "# late stage 1: soft EOS at t = 0.01 s" in log and "distention and damage frozen" in log
    with xr.open_dataset(tmp_path / "whole" / "summary.nc") as s:
        stages = json.loads(s.attrs["soft_eos_stages"])
    assert len(stages) >= 2 and stages[0]["time"] == pytest.approx(0.01) and stages[-1]["sound_speed"] >= 100.0
    assert all(st["sound_speed"] >= late_stage.FACTOR * max(st["flow_speed"], st["stress_speed"]) * (1 - 1e-12)
               for st in stages)
    steps = [int(line.split(" step ")[1].split()[0]) for line in log.splitlines() if line.startswith("output ")]
    per_output = np.diff([0] + steps)  # measured 1017 845 | 337 161: the last 5 ms in a fifth of the steps
    assert per_output[-1] < 0.3 * per_output[1], per_output
    run_scene(sc, tmp_path / "parts", stop_after=3)  # 15 ms: past the first stage, at the second
    again = run_scene(sc, tmp_path / "parts", restart=True)
    np.testing.assert_array_equal(again["beta"].values, whole["beta"].values)
    np.testing.assert_array_equal(again["energy_error"].values, whole["energy_error"].values)
    assert again.attrs["steps"] == whole.attrs["steps"]


def test_epsilon_alpha_compaction_is_counted_by_its_rate_not_its_pressure():
    """An epsilon-alpha material compacts on strain: its crush onset is +inf, and the wait counts particles
    whose alpha falls faster than STRAIN_COMPACTION_SHARE (alpha_0 - 1)/t."""
    from impactflow.physics.porosity import COMPACTION_STRAIN
    onset = late_stage.crush_onset(np.array([1.5]), np.array([COMPACTION_STRAIN]), np.zeros((1, 8)))
    assert onset[0] == np.inf
    t = 0.1
    limit = late_stage.STRAIN_COMPACTION_SHARE * 0.5 / t  # 5e-3 1/s
    rate = np.array([-2 * limit, -0.5 * limit, 0.0, -2 * limit, -2 * limit])
    alpha = np.array([1.3, 1.3, 1.3, 1.0, 1.3])
    mat = np.array([0, 0, 0, 0, 1])
    is_strain = np.array([True, False])
    a0 = np.array([1.5, 1.5])
    # only the first: the second is too slow, the third static, the fourth compacted, the fifth P-alpha
    assert late_stage.compacting_by_strain(rate, alpha, mat, a0, is_strain, t) == 1
    assert late_stage.compacting_by_strain(rate, alpha, mat, a0, np.array([False, False]), t) == 0


def _switch_sim(courant_viscosity):
    """The porosity_cohesion job at cppr 2 with the viscosity switch in solids and Balsara's limiter."""
    from impactflow.engine.simulation import Simulation
    from impactflow.scene import load_scene
    from impactflow.scene.setup import build
    sc = load_scene("campaigns/porosity_cohesion_scene.toml",
                    ["target.alpha0=1.3", "target.cohesion=1000.0", "resolution.projectile_cppr=2.0",
                     "physics.av_switch=true", "physics.av_switch_solids=true", "physics.av_alpha_min=0.0",
                     "physics.balsara=true", "physics.soft_eos_start=0.003",
                     f"physics.courant_viscosity={courant_viscosity}"])
    st = build(sc)
    sim = Simulation(st.particles, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap)
    sim.support_boundary(st.support_mask)
    return sim


def test_effective_late_courant_is_maximal_until_the_soft_eos_and_effective_after_it():
    """'effective_late' runs bit for bit as 'maximal' through the shock stage; from the first soft-EOS stage on
    its Courant criterion pays the viscosity the switch leaves, so the late stage takes fewer steps than with
    'maximal' (the same state, the same stage)."""
    sims = {cv: _switch_sim(cv) for cv in ("maximal", "effective_late")}
    for sim in sims.values():
        sim.run(3.0e-3)
    m, e = sims["maximal"], sims["effective_late"]
    assert e.visc_c is None and m.stats.steps == e.stats.steps
    assert np.array_equal(m.p.x, e.p.x) and np.array_equal(m.p.v, e.p.v)
    steps = {}
    for cv, sim in sims.items():
        sim.soften(300.0)
        s0 = sim.stats.steps
        sim.run(sim.time + 1.0e-3)
        steps[cv] = sim.stats.steps - s0
    print(f"steps over 1 ms after the soft stage: maximal {steps['maximal']}, effective_late "
          f"{steps['effective_late']}")
    assert m.visc_c is None and e.visc_c is not None and e.visc_c.max() > 0.0
    assert steps["effective_late"] < 0.8 * steps["maximal"]


def test_effective_late_courant_needs_a_soft_eos():
    from impactflow.scene import SceneError, load_scene
    with pytest.raises(SceneError, match="physics.courant_viscosity = 'effective_late' .* set physics.soft_eos_start"):
        load_scene("campaigns/porosity_cohesion_scene.toml", ["physics.courant_viscosity=effective_late"])
    with pytest.raises(SceneError, match="courant_viscosity"):
        load_scene("campaigns/porosity_cohesion_scene.toml", ["physics.courant_viscosity=late"])


def test_the_courant_viscosity_default_is_effective_late_where_a_scene_has_a_late_stage():
    """Unset: 'effective_late' with physics.soft_eos_start (validated, docs/resolution.md section 9), else 'maximal';
    a value given is kept; the run log says which one a scene with the switch or Balsara runs."""
    from impactflow.scene import load_scene
    from impactflow.scene.setup import build
    scene = "campaigns/porosity_cohesion_scene.toml"
    switch = ["physics.av_switch=true", "physics.balsara=true"]
    for extra, expected in (([], "maximal"), (["physics.soft_eos_start=0.1"], "effective_late"),
                            (["physics.soft_eos_start=0.1", "physics.courant_viscosity=maximal"], "maximal"),
                            (["physics.courant_viscosity=effective"], "effective")):
        st = build(load_scene(scene, switch + extra))
        assert st.physics.courant_viscosity == expected
        assert f"the Courant criterion pays '{expected}'" in " ".join(st.reasons)
