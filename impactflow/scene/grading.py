"""Graded resolution: fine particles around the impact point, coarser outward.

A graded target is a fine cubic core of spacing s_f within r_core of the
target's centre (the impact point), surrounded by concentric shells
(hemispherical in 3-D, semicircular arcs in 2-D, about the same centre) whose
spacing grows by `ratio` from one shell to the next, up to `s_max`, so that
the spacing ratio between neighbouring particles is bounded by `ratio`.
The shell thicknesses are rescaled so that the last shell ends exactly on
the target's radius R: the outer boundary is a smooth surface.

Each shell is divided into rings of polar angle (3-D) of about one spacing,
and each ring into azimuthal cells of about one spacing; every particle sits
at its cell's centre and owns that cell's exact volume, so the volumes
partition the shells exactly and masses follow the local volume (m = rho V).
The top ring of each shell lies half a spacing below the surface z = 0, as
the lattice's top layer does.

Lengths in m, volumes in m^3 (2-D: m^2, per metre of depth).
"""
import math

import numpy as np


def crater_zone(res, r_p):
    """(s_zone, r_zone) m of resolution.crater_zone_cppr / crater_zone_radius (projectile radius r_p m),
    or None: grading.shell_spacings' zone."""
    if res.get("crater_zone_cppr") is None:
        return None
    return r_p / res["crater_zone_cppr"], res["crater_zone_radius"] * r_p


def shell_spacings(r_inner, r_outer, s_first, ratio, s_max=math.inf, zone=None):
    """(edges, spacings): shell k spans [edges[k], edges[k+1]] with thickness = spacing = spacings[k].

    Spacings are s_first * ratio^k (k = 1, 2, ...) up to s_max, exactly geometric from the core
    outward.  ``zone`` = (s_zone, r_zone) m: a crater zone, where the growth stops at s_zone until the
    shells reach r_zone and resumes from there (the resolution the late stage keeps around a crater
    when the core's particles are merged: resolution.crater_zone_cppr, engine.coarsen).  The remainder
    that makes the last edge land on r_outer is spread over the outer half of the shells (those past the
    crater zone; their thicknesses scaled by one factor, between 1/ratio and ratio), so the fine end of
    the grading is the same at every resolution.
    """
    if not ratio > 1.0:
        raise ValueError(f"grading ratio must be > 1 (got {ratio})")
    if not r_outer > r_inner >= 0.0:
        raise ValueError(f"shells need r_outer > r_inner >= 0 (got {r_inner}, {r_outer})")
    L = r_outer - r_inner
    sp = []
    s, total = s_first, 0.0
    s_zone, r_zone = zone if zone is not None else (math.inf, r_inner)
    while True:
        s = min(s * ratio, s_max)
        if r_inner + total < r_zone:
            s = min(s, s_zone)
        if total + s > L:
            break
        sp.append(s)
        total += s
    gap = L - total  # 0 <= gap < next spacing
    # the shells past the crater zone (all of them without one): only those are stretched
    past = len(sp) - int(np.sum(r_inner + np.cumsum([0.0] + sp[:-1]) < r_zone)) if zone is not None else len(sp)
    if not sp:
        sp = [L]
    elif gap > 0.0:
        if gap > 0.5 * s:  # a last, thinner shell; else stretch the outer half
            k = max(1, min(len(sp) // 2, past))
            outer = float(np.sum(sp[-k:]))
            factor = (outer + gap) / outer
            if factor > ratio and len(sp) > k:
                sp.append(gap)
            else:
                sp[-k:] = [x * factor for x in sp[-k:]]
        else:
            k = max(1, min(len(sp) // 2, past))
            outer = float(np.sum(sp[-k:]))
            sp[-k:] = [x * (outer + gap) / outer for x in sp[-k:]]
    sp = np.array(sp, float)
    edges = r_inner + np.concatenate([[0.0], np.cumsum(sp)])
    edges[-1] = r_outer
    return edges, sp


def count_estimate(dim, R, s_fine, r_core, ratio, s_max=math.inf, zone=None):
    """Approximate particle count of `graded_half_ball` (without building it)."""
    core = (2.0 / 3.0 * math.pi * r_core ** 3 / s_fine ** 3) if dim == 3 else (0.5 * math.pi * r_core ** 2 / s_fine ** 2)
    if r_core >= R:
        return core
    edges, sp = shell_spacings(r_core, R, s_fine, ratio, s_max, zone)
    rc = 0.5 * (edges[:-1] + edges[1:])
    shells = np.sum(2.0 * math.pi * rc ** 2 / sp ** 2) if dim == 3 else np.sum(math.pi * rc / sp)
    return core + float(shells)


def _core(dim, s, r_core, lattice_fn, axisymmetric=False):
    lo0 = 0.0 if axisymmetric else -r_core
    pts = lattice_fn(dim, s, [lo0] * (dim - 1) + [-r_core], [r_core] * (dim - 1) + [0.0])
    keep = np.sum(pts ** 2, axis=1) <= r_core * r_core
    return pts[keep]


def graded_half_ball(dim, R, s_fine, r_core, ratio, s_max=math.inf, lattice_fn=None, seed=1, axisymmetric=False,
                     zone=None, symmetric_y=False):
    """(x (N,dim) m, volume (N,) m^dim, spacing (N,) m) of a graded half-ball z <= 0 of radius R.

    zone = (s_zone, r_zone): the shells' spacing stops growing at s_zone until r_zone (`shell_spacings`).

    lattice_fn(dim, dx, lo, hi) gives the core's lattice points (cubic by default).
    axisymmetric (dim 2): the meridian quarter-disc r >= 0 of an RZ run; "volume" is then each
    particle's area in the (r, z) plane (m^2), which the caller turns into its ring's volume.
    symmetric_y (3-D): every ring has an even number of cells, centred at azimuths (k + 1/2) 2 pi / n (no
    random phase), so the shells are mirror symmetric about y = 0 with no particle on it (with a core
    lattice symmetric in y, run.symmetry = 'mirror_y' simulates exactly the half y > 0).
    """
    if lattice_fn is None:
        from .lattice import lattice

        def lattice_fn(d, dx, lo, hi):
            return lattice("cubic", d, dx, lo, hi)
    core = _core(dim, s_fine, r_core, lattice_fn, axisymmetric)
    xs, vols, sps = [core], [np.full(core.shape[0], s_fine ** dim)], [np.full(core.shape[0], s_fine)]
    if r_core < R:
        edges, sp = shell_spacings(r_core, R, s_fine, ratio, s_max, zone)
        rng = np.random.default_rng(seed)
        for k, s in enumerate(sp):
            r_in, r_out = edges[k], edges[k + 1]
            rc = 0.5 * (r_in + r_out)
            if dim == 2 and axisymmetric:
                n = max(1, int(round(0.5 * math.pi * rc / s)))
                th = (np.arange(n) + 0.5) * 0.5 * math.pi / n  # from the -z axis, r >= 0 only
                pts = np.stack([rc * np.sin(th), -rc * np.cos(th)], axis=1)
                vol = np.full(n, 0.25 * (r_out ** 2 - r_in ** 2) * math.pi / n)
            elif dim == 2:
                n = max(1, int(round(math.pi * rc / s)))
                th = -0.5 * math.pi + (np.arange(n) + 0.5) * math.pi / n  # from the -z axis
                pts = np.stack([rc * np.sin(th), -rc * np.cos(th)], axis=1)
                vol = np.full(n, 0.5 * (r_out ** 2 - r_in ** 2) * math.pi / n)
            else:
                n_th = max(1, int(round(0.5 * math.pi * rc / s)))
                dth = 0.5 * math.pi / n_th
                pts, vol = [], []
                for j in range(n_th):
                    ta, tb = j * dth, (j + 1) * dth
                    th = 0.5 * (ta + tb)
                    n_ph = max(1, int(round(2.0 * math.pi * rc * math.sin(th) / s)))
                    rho = rc * math.sin(th)
                    if symmetric_y:  # the cells of y > 0 and their exact mirror images
                        n_ph = max(2, 2 * int(round(0.5 * n_ph)))
                        ph = (np.arange(n_ph // 2) + 0.5) * 2.0 * math.pi / n_ph
                        yy = rho * np.sin(ph)
                        ring = np.stack([np.tile(rho * np.cos(ph), 2), np.concatenate([yy, -yy]),
                                         np.full(n_ph, -rc * math.cos(th))], axis=1)
                    else:
                        ph = (np.arange(n_ph) + rng.random()) * 2.0 * math.pi / n_ph
                        ring = np.stack([rho * np.cos(ph), rho * np.sin(ph), np.full(n_ph, -rc * math.cos(th))], axis=1)
                    pts.append(ring)
                    vol.append(np.full(n_ph, (2.0 * math.pi / 3.0) * (r_out ** 3 - r_in ** 3)
                                       * (math.cos(ta) - math.cos(tb)) / n_ph))
                pts, vol = np.concatenate(pts), np.concatenate(vol)
            xs.append(pts)
            vols.append(vol)
            sps.append(np.full(pts.shape[0], s))
    return np.concatenate(xs), np.concatenate(vols), np.concatenate(sps)


def graded_line(length, s_fine, fine_length, ratio, s_max=math.inf):
    """(x, spacing) of a 1-D graded row on [0, length]: uniform s_fine on [0, fine_length], then cells
    growing by `ratio` per cell to `length` (the radial structure of `graded_half_ball`)."""
    n_f = max(1, int(round(fine_length / s_fine)))
    s_f = fine_length / n_f
    x = list(s_f * (np.arange(n_f) + 0.5))
    sp = [s_f] * n_f
    if length > fine_length:
        edges, sps = shell_spacings(fine_length, length, s_f, ratio, s_max)
        x += list(0.5 * (edges[:-1] + edges[1:]))
        sp += list(sps)
    return np.array(x), np.array(sp)
