"""Where the reference's "mass faster than v_esc" comes from: the particles with v_z >= v_esc in a snapshot.

    python3 analysis/fast_mass_origin.py RUN_OR_CAMPAIGN_DIR... [--v-esc 2.0] [--snapshot -1]

The reference (Benz & Jutzi 2007, section 4.1) counts the mass moving up faster than the escape speed
at 50 ms, wherever it is; summary.nc keeps that as ejecta_mass_instantaneous.  This script opens the
particles behind it in each run's snapshot (the last by default): the mass above and below the
pre-impact surface (z = 0), by height band and by distance from the impact axis, with the mass-weighted
v_z, and the crossed ejecta (ejecta.nc) beside it.  A half domain's snapshot (symmetry = mirror_y)
counts twice.  A RUN directory holds summary.nc; a campaign directory, jobs/*.  Units: kg, m, m/s.
"""
import argparse
from pathlib import Path

import numpy as np
import xarray as xr

from impactflow.diagnostics import ejecta_mask

HEIGHTS = (-np.inf, -2.0, -0.5, 0.0, 0.5, 2.0, np.inf)
RADII = (0.0, 2.0, 5.0, 10.0, 15.0, np.inf)


def snapshot_state(path):
    """(time s, whole-body masses kg, height above the pre-impact surface m, distance from the impact axis m,
    velocities (N, d) m/s with the vertical last) of a particle snapshot: a half domain's (symmetry = mirror_y)
    masses count twice; 3-D (x, y, z), RZ (r, z) or 2-D plane strain (x, y, y up)."""
    d = xr.open_dataset(path)
    factor = 2.0 if d.attrs.get("symmetry") == "mirror_y" else 1.0
    axes = [a for a in ("x", "y", "z") if a in d.coords] if "r" not in d.coords else ["r", "z"]
    v = np.stack([d[f"v_{a}"].values for a in axes], axis=1)
    up = d[axes[-1]].values
    r = np.hypot(*(d[a].values for a in axes[:-1])) if len(axes) == 3 else np.abs(d[axes[0]].values)
    return float(d.attrs.get("time", np.nan)), factor * d.m.values, up, r, v


def fast_mass(run, v_esc=None, snapshot=-1):
    """dict: time (s), v_esc, total, above, below (kg) and the bands (label, kg, mean v_z m/s, count)."""
    run = Path(run)
    snaps = sorted((run / "snapshots").glob("snap_*.nc"))
    time, m, z, r, v = snapshot_state(snaps[snapshot])
    if v_esc is None:
        v_esc = float(xr.open_dataset(run / "ejecta.nc").attrs["escape_velocity"])
    vz = v[:, -1]
    fast = ejecta_mask(v, v_esc)

    def band(sel):
        s = fast & sel
        return float(m[s].sum()), float(np.average(vz[s], weights=m[s])) if s.any() else 0.0, int(s.sum())

    out = dict(time=time, v_esc=v_esc, total=float(m[fast].sum()),
               above=band(z >= 0.0)[0], below=band(z < 0.0)[0], heights=[], radii=[])
    for lo, hi in zip(HEIGHTS[:-1], HEIGHTS[1:]):
        out["heights"].append((f"z {lo:g}..{hi:g}", *band((z >= lo) & (z < hi))))
    for lo, hi in zip(RADII[:-1], RADII[1:]):
        out["radii"].append((f"r {lo:g}..{hi:g}", *band((r >= lo) & (r < hi))))
    e = xr.open_dataset(run / "ejecta.nc")
    ej = e.is_ejecta.values.astype(bool)
    out["crossed"] = float(e.mass.values[ej].sum())
    return out


def runs(paths):
    for p in map(Path, paths):
        if (p / "summary.nc").exists():
            yield p
        else:
            yield from sorted(q for q in p.glob("jobs/*") if (q / "snapshots").is_dir())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--v-esc", type=float, default=None, help="m/s (default: each run's run.escape_velocity)")
    ap.add_argument("--snapshot", type=int, default=-1, help="index into the run's snapshots (default: the last)")
    a = ap.parse_args(argv)
    for run in runs(a.dirs):
        o = fast_mass(run, a.v_esc, a.snapshot)
        label = ""
        if (run / "job.toml").exists():
            label = (run / "job.toml").read_text().splitlines()[0].split(": ", 1)[-1]
        print(f"{run}  {label}")
        print(f"  t = {o['time']:.4g} s, v_z >= {o['v_esc']:g} m/s: {o['total']:.4g} kg, above the surface "
              f"{o['above']:.4g} kg ({100 * o['above'] / max(o['total'], 1e-300):.1f} %), below {o['below']:.4g} kg; "
              f"crossed ejecta {o['crossed']:.4g} kg")
        for name, mass, v, n in o["heights"] + o["radii"]:
            print(f"    {name:14s} {mass:10.4g} kg  mean v_z {v:7.2f} m/s  n = {n}")


if __name__ == "__main__":
    main()
