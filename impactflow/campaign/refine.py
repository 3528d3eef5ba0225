"""Adaptive refinement of a campaign along one numeric axis (``impactflow sweep FILE --refine beta``).

Between each pair of neighbouring values x_i < x_i+1 of the axis (for every combination of the other axes; at
the finest level where the campaign sweeps a resolution axis) the refinement asks whether a linear
interpolation of the quantity f (``beta`` or another campaign.nc variable on the grid) can be trusted to the
relative ``tolerance``:

* **curvature**: the midpoint of the linear interpolation is compared with the quadratics through the
  neighbouring triples (x_i-1, x_i, x_i+1) and (x_i, x_i+1, x_i+2); the larger difference is the
  interpolation's uncertainty.  With only two values there is no triple: the uncertainty is half the change.
* **error bars**: where campaign.nc has ``<quantity>_error`` (the resolution ladder's), an interval whose
  change |f_i+1 - f_i| exceeds the tolerance but not the sum of the two error bars is not resolved.

An interval is split at its midpoint (rounded to 4 significant digits) when its uncertainty exceeds
``tolerance * |f_mid|`` or its change is not resolved, and it is wider than 1/32 of the axis's span.  Candidates
are taken in order of uncertainty over tolerance, at most ``max_new`` in all.  The added values are written to
the campaign folder's ``refined.json`` (with why each was added), and :func:`~.spec.load_campaign` adds them to
the axis: their jobs are ordinary jobs of the same store (resumable, reduced into campaign.nc with the rest,
marked by the ``<axis>_refined`` coordinate).
"""
from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np

REFINED_FILE = "refined.json"
#: an interval narrower than this share of the axis's span is not split again
MIN_STEP_SHARE = 1.0 / 32.0


class RefineError(ValueError):
    """Bad --refine input; the message names the option and the allowed values."""


def read_refined(output, where=""):
    """{axis: [added values]} from the campaign folder's refined.json ({} without one)."""
    path = Path(output) / REFINED_FILE
    if not path.is_file():
        return {}
    try:
        points = json.loads(path.read_text())["points"]
        out = {}
        for p in points:
            out.setdefault(p["axis"], []).append(float(p["value"]))
        return out
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{where}: {path} is not a refinement record ({exc}); remove it to start over") from None


def refined_points(output):
    """The records of refined.json (axis, value, round, reasons), [] without one."""
    path = Path(output) / REFINED_FILE
    return json.loads(path.read_text())["points"] if path.is_file() else []


def _round(x, digits=4):
    if x == 0:
        return 0.0
    return round(x, digits - 1 - int(math.floor(math.log10(abs(x)))))


def _quad_mid(xs, fs, xm):
    """The quadratic through three points, at xm (Lagrange form)."""
    (x0, x1, x2), (f0, f1, f2) = xs, fs
    return (f0 * (xm - x1) * (xm - x2) / ((x0 - x1) * (x0 - x2)) + f1 * (xm - x0) * (xm - x2) / ((x1 - x0) * (x1 - x2))
            + f2 * (xm - x0) * (xm - x1) / ((x2 - x0) * (x2 - x1)))


def intervals(x, f, err=None):
    """Per interval of the sorted, finite points (x, f[, err]): a dict with the ends, the midpoint, the
    linear and curvature estimates, the change and whether the error bars resolve it."""
    x, f = np.asarray(x, float), np.asarray(f, float)
    e = np.zeros_like(f) if err is None else np.nan_to_num(np.asarray(err, float), nan=0.0)
    ok = np.isfinite(x) & np.isfinite(f)
    order = np.argsort(x[ok])
    x, f, e = x[ok][order], f[ok][order], e[ok][order]
    out = []
    for i in range(x.size - 1):
        xm = 0.5 * (x[i] + x[i + 1])
        lin = 0.5 * (f[i] + f[i + 1])
        quads = [abs(_quad_mid(x[j:j + 3], f[j:j + 3], xm) - lin) for j in (i - 1, i) if 0 <= j and j + 3 <= x.size]
        curvature = max(quads) if quads else 0.5 * abs(f[i + 1] - f[i])
        change = abs(f[i + 1] - f[i])
        bars = e[i] + e[i + 1]
        out.append(dict(lo=float(x[i]), hi=float(x[i + 1]), mid=float(xm), f_mid=float(lin), uncertainty=float(curvature),
                        change=float(change), error_bars=float(bars), from_triples=bool(quads)))
    return out


def propose(ds, axis, quantity, tolerance, max_new, resolution_dims=("resolution", "projectile_cppr")):
    """The values to add along `axis` of campaign.nc `ds`, most uncertain first: a list of dicts
    (value, between, reasons) of at most `max_new`."""
    if tolerance <= 0:
        raise RefineError(f"--tolerance {tolerance!r}: expected a relative tolerance > 0 (e.g. 0.05)")
    if quantity not in ds or axis not in ds[quantity].dims:
        allowed = [v for v in ds.data_vars if axis in ds[v].dims and ds[v].dtype.kind == "f" and "time" not in ds[v].dims
                   and "ejecta_velocity" not in ds[v].dims] if axis in ds.dims else []
        raise RefineError(f"--refine {quantity}: not a campaign.nc variable along {axis}; allowed: {', '.join(allowed)}")
    da = ds[quantity]
    err = ds.get(f"{quantity}_error")
    rdims = [d for d in resolution_dims if d in da.dims and d != axis]
    if rdims:
        da = da.sel({rdims[0]: ds[rdims[0]].values.max()})
    others = [d for d in da.dims if d != axis]
    values = np.asarray(ds[axis].values, float)
    span = float(np.ptp(values))
    cands = {}
    for combo in itertools.product(*[ds[d].values.tolist() for d in others]):
        sel = dict(zip(others, combo))
        f = da.sel(sel).values
        e = err.sel({k: v for k, v in sel.items() if k in err.dims}).values if err is not None else None
        label = ", ".join(f"{k}={v}" for k, v in sel.items()) or "all"
        for iv in intervals(values, f, e):
            scale = tolerance * max(abs(iv["f_mid"]), 1e-300)
            reasons = []
            if iv["uncertainty"] > scale:
                how = ("the quadratics through the neighbouring triples" if iv["from_triples"]
                       else "half the change (two values: no curvature estimate)")
                reasons.append(f"{label}: linear interpolation uncertain by {iv['uncertainty']:.4g} "
                               f"({iv['uncertainty'] / abs(iv['f_mid']):.2%} of {quantity} {iv['f_mid']:.4g}; {how}) "
                               f"> tolerance {tolerance:g}")
            unresolved = err is not None and scale < iv["change"] <= iv["error_bars"]
            if unresolved:
                reasons.append(f"{label}: change {iv['change']:.4g} between {iv['lo']:g} and {iv['hi']:g} is not "
                               f"resolved by the error bars (sum {iv['error_bars']:.4g})")
            if not reasons or iv["hi"] - iv["lo"] <= MIN_STEP_SHARE * span * (1 + 1e-9):
                continue
            value = _round(iv["mid"])
            if value in values or not iv["lo"] < value < iv["hi"]:
                continue
            c = cands.setdefault(value, dict(value=value, between=[iv["lo"], iv["hi"]], reasons=[], score=0.0))
            c["reasons"] += reasons
            # rank: the interval's uncertainty (or an unresolved change) in units of the tolerance
            c["score"] = max(c["score"], max(iv["uncertainty"], iv["change"] if unresolved else 0.0) / scale)
    ranked = sorted(cands.values(), key=lambda c: -c["score"])
    return ranked[:max_new]


def record(output, axis, quantity, tolerance, added, round_no):
    """Append the added values (from :func:`propose`) to refined.json; returns its path."""
    path = Path(output) / REFINED_FILE
    data = json.loads(path.read_text()) if path.is_file() else dict(points=[])
    for c in added:
        data["points"].append(dict(axis=axis, value=c["value"], round=round_no, quantity=quantity, tolerance=tolerance,
                                   between=c["between"], reasons=c["reasons"]))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    tmp.replace(path)
    return path


def refine_axis(camp, axis=None):
    """The axis `--refine` works along: `axis`, or the campaign's only numeric product axis that is not a
    resolution axis; RefineError where it is not a numeric product axis or the choice is ambiguous."""
    product = {name: values for name, _, values in camp.axes}
    numeric = [n for n, v in product.items() if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
               and n not in ("resolution", "projectile_cppr")]
    if axis is None:
        if len(numeric) != 1:
            raise RefineError(f"--refine: name the axis with --refine-axis; numeric axes of {camp.path}: "
                              f"{', '.join(numeric) or '(none)'}")
        return numeric[0]
    if axis not in product:
        zipped = [a[0] for a in camp.zip_axes]
        raise RefineError(f"--refine-axis {axis}: not a product axis of {camp.path}"
                          + (" (zipped axes cannot be refined)" if axis in zipped else "")
                          + f"; numeric axes: {', '.join(numeric) or '(none)'}")
    if axis not in numeric:
        raise RefineError(f"--refine-axis {axis}: not a numeric axis (values {product[axis]}); numeric axes: "
                          f"{', '.join(numeric) or '(none)'}")
    return axis
