"""The CLI: verification runs write netCDF with units and parameters; bad input exits 2 without a traceback."""
import subprocess
import sys

import numpy as np
import xarray as xr
from click.testing import CliRunner

from impactflow.cli import main


def test_verify_list_names_problems():
    out = CliRunner().invoke(main, ["verify", "--list"])
    assert out.exit_code == 0
    for name in ("sod", "sedov", "noh"):
        assert name in out.output


def test_verify_sod_writes_dataset(tmp_path):
    path = tmp_path / "sod.nc"
    out = CliRunner().invoke(main, ["verify", "sod", "--resolution", "100", "--set", "t_end=0.1",
                                    "--output", str(path)])
    assert out.exit_code == 0, out.output
    assert out.output.startswith("verify sod") and "l1_rho=" in out.output and "wall_s=" in out.output
    ds = xr.open_dataset(path)
    for var, unit in (("x", "m"), ("rho", "kg m-3"), ("P", "Pa"), ("e", "J kg-1"), ("v_x", "m s-1"),
                      ("h", "m"), ("m", "kg")):
        assert ds[var].attrs["units"] == unit
    for key in ("gamma", "time", "resolution", "steps", "wall_time_s", "l1_rho", "shock_position"):
        assert key in ds.attrs
    assert ds.attrs["t_end"] == 0.1 and ds.attrs["resolution"] == 100


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "impactflow.cli", *args], capture_output=True, text=True)


def test_bad_input_exits_2_with_one_line():
    for args, needle in ((["verify", "sodd"], "sod"),
                         (["verify", "sod", "--set", "gama=1.3"], "gamma"),
                         (["verify", "sod", "--resolution", "0"], "positive"),
                         (["materials", "unobtanium"], "basalt")):
        r = _cli(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr
        assert needle in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1


def test_materials_lists_library():
    out = CliRunner().invoke(main, ["materials"])
    assert out.exit_code == 0
    for name in ("basalt", "ice", "aluminium", "iron", "granite", "water"):
        assert name in out.output


def test_bench_prints_one_line_last():
    for physics in ("hydro", "solid"):
        out = CliRunner().invoke(main, ["bench", "--physics", physics, "--particles", "2000", "--steps", "2"])
        assert out.exit_code == 0, out.output
        last = out.output.strip().splitlines()[-1]
        assert last.startswith(f"bench physics={physics} particles=")
        fields = dict(kv.split("=") for kv in last.split()[1:])
        assert set(fields) == {"physics", "particles", "neighbours", "steps", "wall_s", "updates_per_s",
                               "pairs_per_s", "compile_s"}
        assert float(fields["pairs_per_s"]) > 0


def test_bench_geometry_plane_and_rz():
    """The 2-D cases: plane strain and axisymmetric, on the same square lattice (ring masses in RZ);
    an RZ run sees its axis mirror images (more pairs per particle near the axis than plane)."""
    from impactflow.bench import build_case
    for geometry in ("plane", "rz"):
        out = CliRunner().invoke(main, ["bench", "--geometry", geometry, "--physics", "solid",
                                        "--particles", "2000", "--steps", "2"])
        assert out.exit_code == 0, out.output
        last = out.output.strip().splitlines()[-1]
        assert last.startswith(f"bench physics=solid geometry={geometry} particles=2025 "), last
    rz = build_case("hydro", 400, 20, geometry="rz")
    plane = build_case("hydro", 400, 20, geometry="plane")
    assert rz.ph.geometry == "rz" and plane.ph.geometry == "cartesian" and rz.p.x.shape == (400, 2)
    np.testing.assert_allclose(rz.p.m, 2.0 * np.pi * rz.p.x[:, 0] * plane.p.m)  # rings of the same squares
    bad = CliRunner().invoke(main, ["bench", "--geometry", "xy"])
    assert bad.exit_code == 2 and "xy" in bad.output


def test_bench_suite_lines_and_ceiling_line(monkeypatch):
    from impactflow import bench
    monkeypatch.setenv("IMPACTFLOW_CEILING", "/nonexistent/pair_ceiling.py")
    monkeypatch.setitem(bench.SUITE_STEPS, 1000, 2)
    monkeypatch.setitem(bench.SUITE_STEPS, 3000, 2)
    out = []
    lines = bench.run_suite(sizes=(1000, 3000), physics=("hydro",), echo=out.append)
    assert lines[-1].startswith("ceiling pairs_per_s=")
    cases = [l for l in lines if l.startswith("bench ")]
    assert len(cases) == 2
    for line in cases:
        fields = dict(kv.split("=") for kv in line.split()[1:])
        assert {"physics", "particles", "neighbours", "steps", "wall_s", "updates_per_s", "pairs_per_s",
                "compile_s", "step_ms", "peak_B_per_particle", "speedup_1to2_threads", "ceiling_fraction",
                "search_ms", "pairloop_ms", "kernels_ms", "integrate_ms"} <= set(fields)
        assert float(fields["updates_per_s"]) > 0 and float(fields["speedup_1to2_threads"]) > 0
        # the phases are the step's profile: each positive, together about the step
        phases = [float(fields[k]) for k in ("search_ms", "pairloop_ms", "kernels_ms", "integrate_ms")]
        # (the phases are means over the steps, step_ms is the median step)
        assert min(phases) > 0 and 0.5 * float(fields["step_ms"]) < sum(phases) < 2.0 * float(fields["step_ms"])
    assert any("cost per step ~ N^" in l for l in out)
