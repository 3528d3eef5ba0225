"""Crossed ejecta leave the computation (run.remove_crossed_ejecta, issue 29's lever): the ballistic fate
against hand values, the removal rule, the engine's subsetting with conserved totals, and a run with the
lever against the same run without it (beta, ejecta mass, energy error) and across a restart."""
import numpy as np
import pytest
import xarray as xr

from impactflow.diagnostics import ejecta as ej
from impactflow.engine.simulation import Simulation
from impactflow.run import run_scene
from impactflow.scene import load_scene
from impactflow.scene.setup import build

SCENE = """
[target]
shape = "half-sphere"
radius = 3.0
material = "basalt"
boundary = "absorbing"
strength_model = "collins"
[projectile]
material = "iron"
mass = 400.0
density = 5500.0
velocity = 5000.0
angle = 90.0
impact_point = [0.0, 0.0]
[resolution]
projectile_cppr = 2.0
fine_radius = 4.0
grading_ratio = 1.2
[run]
dimension = "rz"
end_time = 0.005  # 0.004 s took only two out once debris below 0.8 rho0 carried no stress (session 14)
output_every = 0.00025
escape_velocity = 0.2
ejecta_height = 0.15
gravity = 1.0
"""


def test_ballistic_fate_by_hand():
    # g = 2 m/s^2; v = (3, 4) m/s at 1 m above the surface, 0.5 m from the impact point (r, z):
    # t = (4 + sqrt(16 + 2 * 2 * 1)) / 2 = 4.236068 s, landing at r = 0.5 + 3 t = 13.208204 m
    x = np.array([[0.5, 1.0], [0.5, 1.0], [0.5, 1.0]])
    v = np.array([[3.0, 4.0], [3.0, 4.0], [30.0, 40.0]])
    fate, t, d = ej.ballistic_fate(x, v, x[:, 1], 2.0, 10.0, np.zeros(2))
    assert list(fate) == [ej.FATE_LANDS, ej.FATE_LANDS, ej.FATE_ESCAPES]  # speed 50 >= v_esc = 10 escapes
    assert t[0] == pytest.approx(4.236068, rel=1e-6)
    assert d[0] == pytest.approx(13.208204, rel=1e-6)
    assert np.isnan(t[2]) and np.isnan(d[2])
    # 3-D: the horizontal distance from the impact point, |(1 + 1 t, -2 + 0 t)| at t = 1 s (v_z = 0, h = 1, g = 2)
    fate, t, d = ej.ballistic_fate([[1.0, -2.0, 1.0]], [[1.0, 0.0, 0.0]], np.array([1.0]), 2.0, 10.0, np.zeros(3))
    assert t[0] == pytest.approx(1.0) and d[0] == pytest.approx(np.hypot(2.0, 2.0))
    # no gravity: nothing brings it back; a sphere's surface: it returns, the flight not computed
    assert ej.ballistic_fate(x, v, x[:, 1], 0.0, 10.0, np.zeros(2))[0].tolist() == [ej.FATE_ESCAPES] * 3
    assert ej.ballistic_fate(x[:1], v[:1], x[:1, 1], 2.0, 10.0, np.zeros(2), plane=False)[0][0] == ej.FATE_RETURNS


def test_removable_needs_crossed_outward_and_out_of_reach():
    det = ej.EjectaDetector(5, 2, 1.0)
    x0 = np.array([[0.0, 0.0]] * 5)
    det.update(x0, np.zeros((5, 2)), np.ones(5), 0.0)  # all below the plane z = 1 m
    x = np.array([[0.0, 3.0],    # crossed, 2 m above, h = 0.1: out of reach of everything
                  [0.0, 1.2],    # crossed, 0.4 m from particle 4 (reach 2 x 2 x 0.1 = 0.4 m): stays
                  [5.0, 3.0],    # crossed but moving back down: stays
                  [0.0, 0.5],    # below, not crossed
                  [0.0, 0.8]])   # below, not crossed
    v = np.array([[0.0, 1.0], [0.0, 1.0], [0.0, -1.0], [0.0, 0.0], [0.0, 0.0]])
    det.update(x, np.where(np.arange(5)[:, None] == 2, -v, v), np.ones(5), 1.0)  # 0-2 cross moving up
    assert det.gone.tolist() == [True, True, True, False, False]
    h = np.full(5, 0.1)
    assert det.removable(x, v, h).tolist() == [True, False, False, False, False]
    x[1, 1] = 1.21  # 0.41 m away: out of reach now
    assert det.removable(x, v, h).tolist() == [True, True, False, False, False]
    h[4] = 0.6  # a coarse neighbour's own support reaches both: 2 x 2 x 0.6 = 2.4 m > 2.2 m
    assert det.removable(x, v, h).tolist() == [False] * 5


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "crossed.toml"
    path.write_text(SCENE)
    return path


def test_remove_particles_subsets_every_array_and_keeps_the_totals(scene_file):
    setup = build(load_scene(scene_file))
    sim = Simulation(setup.particles, setup.materials, setup.physics, damping=setup.damping, h_cap=setup.h_cap)
    sim.support_boundary(setup.support_mask)
    for _ in range(20):
        sim.step()
    p, n = sim.p, sim.p.n
    p.extra["id"] = np.arange(n)
    before = sim.totals_with_absorbed()
    flaws = np.diff(p.flaw_start)
    gone = np.zeros(n, bool)
    gone[[3, 10, n - 1]] = True
    keep = sim.remove_particles(gone)
    assert p.n == n - 3 and sim.half.n == n - 3 and keep.tolist() == [i for i in range(n) if not gone[i]]
    np.testing.assert_array_equal(p.extra["id"], keep)
    np.testing.assert_array_equal(np.diff(p.flaw_start), flaws[keep])
    assert p.flaw_eps.size == p.flaw_start[-1]
    # every per-particle array of the simulation follows (n is neither the dimension nor a material count)
    left = [k for k, a in vars(sim).items() if isinstance(a, np.ndarray) and a.shape[:1] == (n,)]
    assert left == []
    assert all(a.shape[0] == n - 3 for a in sim.rates.values())
    after = sim.totals_with_absorbed()
    assert after[0] == pytest.approx(before[0], rel=1e-14)
    np.testing.assert_allclose(after[1], before[1], rtol=1e-13, atol=1e-9)
    assert after[2] == pytest.approx(before[2], rel=1e-13)
    sim.step()  # the pipeline goes on with the rest
    assert np.all(np.isfinite(p.x))


@pytest.fixture(scope="module")
def runs(scene_file, tmp_path_factory):
    base = tmp_path_factory.mktemp("runs")
    scene_on = load_scene(scene_file, overrides=["run.remove_crossed_ejecta=true"])
    run_scene(load_scene(scene_file), base / "off")
    run_scene(scene_on, base / "on")
    run_scene(scene_on, base / "restarted", stop_after=10)
    run_scene(scene_on, base / "restarted", restart=True)
    return base


def test_a_run_with_the_lever_books_the_same_crossings(runs):
    with xr.open_dataset(runs / "on" / "ejecta.nc") as e:
        removed = np.isfinite(e["removed_time"].values)
        assert removed.sum() >= 3, "the scene is meant to take crossed particles out"
        assert np.all(e["fate"].values[removed] >= 0) and np.all(e["fate"].values[~removed] == ej.FATE_NONE)
        assert np.all(e["removed_time"].values[removed] >= e["time"].values[removed])
        ids = e["particle"].values
    with xr.open_dataset(runs / "off" / "ejecta.nc") as f:
        np.testing.assert_array_equal(np.sort(ids), np.sort(f["particle"].values))  # initial indices, as before
    with xr.open_dataset(runs / "on" / "summary.nc") as a, xr.open_dataset(runs / "off" / "summary.nc") as b:
        d_beta = float(np.max(np.abs(a["beta"].values - b["beta"].values)))
        d_err = float(np.max(np.abs(a["energy_error"].values - b["energy_error"].values)))
        print(f"\nremove_crossed_ejecta: {int(removed.sum())} particles out, max |d beta| {d_beta:.2e}, "
              f"max |d energy error| {d_err:.2e}")
        assert d_beta < 1e-3 * float(b["beta"].values[-1])
        np.testing.assert_allclose(a["ejecta_mass"].values, b["ejecta_mass"].values, rtol=1e-3)
        assert float(np.max(np.abs(a["energy_error"].values))) < 1e-3  # the removed energy is still counted
        assert d_err < 1e-5


def test_a_restart_after_removals_continues_the_same_run(runs):
    with xr.open_dataset(runs / "on" / "summary.nc") as a, xr.open_dataset(runs / "restarted" / "summary.nc") as b:
        np.testing.assert_array_equal(a["beta"].values, b["beta"].values)
        np.testing.assert_array_equal(a["energy_error"].values, b["energy_error"].values)
    with xr.open_dataset(runs / "on" / "ejecta.nc") as a, xr.open_dataset(runs / "restarted" / "ejecta.nc") as b:
        for k in ("particle", "time", "removed_time", "fate", "landing_time"):
            np.testing.assert_array_equal(a[k].values, b[k].values)


PLANE_2D = """
[target]
shape = "half-sphere"
radius = 1.0
material = "basalt"
[projectile]
material = "aluminium"
radius = 0.1
velocity = 5000.0
angle = 60.0
impact_point = [0.0]
[resolution]
spacing = 0.05
[run]
dimension = 2
end_time = 3.0e-4
output_every = 2.5e-5
escape_velocity = 1.0
ejecta_height = 0.05
"""


def test_an_oblique_cartesian_run_with_the_lever(tmp_path):
    """2-D plane strain, 60 degrees: the lever changes neither beta nor the ejecta momentum's direction."""
    path = tmp_path / "plane.toml"
    path.write_text(PLANE_2D)
    run_scene(load_scene(path), tmp_path / "off")
    run_scene(load_scene(path, overrides=["run.remove_crossed_ejecta=true"]), tmp_path / "on")
    with xr.open_dataset(tmp_path / "on" / "ejecta.nc") as e:
        n_out = int(np.isfinite(e["removed_time"].values).sum())
    with xr.open_dataset(tmp_path / "on" / "summary.nc") as a, xr.open_dataset(tmp_path / "off" / "summary.nc") as b:
        print(f"\n2-D oblique: {n_out} particles out, beta {float(a['beta'][-1]):.5f} against {float(b['beta'][-1]):.5f}")
        assert n_out > 0
        np.testing.assert_allclose(a["beta"].values, b["beta"].values, rtol=1e-3)
        np.testing.assert_allclose(a["beta_along_impact"].values, b["beta_along_impact"].values, rtol=1e-3)
        assert float(np.max(np.abs(a["energy_error"].values))) < 2 * float(np.max(np.abs(b["energy_error"].values))) + 1e-6
