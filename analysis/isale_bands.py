"""Ejecta by crossing speed against one iSALE-2D tracer table of Raducan et al. (2019): mass, median launch radius
and beta - 1 per band (docs/resolution.md, sections 5 and 7).

    python3 analysis/isale_bands.py TABLE.csv RUN_DIR [RUN_DIR ...] [--until 0.5] [--height 0.84]
        [--impactor-mass 310] [--speed 7000] [--by-radius [--radii 0,0.5,1,2,4,6]]

--by-radius prints, instead, the near field by launch radius (RADIUS_BANDS, m): per band the mass, the
mass-weighted mean speed and beta - 1, so that the speed at a given launch position can be held against
iSALE's (docs/resolution.md section 9); --radii gives other band edges (m, ascending).

TABLE.csv is one table of the GitHub repository sr516/iSALE_ejecta_data (e.g. Porosity/Yd1e3/Yd1e5-10.csv, the
100 kPa, alpha_0 = 1.1 case; columns x, m, v_x, v_y, described in analysis/isale_reference.py).  Each RUN_DIR is an
`impactflow run` output folder of an RZ scene or of a 90-degree 3-D one; its ejecta.nc crossings up to --until (s) are used, with the launch
radius taken as iSALE's is: the crossing radius projected back --height (m, the detection plane's height) along the
crossing velocity.  Tracers and crossings slower than 0.1 m/s are left out, as in the study.
"""
import argparse

import numpy as np
import xarray as xr

from impactflow.diagnostics.ejecta_analysis import crossing_radial, launch_radius

BANDS = ((100.0, np.inf), (30.0, 100.0), (10.0, 30.0), (3.0, 10.0), (0.1, 3.0))
#: launch-radius bands of the near field (m; the impactor's radius is 0.42 m)
RADIUS_BANDS = ((0.0, 0.5), (0.5, 0.6), (0.6, 0.7), (0.7, 0.8), (0.8, 1.0), (1.0, 1.3))


def isale(path):
    """(mass kg, speed m/s, launch radius m, v_z m/s) of the tracers of one table."""
    x, m, vx, vy = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2).T
    return m, np.hypot(vx, vy), np.abs(x), vy


def run(folder, until, height):
    """The same four arrays from a run's ejecta.nc, crossings at t <= until (s)."""
    with xr.open_dataset(f"{folder}/ejecta.nc", decode_times=False) as e:
        k = np.asarray(e["time"].values, float) <= until
        m, vz = e["mass"].values[k], e["v_z"].values[k]
        _, r, vr = crossing_radial(e)  # RZ, or 3-D at 90 degrees: the distance from the impact axis
        r, vr = r[k], vr[k]
    return m, np.hypot(vz, vr), np.abs(launch_radius(r, height, vr, vz)), vz


def row(label, m, v, x0, vz, momentum):
    cells = []
    for lo, hi in BANDS:
        k = (v >= lo) & (v < hi)
        where = f"{np.median(x0[k]):.2f} m" if k.any() else "-"
        cells.append(f"{m[k].sum():.0f} kg, {where}")
    k = v >= BANDS[-1][0]
    r99 = np.quantile(x0[k], 0.99) if k.any() else np.nan
    return (f"| {label} | " + " | ".join(cells) + f" | {m[k].sum():.4g} kg | {np.sum(m[k] * vz[k]) / momentum:.3f} "
            f"| {r99:.2f} m |")


def radius_row(label, m, v, x0, vz, momentum, bands=RADIUS_BANDS):
    cells = []
    for lo, hi in bands:
        k = (x0 >= lo) & (x0 < hi) & (v >= BANDS[-1][0])
        cells.append(f"{m[k].sum():.0f} kg, {np.sum(m[k] * v[k]) / m[k].sum():.0f} m/s, {np.sum(m[k] * vz[k]) / momentum:.3f}"
                     if k.any() else "-")
    return f"| {label} | " + " | ".join(cells) + " |"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("table")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--until", type=float, default=np.inf, help="crossings up to this time (s)")
    ap.add_argument("--height", type=float, default=0.84, help="detection plane height (m)")
    ap.add_argument("--impactor-mass", type=float, default=310.0)
    ap.add_argument("--speed", type=float, default=7000.0)
    ap.add_argument("--by-radius", action="store_true", help="the near field by launch radius instead")
    ap.add_argument("--radii", help="with --by-radius: the band edges (m), comma-separated, ascending")
    a = ap.parse_args(argv)
    p = a.impactor_mass * a.speed
    if a.by_radius:
        bands = RADIUS_BANDS
        if a.radii:
            edges = [float(r) for r in a.radii.split(",")]
            if len(edges) < 2 or any(b <= c for c, b in zip(edges, edges[1:])):
                ap.error(f"--radii {a.radii}: at least two edges, ascending")
            bands = tuple(zip(edges[:-1], edges[1:]))

        def make(label, *arrays):
            return radius_row(label, *arrays, bands=bands)
        unit, first, extra = "m", "launch radius: mass, mean speed, beta - 1", 1
    else:
        bands, unit, first, extra, make = BANDS, "m/s", "ejecta", 4, row
        first_tail = " | total | beta - 1 | launch radius (99 %)"
    head = " | ".join(f"{lo:g}-{hi:g} {unit}" for lo, hi in bands)
    print(f"| {first} | {head}{'' if a.by_radius else first_tail} |")
    print("|---" * (len(bands) + extra) + "|")
    print(make("iSALE-2D", *isale(a.table), p))
    for folder in a.runs:
        print(make(folder, *run(folder, a.until, a.height), p))

if __name__ == "__main__":
    main()
