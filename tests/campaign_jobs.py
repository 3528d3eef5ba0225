"""Fault-injection job functions for the campaign tests (importable by dask workers)."""
import os

from impactflow.campaign import run_job


def raise_or_crash(job):
    """alpha0 = 1.5: raises; alpha0 = 3: kills its worker process; otherwise a normal job."""
    a0 = job["scene"]["target"]["alpha0"]
    if a0 == 1.5:
        raise RuntimeError("injected failure")
    if a0 == 3.0:
        os._exit(13)
    return run_job(job)
