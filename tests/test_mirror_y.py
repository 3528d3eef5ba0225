"""run.symmetry = 'mirror_y': a 3-D half domain y >= 0 whose SPH sums see its mirror images across y = 0
(engine.axis.MirrorExtension), against the whole body on the same lattice (symmetry = 'none').

The scene is campaigns/quickstart_3d.toml's (a 400 kg iron sphere at 10 km/s into a basalt half-space, 2
particles per projectile radius, graded, 3846 particles for the whole body), fracture off so that both runs
have the same (no) random flaws, and short: a few 1e-4 s.
"""
import copy
import time

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from impactflow.cli import main
from impactflow.engine.axis import MirrorExtension
from impactflow.engine.particles import Particles
from impactflow.engine.simulation import Simulation
from impactflow.run import run_scene
from impactflow.scene import SceneError, load_scene
from impactflow.scene.setup import build

SCENE = {
    "target": {"shape": "half-sphere", "radius": 6.0, "material": "basalt", "boundary": "absorbing"},
    "projectile": {"material": "iron", "mass": 400.0, "density": 5500.0, "velocity": 10000.0, "angle": 90.0,
                   "impact_point": [0.0, 0.0]},
    "resolution": {"projectile_cppr": 2.0, "fine_radius": 3.0, "grading_ratio": 1.15},
    "run": {"dimension": 3, "end_time": 3.0e-4, "output_every": 1.0e-4, "escape_velocity": 0.2},
    "physics": {"fracture": False},
}

COMPARED = ("beta", "beta_along_impact", "beta_ejecta_direction", "ejecta_mass", "ejecta_mass_instantaneous",
            "crater_depth", "crater_radius", "energy_error")


def scene(symmetry=None, **over):
    s = copy.deepcopy(SCENE)
    if symmetry is not None:
        s["run"]["symmetry"] = symmetry
    for path, value in over.items():
        table, key = path.split("__")
        s.setdefault(table, {})[key] = value
    return s


def run_pair(tmp_path, **over):
    """{symmetry: (summary Dataset, ejecta Dataset, wall s)} of the whole body and the half domain."""
    out = {}
    for sym in ("none", "mirror_y"):
        t0 = time.perf_counter()
        run_scene(load_scene(scene(sym, **over)), tmp_path / sym)
        wall = time.perf_counter() - t0
        out[sym] = (xr.open_dataset(tmp_path / sym / "summary.nc").load(),
                    xr.open_dataset(tmp_path / sym / "ejecta.nc").load(), wall)
    print()
    print(f"{'':>24} {'whole body':>14} {'half (mirror_y)':>16}  rel. difference")
    full, half = out["none"][0], out["mirror_y"][0]
    print(f"{'particles':>24} {full.attrs['particles']:>14d} {half.attrs['particles']:>16d}")
    print(f"{'wall time (s)':>24} {out['none'][2]:>14.2f} {out['mirror_y'][2]:>16.2f}")
    for k in COMPARED + ("momentum_error", "mass_error"):
        a, b = float(full[k][-1]), float(half[k][-1])
        print(f"{k:>24} {a:>14.7g} {b:>16.7g}  {abs(b - a) / max(abs(a), 1e-300):.2e}")
    return out


# ---------------------------------------------------------------- set-up

def test_default_and_the_half_is_the_whole_bodys_lattice_above_y_0():
    s = load_scene(scene())
    assert s["run"]["symmetry"] == "mirror_y"  # 3-D, cubic, impact point on y = 0: the default
    half = build(s)
    whole = build(load_scene(scene("none")))
    x = whole.particles.x
    assert not np.any(x[:, 1] == 0.0)  # the lattice is offset by half a spacing in y
    mirrored = x * np.array([1.0, -1.0, 1.0])
    key = {tuple(r) for r in x.tolist()}
    assert all(tuple(r) in key for r in mirrored.tolist())  # the whole body is mirror symmetric, exactly
    up = x[:, 1] > 0.0
    assert half.particles.n == int(up.sum()) == whole.particles.n // 2
    for name in ("x", "v", "m", "rho", "h", "mat"):
        np.testing.assert_array_equal(getattr(half.particles, name), getattr(whole.particles, name)[up])
    np.testing.assert_array_equal(half.damping, whole.damping[up])
    assert half.projectile_mass == whole.projectile_mass  # the whole projectile's mass: beta's denominator
    assert any(r.startswith(f"symmetry: mirror_y (half domain y >= 0, {half.particles.n} particles instead of "
                            f"about {whole.particles.n})") for r in half.reasons)
    # no symmetry key where it does not apply: 2-D and RZ scenes resolve as before (job ids unchanged)
    for over in ({"run__dimension": 2, "projectile__impact_point": [0.0]},
                 {"run__dimension": "rz", "projectile__impact_point": [0.0]},
                 {"projectile__impact_point": [0.1, 0.2]},
                 {"resolution__lattice": "hcp"}):
        assert "symmetry" not in load_scene(scene(**over))["run"]


# ---------------------------------------------------------------- bad input

@pytest.mark.parametrize("over, words", [
    ({"run__dimension": 2, "projectile__impact_point": [0.0]}, ["run.dimension", "dimension 3"]),
    ({"run__dimension": "rz", "projectile__impact_point": [0.0]}, ["run.dimension", "dimension 3"]),
    ({"projectile__impact_point": [0.0, 0.3]}, ["projectile.impact_point", "y = 0"]),
    ({"resolution__lattice": "hcp"}, ["resolution.lattice", "symmetric about y = 0"]),
    ({"resolution__projectile_cppr": 0.0, "resolution__spacing": 0.6,
      "resolution__single_particle_projectile": True}, ["single_particle_projectile"]),
])
def test_mirror_y_where_it_does_not_apply_is_refused_naming_the_key(over, words):
    with pytest.raises(SceneError) as exc:
        load_scene(scene("mirror_y", **over), where="s.toml")
    msg = str(exc.value)
    for w in ["s.toml", "run.symmetry", "allowed: none, mirror_y"] + words:
        assert w in msg, msg
    load_scene(scene("none", **over))  # the whole body is fine


@pytest.mark.parametrize("over, words", [
    ({"run__symmetry": "mirror_x"}, ["run.symmetry", "allowed: none, mirror_y"]),
    ({"run__symmetry": "mirror_y", "projectile__angle": 0.0}, ["projectile.angle", "(0, 90]"]),
    ({"run__symmetry": "mirror_y", "projectile__angle": 120.0}, ["projectile.angle", "(0, 90]"]),
])
def test_bad_symmetry_value_and_angle_are_refused(over, words):
    with pytest.raises(SceneError) as exc:
        load_scene(scene(**over))
    for w in words:
        assert w in str(exc.value)


def test_cli_refuses_mirror_y_in_2d_with_exit_2(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[target]\nmaterial = "basalt"\nradius = 1.0\n[projectile]\nradius = 0.1\nimpact_point = [0.0]\n'
                 '[run]\ndimension = 2\nsymmetry = "mirror_y"\n')
    r = CliRunner().invoke(main, ["run", str(f), "--output", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    assert "run.symmetry" in r.output and "none, mirror_y" in r.output
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------- engine

def test_rz_image_extension_is_the_old_construction_bit_for_bit():
    """RZ unchanged: the shared MirrorExtension (axis 0, ring) builds RZ's images as engine.axis did before
    (r -> -r, v_r -> -v_r, S_rz -> -S_rz, area masses m / 2 pi max(|r|, 0.05 h))."""
    rng = np.random.default_rng(3)
    n = 200
    x = np.column_stack([rng.uniform(0.0, 1.0, n), rng.uniform(-1.0, 0.0, n)])
    p = Particles.create(x, rng.normal(size=(n, 2)), rng.uniform(1, 2, n), rng.uniform(1e3, 3e3, n), 0.0,
                         np.full(n, 0.05))
    p.S = rng.normal(size=(n, 3, 3))
    ax = MirrorExtension().build(p)
    ax.fill_state(p, rng.normal(size=n), np.ones(n), None)
    g = ax.g
    assert g.size and np.all(x[g, 0] < 0.11)
    np.testing.assert_array_equal(ax.x[n:, 0], -x[g, 0])
    np.testing.assert_array_equal(ax.x[n:, 1], x[g, 1])
    np.testing.assert_array_equal(ax.v[n:, 0], -p.v[g, 0])
    S = p.S[g].copy()
    S[:, 0, 1] *= -1.0
    S[:, 1, 0] *= -1.0
    np.testing.assert_array_equal(ax.S[n:], S)
    ring = 2 * np.pi * np.maximum(np.abs(ax.x[:, 0]), 0.05 * ax.h)
    np.testing.assert_array_equal(ax.mu, ax.m / ring)


def test_mirror_y_images_flip_y_vy_sxy_syz():
    rng = np.random.default_rng(4)
    n = 100
    x = rng.uniform(0.0, 1.0, (n, 3))
    p = Particles.create(x, rng.normal(size=(n, 3)), np.ones(n), np.ones(n), 0.0, np.full(n, 0.05))
    p.S = rng.normal(size=(n, 3, 3))
    ax = MirrorExtension(axis=1, dim=3, ring=False).build(p)
    ax.fill_state(p, np.zeros(n), np.ones(n), None)
    g = ax.g
    np.testing.assert_array_equal(ax.x[n:], x[g] * [1.0, -1.0, 1.0])
    np.testing.assert_array_equal(ax.v[n:], p.v[g] * [1.0, -1.0, 1.0])
    sign = np.array([[1.0, -1.0, 1.0], [-1.0, 1.0, -1.0], [1.0, -1.0, 1.0]])
    np.testing.assert_array_equal(ax.S[n:], p.S[g] * sign)
    assert ax.ring is None and ax.mu is ax.m


def _rate_sums(st, t_run=5.0e-5):
    """(sum m a / sum m |a|, sum m (v.a + de/dt) / sum m (|v.a| + |de/dt|)) of the pair loops (no damping,
    no gravity) after t_run s of the scene's impact: zero to round-off where momentum and energy are conserved."""
    sim = Simulation(st.particles, st.materials, st.physics, h_cap=st.h_cap)
    sim.run(t_run)
    p = sim.p
    sim.evaluate_rates(p)
    a, de = sim.rates["v"], sim.rates["e"]
    force = np.sum(p.m[:, None] * a, axis=0) / np.sum(p.m[:, None] * np.abs(a), axis=0)
    power = np.sum(p.m * (np.sum(p.v * a, axis=1) + de))
    return force, power / np.sum(p.m * (np.abs(np.sum(p.v * a, axis=1)) + np.abs(de)))


def test_strengthless_rates_conserve_momentum_and_energy_over_the_images():
    """Semi-discrete: the half's net pair force along x and z and its total energy rate vanish to round-off
    (images included), as the whole body's do; the y force on the half is its images' push (the whole body's
    p_y, half plus images, is zero)."""
    over = dict(target__strength=False, projectile__strength=False, target__boundary="free")
    figures = {}
    for sym in ("none", "mirror_y"):
        figures[sym] = _rate_sums(build(load_scene(scene(sym, **over))))
        print(f"{sym:>9}: relative net force (x, y, z) {figures[sym][0]}, relative energy rate {figures[sym][1]:.2e}")
    for sym, (force, power) in figures.items():
        assert abs(force[0]) < 1e-12 and abs(force[2]) < 1e-12, (sym, force)
        assert abs(power) < 1e-12, (sym, power)
    assert abs(figures["none"][0][1]) < 1e-12
    assert abs(figures["mirror_y"][0][1]) > 1e-6  # the images push the half in +y


def test_strengthless_run_conserves_like_the_whole_body(tmp_path):
    out = run_pair(tmp_path, target__strength=False, projectile__strength=False, run__end_time=2.0e-4)
    full, half = out["none"][0], out["mirror_y"][0]
    assert float(half["momentum_error"].max()) < 1e-12 and float(full["momentum_error"].max()) < 1e-12
    assert float(half["mass_error"].max()) == 0.0
    np.testing.assert_allclose(half["energy_error"].values, full["energy_error"].values, rtol=1e-3, atol=1e-12)
    np.testing.assert_allclose(half["absorbed_energy"].values, full["absorbed_energy"].values, rtol=1e-6, atol=1e-9)


# ---------------------------------------------------------------- the half against the whole body

def test_normal_impact_half_domain_matches_the_whole_body(tmp_path):
    out = run_pair(tmp_path)
    full, ej_full, _ = out["none"]
    half, ej_half, _ = out["mirror_y"]
    assert float(full["beta"][-1]) > 1.01 and float(full["crater_depth"][-1]) > 0.0  # something to compare
    for k in ("beta", "ejecta_mass", "crater_depth", "crater_radius"):
        a, b = float(full[k][-1]), float(half[k][-1])
        assert abs(b - a) <= 0.01 * abs(a), (k, a, b)
    # the crossings: half as many, each booking the mass of the particle and its image
    assert ej_half.sizes["crossing"] * 2 == ej_full.sizes["crossing"]
    assert float(ej_half["mass"].sum()) == pytest.approx(float(ej_full["mass"].sum()), rel=1e-9)
    for ds in (half, ej_half):
        assert ds.attrs["symmetry"] == "mirror_y" and "whole-body" in ds.attrs["symmetry_description"]
    assert half.attrs["particles"] * 2 == full.attrs["particles"]
    log = (tmp_path / "mirror_y" / "log.txt").read_text()
    assert "symmetry: mirror_y (half domain y >= 0" in log
    with xr.open_dataset(tmp_path / "mirror_y" / "snapshots" / "snap_0000.nc") as snap:
        assert snap.attrs["symmetry"] == "mirror_y" and float(snap["y"].min()) > 0.0


def test_oblique_impact_half_domain_matches_the_whole_body(tmp_path):
    out = run_pair(tmp_path, projectile__angle=45.0, run__end_time=2.0e-4, run__output_every=1.0e-4)
    full, half = out["none"][0], out["mirror_y"][0]
    for k in ("beta", "beta_along_impact", "ejecta_mass_instantaneous", "crater_depth", "crater_radius"):
        a, b = float(full[k][-1]), float(half[k][-1])
        assert abs(b - a) <= 0.03 * abs(a), (k, a, b)
    # the net crossed-ejecta momentum's direction: the same for both, the whole body's p_y zero (azimuth 0 or
    # 180), and the DART beta's flag saying why it has a value or not (issue 31)
    for k in ("ejecta_momentum_elevation", "ejecta_momentum_azimuth"):
        a, b = float(full[k][-1]), float(half[k][-1])
        assert a == pytest.approx(b, rel=0.03, abs=0.5), (k, a, b)
    assert float(half["ejecta_momentum_azimuth"][-1]) in (pytest.approx(0.0, abs=1e-6), pytest.approx(180.0))
    flag = half["beta_ejecta_direction_flag"]
    assert int(flag[-1]) == int(full["beta_ejecta_direction_flag"][-1])
    meaning = flag.attrs["flag_meanings"].split()[int(flag[-1]) + 1]
    assert (meaning == "ejecta_momentum_not_against_impact") == bool(np.isnan(float(half["beta_ejecta_direction"][-1])))
