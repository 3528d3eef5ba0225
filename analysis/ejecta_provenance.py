"""Where each speed band of a run's ejecta started: the crossed particles' initial positions, against iSALE-2D's
launch positions (issue 29: "open the particles behind a beta").

    python3 analysis/ejecta_provenance.py RUN_DIR [RUN_DIR ...] [--isale TABLE.csv] [--height 0.84]

Each RUN_DIR is an `impactflow run` (or campaign job) folder of a 90-degree impact, RZ or 3-D, with its first
snapshot (snapshots/snap_0000.nc: every particle's initial position) and ejecta.nc (the crossings, is_ejecta rows,
with each crossing's particle index).  Per crossing-speed band (m/s), printed: the mass (kg), beta - 1 (the band's
sum of m v_z over M U, M and U from summary.nc), the initial distance from the impact axis and the initial depth
below the surface (m, median and 10-90 %), the crossing radius and the back-projected launch radius (m, median;
the crossing radius projected --height metres back along the crossing velocity, as iSALE's tables give it), the
crossing's v_r / v_z (median) and its time (s, median).  With --isale, the same bands of an iSALE-2D tracer table of
Raducan et al. (2019) (github sr516/iSALE_ejecta_data; columns x, m, v_x, v_y: launch radius, mass, velocity):
its mass, beta - 1 (M 310 kg, U 7 km/s) and launch radius.
"""
import argparse
from pathlib import Path

import numpy as np
import xarray as xr

from impactflow.diagnostics.ejecta_analysis import crossing_radial, launch_radius

BANDS = ((100.0, np.inf), (30.0, 100.0), (10.0, 30.0), (3.0, 10.0), (0.1, 3.0))


def _pct(a, q):
    return float(np.percentile(a, q)) if len(a) else np.nan


def provenance(folder, height):
    """Per band: dict of mass, beta_minus_one, r0 and depth0 (median, 10 %, 90 %), crossing and launch radius,
    v_r / v_z and time (medians)."""
    folder = Path(folder)
    with xr.open_dataset(folder / "snapshots" / "snap_0000.nc", decode_times=False) as s:
        rz = "r" in s.coords
        r_init = np.abs(s["r"].values) if rz else np.hypot(s["x"].values, s["y"].values)
        z_init = s["z"].values
    with xr.open_dataset(folder / "summary.nc", decode_times=False) as su:
        p_imp = float(su.attrs["projectile_mass"]) * float(su.attrs["impact_speed"])
    with xr.open_dataset(folder / "ejecta.nc", decode_times=False) as e:
        ej = e["is_ejecta"].values == 1
        pid, m, vz, sp, t = (e[k].values[ej] for k in ("particle", "mass", "v_z", "speed", "time"))
        _, r, vr = crossing_radial(e)
        r, vr = r[ej], vr[ej]
    r0, depth0 = r_init[pid], -z_init[pid]
    launch = np.abs(launch_radius(r, height, vr, vz))
    rows = []
    for lo, hi in BANDS:
        k = (sp >= lo) & (sp < hi)
        rows.append(dict(band=(lo, hi), mass=float(m[k].sum()), beta_minus_one=float(np.sum(m[k] * vz[k]) / p_imp),
                         r0=(_pct(r0[k], 50), _pct(r0[k], 10), _pct(r0[k], 90)),
                         depth0=(_pct(depth0[k], 50), _pct(depth0[k], 10), _pct(depth0[k], 90)),
                         crossing_r=_pct(r[k], 50), launch_r=_pct(launch[k], 50),
                         slope=_pct(vr[k] / vz[k], 50), time=_pct(t[k], 50)))
    return rows


def isale(path, impactor_momentum=310.0 * 7000.0):
    x, m, vx, vy = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2).T
    sp = np.hypot(vx, vy)
    out = []
    for lo, hi in BANDS:
        k = (sp >= lo) & (sp < hi)
        out.append(dict(mass=float(m[k].sum()), beta_minus_one=float(np.sum(m[k] * vy[k]) / impactor_momentum),
                        launch_r=_pct(np.abs(x[k]), 50), slope=_pct(vx[k] / vy[k], 50)))
    return out


def _band(lo, hi):
    return f"> {lo:g}" if not np.isfinite(hi) else f"{lo:g}-{hi:g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--isale", default=None)
    ap.add_argument("--height", type=float, default=0.84)
    a = ap.parse_args()
    print("| run | band (m/s) | mass (kg) | beta - 1 | initial r (m), median (10-90 %) | initial depth (m) | "
          "crossing r (m) | launch r (m) | v_r / v_z | time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for run in a.runs:
        for row in provenance(run, a.height):
            lo, hi = row["band"]
            r0, d0 = row["r0"], row["depth0"]
            print(f"| {Path(run).name} | {_band(lo, hi)} | {row['mass']:.3g} | {row['beta_minus_one']:.3f} | "
                  f"{r0[0]:.2f} ({r0[1]:.2f}-{r0[2]:.2f}) | {d0[0]:.2f} ({d0[1]:.2f}-{d0[2]:.2f}) | "
                  f"{row['crossing_r']:.2f} | {row['launch_r']:.2f} | {row['slope']:.2f} | {row['time']:.3f} |")
    if a.isale:
        for (lo, hi), row in zip(BANDS, isale(a.isale)):
            print(f"| iSALE-2D {Path(a.isale).name} | {_band(lo, hi)} | {row['mass']:.3g} | "
                  f"{row['beta_minus_one']:.3f} | - | - | - | {row['launch_r']:.2f} | {row['slope']:.2f} | - |")


if __name__ == "__main__":
    main()
