"""The coarsening lever (engine.coarsen, resolution.coarsen_at): the Lagrangian groups on a lattice, the
merged state against hand values (mass, momentum, total energy, volume, matrix volume, damage volume),
loose groups left alone, the flaws' union, and the engine's merge with its conserved totals."""
import numpy as np
import pytest

from impactflow.engine import coarsen


def _square_lattice(n, s):
    """n x n points of spacing s: r from s/2, z from -s/2 down (the set-up's cubic lattice)."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    return np.stack([(i.ravel() + 0.5) * s, -(j.ravel() + 0.5) * s], axis=1)


def test_lattice_groups_are_the_two_by_two_cells_of_the_fine_lattice():
    s = 0.1
    x0 = _square_lattice(6, s)
    n = x0.shape[0]
    sp = np.full(n, s)
    labels = coarsen.lattice_groups(x0, sp, np.zeros(n, np.int64), np.ones(n, bool), 2)
    assert labels.max() + 1 == 9 and np.all(np.bincount(labels) == 4)
    for g in range(9):  # each group is one 2 s x 2 s square of four neighbours
        pts = x0[labels == g]
        assert np.ptp(pts[:, 0]) == pytest.approx(s) and np.ptp(pts[:, 1]) == pytest.approx(s)
    # factor 4: 16 into one; a 6 x 6 block leaves 2 x 4, 4 x 2 and 2 x 2 remainders (8, 8 and 4 members)
    labels4 = coarsen.lattice_groups(x0, sp, np.zeros(n, np.int64), np.ones(n, bool), 4)
    assert sorted(np.bincount(labels4)) == [4, 8, 8, 16]


def test_lattice_groups_leave_coarse_ineligible_and_lonely_particles_alone():
    s = 0.1
    x0 = _square_lattice(4, s)
    n = x0.shape[0]
    sp = np.full(n, s)
    eligible = np.ones(n, bool)
    eligible[0] = False  # e.g. crossed the ejecta surface: its cell keeps three members
    coarse = np.array([[1.0, -1.0]])  # a shell particle of spacing 0.16 >= 0.75 x 0.2: not coarsened
    labels = coarsen.lattice_groups(np.concatenate([x0, coarse]), np.concatenate([sp, [0.16]]),
                                    np.zeros(n + 1, np.int64), np.concatenate([eligible, [True]]), 2)
    assert labels[0] == -1 and labels[-1] == -1
    assert sorted(np.bincount(labels[labels >= 0])) == [3, 4, 4, 4]
    # materials never mix: the second material's particles make their own groups
    mat = np.zeros(n, np.int64)
    mat[x0[:, 0] > 0.2] = 1
    labels = coarsen.lattice_groups(x0, sp, mat, np.ones(n, bool), 2)
    for g in range(labels.max() + 1):
        assert np.unique(mat[labels == g]).size == 1
    with pytest.raises(ValueError, match="factor"):
        coarsen.lattice_groups(x0, sp, np.zeros(n, np.int64), np.ones(n, bool), 3)


def test_a_particle_left_alone_joins_the_nearest_group_within_a_cell():
    # a group of two at (0.05, -0.05) and (0.15, -0.05) (centre (0.1, -0.05)); a lone particle 0.15 m away joins it,
    # one 0.5 m away (beyond the 0.2 m cell) and one of another material stay alone
    x = np.array([[0.05, -0.05], [0.15, -0.05], [0.25, -0.05], [0.6, -0.05], [0.12, -0.06]])
    m = np.ones(5)
    mat = np.array([0, 0, 0, 0, 1])
    labels = np.array([0, 0, -1, -1, -1])
    out = coarsen.attach_singles(x, m, np.full(5, 0.1), mat, np.ones(5, bool), 2, labels)
    assert list(out) == [0, 0, 0, -1, -1]


def test_merged_state_against_hand_values():
    # two particles, one group: m = 1 and 3 kg, rho 1000 and 1500 kg/m^3, alpha 1.5 and 1.2, v (0, 2) and (1, 0)
    labels = np.array([0, 0])
    x = np.array([[0.0, 0.0], [0.4, 0.0]])
    v = np.array([[0.0, 2.0], [1.0, 0.0]])
    m = np.array([1.0, 3.0])
    rho = np.array([1000.0, 1500.0])
    e = np.array([10.0, 20.0])
    h = np.array([0.3, 0.4])
    D13 = np.cbrt(np.array([1.0, 0.0]))
    alpha = np.array([1.5, 1.2])
    S = np.zeros((2, 3, 3))
    S[0, 0, 0], S[1, 0, 0] = 4.0, 8.0
    out = coarsen.merged_state(labels, x, v, m, rho, e, h, 2, S=S, D13=D13, alpha=alpha,
                               visc_alpha=np.array([0.2, 0.9]))
    assert out["m"][0] == 4.0
    np.testing.assert_allclose(out["x"][0], [0.3, 0.0])  # centre of mass
    np.testing.assert_allclose(out["v"][0], [0.75, 0.5])  # momentum (3, 2) / 4
    # total energy: 1 x 10 + 3 x 20 + 1/2 (1 x 4 + 3 x 1) = 73.5 J = 4 (e + (0.75^2 + 0.5^2)/2)
    assert out["e"][0] == pytest.approx((73.5 - 0.5 * 4 * (0.75 ** 2 + 0.5 ** 2)) / 4)
    assert out["heat"][0] == pytest.approx(3.5 - 0.5 * 4 * 0.8125)
    # volume 1e-3 + 2e-3 = 3e-3 m^3; matrix volume 1e-3/1.5 + 2e-3/1.2 = 2.3333e-3: alpha = 1.285714
    assert out["rho"][0] == pytest.approx(4.0 / 3e-3)
    assert out["alpha"][0] == pytest.approx(3e-3 / (1e-3 / 1.5 + 2e-3 / 1.2))
    assert out["D13"][0] ** 3 == pytest.approx(1.0 / 3.0)  # the damaged third of the volume
    assert out["h"][0] == pytest.approx(0.5)  # sqrt(0.3^2 + 0.4^2): the area it stands for
    assert out["S"][0, 0, 0] == pytest.approx(7.0)  # mass-weighted
    assert out["visc_alpha"][0] == 0.9


def test_a_group_that_has_come_apart_is_left_alone():
    labels = np.array([0, 0, 0, 0, 1, 1, -1])
    x = np.array([[0, 0], [0.1, 0], [0, 0.1], [0.1, 0.1], [1.0, 0], [3.0, 0], [5.0, 5.0]], float)
    m, h = np.ones(7), np.full(7, 0.13)
    out, n_split = coarsen.split_loose_groups(labels, x, m, h, 2)
    assert n_split == 1 and list(out) == [0, 0, 0, 0, -1, -1, -1]


def test_merged_flaws_are_the_union_ascending_with_the_active_counts_summed():
    labels = np.array([0, -1, 0])
    start = np.array([0, 2, 3, 5])
    eps = np.array([1.0, 5.0, 7.0, 2.0, 3.0], np.float32)
    n_active = np.array([1, 0, 2], np.int64)
    rep, keep = coarsen.representatives(labels)
    assert list(rep) == [0] and list(keep) == [0, 1]
    new_start, new_eps, new_active = coarsen.merged_flaws(labels, rep, start, eps, n_active)
    assert list(np.diff(new_start)) == [4, 1, 0]
    assert new_eps[:4].tolist() == [1.0, 2.0, 3.0, 5.0] and new_eps[4] == 7.0
    assert list(new_active) == [3, 0, 0]


def test_merge_particles_conserves_the_totals_and_the_next_steps_run():
    """A real RZ impact (porous basalt rubble, Collins strength, fracture, the soft EOS on) merged at 1 ms:
    mass, p_z and total energy unchanged to round-off, every per-particle array subset, the flaws kept,
    the pressure of the soft EOS continuous in the mean, and the run goes on."""
    from impactflow.engine.simulation import Simulation
    from impactflow.scene import load_scene
    from impactflow.scene.setup import build
    sc = load_scene("campaigns/porosity_cohesion_scene.toml",
                    ["target.alpha0=1.3", "target.cohesion=1000.0", "resolution.projectile_cppr=2.0",
                     "run.end_time=0.01"])
    st = build(sc)
    p = st.particles
    p.extra["id"] = np.arange(p.n)
    sim = Simulation(p, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap)
    sim.run(1.0e-3)
    sim.soften(400.0)
    n0, flaws0 = p.n, int(p.flaw_start[-1])
    vol0 = float(np.sum(p.m / p.rho))
    P_vol0 = float(np.sum(p.m / p.rho * sim.P))
    totals0 = sim.totals()
    eligible = sim.damping == 0.0
    labels = coarsen.lattice_groups(p.extra["x0"], p.extra["spacing0"], p.mat, eligible, 2)
    labels, _ = coarsen.split_loose_groups(labels, p.x, p.m, p.h, 2)
    n_groups = int(labels.max()) + 1
    keep, heat = sim.merge_particles(labels)
    assert n_groups > 50 and p.n == n0 - int(np.sum(labels >= 0)) + n_groups == keep.size
    totals1 = sim.totals()
    assert totals1[0] == pytest.approx(totals0[0], rel=1e-13)
    assert totals1[1][1] == pytest.approx(totals0[1][1], rel=1e-12, abs=1e-9 * np.sum(p.m))
    assert totals1[2] == pytest.approx(totals0[2], rel=1e-12) and heat >= 0.0
    assert float(np.sum(p.m / p.rho)) == pytest.approx(vol0, rel=1e-12)
    assert int(p.flaw_start[-1]) == flaws0 and p.flaw_eps.size == flaws0
    for i in range(p.n):  # every particle's flaws stay ascending
        sl = p.flaw_eps[p.flaw_start[i]:p.flaw_start[i + 1]]
        assert np.all(np.diff(sl) >= 0)
    # the soft EOS: each merged particle's pressure is its members' volume-weighted mean, so the
    # volume integral of P is kept
    assert float(np.sum(p.m / p.rho * sim.P)) == pytest.approx(P_vol0, rel=1e-9)
    for name in ("P", "cs", "dt_min", "damping", "h_cap", "rho_ref"):
        assert getattr(sim, name).shape[0] == p.n, name
    for name in ("x", "v", "rho", "e", "h", "S", "D13", "alpha", "n_active"):
        assert getattr(p, name).shape[0] == p.n == getattr(sim.half, name).shape[0], name
    assert p.extra["id"].shape[0] == p.extra["x0"].shape[0] == p.extra["spacing0"].shape[0] == p.n
    steps0 = sim.stats.steps
    sim.run(sim.time + 5.0e-4)
    assert sim.stats.steps > steps0 and np.isfinite(sim.P).all()
    # no particle was pulled apart or thrown: the fastest is no faster than before the merge's step
    assert float(np.sqrt(np.sum(p.v ** 2, axis=1)).max()) < 7000.0


def test_bad_coarsening_input_is_refused_before_any_compute():
    from impactflow.scene import SceneError, load_scene
    scene = "campaigns/porosity_cohesion_scene.toml"
    # the porous projectile touches 8.27e-5 s after it starts 1 m up (test_late_stage)
    with pytest.raises(SceneError, match=r"resolution.coarsen_at = 8e-05 s is not after the impact \(contact at "
                                         r"t = 8.2\d*e-05 s\)"):
        load_scene(scene, ["resolution.coarsen_at=8.0e-5", "projectile.start_height=1.0"])
    with pytest.raises(SceneError, match=r"resolution.coarsen_at = 0.03 s is not before run.end_time = 0.03 s"):
        load_scene(scene, ["resolution.coarsen_at=0.03"])
    with pytest.raises(SceneError, match=r"resolution.coarsen_to_cppr = 3: projectile_cppr / coarsen_to_cppr = 4 / 3 "
                                         r"must be 1, 2, 4, 8; allowed values here: 4, 2, 1, 0.5"):
        load_scene(scene, ["resolution.coarsen_at=0.01", "resolution.coarsen_to_cppr=3"])
    with pytest.raises(SceneError, match="resolution.coarsen_to_cppr = 2 is given without resolution.coarsen_at"):
        load_scene(scene, ["resolution.coarsen_to_cppr=2"])
    with pytest.raises(SceneError, match=r"resolution.coarsen_at needs resolution.projectile_cppr > 0"):
        load_scene(scene, ["resolution.coarsen_at=0.01", "resolution.projectile_cppr=0", "resolution.spacing=0.2"])
    # a ladder's levels share coarsen_to_cppr: 16 -> 4 merges by 4, 5.66 -> 2.83 by 2, 4 -> 4 not at all
    from impactflow.scene.load import coarsen_factor
    for cppr, to, factor in ((16.0, 4.0, 4), (5.66, 2.83, 2), (4.0, 4.0, 1)):
        sc = load_scene(scene, ["resolution.coarsen_at=0.01", f"resolution.projectile_cppr={cppr}",
                                f"resolution.coarsen_to_cppr={to}"])
        assert coarsen_factor(sc["resolution"]) == factor
    with pytest.raises(SceneError, match="resolution.coarsen_at"):
        load_scene(scene, ["resolution.coarsen_at=-1"])
    # unset, the keys leave the resolved scene as it was (job ids and restart files stay valid)
    assert "coarsen_at" not in load_scene(scene)["resolution"]
    assert load_scene(scene, ["resolution.coarsen_at=0.01"])["resolution"]["coarsen_at"] == 0.01


def test_bad_crater_zone_input_is_refused_before_any_compute():
    from impactflow.scene import SceneError, load_scene
    scene = "campaigns/porosity_cohesion_scene.toml"
    with pytest.raises(SceneError, match="resolution.crater_zone_cppr is given without resolution.crater_zone_radius"):
        load_scene(scene, ["resolution.crater_zone_cppr=2"])
    with pytest.raises(SceneError, match=r"resolution.crater_zone_cppr = 6 must be at most projectile_cppr = 4"):
        load_scene(scene, ["resolution.crater_zone_cppr=6", "resolution.crater_zone_radius=12"])
    # the 9 m target over the porous projectile, (3 x 310 / (4 pi 2700 / 2.7))^(1/3) = 0.4198 m: 21.44 radii
    with pytest.raises(SceneError, match=r"crater_zone_radius = 30 projectile radii must lie between fine_radius = 8 "
                                         r"and the target's radius \(21.44 projectile radii\)"):
        load_scene(scene, ["resolution.crater_zone_cppr=2", "resolution.crater_zone_radius=30"])
    sc = load_scene(scene, ["resolution.projectile_cppr=8", "resolution.crater_zone_cppr=4",
                            "resolution.crater_zone_radius=16"])
    assert sc["resolution"]["crater_zone_cppr"] == 4.0 and "crater_zone_cppr" not in load_scene(scene)["resolution"]


def test_proximity_groups_merge_what_the_flow_sheared_apart_but_keeps_together():
    # four particles that started far apart (their Lagrangian groups came apart) now share one 0.2 m cell,
    # a fifth is alone in its cell, a sixth is another material, a seventh was merged already
    x = np.array([[0.01, -0.01], [0.15, -0.05], [0.05, -0.19], [0.18, -0.18], [0.5, -0.5], [0.1, -0.1],
                  [0.12, -0.12]])
    sp = np.full(7, 0.1)
    mat = np.array([0, 0, 0, 0, 0, 1, 0])
    labels = np.array([-1, -1, -1, -1, -1, -1, 0])
    out = coarsen.proximity_groups(x, sp, mat, np.ones(7, bool), 2, labels)
    assert list(out) == [1, 1, 1, 1, -1, -1, 0]
    # ineligible particles (crossed ejecta) stay out
    elig = np.ones(7, bool)
    elig[:3] = False
    assert list(coarsen.proximity_groups(x, sp, mat, elig, 2, labels)) == [-1, -1, -1, -1, -1, -1, 0]


def test_the_cost_estimate_counts_the_coarse_late_stage():
    """sweep --dry-run: after coarsen_at the job costs the merged particle count at the coarse step, so a cppr-8
    job merged to 4 at 10 ms costs more than cppr 4 throughout and much less than cppr 8 throughout."""
    from types import SimpleNamespace

    from impactflow.campaign.cost import cost_estimate
    from impactflow.scene import load_scene
    common = ["target.alpha0=1.1", "target.cohesion=100000.0", "resolution.fine_radius=16.0", "run.end_time=0.2"]
    cost = {}
    for name, extra in (("fine", ["resolution.projectile_cppr=8.0"]),
                        ("coarsened", ["resolution.projectile_cppr=8.0", "resolution.coarsen_at=0.01"]),
                        ("coarse", ["resolution.projectile_cppr=4.0"])):
        sc = load_scene("campaigns/porosity_cohesion_scene.toml", common + extra)
        cost[name] = cost_estimate(SimpleNamespace(jobs=[SimpleNamespace(scene=sc)]))[0]
    # measured (docs/performance.md): 1 731 / 388 / 213 s of wall
    assert cost["coarse"] < cost["coarsened"] < 0.5 * cost["fine"]
