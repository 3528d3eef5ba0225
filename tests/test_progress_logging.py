"""Progress and logging (issue 18, item 3): a bar over a sweep's jobs on a terminal only (the
``[k/n] job ... ok`` lines stay for scripts), each running job's percent done in `impactflow
status` from its log, the logging module behind every command's -v/-q."""
import logging
import os
import re
import select
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from impactflow.campaign import load_campaign, prepare_store, write_status
from impactflow.campaign.progress import JobsBar
from impactflow.campaign.store import job_progress
from impactflow.cli import main
from tests.test_campaign import SCENE, write

LOG = """# impactflow 0.1.0 (git abc), 1 threads
# particles: 3811 target + 32 projectile
t = 1.0478e-06 s  step 1  dt = 1.048e-06 s (stress)    0.1 %  ETA 56069 s
output 1/5 t = 2.0000e-04 s step 190 beta = 1.0 ejecta = 1 kg
t = 2.9700e-04 s  step 300  dt = 9.479e-07 s (courant)   29.7 %  ETA 1517 s
"""


def test_job_progress_reads_the_last_progress_line(tmp_path):
    assert job_progress(tmp_path) is None  # no log
    (tmp_path / "log.txt").write_text("# impactflow 0.1.0\n# scene {}\n")
    assert job_progress(tmp_path) is None  # a log without a progress line
    (tmp_path / "log.txt").write_text(LOG)
    p = job_progress(tmp_path, end_time=1e-3)
    assert (p["percent"], p["eta_s"], p["t"]) == (29.7, 1517.0, 2.97e-4) and p["age_s"] < 60
    # an output line after it is more recent: percent from its time (or k/n without the end time)
    with open(tmp_path / "log.txt", "a") as f:
        f.write("output 2/5 t = 4.0000e-04 s step 400 beta = 1.1\n")
    assert job_progress(tmp_path, end_time=1e-3)["percent"] == pytest.approx(40.0)
    assert job_progress(tmp_path)["percent"] == pytest.approx(40.0) and job_progress(tmp_path)["eta_s"] is None
    # a restart line, a failure's traceback and a line cut by a crash do not hide the last good line
    with open(tmp_path / "log.txt", "a") as f:
        f.write("# restart from t = 0.0004 s (output 2 of 5, step 400)\n"
                "t = 5.5000e-04 s  step 520  dt = 9.4e-07 s (courant)   55.0 %  ETA inf s\n"
                "# job failed 2026-01-01: RuntimeError: x\nTraceback (most recent call last):\n"
                "t = 5.6e-04 s  step 530  dt = 9.4e-07 s (courant)   5")
    p = job_progress(tmp_path, end_time=1e-3)
    assert p["percent"] == 55.0 and p["eta_s"] is None and p["t"] == 5.5e-4
    # binary junk in the log (a disk error, a stray write) is not a traceback
    with open(tmp_path / "log.txt", "ab") as f:
        f.write(b"\xff\xfe\x00garbage\n")
    assert job_progress(tmp_path, end_time=1e-3)["percent"] == 55.0


def _store(tmp_path, n=2, body="[sweep]\nalpha0 = [1.0, 1.5]\n"):
    path = write(tmp_path, body)
    camp = load_campaign(path, output=tmp_path / "camp")
    prepare_store(camp)
    return path, camp


def test_status_shows_each_running_jobs_percent_from_its_log(tmp_path):
    path, camp = _store(tmp_path)
    run, cancel = camp.job_dir(camp.jobs[0]), camp.job_dir(camp.jobs[1])
    write_status(run, "running", tries=1)
    (run / "log.txt").write_text(LOG)
    write_status(cancel, "cancelled", "interrupted (Ctrl-C) while running")
    (cancel / "log.txt").write_text(LOG.replace("29.7 %", "12.5 %"))
    r = CliRunner().invoke(main, ["status", str(path), "--output", str(camp.output)])
    assert r.exit_code == 0, r.output
    rows = {line.split()[0]: line for line in r.output.splitlines() if not line.startswith("#")}
    assert "running" in rows[camp.jobs[0].id] and " 29.7 % done, ETA 1517 s (t = 0.000297 s, log" in rows[camp.jobs[0].id]
    # no sweep holds the folder: a 'running' record is a stopped job
    assert "no sweep holds the folder" in rows[camp.jobs[0].id]
    assert " 12.5 % done (t = " in rows[camp.jobs[1].id] and "ETA" not in rows[camp.jobs[1].id]
    assert "interrupted (Ctrl-C) while running" in rows[camp.jobs[1].id]
    assert "# cancelled: 1, running: 1" in r.output


def test_bar_counts_finished_jobs_and_the_running_jobs_fractions(tmp_path):
    _, camp = _store(tmp_path, body="[sweep]\nalpha0 = [1.0, 1.5, 2.0]\n")
    jobs = [(j.id, camp.job_dir(j), j.scene["run"]["end_time"]) for j in camp.jobs]
    end = camp.jobs[0].scene["run"]["end_time"]
    (jobs[1][1] / "log.txt").write_text(f"t = {0.25 * end:.4e} s  step 3  dt = 1e-7 s (courant)   25.0 %  ETA 9 s\n")
    import io
    with JobsBar(jobs, poll_s=0.05, file=io.StringIO()) as bar:
        bar.job_done(jobs[0][0], ok=True)
        task = bar.progress.tasks[0]
        assert task.total == 3 and task.completed == pytest.approx(1.25)
        assert (task.fields["ok"], task.fields["failed"], task.fields["done"]) == (1, 0, 1)
        (jobs[1][1] / "log.txt").write_text(f"t = {0.5 * end:.4e} s  step 6  dt = 1e-7 s (courant)   50.0 %  ETA 5 s\n")
        os.utime(jobs[1][1] / "log.txt", ns=(time.time_ns() + 10**9,) * 2)  # a new mtime, also on coarse clocks
        t0 = time.time()
        while bar.progress.tasks[0].completed < 1.49 and time.time() - t0 < 10:
            time.sleep(0.05)  # the polling thread rereads the changed log
        assert bar.progress.tasks[0].completed == pytest.approx(1.5)
        bar.job_done(jobs[2][0], ok=False)
        bar.job_done(jobs[1][0], ok=True)
        task = bar.progress.tasks[0]
        assert task.completed == 3 and (task.fields["ok"], task.fields["failed"]) == (2, 1)
    assert not bar._thread.is_alive()


def _run_on_a_terminal(args, timeout=300):
    """Run the CLI with stdout and stderr on a pseudo-terminal; (exit code, everything it wrote)."""
    master, slave = os.openpty()
    env = dict(os.environ, COLUMNS="120", TERM="xterm")
    proc = subprocess.Popen([sys.executable, "-m", "impactflow.cli", *args], stdin=subprocess.DEVNULL,
                            stdout=slave, stderr=slave, env=env, start_new_session=True)
    os.close(slave)
    chunks, t0 = [], time.time()
    try:
        while time.time() - t0 < timeout:
            ready, _, _ = select.select([master], [], [], 1.0)
            if ready:
                try:
                    data = os.read(master, 65536)
                except OSError:  # EIO: the child closed the terminal
                    break
                if not data:
                    break
                chunks.append(data)
            elif proc.poll() is not None:
                break
        rc = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    return rc, b"".join(chunks).decode("utf-8", "replace")


def _plain(text):
    return re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", text).replace("\r", "\n")


@pytest.mark.slow  # 26 s of two real sweeps on a pseudo-terminal; the bar's counting is test_bar_counts_...
def test_sweep_draws_a_bar_on_a_terminal_and_keeps_the_job_lines_off_it(tmp_path):
    # two jobs: one done, one stopped by run.max_steps at its second step (failed): the bar's counts
    body = "[sweep]\n[sweep.zip]\nalpha0 = [1.0, 1.5]\nmax_steps = [10000000, 1]\n[execution]\nworkers = 2\n"
    path = write(tmp_path, body)
    rc, text = _run_on_a_terminal(["sweep", str(path), "--output", str(tmp_path / "tty")])
    plain = _plain(text)
    assert rc == 1, plain
    assert re.search(r"jobs .*2/2 ok 1 failed 1 \d+:\d\d:\d\d ETA", plain), plain  # the bar's last state
    assert re.search(r"\[\d/2\] job \w+ ok  alpha0=1.0", plain) and re.search(r"\[\d/2\] job \w+ failed", plain)
    assert "impactflow: warning: job " in plain and "failed: simulation stopped" in plain
    assert "Traceback" not in plain and "sweep " in plain and "ok=1 failed=1" in plain
    # through a pipe: no bar, the same lines for scripts
    off = subprocess.run([sys.executable, "-m", "impactflow.cli", "sweep", str(path), "--output", str(tmp_path / "pipe")],
                         capture_output=True, text=True, timeout=300)
    assert off.returncode == 1, off.stdout + off.stderr
    lines = off.stdout.strip().splitlines()
    assert "\x1b" not in off.stdout + off.stderr and "━" not in off.stdout and "ETA" not in off.stdout
    assert lines[0].startswith("# campaign ") and lines[-1].startswith("sweep ") and "ok=1 failed=1" in lines[-1]
    assert sorted(line.split()[0] for line in lines if line.startswith("[")) == ["[1/2]", "[2/2]"]
    assert all(line.startswith(("# ", "[", "sweep ")) for line in lines), lines
    assert off.stderr.startswith("impactflow: warning: job ") and len(off.stderr.strip().splitlines()) == 1
    # -q: the result line alone (and the warning)
    q = subprocess.run([sys.executable, "-m", "impactflow.cli", "sweep", "-q", str(path), "--output",
                        str(tmp_path / "pipe"), "--rerun-failed"], capture_output=True, text=True, timeout=300)
    assert q.returncode == 1 and q.stdout.strip().splitlines() == [lines[-1]], q.stdout
    assert "impactflow: warning: job " in q.stderr


@pytest.fixture
def restore_logging():
    lg = logging.getLogger("impactflow")
    level, handlers = lg.level, list(lg.handlers)
    yield
    lg.setLevel(level)
    lg.handlers[:] = handlers


def test_every_command_takes_v_and_q_before_or_after_its_name(tmp_path, restore_logging):
    path, camp = _store(tmp_path)
    args = [str(path), "--output", str(camp.output)]
    r = CliRunner().invoke(main, ["sweep", "--dry-run", *args])
    base = r.output
    assert r.exit_code == 0 and "# 2 jobs" in base
    for argv in (["-v", "sweep", "--dry-run", *args], ["sweep", "--dry-run", *args, "-v"]):
        r = CliRunner().invoke(main, argv)
        assert r.exit_code == 0 and "campaign c: 2 jobs" in r.output, r.output  # a debug record of the loader
        assert logging.getLogger("impactflow").level == logging.DEBUG
    r = CliRunner().invoke(main, ["-q", "status", *args])
    assert r.exit_code == 0 and "pending" in r.output  # status's table is its result
    assert logging.getLogger("impactflow").level == logging.WARNING
    r = CliRunner().invoke(main, ["-q", "sweep", *args, "-v"])
    assert r.exit_code == 2 and "-q and -v exclude each other" in r.output
    from impactflow.cli import main as group
    names = sorted(group.commands)
    assert names == ["bench", "materials", "report", "run", "status", "sweep", "verify"]
    for name in names:
        opts = {o for p in group.commands[name].params for o in getattr(p, "opts", [])}
        assert {"-v", "-q", "--verbose", "--quiet"} <= opts, name
    # materials -q still prints its result; -v prints the same and nothing else is lost
    r = CliRunner().invoke(main, ["materials", "basalt", "-q"])
    assert r.exit_code == 0 and "basalt" in r.output
    # the run command's output lines are log records: -q leaves the result line only
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE.replace("[scene.", "["))
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(tmp_path / "r"), "-q"])
    assert r.exit_code == 0, r.output
    assert r.output.strip().splitlines()[-1].startswith("run ") and len(r.output.strip().splitlines()) == 1, r.output
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(tmp_path / "r2")])
    assert r.exit_code == 0 and "output 4/4" in r.output and "# particles:" in r.output
