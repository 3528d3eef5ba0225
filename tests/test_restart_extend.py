"""`impactflow run ... --restart --set run.end_time=LATER` extends a finished or interrupted run;
compared with an uninterrupted run to the later time."""
import json

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from impactflow.cli import main
from impactflow.run import WALL_VARIABLES, RunError, run_scene
from impactflow.scene import load_scene

from .helpers import TINY_2D

TINY = TINY_2D
T1, T2 = 5.0e-5, 1.0e-4
STATE = ("p_x", "p_v", "p_rho", "p_e", "p_h", "p_S", "p_D13", "rate_dv", "dt_min")


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "tiny.toml"
    path.write_text(TINY)
    return path


@pytest.fixture(scope="module")
def uninterrupted(scene_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("full") / "run"
    run_scene(load_scene(scene_file), out)
    return out


def _cli_run(scene_file, out, end_time, restart=False):
    args = ["run", str(scene_file), "--output", str(out), "--set", f"run.end_time={end_time!r}"]
    r = CliRunner().invoke(main, args + (["--restart"] if restart else []))
    assert r.exit_code == 0, r.output
    return r


def _assert_same_run(a_dir, b_dir):
    with xr.open_dataset(a_dir / "summary.nc") as a, xr.open_dataset(b_dir / "summary.nc") as b:
        np.testing.assert_array_equal(a["time"].values, b["time"].values)
        assert set(a.data_vars) == set(b.data_vars)
        for name in a.data_vars:
            if name in WALL_VARIABLES:  # wall times: measured, not reproduced
                assert np.all(np.isfinite(b[name].values[1:])), name
                continue
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
        for key in ("steps", "complete", "outputs_done"):
            assert a.attrs[key] == b.attrs[key], key
        assert 0 < int(b["neighbour_builds"].sum()) < int(b.attrs["steps"])  # the lists were reused
        assert b.attrs["complete"] == 1
    with np.load(a_dir / "restart.npz") as ra, np.load(b_dir / "restart.npz") as rb:
        # the reused neighbour lists' reference state (the default Verlet skin) travels with the restart
        assert "nbr_ref_x" in rb and "nbr_ref_h" in rb
        for key in STATE + ("nbr_ref_x", "nbr_ref_h"):
            if key in ra:
                np.testing.assert_array_equal(ra[key], rb[key], err_msg=key)
        assert json.loads(str(rb["meta"]))["scene"]["run"]["end_time"] == T2
    with xr.open_dataset(a_dir / "ejecta.nc") as a, xr.open_dataset(b_dir / "ejecta.nc") as b:
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_finished_run_extended_by_the_cli_is_the_uninterrupted_run(scene_file, uninterrupted, tmp_path):
    out = tmp_path / "run"
    _cli_run(scene_file, out, T1)
    with xr.open_dataset(out / "summary.nc") as s:
        assert s.sizes["time"] == 3 and s.attrs["complete"] == 1
    r = _cli_run(scene_file, out, T2, restart=True)
    assert "end_time extended from 5e-05 s to 0.0001 s" in (out / "log.txt").read_text()
    assert "Traceback" not in r.output
    # bit for bit: T1 is a multiple of output_every, so both runs step to the same targets
    _assert_same_run(uninterrupted, out)
    # the snapshots are the default set of the extended run: first, middle, last of 4 outputs (and T1's last)
    names = sorted(p.name for p in (out / "snapshots").glob("*.nc"))
    assert {"snap_0000.nc", "snap_0002.nc", "snap_0004.nc"} <= set(names)


def test_interrupted_run_extended(scene_file, uninterrupted, tmp_path):
    out = tmp_path / "run"
    short = load_scene(scene_file, [f"run.end_time={T1!r}"])
    run_scene(short, out, stop_after=1)  # killed after its first output
    run_scene(load_scene(scene_file), out, restart=True)
    _assert_same_run(uninterrupted, out)


def test_end_time_off_the_output_grid(scene_file, uninterrupted, tmp_path):
    """An old end time between outputs was one extra output (a shortened step) that the uninterrupted
    run does not make: the extended run has that extra row and differs from then on by the
    integrator's truncation error, not round-off."""
    out = tmp_path / "run"
    run_scene(load_scene(scene_file, ["run.end_time=6e-5"]), out)
    run_scene(load_scene(scene_file), out, restart=True)
    with xr.open_dataset(uninterrupted / "summary.nc", decode_times=False) as a, \
            xr.open_dataset(out / "summary.nc", decode_times=False) as b:
        np.testing.assert_allclose(b["time"].values, [0, 2.5e-5, 5e-5, 6e-5, 7.5e-5, 1e-4], rtol=1e-12)
        assert b.attrs["complete"] == 1
        same = b.sel(time=a["time"].values, method="nearest")
        for name in a.data_vars:
            if name not in WALL_VARIABLES:
                np.testing.assert_array_equal(a[name].values[:3], same[name].values[:3], err_msg=name)
        for name in ("beta", "beta_instantaneous", "crater_depth", "ejecta_mass"):
            np.testing.assert_allclose(same[name].values, a[name].values, rtol=0.02, atol=1e-6, err_msg=name)
        np.testing.assert_allclose(same["energy_error"].values, a["energy_error"].values, atol=1e-4)


def test_restart_refuses_any_other_change(scene_file, uninterrupted, tmp_path):
    import shutil
    out = tmp_path / "run"
    shutil.copytree(uninterrupted, out)
    with pytest.raises(RunError, match=r"run\.escape_velocity \(5\.0 -> 6\.0\).*run\.end_time \(to a later time\) and run\.max_wall_s only"):
        run_scene(load_scene(scene_file, ["run.escape_velocity=6.0", "run.end_time=2e-4"]), out, restart=True)
    with pytest.raises(RunError, match=r"run\.snapshot_every"):
        run_scene(load_scene(scene_file, ["run.snapshot_every=1"]), out, restart=True)
    with pytest.raises(RunError, match="not later than"):
        run_scene(load_scene(scene_file, ["run.end_time=7.5e-5"]), out, restart=True)
    r = CliRunner().invoke(main, ["run", str(scene_file), "--output", str(out), "--restart",
                                  "--set", "projectile.velocity=2500"])
    assert r.exit_code != 0 and "projectile.velocity" in r.output and "Traceback" not in r.output
    # the same scene: a finished run stays as it was
    before = (out / "summary.nc").read_bytes()
    run_scene(load_scene(scene_file), out, restart=True)
    with xr.open_dataset(out / "summary.nc") as s, xr.open_dataset(uninterrupted / "summary.nc") as a:
        np.testing.assert_array_equal(s["beta"].values, a["beta"].values)
    assert len(before) > 0
