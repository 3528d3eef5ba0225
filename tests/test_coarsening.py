"""A run with the coarsening lever (resolution.coarsen_at): the merge is logged and kept in summary.nc, the
conservation totals do not jump at it, and a run stopped after it and restarted is the uninterrupted run,
bit for bit (the merged particles' h caps and Lagrangian spacings travel in the restart file)."""
import json

import numpy as np
import pytest
import xarray as xr

from impactflow.run import run_scene
from impactflow.scene import load_scene


def test_a_coarsened_run_logs_the_merge_and_a_restart_after_it_reproduces_it(tmp_path):
    sc = load_scene("campaigns/porosity_cohesion_scene.toml",
                    ["target.alpha0=1.3", "target.cohesion=1000.0", "resolution.projectile_cppr=2.83",
                     "run.end_time=0.01", "run.output_every=0.0025", "resolution.coarsen_at=0.005",
                     "run.remove_crossed_ejecta=true"])
    whole = run_scene(sc, tmp_path / "whole")
    log = (tmp_path / "whole" / "log.txt").read_text()
    assert "# coarsened at t = 0.005 s (resolution.coarsen_at, factor 2)" in log
    with xr.open_dataset(tmp_path / "whole" / "summary.nc") as s:
        rec = json.loads(s.attrs["coarsened"])[0]
        energy_error = s["energy_error"].values.copy()
        momentum_error = s["momentum_error"].values.copy()
    assert rec["particles_after"] < 0.6 * rec["particles_before"] and rec["groups"] > 100
    assert abs(rec["mass_change"]) < 1e-9 and abs(rec["energy_change"]) < 1e-9 * 0.5 * 310.0 * 7000.0 ** 2
    # the totals do not jump at the merge (outputs 2 -> 3 straddle it): within the scheme's drift
    assert abs(energy_error[3] - energy_error[2]) < 1e-4 and abs(momentum_error[3] - momentum_error[2]) < 1e-4
    run_scene(sc, tmp_path / "parts", stop_after=3)  # 7.5 ms: after the merge
    again = run_scene(sc, tmp_path / "parts", restart=True)
    np.testing.assert_array_equal(again["beta"].values, whole["beta"].values)
    np.testing.assert_array_equal(again["crater_radius"].values, whole["crater_radius"].values)
    assert again.attrs["steps"] == whole.attrs["steps"]
    assert (tmp_path / "parts" / "log.txt").read_text().count("# coarsened at") == 1


@pytest.mark.slow
def test_a_fine_early_stage_coarsened_keeps_the_fine_beta(tmp_path):
    """The lever against the run it replaces (issue 29, item 5): porosity_cohesion at alpha_0 = 1.1, 100 kPa, to
    60 ms.  cppr 4 merged to cppr 2 at 10 ms stays near the cppr-4 run, where the cppr-2 run is far below it: the
    coarsened run recovers most of the fine run's beta (the early, near-projectile ejecta are the fine run's).
    The full-size case (cppr 8 merged to 4 against cppr 8, to the settled beta) is in docs/resolution.md."""
    import time
    common = ["target.alpha0=1.1", "target.cohesion=100000.0", "resolution.fine_radius=16.0", "run.end_time=0.06",
              "run.output_every=0.005", "run.remove_crossed_ejecta=true"]
    beta, wall = {}, {}
    for name, extra in (("fine", ["resolution.projectile_cppr=4.0"]),
                        ("coarsened", ["resolution.projectile_cppr=4.0", "resolution.coarsen_at=0.01"]),
                        ("coarse", ["resolution.projectile_cppr=2.0"])):
        t0 = time.perf_counter()
        ds = run_scene(load_scene("campaigns/porosity_cohesion_scene.toml", common + extra), tmp_path / name)
        wall[name] = time.perf_counter() - t0
        beta[name] = ds["beta"].values.copy()
    fine, coarsened, coarse = beta["fine"], beta["coarsened"], beta["coarse"]
    err_c = np.abs(coarsened[3:] / fine[3:] - 1.0)
    err_2 = np.abs(coarse[3:] / fine[3:] - 1.0)
    print(f"beta(60 ms): cppr 4 {fine[-1]:.4f}, 4 -> 2 at 10 ms {coarsened[-1]:.4f}, cppr 2 {coarse[-1]:.4f}; "
          f"largest difference from 15 ms: {100 * err_c.max():.2f} % against {100 * err_2.max():.2f} %; "
          f"wall {wall['fine']:.0f} / {wall['coarsened']:.0f} / {wall['coarse']:.0f} s")
    assert err_c.max() < 0.3 * err_2.max()
    assert err_c.max() < 0.03
