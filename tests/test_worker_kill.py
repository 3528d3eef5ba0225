"""kill -9 of a dask worker process mid-job (issue 18, item 8): the campaign still finishes, with that job
retried (continuing from its restart file) while tries remain, or failed ("worker lost") when none do."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import xarray as xr

from impactflow.campaign import load_campaign
from tests.test_campaign import SCENE, write

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="reads the process tree in /proc")


def _record(job_dir):
    try:
        return json.loads((Path(job_dir) / "status.json").read_text())
    except (OSError, ValueError):
        return {}


def _parent(pid):
    # /proc/PID/stat: "pid (comm) state ppid ..."; comm may hold spaces, so split after its ')'
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])


def _ancestors(pid):
    out = []
    while pid > 1:
        pid = _parent(pid)
        out.append(pid)
    return out


def _wait_for(pred, timeout=300, what="condition"):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if pred():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _sweep_and_kill_a_worker(tmp_path, max_tries):
    """A real `impactflow sweep` of two 1 ms jobs on two local workers; once both run and the first has a
    restart file, its worker process (the pid its status record names, a grandchild of the sweep through
    its nanny) gets SIGKILL. Returns (exit code, stdout, the killed job's folder, the other's, the pid)."""
    path = write(tmp_path, f"[sweep]\nalpha0 = [1.0, 1.5]\n[execution]\nworkers = 2\nmax_tries = {max_tries}\n",
                 scene=SCENE.replace("end_time = 1.0e-4", "end_time = 1.0e-3"))
    out = tmp_path / "camp"
    camp = load_campaign(path, output=out)
    dirs = [camp.job_dir(j) for j in camp.jobs]
    proc = subprocess.Popen([sys.executable, "-m", "impactflow.cli", "sweep", str(path), "--output", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        def both_running():
            recs = [_record(d) for d in dirs]
            return (all(r.get("state") == "running" for r in recs) and len({r.get("pid") for r in recs}) == 2
                    and any((d / "restart.npz").is_file() for d in dirs))
        _wait_for(both_running, what="two jobs running on two workers, one with a restart file")
        victim = next(d for d in dirs if (d / "restart.npz").is_file())
        other = next(d for d in dirs if d != victim)
        pid = _record(victim)["pid"]
        assert proc.pid in _ancestors(pid), "the job's pid is not a worker process of this sweep"
        os.kill(pid, signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=400)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    print(f"exit {proc.returncode}; killed worker {pid} running job {victim.name}\nstdout:\n{stdout}stderr:\n{stderr}")
    assert "Traceback" not in stdout + stderr
    return proc.returncode, stdout, stderr, victim, other, pid


def test_a_killed_worker_s_job_is_retried_and_the_campaign_finishes(tmp_path):
    rc, stdout, stderr, victim, other, pid = _sweep_and_kill_a_worker(tmp_path, max_tries=2)
    assert rc == 0, stdout + stderr
    assert "ok=2 failed=0" in stdout
    rec = _record(victim)
    assert rec["state"] == "ok" and rec["tries"] == 2 and rec.get("pid") != pid  # a second try, elsewhere
    assert "# restart from t = " in (victim / "log.txt").read_text()  # it continued from its restart file
    assert _record(other)["state"] == "ok" and _record(other)["tries"] == 1
    with xr.open_dataset(tmp_path / "camp" / "campaign.nc") as ds:
        assert (ds["status"] == "ok").all()


@pytest.mark.slow  # a second real sweep and kill (10 s); the retry path above stays in the default suite
def test_a_killed_worker_s_job_fails_when_no_try_is_left(tmp_path):
    rc, stdout, stderr, victim, other, pid = _sweep_and_kill_a_worker(tmp_path, max_tries=1)
    assert rc == 1, stdout + stderr  # some jobs failed: after reducing what finished
    assert "ok=1 failed=1" in stdout and f"job {victim.name} failed" in stdout
    rec = _record(victim)
    assert rec["state"] == "failed" and "KilledWorker" in rec["reason"] and "worker lost 1 times" in rec["reason"]
    assert f"impactflow: warning: job {victim.name} failed: KilledWorker" in stderr
    assert _record(other)["state"] == "ok"
    with xr.open_dataset(tmp_path / "camp" / "campaign.nc") as ds:
        assert sorted(str(s) for s in ds["status"].values) == ["failed", "ok"]
