"""Richardson extrapolation of a quantity over a resolution ladder (any spacing unit)."""
import math

import numpy as np


def richardson(spacings, values):
    """Richardson extrapolation from the three finest levels that have a value.

    spacings h (any unit, decreasing or not), values f(h); a NaN value (a level whose job failed)
    is left out, so the estimate is that of the finest level that finished.  Solves
    (f1 - f2)/(f2 - f3) = (h1^p - h2^p)/(h2^p - h3^p) for the order p and
    returns (f_extrapolated, error_estimate = |f_ext - f_finest|, p); p and
    f_ext are NaN when the three values are not monotone (no asymptotic
    range), and the error estimate is then |f3 - f2|.
    """
    h = np.asarray(spacings, float)
    f = np.asarray(values, float)
    keep = np.isfinite(f) & np.isfinite(h)
    h, f = h[keep], f[keep]
    order = np.argsort(-h)  # coarse to fine
    h, f = h[order][-3:], f[order][-3:]
    if h.size < 3:
        return math.nan, math.nan, math.nan
    d12, d23 = f[0] - f[1], f[1] - f[2]
    if d23 == 0.0 or d12 / d23 <= 0.0:
        return math.nan, abs(d23), math.nan
    ratio = d12 / d23

    def g(p):
        return (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - ratio

    from scipy.optimize import brentq
    try:
        p = brentq(g, 0.05, 12.0)
    except ValueError:
        return math.nan, abs(d23), math.nan
    c = d23 / (h[1] ** p - h[2] ** p)
    f_ext = f[2] - c * h[2] ** p
    return float(f_ext), float(abs(f_ext - f[2])), float(p)
