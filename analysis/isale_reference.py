"""beta and M(>v) of the iSALE-2D runs of Raducan et al. (2019, Icarus 329, 282), from the authors' public ejecta
tables, the peer-code reference for campaigns/porosity_cohesion.toml (issue 29, 33).

    python3 analysis/isale_reference.py FOLDER [--impactor-mass 310] [--speed 7000] [--vmin 0.1]

FOLDER holds the tables of the GitHub repository sr516/iSALE_ejecta_data (its Porosity/Yd1e3, Yd1e4 folders),
one CSV per run, named Yd1eK-PP.csv (damaged cohesion 10^K Pa, porosity PP %), columns x, m, v_x, v_y: per tracer
the launch position (m, the crossing radius projected back along its path), the mass (kg) and the velocity
(m/s) where it crossed the plane 2a = 0.84 m above the surface (the repository's pySALEPlot/integration.py).
Printed per run: the tracer count, the ejecta mass, beta = 1 + sum m v_y / (m_imp U) over the tracers faster
than --vmin, and M(>v) at 1, 10 and 100 m/s.  The study's porosities 10-50 % are the distentions 1.1, 1.3, 1.44,
1.67 and 2.0 of impactflow's scenes (docs in shared/design/validation-isale.md).  The study used the epsilon-alpha
porosity model, 40 cells per projectile radius regridded to about 5 at late times.
"""
import argparse
import re
from pathlib import Path

import numpy as np

DISTENTION = {10: 1.1, 20: 1.3, 30: 1.44, 40: 1.67, 50: 2.0}


def table(path, impactor_mass, speed, v_min):
    """dict: cohesion (Pa), porosity (%), alpha0, tracers, ejecta mass (kg), beta, M(>1, 10, 100 m/s) kg."""
    m = re.match(r"Yd1e(\d)-(\d+)\.csv$", Path(path).name)
    d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    _, mass, vx, vy = d.T
    v = np.hypot(vx, vy)
    keep = v > v_min
    out = dict(cohesion=10.0 ** int(m.group(1)), porosity=int(m.group(2)), tracers=int(keep.sum()),
               ejecta_mass=float(mass[keep].sum()),
               beta=1.0 + float(np.sum(mass[keep] * vy[keep])) / (impactor_mass * speed))
    out["alpha0"] = DISTENTION.get(out["porosity"], float("nan"))
    for vv in (1.0, 10.0, 100.0):
        out[f"M>{vv:g}"] = float(mass[keep & (v > vv)].sum())
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder")
    ap.add_argument("--impactor-mass", type=float, default=310.0)
    ap.add_argument("--speed", type=float, default=7000.0)
    ap.add_argument("--vmin", type=float, default=0.1)
    a = ap.parse_args(argv)
    rows = []
    for p in sorted(Path(a.folder).rglob("Yd1e*-*.csv")):
        r = table(p, a.impactor_mass, a.speed, a.vmin)
        # the repository's Yd1e3 folder also holds copies of 100 kPa tables: the name, not the folder, says which
        rows.append((r["cohesion"], r["porosity"], str(p.relative_to(a.folder)), r))
    print("| cohesion (Pa) | porosity (%) | alpha_0 | file | tracers | ejecta (kg) | beta | M(>1 m/s) | M(>10 m/s) | "
          "M(>100 m/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for coh, por, name, r in sorted(rows, key=lambda t: (-t[0], t[1], t[2])):
        print(f"| {coh:g} | {por} | {r['alpha0']:g} | {name} | {r['tracers']} | {r['ejecta_mass']:.4g} | "
              f"{r['beta']:.3f} | {r['M>1']:.4g} | {r['M>10']:.4g} | {r['M>100']:.4g} |")


if __name__ == "__main__":
    main()
