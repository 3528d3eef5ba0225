"""Long campaigns (issue 34): a wall-clock cap is a checkpoint, not a failure.  A capped job keeps its
results in campaign.nc, `sweep --continue` resumes it from its restart file with an unchanged job id,
raising run.end_time continues every job, and campaign.nc is rewritten as jobs finish."""
import json
import time

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from impactflow.campaign import load_campaign, sweep
from impactflow.campaign.execute import run_job
from impactflow.campaign.store import job_record, prepare_store
from impactflow.cli import main
from impactflow.engine.simulation import Simulation, WallCapReached
from tests.test_campaign import SCENE, write

ONE_JOB = "[sweep]\nalpha0 = [1.2]\n[execution]\nworkers = 1\n"


def _quiet(*a, **k):
    pass


def _beta_t(out):
    """beta(t) of the campaign's only job, from its own summary.nc (output times, values)."""
    camp_dir = out / "jobs"
    (jdir,) = [d for d in camp_dir.iterdir() if d.is_dir()]
    with xr.open_dataset(jdir / "summary.nc", decode_times=False) as s:
        return jdir.name, s["beta"].values.copy(), s["ejecta_mass"].values.copy()


def _cap_after(t_cap):
    """A Simulation.run that integrates halfway past the first output target beyond t_cap (s), then
    stops there as the wall-clock cap would: the steps after the last output are lost, as in a real cap."""
    real_run = Simulation.run

    def run(self, t_end, **kw):
        if t_end > t_cap * (1 + 1e-9):
            real_run(self, 0.5 * (self.time + t_end), **kw)
            raise WallCapReached("wall-clock cap max_wall_s = 1 s reached (test)", self.time, self.stats.steps)
        return real_run(self, t_end, **kw)

    return run


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The same job run straight to its end, uncapped: (job id, beta at every output, ejecta mass)."""
    tmp = tmp_path_factory.mktemp("ref")
    path = write(tmp, ONE_JOB)
    sweep(load_campaign(path, output=tmp / "ref"), echo=_quiet)
    return _beta_t(tmp / "ref")


def test_a_capped_job_keeps_its_results_and_continues_to_the_uncapped_run(tmp_path, monkeypatch, reference):
    path = write(tmp_path, ONE_JOB)
    out = tmp_path / "camp"
    camp = load_campaign(path, output=out)
    (job,) = camp.jobs
    prepare_store(camp)
    # the cap strikes between the second and third of four outputs (in this process: a real run)
    monkeypatch.setattr(Simulation, "run", _cap_after(5.0e-5))
    d = camp.job_dir(job)
    run_job(dict(id=job.id, dir=str(d), scene=job.scene))
    monkeypatch.undo()
    rec = json.loads((d / "status.json").read_text())
    assert rec["state"] == "capped" and "traceback" not in rec and "Traceback" not in (d / "log.txt").read_text()
    assert rec["t_reached"] == pytest.approx(5.0e-5) and np.isfinite(rec["beta"])
    assert "# capped: stopped at its wall-clock cap" in (d / "log.txt").read_text()
    info = job_record(d, job.scene)
    assert info["state"] == "capped" and info["end_reason"] == "wall_cap"
    # status: the time reached, beta there and its change over the last fifth; no traceback
    r = CliRunner().invoke(main, ["status", str(path), "--output", str(out)])
    assert r.exit_code == 0, r.output
    line = next(ln for ln in r.output.splitlines() if ln.startswith(job.id))
    assert " capped " in line and "t = 5e-05 s" in line and f"beta = {reference[1][2]:.4f}" in line
    assert "last fifth" in line and "traceback" not in line and "# capped: 1" in r.output
    # campaign.nc: the capped job's last state, not NaN
    ds = sweep(camp, echo=_quiet)  # a plain sweep runs nothing: capped jobs wait for --continue
    assert str(ds["status"].values.ravel()[0]) == "capped" and ds.attrs["jobs_capped"] == 1
    assert float(ds["beta"].values.ravel()[0]) == reference[1][2]  # beta at 5e-5 s, output 2 of 4
    assert float(ds["end_time"].values.ravel()[0]) == pytest.approx(5.0e-5)
    assert int(ds["beta_settled"].values.ravel()[0]) in (0, 1) and ds.attrs["sweep_state"] == "finished"
    with xr.open_dataset(out / "campaign.nc") as on_disk:
        assert np.isfinite(on_disk["beta"].values).all() and np.isfinite(on_disk["ejecta_mass"].values).all()
    # --continue with a new cap (none): the same job id, and the run the uncapped one made
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out), "--continue", "--max-wall-s", "0"])
    assert r.exit_code == 0, r.output
    assert "1 to run" in r.output and "ok=1 failed=0 capped=0" in r.output
    jid, beta, ejecta = _beta_t(out)
    assert jid == job.id == reference[0]
    np.testing.assert_array_equal(beta, reference[1])  # the restart reproduces the uninterrupted run exactly
    np.testing.assert_array_equal(ejecta, reference[2])
    assert "# restart from t = 5e-05 s (output 2 of 4" in (d / "log.txt").read_text()
    # nothing capped any more: --continue says so and exits 0
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out), "--continue"])
    assert r.exit_code == 0 and "no job of" in r.output and "nothing to continue" in r.output, r.output


def test_a_real_wall_cap_is_capped_not_failed_through_the_cli(tmp_path):
    # run.max_wall_s = 1e-9 s: the cap strikes at the first step, before the first output (t reached: 0)
    path = write(tmp_path, ONE_JOB, scene=SCENE + "max_wall_s = 1e-9\n")
    out = tmp_path / "camp"
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out)])
    assert r.exit_code == 0, r.output
    assert "ok=0 failed=0 capped=1" in r.output and "--continue" in r.output and "Traceback" not in r.output
    assert "job " in r.output and " capped  alpha0=1.2  (capped at its wall-clock limit: t = 0 s" in r.output
    with xr.open_dataset(out / "campaign.nc") as ds:
        assert str(ds["status"].values.ravel()[0]) == "capped"
        assert float(ds["beta"].values.ravel()[0]) == 1.0 and float(ds["end_time"].values.ravel()[0]) == 0.0
    # impactflow run: exit code 4 and the command that continues it
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE.replace("[scene.", "[") + "max_wall_s = 1e-9\n")
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(tmp_path / "run")])
    assert r.exit_code == 4, r.output
    assert "capped t_reached=0 s" in r.output and "--restart" in r.output
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(tmp_path / "run"), "--restart",
                                  "--set", "run.max_wall_s=0"])
    assert r.exit_code == 0, r.output
    assert "t_end=0.0001 s" in r.output


def test_raising_end_time_continues_the_same_job_from_its_restart_file(tmp_path, reference):
    out = tmp_path / "camp"
    short = write(tmp_path, ONE_JOB, scene=SCENE.replace("end_time = 1.0e-4", "end_time = 5.0e-5"))
    camp = load_campaign(short, output=out)
    sweep(camp, echo=_quiet)
    jid = camp.jobs[0].id
    assert jid == reference[0]  # run.end_time is not part of the job id
    # the campaign file now asks for the longer run: the same folder, the job pending until continued
    longer = write(tmp_path, ONE_JOB)
    r = CliRunner().invoke(main, ["status", str(longer), "--output", str(out)])
    assert r.exit_code == 0, r.output
    assert f"{jid}  pending" in r.output and "run.end_time raised from 5e-05 s to 0.0001 s" in r.output
    r = CliRunner().invoke(main, ["sweep", str(longer), "--output", str(out)])
    assert r.exit_code == 0 and "1 to run" in r.output and "ok=1" in r.output, r.output
    got = _beta_t(out)
    assert got[0] == jid
    np.testing.assert_array_equal(got[1], reference[1])  # bit for bit: 5e-5 s is a multiple of output_every
    assert "run.end_time extended from 5e-05 s to 0.0001 s" in (out / "jobs" / jid / "log.txt").read_text()


def test_a_store_made_before_end_time_left_the_job_id_is_found_and_relabelled(tmp_path):
    path = write(tmp_path, ONE_JOB)
    out = tmp_path / "camp"
    camp = load_campaign(path, output=out)
    sweep(camp, echo=_quiet)
    (job,) = camp.jobs
    assert job.legacy_id != job.id
    # as the store looked before: the folder under the old id, campaign.json with the old identity
    (out / "jobs" / job.id).rename(out / "jobs" / job.legacy_id)
    ident = json.loads((out / "campaign.json").read_text())
    ident["identity"] = camp.legacy_identity
    (out / "campaign.json").write_text(json.dumps(ident))
    r = CliRunner().invoke(main, ["status", str(path), "--output", str(out)])
    assert f"{job.id}  ok" in r.output, r.output
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out)])
    assert r.exit_code == 0 and "0 to run" in r.output, r.output
    assert (out / "jobs" / job.id / "summary.nc").is_file() and not (out / "jobs" / job.legacy_id).exists()
    assert json.loads((out / "campaign.json").read_text())["identity"] == camp.identity


def test_sweeping_end_time_alone_is_refused_before_any_compute(tmp_path):
    path = write(tmp_path, "[sweep]\nend_time = [1.0e-4, 2.0e-4]\n")
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(tmp_path / "x")])
    assert r.exit_code == 2 and "differ only in run.end_time" in r.output and str(path) in r.output
    assert not (tmp_path / "x").exists()
    r = CliRunner().invoke(main, ["sweep", str(write(tmp_path, ONE_JOB, name="d.toml")), "--max-wall-s", "-1"])
    assert r.exit_code == 2 and "--max-wall-s" in r.output


def wait_for_interim_campaign_nc(job):
    """A job function (run on a dask worker) whose second job first waits until the sweep has written
    campaign.nc with the first job's result while the sweep is still running."""
    from pathlib import Path
    camp_dir = Path(job["dir"]).parent.parent
    if job["scene"]["target"]["alpha0"] == 1.5:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                with xr.open_dataset(camp_dir / "campaign.nc") as ds:
                    if ds.attrs.get("sweep_state") == "running" and (ds["status"].values == "ok").sum() == 1:
                        (camp_dir / "interim.json").write_text(json.dumps(
                            dict(status=[str(s) for s in ds["status"].values.ravel()],
                                 beta=[float(b) for b in ds["beta"].values.ravel()])))
                        break
            except (OSError, ValueError, KeyError):
                pass
            time.sleep(0.2)
    return run_job(job)


def test_campaign_nc_is_rewritten_as_jobs_finish(tmp_path):
    path = write(tmp_path, "[sweep]\nalpha0 = [1.2, 1.5]\n[execution]\nworkers = 1\n")
    out = tmp_path / "camp"
    ds = sweep(load_campaign(path, output=out), echo=_quiet, job_fn=wait_for_interim_campaign_nc)
    interim = json.loads((out / "interim.json").read_text())
    assert interim["status"][0] == "ok" and interim["status"][1] in ("pending", "running")
    assert interim["beta"][0] == float(ds["beta"].values[0]) and ds.attrs["sweep_state"] == "finished"


def test_the_report_marks_capped_points(tmp_path):
    path = write(tmp_path, "[sweep]\nalpha0 = [1.0, 1.5]\n[execution]\nworkers = 2\n",
                 scene=SCENE + "max_wall_s = 1e-9\n")
    out = tmp_path / "camp"
    sweep(load_campaign(path, output=out), echo=_quiet)
    r = CliRunner().invoke(main, ["report", str(out / "campaign.nc")])
    assert r.exit_code == 0, r.output
    md = (out / "report" / "report.md").read_text()
    assert "2 capped (stopped at their wall-clock cap" in md and "--continue" in md
    assert md.count("| capped | 0 | 1.0000 |") == 2  # the time reached, and beta there
