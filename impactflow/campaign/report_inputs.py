"""The campaign file's ``[report]`` table: its keys, their checks, and the reference data it names.

``[report]`` (all optional; not part of the campaign's identity or of any job id):

* ``note``: a caveat printed under the beta figure and at the top of report.md;
* ``[report.scaling]``: the point-source scaling overlay (:mod:`impactflow.diagnostics.scaling`):
  ``material_class`` (a key of ``SCALING_CLASSES``, required), ``strength`` (Pa; default: each job's
  ``target.cohesion``), ``launch_angle`` (degrees above the horizontal, default 45);
* ``[report.reference]``: a CSV of reference values to overlay and tabulate against: ``csv`` (path relative to
  the campaign file, required), ``label`` (required), ``source`` (required: where the numbers come from).

The CSV has a header row; ``#`` lines are comments.  Its columns are campaign axes (at least one, each a
dimension of campaign.nc, e.g. ``alpha0``), one quantity (:data:`REFERENCE_QUANTITIES`: ``beta``,
``ejecta_mass`` kg, ``ejecta_mass_instantaneous`` kg or ``crater_radius`` m) and optionally ``<quantity>_error`` (the same unit).  Everything is
checked when the campaign file is read, before any compute.
"""
from __future__ import annotations

from pathlib import Path

#: the campaign.nc variables a reference CSV may give, with their units
REFERENCE_QUANTITIES = {"beta": "1", "ejecta_mass": "kg", "ejecta_mass_instantaneous": "kg", "crater_radius": "m"}

REPORT_KEYS = ("note", "scaling", "reference")
SCALING_KEYS = {"material_class": str, "strength": float, "launch_angle": float}
REFERENCE_KEYS = {"csv": str, "label": str, "source": str}


class ReportInputError(ValueError):
    """A bad [report] entry; the message names the key (the caller adds the file)."""


def _check_table(name, table, keys, required):
    from ..scene.schema import _shown
    if not isinstance(table, dict):
        raise ReportInputError(f"'report.{name}' must be a table [report.{name}] (got {table!r})")
    for k, v in table.items():
        if k not in keys:
            raise ReportInputError(f"unknown key 'report.{name}.{_shown(k)}'; allowed: {', '.join(keys)}")
        want = keys[k]
        ok = isinstance(v, str) if want is str else (isinstance(v, (int, float)) and not isinstance(v, bool))
        if not ok:
            raise ReportInputError(f"report.{name}.{k} = {v!r}: expected {'a string' if want is str else 'a number'}")
    for k in required:
        if k not in table:
            raise ReportInputError(f"report.{name}.{k} is missing (required: {', '.join(required)})")


def check_scaling(table):
    """The [report.scaling] table, checked; returns it with its defaults."""
    from ..diagnostics.scaling import SCALING_CLASSES
    _check_table("scaling", table, SCALING_KEYS, ("material_class",))
    cls = table["material_class"]
    if cls not in SCALING_CLASSES:
        raise ReportInputError(f"report.scaling.material_class = {cls!r}: allowed: {', '.join(SCALING_CLASSES)}")
    if "strength" in table and table["strength"] <= 0:
        raise ReportInputError(f"report.scaling.strength = {table['strength']!r}: expected a strength > 0 (Pa)")
    angle = table.get("launch_angle", 45.0)
    if not 0.0 < angle <= 90.0:
        raise ReportInputError(f"report.scaling.launch_angle = {angle!r}: expected degrees in (0, 90]")
    return dict(table, launch_angle=float(angle))


def read_reference(path, axes, key="report.reference.csv"):
    """The reference CSV as a pandas DataFrame, checked against the campaign's axis names `axes`.

    Returns (frame, axis columns, quantity).  Raises ReportInputError naming `key` where the file is missing or
    unreadable, or its columns are not campaign axes plus one quantity (and its optional error column)."""
    import pandas as pd
    path = Path(path)
    if not path.is_file():
        raise ReportInputError(f"{key} = {str(path)!r}: file not found")
    try:
        frame = pd.read_csv(path, comment="#", skipinitialspace=True)
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise ReportInputError(f"{key} = {str(path)!r}: not a readable CSV ({exc})") from None
    cols = [str(c).strip() for c in frame.columns]
    frame.columns = cols
    quantities = [c for c in cols if c in REFERENCE_QUANTITIES]
    if len(quantities) != 1:
        raise ReportInputError(f"{key} = {str(path)!r}: needs exactly one quantity column of "
                               f"{', '.join(REFERENCE_QUANTITIES)} (got columns {', '.join(cols)})")
    quantity = quantities[0]
    axis_cols = [c for c in cols if c not in (quantity, f"{quantity}_error")]
    unknown = [c for c in axis_cols if c not in axes]
    if unknown or not axis_cols:
        raise ReportInputError(f"{key} = {str(path)!r}: columns {', '.join(unknown) or '(none)'} are not axes of the "
                               f"campaign; its axes: {', '.join(axes) or '(none: the campaign sweeps nothing)'}; a "
                               f"reference CSV gives axis columns, one of {', '.join(REFERENCE_QUANTITIES)} and "
                               f"optionally <quantity>_error")
    if frame.empty:
        raise ReportInputError(f"{key} = {str(path)!r}: no rows")
    bad = [c for c in [quantity] + [c for c in cols if c.endswith("_error")]
           if not pd.api.types.is_numeric_dtype(frame[c])]
    if bad:
        raise ReportInputError(f"{key} = {str(path)!r}: column(s) {', '.join(bad)} must be numbers")
    return frame, axis_cols, quantity


def check_reference(table, campaign_dir, axes):
    """The [report.reference] table, checked (its CSV read against the campaign's axes); returns it with the
    CSV's resolved path."""
    _check_table("reference", table, REFERENCE_KEYS, ("csv", "label", "source"))
    path = (Path(campaign_dir) / table["csv"]).resolve()
    read_reference(path, axes)
    return dict(table, csv_path=str(path))


def check_report(report, campaign_dir, axes):
    """The whole [report] table, checked; returns it normalised (defaults filled, the CSV's path resolved)."""
    from ..scene.schema import _shown
    out = {}
    for k, v in report.items():
        if k not in REPORT_KEYS:
            raise ReportInputError(f"unknown key 'report.{_shown(k)}'; allowed: {', '.join(REPORT_KEYS)}")
        if k == "note":
            if not isinstance(v, str):
                raise ReportInputError(f"report.note = {v!r}: expected a string")
            out[k] = v
        elif k == "scaling":
            out[k] = check_scaling(v)
        else:
            out[k] = check_reference(v, campaign_dir, axes)
    return out
