"""The job store survives misuse (issue 18, item 4): real path containment for `output`, one sweep per
campaign folder (filelock), DASK_SCHEDULER_ADDRESS, full tracebacks of failures, provenance, Ctrl-C."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from impactflow.campaign import CampaignBusy, CampaignError, campaign_lock, load_campaign, lock_holder
from impactflow.cli import main
from tests.test_campaign import SCENE, write


@pytest.mark.parametrize("output", ["../camp2", "../camp-other/x", "sub/../../camp2"])
def test_output_in_a_sibling_folder_is_refused(tmp_path, output):
    # the campaign lives in tmp/camp; tmp/camp2 shares the string prefix "tmp/camp" but is not inside it
    (tmp_path / "camp").mkdir()
    path = write(tmp_path / "camp", f"output = {output!r}\n[sweep]\nalpha0 = [1.0]\n")
    with pytest.raises(CampaignError, match="escapes the campaign's folder"):
        load_campaign(path)
    r = CliRunner().invoke(main, ["sweep", str(path)])
    assert r.exit_code == 2 and "escapes" in r.output and "Traceback" not in r.output
    assert not (tmp_path / "camp2").exists() and not (tmp_path / "camp-other").exists()


def test_output_through_a_symlink_out_of_the_folder_is_refused(tmp_path):
    (tmp_path / "camp").mkdir()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "camp" / "link").symlink_to(tmp_path / "elsewhere")
    path = write(tmp_path / "camp", "output = 'link/runs'\n[sweep]\nalpha0 = [1.0]\n")
    with pytest.raises(CampaignError, match="escapes"):
        load_campaign(path)


@pytest.mark.parametrize("output, expect", [("runs", "runs"), ("a/b/../runs", "a/runs"), (".", "")])
def test_output_inside_the_folder_is_accepted(tmp_path, output, expect):
    (tmp_path / "camp").mkdir()
    path = write(tmp_path / "camp", f"output = {output!r}\n[sweep]\nalpha0 = [1.0]\n")
    camp = load_campaign(path)
    assert camp.output == (tmp_path / "camp" / expect).resolve()


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "impactflow.cli", *args], capture_output=True, text=True, **kw)


def _wait_for(pred, timeout=240, what="condition"):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if pred():
            return time.time() - t0
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _state(job_dir):
    try:
        return json.loads((Path(job_dir) / "status.json").read_text()).get("state")
    except (OSError, ValueError):
        return None


def test_a_lock_of_a_killed_process_does_not_block(tmp_path):
    # filelock's lock is the kernel's flock: kill -9 of the holder drops it, and the left-over
    # sweep.lock.json (the dead holder's record) is overwritten by the next holder
    out = tmp_path / "camp"
    code = ("import sys, time; from impactflow.campaign import campaign_lock\n"
            "with campaign_lock(sys.argv[1]):\n    print('held', flush=True); time.sleep(600)\n")
    proc = subprocess.Popen([sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        with pytest.raises(CampaignBusy, match=f"pid {proc.pid} on {socket.gethostname()}"):
            with campaign_lock(out):
                pass
        assert lock_holder(out)["pid"] == proc.pid
    finally:
        proc.kill()
        proc.wait()
    assert json.loads((out / "sweep.lock.json").read_text())["pid"] == proc.pid  # stale record left behind
    assert lock_holder(out) is None  # its pid is gone
    with campaign_lock(out) as lock_file:
        assert lock_file == out / "sweep.lock"
        assert json.loads((out / "sweep.lock.json").read_text())["pid"] == os.getpid()
    assert not (out / "sweep.lock.json").exists()


def test_second_sweep_is_refused_while_one_runs_and_a_killed_sweep_does_not_block(tmp_path):
    # one job long enough (end time 3 ms, ~15-60 s here) to be running while the second sweep starts
    path = write(tmp_path, "[sweep]\nalpha0 = [1.0]\n[execution]\nworkers = 1\n",
                 scene=SCENE.replace("end_time = 1.0e-4", "end_time = 3.0e-3"))
    out = tmp_path / "camp"
    camp = load_campaign(path, output=out)
    jdir = camp.job_dir(camp.jobs[0])
    first = subprocess.Popen([sys.executable, "-m", "impactflow.cli", "sweep", str(path), "--output", str(out)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        _wait_for(lambda: _state(jdir) == "running", what="the first sweep's job to run")
        record = json.loads((jdir / "status.json").read_text())
        t0 = time.time()
        second = _cli("sweep", str(path), "--output", str(out), timeout=120)
        refused_s = time.time() - t0
        assert first.poll() is None and _state(jdir) == "running", "the first sweep must still be running"
        assert second.returncode == 2, second.stderr
        msg = second.stderr.strip()
        assert len(msg.splitlines()) == 1 and "Traceback" not in msg
        assert "in use by another sweep" in msg and str(out / "sweep.lock") in msg
        assert f"pid {first.pid} on {socket.gethostname()}, started " in msg and "sweep" in msg
        assert json.loads((jdir / "status.json").read_text()) == record  # the job's record was not touched
        status = _cli("status", str(path), "--output", str(out), timeout=120)
        assert f"# a sweep is running on {out}: pid {first.pid}" in status.stdout
        print(f"refused in {refused_s:.1f} s: {msg}")
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()
    # killed mid-job: its record says running and its lock is gone (on a loaded machine the job may have
    # finished between the status check and the kill: then it says ok, and the lock must still be free)
    assert _state(jdir) in ("running", "ok")
    assert json.loads((out / "sweep.lock.json").read_text())["pid"] == first.pid  # and its holder record stays
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out)])
    assert r.exit_code == 0, r.output
    assert "ok=1" in r.output and "failed=0" in r.output


class _Reached(Exception):
    pass


def _capture_client(monkeypatch):
    """distributed.Client replaced by one that records its address and stops the sweep there."""
    import distributed

    from impactflow.campaign import execute
    seen = []

    def fake_client(address=None, **kw):
        seen.append(address)
        raise _Reached(address)

    def no_local_cluster(**kw):
        raise AssertionError("a LocalCluster was started instead of using the scheduler address")

    monkeypatch.setattr(distributed, "Client", fake_client)
    monkeypatch.setattr(distributed, "LocalCluster", no_local_cluster)
    monkeypatch.setattr(execute, "_warm_up", lambda camp, echo: None)
    return seen


def test_dask_scheduler_address_is_honoured_like_scheduler(tmp_path, monkeypatch):
    from impactflow.campaign import make_client, scheduler_address, sweep
    seen = _capture_client(monkeypatch)
    path = write(tmp_path, "[sweep]\nalpha0 = [1.0]\n[execution]\nscheduler = 'tcp://from-file:8786'\n")
    camp = load_campaign(path, output=tmp_path / "camp")
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    assert scheduler_address(camp) == ("tcp://from-file:8786", "execution.scheduler")
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://from-env:8786")
    assert scheduler_address(camp) == ("tcp://from-env:8786", "DASK_SCHEDULER_ADDRESS")
    assert scheduler_address(camp, "tcp://from-flag:1") == ("tcp://from-flag:1", "--scheduler")
    with pytest.raises(_Reached):
        make_client(camp)
    assert seen[-1] == "tcp://from-env:8786"
    # through sweep() and through the command line
    lines = []
    with pytest.raises(_Reached):
        sweep(camp, echo=lines.append)
    assert seen[-1] == "tcp://from-env:8786" and "# dask scheduler tcp://from-env:8786 (from DASK_SCHEDULER_ADDRESS)" in lines
    plain = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0]\n", name="p.toml"), output=tmp_path / "p")
    r = CliRunner().invoke(main, ["sweep", str(plain.path), "--output", str(plain.output)])
    assert isinstance(r.exception, _Reached) and seen[-1] == "tcp://from-env:8786", r.output
    r = CliRunner().invoke(main, ["sweep", str(plain.path), "--output", str(plain.output), "--scheduler", "tcp://flag:2"])
    assert isinstance(r.exception, _Reached) and seen[-1] == "tcp://flag:2"
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "")  # empty: a LocalCluster (refused by the fake above)
    r = CliRunner().invoke(main, ["sweep", str(plain.path), "--output", str(plain.output)])
    assert isinstance(r.exception, AssertionError) and "LocalCluster" in str(r.exception)


def test_failures_keep_the_full_traceback_in_status_and_log(tmp_path, monkeypatch):
    from impactflow.campaign import execute, sweep
    from tests.job_store_jobs import fail_inside_or_outside_run_job
    monkeypatch.setattr(execute, "_warm_up", lambda camp, echo: None)  # no simulation runs
    path = write(tmp_path, "[sweep]\nalpha0 = [1.0, 1.5]\n[execution]\nworkers = 1\n")
    camp = load_campaign(path, output=tmp_path / "camp")
    ds = sweep(camp, echo=lambda *a: None, job_fn=fail_inside_or_outside_run_job)
    reasons = {float(a): str(r) for a, r in zip(ds["alpha0"].values, ds["failure_reason"].values)}
    assert reasons == {1.0: "ValueError: deep failure", 1.5: "RuntimeError: raised outside run_job"}
    by_a0 = {j.params["alpha0"]: camp.job_dir(j) for j in camp.jobs}
    inside = json.loads((by_a0[1.0] / "status.json").read_text())
    assert inside["state"] == "failed" and inside["reason"] == "ValueError: deep failure"
    tb = inside["traceback"]
    assert tb.startswith("Traceback (most recent call last):") and tb.rstrip().endswith("ValueError: deep failure")
    for frame in ("in run_job", "in _failing_run_scene", "in _deep_helper", 'raise ValueError("deep failure")'):
        assert frame in tb, frame
    assert tb.count("in _deep_helper") == 4  # every frame, not the last one only
    log = (by_a0[1.0] / "log.txt").read_text()
    assert log.startswith("run started\n") and "# job failed" in log and tb.rstrip() in log
    outside = json.loads((by_a0[1.5] / "status.json").read_text())
    assert outside["reason"] == "RuntimeError: raised outside run_job"
    assert "in fail_inside_or_outside_run_job" in outside["traceback"]
    assert "in fail_inside_or_outside_run_job" in (by_a0[1.5] / "log.txt").read_text()
    # a later attempt's record does not carry the old traceback
    from impactflow.campaign import write_status
    write_status(by_a0[1.0], "running")
    assert "traceback" not in json.loads((by_a0[1.0] / "status.json").read_text())


def test_a_simulation_failure_through_the_cli_keeps_its_traceback(tmp_path):
    # run.max_steps = 1 stops the job at its second step (SimulationError inside run_scene)
    path = write(tmp_path, "[sweep]\nalpha0 = [1.0]\n[execution]\nworkers = 1\n", scene=SCENE + "max_steps = 1\n")
    out = tmp_path / "camp"
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out)])
    assert r.exit_code == 1, r.output
    camp = load_campaign(path, output=out)
    jdir = camp.job_dir(camp.jobs[0])
    rec = json.loads((jdir / "status.json").read_text())
    assert rec["reason"].startswith("simulation stopped:")
    assert "Traceback (most recent call last):" in rec["traceback"] and "in run_scene" in rec["traceback"]
    assert rec["traceback"].rstrip() in (jdir / "log.txt").read_text()
    r = CliRunner().invoke(main, ["status", str(path), "--output", str(out)])
    assert f"[traceback: {jdir / 'log.txt'}]" in r.output


def _git(cwd, *args):
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=cwd, check=True,
                   capture_output=True)


def test_git_state_revision_and_dirty_flag(tmp_path):
    from impactflow.campaign.provenance import git_state
    repo = tmp_path / "repo"
    pkg = repo / "pkg"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("x = 1\n")
    (repo / "README").write_text("r\n")
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "commit", "-q", "-m", "c")
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True).stdout.strip()
    assert git_state(pkg) == {"git_revision": head, "git_dirty": False, "git_changes": []}
    (repo / "campaign-output.nc").write_text("")  # untracked outside the package: still clean
    assert git_state(pkg)["git_dirty"] is False
    (pkg / "new_module.py").write_text("")  # untracked inside the package: dirty
    st = git_state(pkg)
    assert st["git_dirty"] is True and st["git_changes"] == ["?? pkg/new_module.py"]
    (pkg / "new_module.py").unlink()
    (repo / "README").write_text("changed\n")  # a tracked file anywhere: dirty
    st = git_state(pkg)
    assert st["git_dirty"] is True and st["git_changes"] == [" M README"] and st["git_revision"] == head
    plain = tmp_path / "not-a-checkout"
    plain.mkdir()
    (plain / "__init__.py").write_text("")
    assert git_state(plain) == {"git_revision": "unknown", "git_dirty": None, "git_changes": []}


def test_campaign_provenance_records_versions_and_source_tree(tmp_path):
    from importlib.metadata import version

    import impactflow
    from impactflow.campaign import prepare_store
    from impactflow.campaign.reduce import reduce_campaign
    from impactflow.campaign.report import make_report
    camp = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0, 1.5]\n"), output=tmp_path / "camp")
    prepare_store(camp)
    ds = reduce_campaign(camp)  # nothing run: every job pending, provenance all the same
    prov = json.loads(ds.attrs["provenance"])
    assert prov["versions"]["python"] == "%d.%d.%d" % sys.version_info[:3]
    for name in ("numpy", "numba", "xarray", "dask", "distributed"):
        assert prov["versions"][name] == version(name)
    assert prov["versions"]["impactflow"] == impactflow.__version__
    pkg = Path(impactflow.__file__).parent
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=pkg, capture_output=True, text=True)
    if head.returncode == 0:  # a git checkout (the usual editable install)
        assert prov["git_revision"] == head.stdout.strip()
        porcelain = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=pkg,
                                   capture_output=True, text=True).stdout.strip()
        assert prov["git_dirty"] is (bool(porcelain) or any(c.startswith("??") for c in prov["git_changes"]))
    assert {"identity", "execution", "base_scene", "platform"} <= set(prov)
    files = make_report(tmp_path / "camp" / "campaign.nc")
    md = next(f for f in files if f.name == "report.md").read_text()
    assert "| git_dirty |" in md and "| git_revision |" in md and '"numba": "' in md


def _sigint_ignored_in(pid):
    fields = dict(line.split(":\t", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines() if ":\t" in line)
    return bool(int(fields["SigIgn"], 16) >> (signal.SIGINT - 1) & 1)


@pytest.mark.skipif(not Path("/proc/self/status").is_file(), reason="reads /proc/PID/status")
def test_local_workers_ignore_sigint_also_when_restarted(tmp_path):
    # Ctrl-C reaches the whole process group; the runner alone must act on it
    from impactflow.campaign import execute
    camp = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0]\n"), output=tmp_path / "camp")
    with execute._sigint_ignored():
        client, cluster = execute.make_client(camp, workers=1)
    try:
        assert not _sigint_ignored_in(os.getpid())  # the runner's own Ctrl-C handling is back
        client.register_plugin(execute._ignore_sigint_plugin())
        (pid,) = client.run(os.getpid).values()
        assert _sigint_ignored_in(pid)
        os.kill(pid, signal.SIGKILL)  # the nanny starts a new worker, from a runner that handles SIGINT
        def new_worker():
            pids = list(client.run(os.getpid, on_error="ignore").values())
            return len(pids) == 1 and pids[0] != pid and pids[0]
        _wait_for(new_worker, timeout=60, what="a new worker")
        new = new_worker()
        assert _sigint_ignored_in(new)
    finally:
        client.close()
        cluster.close()


def test_ctrl_c_cancels_the_interrupted_jobs_and_the_same_command_resumes_them(tmp_path):
    # three jobs on two workers: two running and one waiting when SIGINT reaches the process group
    path = write(tmp_path, "[sweep]\nalpha0 = [1.0, 1.5, 2.0]\n[execution]\nworkers = 2\n",
                 scene=SCENE.replace("end_time = 1.0e-4", "end_time = 1.0e-3"))
    out = tmp_path / "camp"
    camp = load_campaign(path, output=out)
    dirs = [camp.job_dir(j) for j in camp.jobs]
    command = [sys.executable, "-m", "impactflow.cli", "sweep", str(path), "--output", str(out)]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        _wait_for(lambda: sum(_state(d) == "running" for d in dirs) == 2 and any((d / "restart.npz").is_file()
                                                                                 for d in dirs),
                  what="two running jobs with a restart file")
        t0 = time.time()
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
        stop_s = time.time() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    print(f"exit {proc.returncode} {stop_s:.1f} s after SIGINT; stdout:\n{stdout}stderr:\n{stderr}")
    assert proc.returncode == 130
    assert stderr == "" and "Traceback" not in stdout
    lines = stdout.strip().splitlines()
    assert all(line.startswith(("# campaign ", "# kernels ", "[")) for line in lines[:-1]), lines
    states = [_state(d) for d in dirs]
    assert "failed" not in states and set(states) <= {"cancelled", "ok"}, states
    running = sum(json.loads((d / "status.json").read_text())["reason"] == "interrupted (Ctrl-C) while running"
                  for d in dirs if _state(d) == "cancelled")
    waiting = states.count("cancelled") - running
    assert running >= 1
    assert lines[-1] == (f"# interrupted (Ctrl-C): {running} running and {waiting} waiting jobs marked cancelled, "
                         f"{states.count('ok')} finished; run the same command to continue")
    assert not (out / "sweep.lock.json").exists()  # the lock went with the interrupted sweep
    interrupted = [d for d in dirs if _state(d) == "cancelled" and (d / "restart.npz").is_file()]
    again = subprocess.run(command, capture_output=True, text=True, timeout=400)
    assert again.returncode == 0, again.stdout + again.stderr
    assert f"{states.count('cancelled')} to run" in again.stdout and "ok=3 failed=0" in again.stdout
    assert interrupted and all("# restart from" in (d / "log.txt").read_text() for d in interrupted)


def test_a_job_stopped_before_its_first_restart_file_starts_afresh(tmp_path):
    # Ctrl-C or kill -9 between a job's first summary.nc and its first restart.npz: no restart
    # file to continue from, and run_scene refuses a folder that holds a summary
    from impactflow.campaign import prepare_store, sweep
    camp = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0]\n[execution]\nworkers = 1\n"), output=tmp_path / "c")
    prepare_store(camp)
    jdir = camp.job_dir(camp.jobs[0])
    (jdir / "summary.nc").write_bytes(b"half a netCDF file")
    (jdir / "status.json").write_text(json.dumps({"state": "cancelled", "reason": "interrupted (Ctrl-C) while running"}))
    ds = sweep(camp, echo=lambda *a: None)
    assert str(ds["status"].values.ravel()[0]) == "ok", str(ds["failure_reason"].values)
