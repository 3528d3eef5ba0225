"""Impact scenes: validation, set-up, diagnostics, `impactflow run`, restart."""
import copy

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from impactflow import diagnostics as dg
from impactflow.cli import main
from impactflow.run import WALL_VARIABLES, run_scene
from impactflow.scene import SceneError, load_scene
from impactflow.scene.setup import PROJECTILE, TARGET, build

TINY = {
    "target": {"shape": "half-sphere", "radius": 1.0, "material": "basalt"},
    "projectile": {"material": "aluminium", "radius": 0.1, "velocity": 2000.0, "angle": 60.0, "impact_point": [0.0]},
    "resolution": {"spacing": 0.1},
    "run": {"dimension": 2, "end_time": 1.0e-4, "output_every": 2.5e-5, "escape_velocity": 5.0},
}


def tiny(**over):
    s = copy.deepcopy(TINY)
    for path, value in over.items():
        table, key = path.split("__")
        s.setdefault(table, {})[key] = value
    return s


# ---------------------------------------------------------------- validation

@pytest.mark.parametrize("over, words", [
    ({"target__alpha0": 0.9}, ["target.alpha0", ">= 1"]),
    ({"projectile__velocity": -1.0}, ["projectile.velocity", "> 0"]),
    ({"projectile__velocity": 3.0e5}, ["projectile.velocity", "equations of state"]),
    ({"projectile__angle": 0.0}, ["projectile.angle", "(0, 90]"]),
    ({"projectile__angle": 95.0}, ["projectile.angle", "(0, 90]"]),
    ({"target__material": "basalr"}, ["target.material", "basalt"]),
    ({"run__end_time": 1e-5}, ["end_time", "first output"]),
    ({"projectile__start_height": 0.05}, ["start_height", "inside the target"]),
    ({"target__shape": "cube"}, ["target.shape", "half-sphere, sphere, box"]),
    ({"target__radius_m": 3.0}, ["target.radius_m", "did you mean 'radius'"]),
    ({"run__ejecta_height": -0.1}, ["run.ejecta_height", "> 0"]),
    ({"run__ejecta_height": 5.0}, ["run.ejecta_height", "above the target's size"]),
    ({"resolution__projectile_cppr": 400.0}, ["resolution.projectile_cppr", "max_particles"]),
    ({"resolution__projectile_cppr": 2.0, "resolution__fine_radius": 20.0}, ["resolution.fine_radius",
                                                                           "beyond the target"]),
    ({"resolution__projectile_cppr": 2.0, "resolution__grading_ratio": 1.0}, ["resolution.grading_ratio", "> 1"]),
    ({"resolution__grading_ratio": 0.9}, ["resolution.grading_ratio", "> 1"]),
    ({"resolution__projectile_cppr": 0.5}, ["resolution.projectile_cppr", ">= 1"]),
    ({"resolution__spacing": 0.3}, ["single particle", "resolution.projectile_cppr"]),
    ({"target__boundary": "sticky"}, ["target.boundary", "absorbing, free"]),
    ({"projectile__alpha0": 0.5}, ["projectile.alpha0", ">= 1"]),
    ({"projectile__alpha0": 2.0, "projectile__material": "iron"}, ["projectile.alpha0", "no porous preset",
                                                                   "aluminium"]),
    ({"target__shape": "sphere", "target__boundary": "absorbing"}, ["target.boundary", "sphere"]),
])
def test_bad_scene_is_rejected_naming_the_key(over, words):
    with pytest.raises(SceneError) as exc:
        load_scene(tiny(**over), where="tiny.toml")
    msg = str(exc.value)
    assert msg.startswith("tiny.toml")
    for w in words:
        assert w in msg


@pytest.mark.parametrize("line", ["[run]\nejecta_height = -1.0", "[resolution]\nprojectile_cppr = 500.0",
                                  "[resolution]\nprojectile_cppr = 2.0\nfine_radius = 50.0",
                                  "[resolution]\nprojectile_cppr = 2.0\ngrading_ratio = 1.0"])
def test_cli_bad_resolution_and_ejecta_keys_exit_2(tmp_path, line):
    scene = tmp_path / "s.toml"
    scene.write_text('[target]\nmaterial = "basalt"\nradius = 1.0\n[projectile]\nradius = 0.1\n' + line + "\n")
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    key = line.split("\n")[-1].split(" =")[0]
    assert key in r.output and str(scene) in r.output
    assert not (tmp_path / "out").exists()


def test_single_particle_projectile_only_when_asked_and_warned():
    s = load_scene(tiny(resolution__spacing=0.3, resolution__single_particle_projectile=True))
    st = build(s)
    assert int(np.sum(st.particles.mat == PROJECTILE)) == 1
    assert any("ONE particle" in w for w in st.warnings)


def test_resolved_projectile_and_graded_target():
    s = load_scene(tiny(resolution__projectile_cppr=4.0, resolution__fine_radius=3.0,
                        resolution__grading_ratio=1.1, projectile__angle=90.0))
    st = build(s)
    p = st.particles
    proj, targ = p.mat == PROJECTILE, p.mat == TARGET
    assert st.graded and st.spacing == pytest.approx(0.1 / 4.0)
    assert st.projectile_cppr == pytest.approx(4.0)
    assert 40 <= int(proj.sum()) <= 60  # pi cppr^2 ~ 50 in 2-D
    # masses follow the local volume: target total = bulk density x half-disk area
    assert float(p.m[targ].sum()) == pytest.approx(st.materials[0].bulk_density * 0.5 * np.pi, rel=0.01)
    assert p.m[proj].max() / p.m[targ].min() < 5.0   # comparable particle masses at the impact point
    assert p.h[targ].max() > 3.0 * p.h[targ].min()   # graded: h follows the local spacing
    assert st.boundary == "absorbing" and st.damping is not None and st.damping[proj].max() == 0.0
    assert st.ejecta_height == pytest.approx(0.2)


def test_projectile_spacing_with_projectile_cppr_resolves_the_projectile_alone():
    """projectile_cppr sets the target's fine spacing; projectile_spacing, given too, the projectile's own
    (until 2026-12-25 it was silently ignored beside projectile_cppr)."""
    s = load_scene(tiny(resolution__projectile_cppr=4.0, resolution__fine_radius=3.0,
                        resolution__grading_ratio=1.1, resolution__projectile_spacing=0.05, projectile__angle=90.0))
    st = build(s)
    proj = st.particles.mat == PROJECTILE
    assert st.spacing == pytest.approx(0.1 / 4.0)  # the target's fine zone: r_p / cppr
    assert st.projectile_cppr == pytest.approx(2.0)  # the projectile: r_p / projectile_spacing
    assert 8 <= int(proj.sum()) <= 16  # pi 2^2 ~ 13 in 2-D


def test_free_boundary_warns_when_the_reflection_returns_before_the_end():
    st = build(load_scene(tiny(target__boundary="free", run__end_time=2e-3, run__output_every=1e-3)))
    assert st.damping is None and any("first reflection" in w for w in st.warnings)
    st = build(load_scene(tiny(target__boundary="free")))
    assert not st.warnings


def test_cli_bad_scene_exits_2_and_leaves_no_folder(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('[target]\nmaterial = "basalt"\nalpha0 = 0.5\n[projectile]\nradius = 0.1\n')
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(out)])
    assert r.exit_code == 2
    assert "target.alpha0" in r.output and str(scene) in r.output
    assert not out.exists()
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(out), "--set", "projectil.mass=3"])
    assert r.exit_code == 2 and "projectil" in r.output and not out.exists()


# ---------------------------------------------------------------- set-up

def test_porous_projectile_has_its_bulk_density_mass_and_crush_curve():
    """Raducan et al. 2019's impactor: aluminium (matrix 2700 kg/m^3) at alpha_0 = 2.7, 310 kg, so
    bulk 1000 kg/m^3 and radius (3 M / (4 pi 1000))^(1/3) = 0.4198 m; its crush curve is aluminium's
    porous preset (Jutzi et al. 2008: P_e = 8e7, P_s = 7e8 Pa) rescaled to alpha_0 = 2.7."""
    d = tiny(projectile__alpha0=2.7, projectile__mass=310.0, run__dimension="rz", projectile__angle=90.0,
             target__radius=2.0)
    del d["projectile"]["radius"]
    s = load_scene(d)
    st = build(s)
    p = st.particles
    proj = p.mat == PROJECTILE
    assert st.projectile_radius == pytest.approx((3.0 * 310.0 / (4.0 * np.pi * 1000.0)) ** (1.0 / 3.0), rel=1e-12)
    assert np.allclose(p.rho[proj], 1000.0)
    assert float(np.sum(p.m[proj])) == pytest.approx(310.0, rel=1e-12)
    m_p = st.materials[1]
    assert m_p.alpha_0 == 2.7 and m_p.rho0 == 2700.0
    assert (m_p.porosity.crush.P_e, m_p.porosity.crush.P_s) == (8.0e7, 7.0e8)
    assert st.physics.porosity and any("porosity on: projectile alpha_0 = 2.7" in r for r in st.reasons)
    assert not st.materials[0].has_porosity  # the target stays solid
    from impactflow.engine.simulation import Simulation
    sim = Simulation(p, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap)
    assert np.allclose(p.alpha[proj], 2.7) and np.allclose(p.alpha[~proj], 1.0)
    sim.run(2.0e-4)
    # the projectile crushes on impact: its front rings compact (alpha falls towards 1)
    assert float(p.alpha[proj].min()) < 2.0
    assert float(p.alpha[~proj].max()) == 1.0


def test_an_unset_projectile_alpha0_keeps_job_ids():
    from impactflow.campaign.spec import job_id
    a = job_id(load_scene(tiny()))
    assert "alpha0" not in load_scene(tiny())["projectile"] or load_scene(tiny())["projectile"]["alpha0"] is None
    assert a != job_id(load_scene(tiny(projectile__alpha0=1.5)))

def test_setup_masses_density_and_placement():
    s = load_scene(tiny(target__alpha0=1.5))
    st = build(s)
    p = st.particles
    t = p.mat == TARGET
    rho_s = 2700.0
    assert np.allclose(p.rho[t], rho_s / 1.5)
    assert np.allclose(p.m[t], rho_s / 1.5 * 0.1 ** 2)
    assert p.x[t, -1].max() < 0.0 and p.x[~t, -1].min() > 0.0  # projectile above the surface
    assert st.physics.porosity and st.physics.strength
    v = p.v[p.mat == PROJECTILE]
    assert np.allclose(np.linalg.norm(v, axis=1), 2000.0)
    assert np.allclose(v[:, -1], -2000.0 * np.sin(np.radians(60.0)))
    assert any("porosity on" in r for r in st.reasons)
    flat = build(load_scene(tiny()))
    assert not flat.physics.porosity and any("porosity off: alpha_0 = 1" in r for r in flat.reasons)
    soft = build(load_scene(tiny(target__strength=False, projectile__strength=False)))
    assert not soft.physics.strength and any("strengthless" in r for r in soft.reasons)


def test_hcp_lattice_has_the_same_density():
    for dim, size in ((2, [2.0, 1.0]), (3, [1.0, 1.0, 1.0])):
        s = load_scene(tiny(target__shape="box", target__size=size, resolution__lattice="hcp",
                            run__dimension=dim, projectile__impact_point=[0.0] * (dim - 1)))
        st = build(s)
        n_t = int(np.sum(st.particles.mat == TARGET))
        assert abs(n_t * 0.1 ** dim / np.prod(size) - 1.0) < 0.15


# ---------------------------------------------------------------- diagnostics

def test_beta_is_one_when_nothing_escapes():
    m = np.ones(4)
    v = np.array([[0.0, -3.0], [1.0, 0.5], [0.0, -100.0], [50.0, 0.9]])
    beta, beta_u = dg.momentum_transfer(m, v, 1.0, 10.0, np.array([0.0, -1.0]))
    assert beta == 1.0 and beta_u == 1.0
    assert dg.ejecta_mass(m, v, 1.0) == 0.0


def test_constructed_ejecta_give_exact_beta_and_cumulative_mass():
    m = np.array([2.0, 3.0, 5.0, 7.0])
    v = np.array([[0.0, 0.0, 10.0], [3.0, 0.0, 100.0], [0.0, 0.0, 0.5], [0.0, 0.0, -50.0]])
    d = np.array([np.cos(np.pi / 6), 0.0, -np.sin(np.pi / 6)])
    P = 1000.0  # projectile momentum M v
    beta, beta_u = dg.momentum_transfer(m, v, 1.0, P, d)
    assert beta == pytest.approx(1.0 + (2 * 10 + 3 * 100) / (P * 0.5))
    u = -d
    assert beta_u == pytest.approx(1.0 + (2 * 10 * u[2] + 3 * (3 * u[0] + 100 * u[2])) / P)
    grid = np.array([0.1, 1.0, 10.0, 50.0, 100.0, 200.0])
    assert np.allclose(dg.cumulative_ejecta_mass(m, v, grid), [10.0, 5.0, 5.0, 3.0, 3.0, 0.0])


def test_crater_of_a_dug_lattice():
    dx = 0.1
    xs = np.arange(-2.0, 2.0, dx) + dx / 2
    zs = -dx / 2 - dx * np.arange(10)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    x = np.stack([X.ravel(), Z.ravel()], axis=1)
    keep = ~((np.abs(x[:, 0]) < 0.5) & (x[:, 1] > -0.3))  # a 1 m wide, 0.3 m deep pit
    x = x[keep]
    v = np.zeros_like(x)
    depth, radius = dg.crater(x, v, np.ones(len(x), bool), 1.0, dx, np.zeros(2))
    assert depth == pytest.approx(0.3, abs=0.05)
    assert radius == pytest.approx(0.5, abs=0.1)
    assert dg.crater(np.stack([X.ravel(), Z.ravel()], 1), np.zeros((X.size, 2)), np.ones(X.size, bool), 1.0,
                     dx, np.zeros(2)) == (0.0, 0.0)


# ---------------------------------------------------------------- runs

def test_tiny_impact_end_to_end_and_restart(tmp_path):
    s = load_scene(tiny())
    full = run_scene(s, tmp_path / "full")
    ds = xr.open_dataset(tmp_path / "full" / "summary.nc")
    for name in ("beta", "beta_along_impact", "ejecta_mass", "ejecta_mass_cumulative", "crater_depth",
                 "crater_radius", "mass_error", "momentum_error", "energy_error"):
        assert name in ds and "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert ds.sizes["time"] == 5 and ds.sizes["ejecta_velocity"] == dg.EJECTA_VELOCITY_GRID.size
    assert {"wall_time_s", "steps", "provenance"} <= set(ds.attrs)
    assert np.all(np.isfinite(ds["beta"])) and ds["beta"][0] == 1.0
    assert float(ds["momentum_error"].max()) < 1e-10  # momentum conserved to round-off
    assert float(ds["mass_error"].max()) == 0.0
    assert float(ds["energy_error"].max()) < 1e-3
    log = (tmp_path / "full" / "log.txt").read_text()
    assert "porosity off: alpha_0 = 1" in log and "fracture on" in log
    # interrupted after 2 outputs, then restarted: the same result
    run_scene(s, tmp_path / "split", stop_after=2)
    part = xr.open_dataset(tmp_path / "split" / "summary.nc")
    assert part.sizes["time"] == 3 and part.attrs["complete"] == 0
    run_scene(s, tmp_path / "split", restart=True)
    again = xr.open_dataset(tmp_path / "split" / "summary.nc")
    for name in full.data_vars:
        if name not in WALL_VARIABLES:  # measured wall times differ between runs
            np.testing.assert_array_equal(again[name].values, ds[name].values)
    assert again.attrs["steps"] == ds.attrs["steps"] and again.attrs["complete"] == 1
    with np.load(tmp_path / "full" / "restart.npz") as a, np.load(tmp_path / "split" / "restart.npz") as b:
        for key in ("p_x", "p_v", "p_e", "p_S", "p_D13"):
            np.testing.assert_array_equal(a[key], b[key])
    ds.close(), part.close(), again.close()


def test_a_run_stops_complete_once_beta_has_settled(tmp_path):
    """run.beta_tolerance: the tiny impact, run to 1e-4 s without it, is cut at the first output
    where beta changed by less than the tolerance over the last fifth; beta there is the full run's."""
    ejecting = dict(projectile__velocity=5000.0, run__ejecta_height=0.05, run__end_time=8e-4,
                    run__output_every=4e-5, run__escape_velocity=1.0)
    run_scene(load_scene(tiny(**ejecting)), tmp_path / "full")
    full = xr.open_dataset(tmp_path / "full" / "summary.nc")
    change = full["beta_change_last_fifth"].values
    assert full.attrs["end_reason"] == "end_time" and np.isnan(change).sum() == 0
    # by hand from the crossings at the last output
    ej = xr.open_dataset(tmp_path / "full" / "ejecta.nc")
    t_end = float(dg_seconds(full["time"])[-1])
    pz = ej["mass"].values * ej["v_y"].values * (ej["is_ejecta"].values == 1)
    p_n = full.attrs["projectile_mass"] * 5000.0 * np.sin(np.radians(60.0))
    b_now = 1.0 + pz[ej["time"].values <= t_end].sum() / p_n
    b_then = 1.0 + pz[ej["time"].values <= 0.8 * t_end].sum() / p_n
    assert b_now == pytest.approx(float(full["beta"][-1]), rel=1e-12)
    assert change[-1] == pytest.approx((b_now - b_then) / b_now, rel=1e-9, abs=1e-15)
    assert b_then > 1.0 and change[-1] > 0.0  # ejecta crossed before and during the last fifth
    # the first output, from the SETTLING_MIN_OUTPUTS-th on, where beta changed by less than 5 %, had ejecta before,
    # and the ejecta still in flight below the detection plane would add less than 5 % of beta
    from impactflow.diagnostics.ejecta import SETTLING_MIN_OUTPUTS
    flight, beta = full["beta_in_flight"].values, full["beta"].values
    k = next(i for i in range(SETTLING_MIN_OUTPUTS, change.size) if change[i] < 0.05 and
             1.0 + pz[ej["time"].values <= 0.8 * float(dg_seconds(full["time"])[i])].sum() / p_n > 1.0
             and flight[i] < 0.05 * beta[i])
    # the in-flight condition matters here: the rule without it would have stopped earlier
    k_old = next(i for i in range(SETTLING_MIN_OUTPUTS, change.size) if change[i] < 0.05 and
                 1.0 + pz[ej["time"].values <= 0.8 * float(dg_seconds(full["time"])[i])].sum() / p_n > 1.0)
    assert k > k_old and flight[k_old] >= 0.05 * beta[k_old]
    print(f"\nsettled at output {k} (without the in-flight condition: {k_old}); in flight there "
          f"{flight[k]:.4g}, at {k_old} {flight[k_old]:.4g}")
    assert k < change.size - 1
    early = [i for i in range(1, SETTLING_MIN_OUTPUTS) if change[i] < 0.05 and full["beta"].values[i] > 1.0]
    print(f"\nsettled at output {k}; outputs before the minimum that the 5 % rule alone would have taken: {early}")
    cut = run_scene(load_scene(tiny(run__beta_tolerance=0.05, **ejecting)), tmp_path / "cut")
    ds = xr.open_dataset(tmp_path / "cut" / "summary.nc")
    assert ds.sizes["time"] == k + 1 and ds.attrs["complete"] == 1 and ds.attrs["end_reason"] == "beta_settled"
    assert float(ds["beta"][-1]) == float(full["beta"][k])
    assert "beta settled" in (tmp_path / "cut" / "log.txt").read_text()
    assert cut.sizes["time"] == k + 1
    full.close(), ej.close(), ds.close()


def dg_seconds(t):
    from impactflow.io import cf
    return cf.seconds(t)


def test_run_refuses_a_used_folder_and_a_restart_without_state(tmp_path):
    s = load_scene(tiny(run__end_time=2.5e-5))
    run_scene(s, tmp_path / "a")
    from impactflow.run import RunError
    with pytest.raises(RunError):
        run_scene(s, tmp_path / "a")
    with pytest.raises(RunError):
        run_scene(s, tmp_path / "b", restart=True)
