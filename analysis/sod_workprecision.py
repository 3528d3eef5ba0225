"""Sod work-precision side by side: impactflow's ladder and PySPH 1.0b2's `mpm` scheme, one run.

    python3 analysis/sod_workprecision.py [--pysph-script ../shared/bench/pysph_sod_workprecision.sh]
                                          [--levels 200,400,800,1600,3200] [--nls "160 320 640 1280 2560 5120"]

Runs PySPH's script (SCHEMES=mpm, serial; it needs its virtual environment and `sodshock`, see
the script's header), then `impactflow verify sod --convergence` at 2 threads and at 1 thread,
and prints one table: L1(rho) against wall time for each, the fitted orders, and each code's
L1 at 1, 3 and 10 s (log-log interpolation; '(extrap)' beyond a ladder's ends), with the ratio
impactflow / PySPH.  Both errors are volume-weighted L1 of rho against the exact Riemann
solution at t = 0.2 over the same window, the inner 80 % of the tube (impactflow's l1_rho_inner); wall times are the time-stepping loops only.
Run it on a quiet machine: both codes' wall times go into the comparison.
"""
import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DEFAULT_SCRIPT = HERE.parent.parent / "shared" / "bench" / "pysph_sod_workprecision.sh"
WALLS = (1.0, 3.0, 10.0)


def at_wall(walls, errors, target):
    """L1 at wall time `target` (s) by log-log interpolation; (value, extrapolated?)."""
    order = np.argsort(walls)
    lw, le = np.log(np.asarray(walls)[order]), np.log(np.asarray(errors)[order])
    x = np.log(target)
    if lw[0] <= x <= lw[-1]:
        return float(np.exp(np.interp(x, lw, le))), False
    j = (0, 1) if x < lw[0] else (-2, -1)
    slope = (le[j[1]] - le[j[0]]) / (lw[j[1]] - lw[j[0]])
    return float(np.exp(le[j[0]] + slope * (x - lw[j[0]]))), True


def pysph(script, nls):
    env = dict(os.environ, SCHEMES="mpm", NLS=nls, OMP_NL="0")
    out = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True)
    sys.stdout.write(out.stdout)
    if out.returncode != 0:
        sys.stderr.write(out.stderr)
        raise SystemExit(f"PySPH script failed (rc {out.returncode})")
    rows = []
    for line in out.stdout.splitlines():
        m = re.match(r"pysph_sod scheme=mpm particles=(\d+) steps=(\d+) wall_s=(\S+) l1_rho=(\S+) threads=1", line)
        if m:
            rows.append((int(m[1]), float(m[3]), float(m[4])))
    return rows


def impactflow_ladder(levels, threads):
    code = ("import sys; from impactflow.verification.convergence import run_ladder; "
            f"ds = run_ladder('sod', {levels!r}, echo=lambda s: None); "
            "[print('impactflow_sod particles=%d wall_s=%.4g l1_rho=%.4g' % (n, w, e)) for n, w, e in "
            "zip(ds['particles'].values, ds['wall_time'].values, ds['l1_rho_inner'].values)]")
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if out.returncode != 0:
        sys.stderr.write(out.stderr)
        raise SystemExit("impactflow ladder failed")
    rows = []
    for line in out.stdout.splitlines():
        m = re.match(r"impactflow_sod particles=(\d+) wall_s=(\S+) l1_rho=(\S+)", line)
        if m:
            rows.append((int(m[1]), float(m[2]), float(m[3])))
            print(f"{line} threads={threads}")
    return rows


def order(rows):
    n = np.array([r[0] for r in rows], float)
    e = np.array([r[2] for r in rows])
    return -np.polyfit(np.log(n), np.log(e), 1)[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pysph-script", default=str(DEFAULT_SCRIPT))
    ap.add_argument("--levels", default="200,400,800,1600,3200")
    ap.add_argument("--nls", default="160 320 640 1280 2560 5120")
    args = ap.parse_args()
    levels = [int(v) for v in args.levels.split(",")]
    ours = {t: impactflow_ladder(levels, t) for t in (2, 1)}
    peer = pysph(args.pysph_script, args.nls)
    print("\n| code | threads | particles | wall (s) | L1(rho) |\n|---|---|---|---|---|")
    for name, rows, t in [("impactflow", ours[2], 2), ("impactflow", ours[1], 1), ("PySPH mpm", peer, 1)]:
        for n, w, e in rows:
            print(f"| {name} | {t} | {n} | {w:.3g} | {e:.4g} |")
    print(f"\norders (fit over all levels): impactflow {order(ours[2]):.2f}, PySPH mpm {order(peer):.2f}")
    print("\n| wall (s) | PySPH mpm L1 | impactflow 1 thread | ratio | impactflow 2 threads | ratio |\n"
          "|---|---|---|---|---|---|")
    for wt in WALLS:
        pe, px = at_wall([r[1] for r in peer], [r[2] for r in peer], wt)
        cells = [f"{wt:g}", f"{pe:.3g}{' (extrap)' if px else ''}"]
        for t in (1, 2):
            oe, ox = at_wall([r[1] for r in ours[t]], [r[2] for r in ours[t]], wt)
            cells += [f"{oe:.3g}{' (extrap)' if ox else ''}", f"{oe / pe:.2f}"]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
