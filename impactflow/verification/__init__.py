"""Verification problems with analytic solutions, run by `impactflow verify NAME`."""
# importing each problem's module registers it
from . import (  # noqa: F401
    absorbing,
    column_collapse,
    compaction,
    compaction_strain,
    confined_compression,
    elastic,
    flyer_plate,
    gravity_column,
    noh,
    noh_rz,
    oblique_jet,
    rings,
    sedov,
    sod,
    spall,
    stress,
    taylor_bar,
)
from .registry import PROBLEMS, VerificationError, get_problem, resolve_params, run_problem  # noqa: F401
