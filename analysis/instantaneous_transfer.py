"""The reference's Figure 4 measure from a run's snapshots: P_trans(t) = 1 + sum m v_z / p_proj over every
particle with v_z >= v, for several thresholds v.

    python3 analysis/instantaneous_transfer.py RUN... [--v 0.2 1 2 5 10] [--csv OUT.csv]

Benz & Jutzi (2007, section 4.2) count, at each time, the particles moving up at the escape speed or faster,
wherever they are ("potentially ejected"), and find an early peak at alpha_0 = 1, from the rarefaction behind
the shock, that porous targets lack.  Their escape speed for the asteroid is not given, so this prints the
measure for several thresholds, one row per snapshot: time (ms), then P_trans and the mass (kg) per threshold.
Run with `run.remove_crossed_ejecta` off (a removed particle is not in the snapshots) and a snapshot at every
output (`run.snapshot_every = 1`).  A half domain (symmetry = mirror_y) counts twice; RZ masses are rings'.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from impactflow.diagnostics import ejecta_mass, momentum_transfer

sys.path.insert(0, str(Path(__file__).parent))
from fast_mass_origin import snapshot_state  # noqa: E402  (the same snapshot reading, beside this script)


def series(run, thresholds):
    """(times s, P_trans (n_t, n_v), mass kg (n_t, n_v)) from the run's snapshots: diagnostics.momentum_transfer
    and ejecta_mass (the summary's beta_instantaneous and ejecta_mass_instantaneous) at each threshold."""
    run = Path(run)
    s = xr.open_dataset(run / "summary.nc")
    angle = np.radians(float(json.loads(s.attrs["scene"])["projectile"]["angle"]))
    p_proj = float(s.attrs["projectile_mass"]) * float(s.attrs["impact_speed"])
    times, p_out, m_out = [], [], []
    for f in sorted((run / "snapshots").glob("snap_*.nc")):
        t, m, _, _, v = snapshot_state(f)
        direction = np.zeros(v.shape[1])
        direction[0], direction[-1] = np.cos(angle), -np.sin(angle)  # incoming: downrange and down
        times.append(t)
        p_out.append([momentum_transfer(m, v, u, p_proj, direction)[0] for u in thresholds])
        m_out.append([ejecta_mass(m, v, u) for u in thresholds])
    return np.array(times), np.array(p_out), np.array(m_out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--v", type=float, nargs="+", default=[0.2, 1.0, 2.0, 5.0, 10.0], help="thresholds, m/s")
    ap.add_argument("--csv", default=None, help="also write every run's series to this CSV file")
    a = ap.parse_args(argv)
    rows = []
    for run in a.runs:
        t, p, m = series(run, a.v)
        k = int(np.argmax(p[:, 0])) if t.size else 0
        print(f"{run}: {t.size} snapshots")
        print("  t (ms)  " + "  ".join(f"P(v_z>={v:g})  M(v_z>={v:g}) kg" for v in a.v))
        for i in range(t.size):
            print(f"  {1e3 * t[i]:6.2f}  " + "  ".join(f"{p[i, j]:12.4f}  {m[i, j]:14.4g}" for j in range(len(a.v))))
            rows.append([str(run), t[i], *p[i], *m[i]])
        for j, v in enumerate(a.v):
            k = int(np.argmax(p[:, j]))
            print(f"  v >= {v:g} m/s: largest P_trans {p[k, j]:.4f} at {1e3 * t[k]:.2f} ms, last {p[-1, j]:.4f} "
                  f"({100 * (p[-1, j] - p[k, j]) / p[k, j]:+.1f} % from the largest)")
    if a.csv:
        head = ["run", "time_s"] + [f"P_trans_v{v:g}" for v in a.v] + [f"mass_kg_v{v:g}" for v in a.v]
        with open(a.csv, "w") as fh:
            fh.write(",".join(head) + "\n")
            for r in rows:
                fh.write(",".join(str(x) for x in r) + "\n")


if __name__ == "__main__":
    main()
