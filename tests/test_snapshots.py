"""Particle snapshots of a real run (the 3-D quickstart scene, its target cut to 3 m and its run to
0.1 ms: 2 273 particles, about 2 s instead of 40 s for the whole scene to 0.2 ms): a CF time coordinate
that xr.open_mfdataset stacks along, the CF checker on a snapshot."""
import os
import stat
import warnings

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from xarray.core.options import OPTIONS as XR_OPTIONS

from impactflow.cli import main
from impactflow.io import cf
from impactflow.io.particles import open_snapshots

from .cf_check import POINT_FEATURE_CRASH, cf_check, report

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICKSTART = os.path.join(ROOT, "campaigns", "quickstart_scene.toml")
TIMES = [0.0, 5.0e-5, 1.0e-4]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("qs") / "run"
    r = CliRunner().invoke(main, ["run", QUICKSTART, "--output", str(out), "--set", "run.end_time=0.0001",
                                  "--set", "run.output_every=0.00005", "--set", "run.snapshot_every=1",
                                  "--set", "target.radius=3.0"])
    assert r.exit_code == 0, r.output
    return out


def test_each_snapshot_has_a_time_coordinate(run_dir):
    paths = sorted((run_dir / "snapshots").glob("snap_*.nc"))
    assert [p.name for p in paths] == ["snap_0000.nc", "snap_0001.nc", "snap_0002.nc"]
    for path, t in zip(paths, TIMES):
        with xr.open_dataset(path, decode_times=False) as ds:
            assert ds.sizes["time"] == 1 and ds["time"].dims == ("time",)
            assert ds["time"].attrs["standard_name"] == "time" and ds["time"].attrs["units"] == cf.TIME_UNITS
            np.testing.assert_allclose(ds["time"].values, [t], rtol=1e-12, atol=0)
            # the variables a user's script reads are where they were: names, one particle dimension
            for name in ("x", "y", "z", "v_x", "v_y", "v_z", "rho", "e", "h", "m", "P", "material"):
                assert ds[name].dims == ("particle",), name
            assert ds.attrs["time"] == pytest.approx(t, abs=1e-15)  # the old attribute stays
        assert stat.S_IMODE(os.stat(path).st_mode) & 0o044, "output files are readable by others as umask allows"


@pytest.mark.parametrize("how", [dict(combine="nested", concat_dim="time"), dict(combine="by_coords")])
def test_open_mfdataset_stacks_along_time(run_dir, how):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)  # xarray's note on its coming combine defaults
        with xr.open_mfdataset(str(run_dir / "snapshots" / "*.nc"), **how) as ds:
            assert ds.sizes["time"] == 3 and ds["rho"].dims == ("time", "particle")
            np.testing.assert_allclose(cf.seconds(ds["time"]), TIMES, atol=1e-12)
            _check_stacked(run_dir, ds)


def _check_stacked(run_dir, ds):
    assert ds["x"].dims == ("time", "particle")
    for k, path in enumerate(sorted((run_dir / "snapshots").glob("snap_*.nc"))):
        with xr.open_dataset(path) as one:
            for name in ("x", "z", "v_z", "rho", "e", "P"):
                np.testing.assert_array_equal(ds[name].isel(time=k).values, one[name].values)
    assert float(np.abs(ds["z"].isel(time=-1) - ds["z"].isel(time=0)).max()) > 0  # they are not one snapshot


@pytest.mark.parametrize("new_defaults", [False, True])
def test_open_snapshots_stacks_with_either_xarray_default(run_dir, new_defaults):
    if "use_new_combine_kwarg_defaults" not in XR_OPTIONS:
        pytest.skip("this xarray has no switch for its coming combine defaults")
    opts = {"use_new_combine_kwarg_defaults": new_defaults}
    with xr.set_options(**opts), warnings.catch_warnings():
        warnings.simplefilter("error", FutureWarning)  # explicit options: no note from xarray
        for source in (run_dir, run_dir / "snapshots"):
            with open_snapshots(source) as ds:
                assert ds.sizes["time"] == 3
                _check_stacked(run_dir, ds)


def test_snapshot_passes_the_cf_checker(run_dir):
    path = run_dir / "snapshots" / "snap_0002.nc"
    failures, crashed = cf_check(path)
    assert failures["error"] == [] and failures["warning"] == [], report(path)
    assert set(crashed) <= {POINT_FEATURE_CRASH}
    with xr.open_dataset(path, decode_coords=False) as ds:
        assert ds.attrs["featureType"] == "point" and ds.attrs["Conventions"] == "CF-1.10"
        assert ds["rho"].attrs["coordinates"] == "x y z"
        assert ds["material"].attrs["flag_meanings"] == "target projectile"


# ---------------------------------------------------------------- ParaView: .vtu and .pvd

def test_vtu_read_back_with_meshio(run_dir):
    import meshio
    for path in sorted((run_dir / "snapshots").glob("snap_*.nc")):
        m = meshio.read(path.with_suffix(".vtu"))
        with xr.open_dataset(path) as ds:
            n = ds.sizes["particle"]
            assert m.points.shape == (n, 3)
            assert [c.type for c in m.cells] == ["vertex"] and m.cells[0].data.shape == (n, 1)
            np.testing.assert_array_equal(m.cells[0].data[:, 0], np.arange(n))
            np.testing.assert_array_equal(m.points, np.stack([ds[a].values for a in ("x", "y", "z")], axis=1))
            assert m.point_data["velocity"].shape == (n, 3)
            np.testing.assert_array_equal(m.point_data["velocity"],
                                          np.stack([ds[a].values for a in ("v_x", "v_y", "v_z")], axis=1))
            expected = {"velocity", "rho", "e", "P", "m", "h", "material"} | {k for k in ("damage", "alpha", "S")
                                                                                 if k in ds}
            assert "damage" in expected  # the quickstart has fracture on
            assert set(m.point_data) == expected
            for name in expected - {"velocity", "S"}:
                np.testing.assert_array_equal(m.point_data[name].reshape(n), ds[name].values, err_msg=name)
            assert m.point_data["S"].shape == (n, 9)
            np.testing.assert_array_equal(m.point_data["S"].reshape(n, 3, 3), ds["S"].values)


def test_pvd_lists_the_snapshots_with_their_times(run_dir):
    import xml.etree.ElementTree as ET
    root = ET.parse(run_dir / "snapshots.pvd").getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    entries = [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
    assert [f for _, f in entries] == [f"snapshots/snap_{k:04d}.vtu" for k in range(3)]
    np.testing.assert_allclose([t for t, _ in entries], TIMES, atol=1e-15)
    for _, f in entries:
        assert (run_dir / f).is_file()


TINY = {
    "target": {"shape": "half-sphere", "radius": 1.0, "material": "basalt"},
    "projectile": {"material": "aluminium", "radius": 0.1, "velocity": 2000.0, "angle": 60.0, "impact_point": [0.0]},
    "resolution": {"spacing": 0.1},
    "run": {"dimension": 2, "end_time": 1.0e-4, "output_every": 2.5e-5, "escape_velocity": 5.0},
}


def test_default_snapshots_first_middle_last_change_no_result(tmp_path):
    import copy

    import meshio

    from impactflow.campaign import job_id
    from impactflow.run import WALL_VARIABLES, run_scene, snapshot_outputs
    from impactflow.scene import load_scene
    assert snapshot_outputs(None, 4) == {0, 2, 4} and snapshot_outputs(None, 5) == {0, 3, 5}
    assert snapshot_outputs(None, 1) == {0, 1} and snapshot_outputs(2, 5) == {0, 2, 4}
    assert snapshot_outputs(0, 5) == set()  # 0: none
    default = load_scene(TINY)
    assert default["run"]["snapshot_every"] is None  # not set
    run_scene(default, tmp_path / "default")
    names = sorted(p.name for p in (tmp_path / "default" / "snapshots").iterdir())
    assert names == [f"snap_{k:04d}.{ext}" for k in (0, 2, 4) for ext in ("nc", "vtu")]
    m = meshio.read(tmp_path / "default" / "snapshots" / "snap_0004.vtu")
    with xr.open_dataset(tmp_path / "default" / "snapshots" / "snap_0004.nc") as ds:
        # 2-D: (x, y, 0), y the vertical
        np.testing.assert_array_equal(m.points, np.stack([ds["x"].values, ds["y"].values, 0 * ds["x"].values], 1))
    every = copy.deepcopy(TINY)
    every["run"]["snapshot_every"] = 1
    every = load_scene(every)
    assert job_id(every) == job_id(default)  # cosmetic
    run_scene(every, tmp_path / "every")
    assert len(list((tmp_path / "every" / "snapshots").glob("*.vtu"))) == 5
    with xr.open_dataset(tmp_path / "default" / "summary.nc") as a, xr.open_dataset(tmp_path / "every" / "summary.nc") as b:
        for name in a.data_vars:
            if name not in WALL_VARIABLES:  # measured wall times differ between runs
                np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
        assert a.attrs["steps"] == b.attrs["steps"]


def test_vtu_of_an_rz_snapshot_and_pvd_update(tmp_path):
    import meshio

    from impactflow.engine.particles import Particles
    from impactflow.io.particles import particles_dataset
    from impactflow.io.vtk import read_pvd, update_pvd, write_vtu
    n = 5
    rng = np.random.default_rng(2)
    p = Particles.create(rng.random((n, 2)), rng.random((n, 2)), 1.0, 2.0, 3.0, 0.1, mat=[0, 0, 0, 1, 1])
    p.alpha, p.S = np.full(n, 1.2), rng.random((n, 3, 3))
    ds = particles_dataset(p, np.ones(n), geometry="rz", time=3e-4)
    vtu = write_vtu(ds, tmp_path / "snapshots" / "snap_0003.vtu")
    m = meshio.read(vtu)
    np.testing.assert_array_equal(m.points, np.c_[p.x, np.zeros(n)])  # X = r, Y = z
    np.testing.assert_array_equal(m.point_data["velocity"], np.c_[p.v, np.zeros(n)])
    np.testing.assert_array_equal(m.point_data["S"].reshape(n, 3, 3), p.S)
    assert set(m.point_data) == {"velocity", "rho", "e", "P", "m", "h", "material", "alpha", "S"}
    pvd = tmp_path / "snapshots.pvd"
    update_pvd(pvd, vtu, 3e-4)
    update_pvd(pvd, tmp_path / "snapshots" / "snap_0001.vtu", 1e-4)
    update_pvd(pvd, vtu, 3e-4)  # written again (a restart): replaced, not doubled
    assert read_pvd(pvd) == [(1e-4, "snapshots/snap_0001.vtu"), (3e-4, "snapshots/snap_0003.vtu")]
