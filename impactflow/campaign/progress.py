"""A progress bar over a sweep's jobs (rich), for a terminal only.

The bar counts finished jobs plus the running jobs' own progress, read as fractions from the
last progress line of each job's ``log.txt`` (:func:`~impactflow.campaign.store.job_progress`),
so its ETA moves while long jobs run and not only when one finishes.  It shows the ok and
failed counts of this sweep.  Off a terminal (a pipe, a file, a batch job) the sweep prints
its ``[k/n] job ... ok`` lines only: scripts parse them.

Why rich (not tqdm): it is already installed with impactflow's own tools (import-linter, meshio
depend on it), it draws custom columns (ok/failed counts) without subclassing, and while the bar
is live it prints the job lines above it (``redirect_stdout``), so they stay readable.
"""
from __future__ import annotations

import threading

from .store import job_progress


class JobsBar:
    """A live bar over ``jobs`` [(id, job folder, end time s)]; ``job_done(id, ok, capped)`` as each finishes.

    A context manager: the bar and its log-polling thread (every ``poll_s``) stop on exit, also
    after Ctrl-C, before the sweep prints its last line.
    """

    def __init__(self, jobs, poll_s=1.0, file=None):
        self.jobs = list(jobs)
        self.poll_s = poll_s
        self.file = file
        self.ok = self.failed = self.capped = 0
        self.reported = set()
        self._seen = {}  # job id -> (log mtime_ns, fraction)
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread = None
        self.progress = None

    def __enter__(self):
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
        console = Console(file=self.file) if self.file is not None else None
        self.progress = Progress(
            TextColumn("jobs"), BarColumn(),
            TextColumn("{task.fields[done]}/{task.total:.0f}"),
            TextColumn("[green]ok {task.fields[ok]}[/] [red]failed {task.fields[failed]}[/]"
                       "{task.fields[capped_text]}"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            console=console, transient=False)
        self.progress.start()
        self.task = self.progress.add_task("jobs", total=len(self.jobs), done=0, ok=0, failed=0, capped_text="")
        self._thread = threading.Thread(target=self._poll, name="impactflow-jobs-bar", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        self.refresh()
        self.progress.stop()
        return False

    def job_done(self, job_id, ok, capped=False):
        with self._lock:
            self.reported.add(job_id)
            if capped:
                self.capped += 1
            elif ok:
                self.ok += 1
            else:
                self.failed += 1
        self.refresh()

    def fractions(self):
        """{job id: fraction done} of the jobs not yet reported finished that have a progress line."""
        out = {}
        for jid, d, end_time in self.jobs:
            if jid in self.reported:
                continue
            try:
                mtime = (d / "log.txt").stat().st_mtime_ns
            except OSError:
                continue
            seen = self._seen.get(jid)
            if seen is None or seen[0] != mtime:
                prog = job_progress(d, end_time)
                seen = (mtime, min(0.99, prog["percent"] / 100.0) if prog else 0.0)
                self._seen[jid] = seen
            out[jid] = seen[1]
        return out

    def refresh(self):
        frac = self.fractions()
        with self._lock:
            done = len(self.reported)
            self.progress.update(self.task, completed=done + sum(frac.values()), done=done, ok=self.ok,
                                 failed=self.failed,
                                 capped_text=f" [magenta]capped {self.capped}[/]" if self.capped else "")

    def _poll(self):
        while not self._stop.wait(self.poll_s):
            try:
                self.refresh()
            except Exception:  # noqa: BLE001 - a bar that cannot read a log must not stop the sweep
                pass
