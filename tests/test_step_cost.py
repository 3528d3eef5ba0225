"""What sets a run's cost (issue 29 item 1): the time-step limiter by criterion, material and particle
group, and the wall time per step by phase, in log.txt and summary.nc; `impactflow bench --scene`."""
import re

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from impactflow.campaign.store import _OUTPUT, _PROGRESS
from impactflow.cli import main
from impactflow.engine.simulation import PHASES, StepRecord
from impactflow.run import COST_VARIABLES, LIMITER_CRITERIA, LIMITER_GROUPS, WALL_VARIABLES, StepCost, run_scene
from impactflow.scene import load_scene
from impactflow.scene.setup import build

# a small graded RZ impact with an absorbing layer: every group but the ejecta exists at t = 0
SCENE = """
[target]
shape = "half-sphere"
radius = 3.0
material = "basalt_rubble"
alpha0 = 1.3
cohesion = 1000.0
boundary = "absorbing"
[projectile]
material = "aluminium"
mass = 310.0
velocity = 7000.0
[resolution]
projectile_cppr = 2.0
fine_radius = 3.0
grading_ratio = 1.3
[run]
dimension = "rz"
end_time = 2.0e-4
output_every = 1.0e-4
ejecta_height = 0.84
"""


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cost") / "small.toml"
    path.write_text(SCENE)
    return path


@pytest.fixture(scope="module")
def run_dir(scene_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("cost_run") / "run"
    run_scene(load_scene(scene_file), out, progress_every_s=0.0)
    return out


def test_groups_of_the_scene(scene_file):
    setup = build(load_scene(scene_file))
    cost = StepCost(setup)
    present = {LIMITER_GROUPS[g] for g in np.unique(cost.group0)}
    assert present == {"projectile", "target_fine", "target_graded", "absorbing_layer"}
    proj = np.nonzero(cost.group0 == LIMITER_GROUPS.index("projectile"))[0]
    assert np.all(setup.particles.mat[proj] == 1)
    layer = np.nonzero(setup.damping > 0)[0]
    assert np.all(cost.group0[layer] == LIMITER_GROUPS.index("absorbing_layer"))
    # any particle above the ejecta plane is an ejectum, whatever it started as
    x = setup.particles.x.copy()
    k = int(layer[0])
    assert LIMITER_GROUPS[cost.group(x, k)] == "absorbing_layer"
    x[k, -1] = setup.ejecta_height + 0.01
    assert LIMITER_GROUPS[cost.group(x, k)] == "above_ejecta_surface"


def test_limiter_counts_skip_output_steps(scene_file):
    setup = build(load_scene(scene_file))
    cost = StepCost(setup)

    class Sim:  # the two things on_step reads
        p = setup.particles

    cost.on_step(Sim, StepRecord(1, 1e-6, 1e-6, "stress", 0))
    cost.on_step(Sim, StepRecord(2, 2e-6, 1e-6, "stress", 0))
    cost.on_step(Sim, StepRecord(3, 2.5e-6, 5e-7, "output", 0))
    proj = int(np.nonzero(setup.particles.mat == 1)[0][0])
    cost.on_step(Sim, StepRecord(4, 3.5e-6, 1e-6, "courant", proj))
    assert cost.steps == 4 and int(cost.counts.sum()) == 3
    c, m, g = np.unravel_index(int(np.argmax(cost.counts)), cost.counts.shape)
    assert (LIMITER_CRITERIA[c], m) == ("stress", 0)
    assert cost.totals() == {}  # nothing booked before the interval closes


def test_summary_and_log_report_the_cost(run_dir):
    with xr.open_dataset(run_dir / "summary.nc", decode_times=False) as s:
        for name, (units, _) in COST_VARIABLES.items():
            assert s[name].attrs["units"] == units, name
        steps = s["interval_steps"].values
        assert steps[0] == 0 and int(steps.sum()) == int(s.attrs["steps"]) and np.all(steps[1:] > 0)
        t = s["time"].values
        np.testing.assert_allclose(s["dt_mean"].values[1:] * steps[1:], np.diff(t), rtol=1e-9)
        assert s["dt_limiter"].values[0] == -1 and np.all(s["dt_limiter"].values[1:] >= 0)
        assert np.all(s["dt_limiter_group"].values[1:] >= 0) and np.all(s["dt_limiter_material"].values[1:] >= 0)
        assert s["dt_limiter_material"].attrs["material_names"] == "basalt_rubble aluminium"
        frac = s["dt_limiter_fraction"].values[1:]
        assert np.all((frac > 0) & (frac <= 1))
        assert np.all(s["dt_smallest"].values[1:] <= s["dt_mean"].values[1:] * 1.5)
        split = sum(s[f"wall_{k}"].values[1:] for k in PHASES)
        assert np.all(s["wall_per_step"].values[1:] > 0)
        assert np.all(split <= s["wall_per_step"].values[1:] * (1 + 1e-9))
        for k in PHASES:
            assert np.all(s[f"wall_{k}"].values[1:] >= 0), k
        counted = sum(int(v) for v in __import__("json").loads(s.attrs["limiting_groups"]).values())
        assert 0 < counted <= int(s.attrs["steps"])
    log = (run_dir / "log.txt").read_text().splitlines()
    cost = [line for line in log if line.startswith("# cost output ")]
    assert len(cost) == 2 and re.search(r"ms/step \(search [0-9.]+, pairs .* limited by \w+ \w+ \w+ \d+ %", cost[0])
    progress = [line for line in log if line.startswith("t = ")]
    assert progress and all(_PROGRESS.match(line) for line in progress)
    assert all(re.search(r"\((\w+); (basalt_rubble|aluminium) (\w+)\)|\(output\)", line) for line in progress)
    assert any("; " in line for line in progress)
    assert len([line for line in log if _OUTPUT.match(line)]) == 2
    assert set(WALL_VARIABLES) <= set(COST_VARIABLES)


def test_bench_scene(scene_file, monkeypatch):
    monkeypatch.setenv("IMPACTFLOW_CEILING", "/nonexistent/pair_ceiling.py")  # no ceiling run: NaN
    r = CliRunner().invoke(main, ["bench", "--scene", str(scene_file), "--steps", "5",
                                  "--set", "target.cohesion=2000.0"])
    assert r.exit_code == 0, r.output
    line = r.output.strip().splitlines()[-1]
    f = dict(kv.split("=", 1) for kv in line.split()[1:])
    assert f["steps"] == "5" and float(f["step_ms"]) > 0 and float(f["pairs_per_s"]) > 0
    assert sum(float(f[k]) for k in ("search_ms", "pairloop_ms", "kernels_ms", "integrate_ms")) > 0
    crit, mat, group = f["limiter"].split(":")
    assert crit in LIMITER_CRITERIA and mat in ("basalt_rubble", "aluminium") and group in LIMITER_GROUPS
    assert f["ceiling_fraction"] == "nan"


@pytest.mark.parametrize("args, named", [
    (["--scene", "/nonexistent/scene.toml"], "--scene"),
    (["--steps", "0"], "--steps"),
    (["--steps", "-3"], "--steps"),
    (["--particles", "10"], "--particles"),
    (["--set", "target.bogus=1"], "target.bogus"),
])
def test_bench_scene_bad_input(scene_file, args, named):
    if args[0] != "--scene":
        args = ["--scene", str(scene_file)] + args
    r = CliRunner().invoke(main, ["bench"] + args)
    assert r.exit_code == 2, r.output
    assert named in r.output


def test_rz_restart_with_reused_lists_is_the_uninterrupted_run(scene_file, run_dir, tmp_path):
    """The reused lists' reference state travels in restart.npz: an RZ impact (mirror images) stopped
    at its first output and restarted is the uninterrupted run exactly, neighbour builds included.
    (It was not, with or without the skin, until the restart evaluated P and cs of the restored state:
    the first step's yield return read P = 0, 154 steps instead of 153.)"""
    out = tmp_path / "split"
    run_scene(load_scene(scene_file), out, stop_after=1)
    with np.load(out / "restart.npz") as r:
        assert "nbr_ref_x" in r and "nbr_ref_h" in r
    run_scene(load_scene(scene_file), out, restart=True)
    with xr.open_dataset(run_dir / "summary.nc") as a, xr.open_dataset(out / "summary.nc") as b:
        assert int(a["neighbour_builds"].values[1:].sum()) < int(a.attrs["steps"])  # the lists were reused
        for name in a.data_vars:
            if name not in WALL_VARIABLES:
                np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    with np.load(run_dir / "restart.npz") as ra, np.load(out / "restart.npz") as rb:
        for key in ("p_x", "p_v", "p_rho", "p_e", "p_h", "p_S", "p_alpha", "nbr_ref_x", "nbr_ref_h"):
            np.testing.assert_array_equal(ra[key], rb[key], err_msg=key)


def test_negative_skin_is_bad_input(scene_file, tmp_path):
    out = tmp_path / "neg"
    r = CliRunner().invoke(main, ["run", str(scene_file), "--output", str(out), "--set", "physics.neighbour_skin=-0.1"])
    assert r.exit_code == 2 and "physics.neighbour_skin" in r.output, r.output
    assert not out.exists()  # refused before anything is built or written
