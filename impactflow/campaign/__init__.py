"""Campaigns: `impactflow sweep campaign.toml`.

A campaign file names a base scene (``scene = "file.toml"`` relative to the
campaign file, or an inline ``[scene]`` table), a ``[sweep]`` product grid
and an optional ``[sweep.zip]`` group of axes that vary together, an
``[execution]`` table and an optional ``[cluster]`` table (dask-jobqueue).
Sweep keys name a scene key by its last part (``alpha0``, ``velocity``,
``angle``; ``resolution`` means resolution.target_particles, ``projectile_cppr``
resolution.projectile_cppr) or by its
dotted path (``projectile.velocity``).

Everything is validated before any compute: every job's scene is resolved
with `impactflow.scene.load_scene`, so a bad value is reported with the
campaign file, the dotted key and the allowed values.

Job store (``DIR/jobs/<id>/``): ``job.toml`` (the resolved scene),
``status.json`` (state: running, ok, capped, failed, cancelled; reason; tries;
a failure's full ``traceback``; a capped job's ``t_reached`` and ``beta``),
``log.txt`` (the run's log, and a failure's traceback), ``summary.nc``,
``restart.npz``.  A job's id is a hash of its resolved physics parameters
(cosmetic keys and run.end_time excluded).  A job is done when its
``summary.nc`` exists, opens and says ``complete = 1``.  Running the sweep
again runs only what is missing (continuing a killed job from its last
output, and a job whose run.end_time was raised from its restart file),
failed jobs with ``--rerun-failed``, and jobs stopped at their wall-clock
cap (``capped``, a checkpoint: their results so far are in campaign.nc) with
``--continue``.  campaign.nc is rewritten as each job finishes.

One sweep at a time per folder: a sweep holds ``DIR/sweep.lock`` (an OS
lock, dropped when its process dies) and writes who it is to
``DIR/sweep.lock.json``; a second sweep of the same folder refuses at once
with that record and exit code 2 (why refuse and not wait:
:mod:`impactflow.campaign.lock`).

Ctrl-C (SIGINT to the process group) reaches the runner alone (local
workers start with SIGINT ignored); it stops the workers, marks every job
it has not seen finish ``cancelled``, prints one line and raises
``SweepInterrupted`` (exit code 130); the same command continues them.
"""
from .cost import STEPS_PER_COURANT, UPDATES_PER_S, cost_estimate
from .execute import _warm_up, make_client, make_jobqueue_cluster, run_job, scheduler_address, sweep
from .lock import CampaignBusy, campaign_lock, lock_holder
from .spec import (
    ALIASES,
    COSMETIC_KEYS,
    DIM_UNITS,
    STATES,
    Campaign,
    CampaignError,
    Job,
    expand,
    job_id,
    load_campaign,
)
from .store import check_store, job_table, prepare_store, read_status, scene_toml, write_status

__all__ = [
    "ALIASES", "COSMETIC_KEYS", "DIM_UNITS", "STATES", "STEPS_PER_COURANT", "UPDATES_PER_S",
    "Campaign", "CampaignBusy", "CampaignError", "Job", "campaign_lock", "check_store", "cost_estimate",
    "expand", "job_id", "job_table", "load_campaign", "lock_holder", "make_client", "make_jobqueue_cluster",
    "prepare_store", "read_status", "run_job", "scene_toml", "scheduler_address", "sweep", "write_status",
    "_warm_up",
]
