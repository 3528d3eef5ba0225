"""The job store (``DIR/jobs/<id>/``): resolved scenes, status records written
atomically, the job table."""
from __future__ import annotations

import json
import math
import os
import re
import time
from pathlib import Path

from .spec import CampaignError


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return json.dumps(str(v))


def scene_toml(scene):
    """The resolved scene as TOML (keys with no value, i.e. derived defaults, are left out)."""
    lines = []
    for t, keys in scene.items():
        lines.append(f"[{t}]")
        for k, v in keys.items():
            if v is not None:
                lines.append(f"{k} = {_toml_value(v)}")
        lines.append("")
    return "\n".join(lines)


def _atomic_write(path, text):
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def _status_record(job_dir):
    """The job folder's status.json as a dict ({} when missing or unreadable)."""
    try:
        return json.loads((Path(job_dir) / "status.json").read_text())
    except (OSError, json.JSONDecodeError):
        return {}


def _no_results(state, reason):
    """A job_record dict before any result is read."""
    return dict(state=state, reason=reason, t_reached=None, beta=None, beta_change_last_fifth=None, end_reason=None)


def job_record(job_dir, scene=None):
    """Where a job folder stands: a dict with

    - ``state``: ``ok`` (summary.nc opens and is complete: run to its end time, or beta settled),
      ``capped`` (stopped at its wall-clock cap, run.max_wall_s: a checkpoint; ``sweep --continue``
      resumes it), ``failed``, ``cancelled``, ``running`` or ``pending``;
    - ``reason``: why it is not ok ('' when ok);
    - ``t_reached`` (s), ``beta``, ``beta_change_last_fifth`` and ``end_reason`` (``end_time``,
      ``beta_settled``, ``wall_cap``, ``running``) from the last output of its summary.nc (None
      without a readable one).

    ``scene``: the job's resolved scene as the campaign file now gives it.  A job that ran to an
    earlier run.end_time than the scene's (and whose beta did not settle) is ``pending``: the
    sweep continues it from its restart file (the restart extension of ``impactflow run``).
    """
    job_dir = Path(job_dir)
    st = _status_record(job_dir)
    out = _no_results(st.get("state", "pending"), st.get("reason", ""))
    summary = job_dir / "summary.nc"
    complete, ran_to = False, None
    if summary.is_file():
        try:
            import xarray as xr

            from ..io import cf
            with xr.open_dataset(summary, decode_times=False) as ds:
                complete = int(ds.attrs.get("complete", 0)) == 1
                out["end_reason"] = str(ds.attrs.get("end_reason", "end_time" if complete else "running"))
                if ds.sizes.get("time", 0):
                    out["t_reached"] = float(cf.seconds(ds["time"])[-1])
                    out["beta"] = float(ds["beta"].values[-1])
                    if "beta_change_last_fifth" in ds:
                        out["beta_change_last_fifth"] = float(ds["beta_change_last_fifth"].values[-1])
                try:
                    ran_to = float(json.loads(ds.attrs.get("scene", "{}"))["run"]["end_time"])
                except (ValueError, KeyError, TypeError):
                    ran_to = None
        except Exception as exc:  # noqa: BLE001 - a corrupt file is simply not done
            out["reason"] = out["reason"] or f"summary.nc unreadable: {exc}"
            complete = False
    if complete:
        want = None if scene is None else float(scene["run"]["end_time"])
        if (want is not None and ran_to is not None and want > ran_to * (1 + 1e-12)
                and out["end_reason"] != "beta_settled" and (job_dir / "restart.npz").is_file()):
            out.update(state="pending", reason=f"run.end_time raised from {ran_to:g} s to {want:g} s: "
                                               f"continues from its restart file")
        else:
            out.update(state="ok", reason="")
        return out
    if out["state"] == "ok":
        out["state"] = "failed"  # marked ok but the result does not validate
        out["reason"] = "summary.nc missing or incomplete"
    elif out["end_reason"] == "wall_cap" and out["state"] not in ("running", "failed"):
        out["state"] = "capped"  # the summary says so, whatever the record (e.g. none was written)
    if out["state"] == "capped" and out["t_reached"] is None:
        out.update(state="failed", reason="capped, but its summary.nc is missing or unreadable")
    return out


def read_status(job_dir, scene=None):
    """(state, reason) of a job folder (:func:`job_record`)."""
    rec = job_record(job_dir, scene)
    return rec["state"], rec["reason"]


def write_status(job_dir, state, reason="", **extra):
    """Update status.json atomically (state, reason, time and ``extra`` keys; a traceback is kept
    only with the record it came with)."""
    job_dir = Path(job_dir)
    old = _status_record(job_dir)
    if "traceback" not in extra:
        old.pop("traceback", None)
    old.update(state=state, reason=reason, time=time.time(), **extra)
    _atomic_write(job_dir / "status.json", json.dumps(old, indent=1))


def check_store(camp):
    """Refuse a folder of another campaign (reads only: nothing is written before this passes)."""
    out = camp.output
    ident_file = out / "campaign.json"
    if ident_file.is_file():
        try:
            old = json.loads(ident_file.read_text())
        except (OSError, ValueError) as exc:
            raise CampaignError(f"{ident_file} is unreadable ({exc}); choose another --output") from None
        if old.get("identity") not in (camp.identity, camp.legacy_identity):
            raise CampaignError(f"{out} holds the jobs of another campaign ({old.get('campaign')}); "
                                f"choose another --output")
    elif out.exists() and (out / "jobs").exists():
        raise CampaignError(f"{out} holds job folders but no campaign.json; choose another --output")


def prepare_store(camp):
    """Create the campaign folder and job folders; refuse a folder of another campaign."""
    out = camp.output
    ident_file = out / "campaign.json"
    check_store(camp)
    (out / "jobs").mkdir(parents=True, exist_ok=True)
    _atomic_write(ident_file, json.dumps(dict(identity=camp.identity, campaign=str(camp.path.resolve())), indent=1))
    for job in camp.jobs:
        d = camp.job_dir(job)
        if d.name != job.id:  # stored under its legacy id (run.end_time was part of it): relabel
            os.replace(d, d.with_name(job.id))
            d = camp.job_dir(job)
        d.mkdir(exist_ok=True)
        text = f"# job {job.id}: {json.dumps(job.params)}\n" + scene_toml(job.scene)
        try:
            same = (d / "job.toml").read_text() == text
        except OSError:
            same = False
        if not same:  # new, or run.end_time / run.max_wall_s changed in the campaign file
            _atomic_write(d / "job.toml", text)


#: run.py's progress line in a job's log.txt: "t = 1.2e-04 s  step 120  dt = ... (courant)   29.7 %  ETA 1517 s"
_PROGRESS = re.compile(r"^t = (\S+) s\s.*?([0-9.]+) %\s+ETA (\S+) s\s*$")
#: and its output line: "output 4/5 t = 8.0000e-04 s step 992 ..."
_OUTPUT = re.compile(r"^output (\d+)/(\d+) t = (\S+) s\b")


def job_progress(job_dir, end_time=None, tail_bytes=16384):
    """How far a job's run got, from the last progress or output line of its log.txt.

    Returns a dict (percent, eta_s: None when the last line is an output line or the ETA is not a
    number, t: simulated time in s, age_s: seconds since the log was written) or None when the log
    has no such line.  ``end_time`` (s) turns an output line's time into a percentage (without it:
    output k of n is k/n).  Reads only the log's last ``tail_bytes``.
    """
    log = Path(job_dir) / "log.txt"
    try:
        with open(log, "rb") as f:
            size = f.seek(0, os.SEEK_END)
            f.seek(max(0, size - tail_bytes))
            text = f.read().decode("utf-8", "replace")
        age = max(0.0, time.time() - log.stat().st_mtime)
    except OSError:
        return None
    for line in reversed(text.splitlines()):
        m, o = _PROGRESS.match(line), _OUTPUT.match(line)
        try:
            if m:
                eta = float(m.group(3))
                return dict(percent=float(m.group(2)), eta_s=eta if math.isfinite(eta) else None,
                            t=float(m.group(1)), age_s=age)
            if o:
                k, n, t = int(o.group(1)), int(o.group(2)), float(o.group(3))
                pct = 100.0 * t / end_time if end_time else 100.0 * k / max(n, 1)
                return dict(percent=min(pct, 100.0), eta_s=None, t=t, age_s=age)
        except ValueError:  # a line cut by a crash or a concurrent write: look further back
            continue
    return None


def job_table(camp):
    """Rows (id, params, state, reason) of every job."""
    return [(job.id, job.params, rec["state"], rec["reason"]) for job, rec in job_records(camp)]


def job_records(camp):
    """[(job, :func:`job_record` dict)] of every job of the campaign (pending where no folder exists)."""
    rows = []
    for job in camp.jobs:
        d = camp.job_dir(job)
        rec = job_record(d, job.scene) if d.exists() else _no_results("pending", "")
        rows.append((job, rec))
    return rows
