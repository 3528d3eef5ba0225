"""CF-1.10 metadata shared by every netCDF file impactflow writes.

:func:`~impactflow.io.particles.write_netcdf` calls :func:`apply` on each
Dataset before writing: the global attributes ``Conventions``, ``title``,
``history``, ``source`` and ``references`` are filled in (a producer's own
``title`` is kept), and no coordinate variable gets a ``_FillValue``
(CF 2.5.1; xarray adds a NaN one to float variables unless told not to).

Time.  CF 4.4 wants a time coordinate's units as ``<unit> since <epoch>``,
and ``standard_name = "time"``.  A simulation has no calendar date, so
:data:`TIME_UNITS` counts seconds since a nominal epoch (1970-01-01, t = 0 is
the start of the run: the projectile at contact).  The stored numbers are the
plain seconds they always were; xarray decodes such a coordinate to
datetime64 by default.  ``xr.open_dataset(path, decode_times=False)`` gives
the plain float seconds, and :func:`seconds` turns either form into floats.
"""
from __future__ import annotations

import datetime as _dt
import re

import numpy as np

CONVENTIONS = "CF-1.10"

#: the reference paper of the method (title and authors as printed in the paper; docs/physics.md, References), and the
#: full derivation with the porous verification tests the project follows
REFERENCES = (
    "Benz, W. & Jutzi, M., Collision and impact simulations including porosity, "
    "Proceedings IAU Symposium 236, Near Earth Objects, our Celestial Neighbors: Opportunity and Risk "
    "(Cambridge University Press, 2007); "
    "Jutzi, M., Benz, W. & Michel, P. 2008, Numerical simulations of impacts involving porous bodies: "
    "I. Implementing sub-resolution porosity in a 3D SPH hydrocode, Icarus 198, 242-255"
)

#: CF time units of every time coordinate: seconds since a nominal epoch (t = 0 is the start of the run)
TIME_UNITS = "seconds since 1970-01-01 00:00:00"
TIME_EPOCH = np.datetime64("1970-01-01T00:00:00", "ns")


def time_attrs(long_name="simulated time since the start of the run"):
    """Attributes of a CF time coordinate (seconds since the nominal epoch, see the module doc)."""
    return {"units": TIME_UNITS, "calendar": "standard", "standard_name": "time", "axis": "T",
            "long_name": long_name,
            "comment": "t = 0 is the start of the run; the epoch's date has no meaning. "
                       "xarray: open with decode_times=False for plain seconds"}


def seconds(values):
    """Float seconds since the start of the run from a time coordinate, decoded (datetime64) or not."""
    a = np.asarray(getattr(values, "values", values))
    if a.dtype.kind == "M":
        return (a - TIME_EPOCH) / np.timedelta64(1, "s")
    if a.dtype.kind == "m":
        return a / np.timedelta64(1, "s")
    return a.astype(float)


def _source():
    from .. import __version__
    return f"impactflow {__version__}: SPH with the P-alpha porosity model (Benz & Jutzi), numba"


def global_attrs(ds, title=None, history=None):
    """The CF global attributes for ``ds`` (its own ones kept; ``history`` gets a line appended)."""
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    line = f"{now}: {history or 'written by ' + _source().split(':')[0]}"
    old = str(ds.attrs.get("history", "")).strip()
    return {"Conventions": CONVENTIONS,
            "title": str(ds.attrs.get("title") or title or "impactflow output"),
            "history": f"{old}\n{line}" if old else line,
            "source": str(ds.attrs.get("source") or _source()),
            "references": str(ds.attrs.get("references") or REFERENCES)}


def flag_meanings(names):
    """CF flag_meanings text from names: blank-separated words of letters, digits, _ - . + @, unique."""
    words = []
    for k, n in enumerate(names):
        w = re.sub(r"[^A-Za-z0-9_.+@-]+", "_", str(n)).strip("_") or f"material_{k}"
        if w in words:
            w = f"{w}_{k}"
        words.append(w)
    return " ".join(words)


def flag_codes(values, names):
    """(int8 codes, attributes) of a CF flag variable: float values 0 .. len(names) - 2 as they are, NaN or
    negative as -1 (names[0], e.g. 'none' or 'unknown'), with flag_values and flag_meanings."""
    a = np.asarray(values, dtype=float)
    codes = np.where(np.isfinite(a) & (a >= 0), a, -1).astype(np.int8)
    return codes, {"flag_values": np.arange(-1, len(names) - 1, dtype=np.int8), "flag_meanings": flag_meanings(names)}


def encoding(ds, encoding=None):
    """netCDF encoding for ``ds``: the given one, plus no _FillValue on any coordinate (CF 2.5.1)."""
    enc = {k: dict(v) for k, v in (encoding or {}).items()}
    for name in ds.coords:
        if name not in enc:  # an explicit encoding replaces the variable's own: keep what decodes it
            enc[name] = {k: v for k, v in ds[name].encoding.items() if k in ("units", "calendar", "dtype")}
        enc[name].setdefault("_FillValue", None)
    return enc


def apply(ds, title=None, history=None):
    """A shallow copy of ``ds`` with the CF global attributes (see :func:`global_attrs`)."""
    out = ds.copy(deep=False)
    out.attrs = dict(ds.attrs)
    out.attrs.update(global_attrs(ds, title, history))
    return out
