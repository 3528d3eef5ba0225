"""Axisymmetric (RZ) geometry against exact solutions and its own 3-D counterpart's invariants."""
import numpy as np
import pytest

from impactflow.scene import SceneError, load_scene
from impactflow.scene.setup import build
from impactflow.verification import run_problem


def test_sedov_in_rz_against_the_3d_similarity_solution():
    """The 3-D point blast run in RZ: shock radius against xi (E t^2/rho0)^(1/5), energy, and
    the front's spherical symmetry (the density peak's radius on the axis against the equator).

    Measured (2026-12-17): radius error 0.099 / 0.042 / 0.031 at resolution 24 / 48 / 96 (first
    order), energy error 1.3e-3 to 1.5e-3, axis asymmetry 0.004 / 0.017 / 0.19: at 96 a jet
    along the axis runs ahead (docs/rz.md), which is why the RZ impacts stay unvalidated."""
    r = run_problem("sedov", ["geometry=rz"], resolution=48)
    print(r.summary)
    assert r.errors["shock_radius_error"] < 0.05
    assert r.errors["energy_error"] < 5e-3
    assert r.errors["axis_asymmetry"] < 0.05
    assert r.dataset.attrs["geometry"] == "rz" and "r" in r.dataset and "v_z" in r.dataset


QS = "campaigns/quickstart_scene.toml"


def test_rz_impact_scenes_are_refused_unless_asked_for():
    with pytest.raises(SceneError, match="run.allow_unvalidated_rz"):
        load_scene(QS, ["run.dimension=rz"])
    ok = ["run.dimension=rz", "run.allow_unvalidated_rz=true"]
    for bad, key in ((["projectile.angle=45"], "projectile.angle"),
                     (["projectile.impact_point=[0.5, 0.0]"], "projectile.impact_point"),
                     (["target.shape=box", "target.size=[4.0, 4.0, 2.0]"], "target.shape"),
                     (["run.dimension=4"], "run.dimension")):
        with pytest.raises(SceneError, match=key.replace(".", r"\.")):
            load_scene(QS, ok + bad)


def test_rz_scene_rings_carry_the_3d_masses_and_conserve_p_z():
    s = load_scene(QS, ["run.dimension=rz", "run.allow_unvalidated_rz=true", "resolution.projectile_cppr=4"])
    st = build(s)
    p = st.particles
    assert p.dim == 2 and float(p.x[:, 0].min()) > 0.0 and st.physics.geometry == "rz"
    proj, targ = p.mat == 1, p.mat == 0
    assert abs(p.m[proj].sum() - 400.0) < 1e-9 * 400.0           # the projectile's 3-D mass, exactly
    R, rho = 6.0, st.materials[0].bulk_density
    assert abs(p.m[targ].sum() / (rho * 2.0 / 3.0 * np.pi * R ** 3) - 1.0) < 0.03   # the half-ball's mass
    from impactflow.engine.simulation import Simulation
    sim = Simulation(p, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap)
    _, p0, e0 = sim.totals()
    for _ in range(60):
        sim.step()
    _, p1, e1 = sim.totals_with_absorbed()
    print(f"rz impact, 60 steps to t = {sim.time:.3g} s: p_z error {abs(p1[1] - p0[1]) / abs(p0[1]):.2e}, "
          f"energy error {abs(e1 - e0) / e0:.2e}")
    assert abs(p1[1] - p0[1]) < 1e-10 * abs(p0[1])
    assert abs(e1 - e0) < 1e-3 * e0


def test_spherical_noh_in_rz():
    """Noh's spherical implosion in RZ (issue 16's target: post-shock density 64 within 5 %).

    The exact solution is checked by hand: behind the shock 4^3 = 64, ahead of it at R = 0.4,
    t = 0.6: (1 + 0.6/0.4)^2 = 6.25; the shock at (gamma - 1)/2 t = 0.2.  The run's pre-shock
    density (compressed by the convergence alone, so by the hoop term of the continuity equation)
    is within 3 %.  The shocked plateau is NOT within 5 % yet (measured 2026-12-17, resolution
    25 / 50 / 100: see docs/rz.md): the bounds below guard today's values, the axis worst."""
    from impactflow.verification import noh_rz
    params = dict(noh_rz.DEFAULTS)
    rho, v, R_shock = noh_rz.exact(np.array([0.1, 0.4]), 0.6, params)
    assert R_shock == pytest.approx(0.2) and rho[0] == pytest.approx(64.0) and rho[1] == pytest.approx(6.25)
    assert v.tolist() == [0.0, -1.0]
    r = run_problem("noh-rz", ["radius=1.5"], resolution=25)  # R > 1.5: a pre-shock band 0.3 < R < 0.8
    print(r.summary)
    assert r.errors["preshock_density_error"] < 0.03
    assert r.errors["energy_error"] < 1e-3
    assert r.errors["plateau_density_error_off_axis"] < 0.45
    assert r.errors["plateau_density_error_axis"] < 0.75


def test_elastic_pulse_along_the_axis_in_rz():
    """A uniaxial-strain pulse along an RZ cylinder travels at c_l = sqrt((K + 4 mu/3)/rho0), on the
    axis row and off it (measured 2026-12-17: 3.3 / 0.69 / 0.12 % on the axis, 6.2 / 0.93 / 0.57 %
    at r = 0.1, resolution 40 / 80 / 160)."""
    r = run_problem("elastic-wave-rz", resolution=80)
    print(r.summary)
    assert r.errors["wave_speed_error_axis"] < 0.02
    assert r.errors["wave_speed_error_off_axis"] < 0.02
