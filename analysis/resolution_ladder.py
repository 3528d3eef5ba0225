"""beta(t) of one case over a resolution ladder, and where its change with resolution comes from (issue 29, item 5).

    python3 analysis/resolution_ladder.py RUN_DIR RUN_DIR RUN_DIR [...] [--at 0.1,0.3,0.5,1.0] [--tolerance 0.01]

Each RUN_DIR is an `impactflow run` output folder of the same scene at another projectile_cppr.  Printed:

1. beta at each time of --at (s) per level (the time a level reached, if earlier), the increments between
   levels, and Richardson's extrapolation, error estimate and order (diagnostics.richardson, the three finest
   levels, spacings from the runs' own projectile spacing);
2. per level, the time beta settled by the 1 % rule (change over the last fifth <= --tolerance, beta at 0.8 t
   at least 1.01) and beta there, the steps and the wall time;
3. beta - 1 at the last common --at time split by crossing speed (m/s) and by crossing radius (m): the share
   of each band per level, so that the bands that grow with resolution show.
"""
import argparse
from pathlib import Path

import numpy as np
import xarray as xr

from impactflow.diagnostics import beta_settled, richardson

SPEED_BANDS = (0.0, 3.0, 10.0, 30.0, 100.0, 300.0, np.inf)
RADIUS_BANDS = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0, np.inf)


def _load(folder):
    folder = Path(folder)
    with xr.open_dataset(folder / "summary.nc", decode_times=False) as s:
        run = dict(name=folder.name, t=np.asarray(s["time"].values, float), beta=s["beta"].values.copy(),
                   change=s["beta_change_last_fifth"].values.copy(), cppr=float(s.attrs["projectile_cppr"]),
                   spacing=float(s.attrs["spacing"]), steps=int(s.attrs["steps"]),
                   wall=float(s.attrs["wall_time_s"]), mass=float(s.attrs["projectile_mass"]),
                   speed=float(s.attrs["impact_speed"]), particles=int(s.attrs["particles"]),
                   v_esc=float(s.attrs["escape_velocity"]),
                   in_flight=s["beta_in_flight"].values.copy() if "beta_in_flight" in s else None)
    with xr.open_dataset(folder / "ejecta.nc", decode_times=False) as e:
        names = list(e.data_vars)
        horiz = [k for k in ("r", "x") if k in names][0]
        vert = "z" if "z" in names else "y"
        run.update(ct=np.asarray(e["time"].values, float), m=e["mass"].values.copy(),
                   vz=e[f"v_{vert}"].values.copy(), cs=e["speed"].values.copy(), cr=np.abs(e[horiz].values))
    return run


def beta_at(run, t):
    """beta at the output nearest t (s) not after the last output, and the time it is at."""
    k = int(np.clip(np.searchsorted(run["t"], t * (1 - 1e-9)), 0, run["t"].size - 1))
    return float(run["beta"][k]), float(run["t"][k])


def settled_at(run, tolerance):
    """(t, beta) of the first output where the run's settling rule holds (diagnostics.beta_settled: the change over
    the last fifth, the least number of outputs, and the ejecta in flight where summary.nc has them), or (nan, nan)."""
    flight = run.get("in_flight")
    for k in range(run["t"].size):
        then = np.interp(0.8 * run["t"][k], run["t"], run["beta"])
        extra = {} if flight is None else dict(in_flight=float(flight[k]), beta_now=float(run["beta"][k]))
        if beta_settled(then, run["change"][k], tolerance, outputs=k, **extra):
            return float(run["t"][k]), float(run["beta"][k])
    return float("nan"), float("nan")


def band_shares(run, t, bands, key):
    """beta - 1 carried by crossings up to t (s) with run[key] in each band."""
    sel = (run["ct"] <= t * (1 + 1e-9)) & (run["cs"] >= run["v_esc"])
    p = run["mass"] * run["speed"]
    return [float(np.sum(run["m"][sel & (run[key] >= lo) & (run[key] < hi)] * run["vz"][sel & (run[key] >= lo)
                                                                                   & (run[key] < hi)]) / p)
            for lo, hi in zip(bands[:-1], bands[1:])]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--at", default="0.1,0.3,0.5,1.0")
    ap.add_argument("--tolerance", type=float, default=0.01)
    a = ap.parse_args(argv)
    runs = sorted((_load(r) for r in a.runs), key=lambda r: r["cppr"])
    times = [float(x) for x in a.at.split(",")]
    print("level: " + " | ".join(f"{r['name']} cppr {r['cppr']:g}, {r['particles']} particles" for r in runs))
    print("\n| t (s) | " + " | ".join(f"cppr {r['cppr']:g}" for r in runs) + " | increments | extrapolated, error, order |")
    print("|---" * (len(runs) + 3) + "|")
    for t in times:
        vals = [beta_at(r, t) for r in runs]
        b = np.array([v[0] for v in vals])
        reached = [v[1] for v in vals]
        if any(abs(tt - t) > 1e-6 * max(t, 1e-12) for tt in reached):
            cells = [f"{v:.4f} (at {tt:g})" for v, tt in zip(b, reached)]
        else:
            cells = [f"{v:.4f}" for v in b]
        ext, err, order = richardson([r["spacing"] for r in runs], b)
        inc = ", ".join(f"{d:+.4f}" for d in np.diff(b))
        print(f"| {t:g} | " + " | ".join(cells) + f" | {inc} | {ext:.4f}, {err:.4f}, {order:.2f} |")
    print("\n| level | settled at (s) | beta there | steps | wall (s) |\n|---|---|---|---|---|")
    for r in runs:
        ts, bs = settled_at(r, a.tolerance)
        print(f"| cppr {r['cppr']:g} | {ts:g} | {bs:.4f} | {r['steps']} | {r['wall']:.0f} |")
    t_last = min(min(times), min(float(r["t"][-1]) for r in runs))
    t_last = max([t for t in times if all(float(r["t"][-1]) >= t * (1 - 1e-9) for r in runs)] or [t_last])
    for key, bands, unit in (("cs", SPEED_BANDS, "m/s"), ("cr", RADIUS_BANDS, "m")):
        label = "crossing speed" if key == "cs" else "crossing radius"
        print(f"\nbeta - 1 at t = {t_last:g} s by {label} ({unit}):\n| band | "
              + " | ".join(f"cppr {r['cppr']:g}" for r in runs) + " |\n" + "|---" * (len(runs) + 1) + "|")
        shares = [band_shares(r, t_last, bands, key) for r in runs]
        for k, (lo, hi) in enumerate(zip(bands[:-1], bands[1:])):
            print(f"| {lo:g}-{hi:g} | " + " | ".join(f"{s[k]:.3f}" for s in shares) + " |")
        print("| all | " + " | ".join(f"{sum(s):.3f}" for s in shares) + " |")


if __name__ == "__main__":
    main()
