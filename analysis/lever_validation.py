"""A late-time lever's run against the reference run of the same case (issue 29, item 4).

    python3 analysis/lever_validation.py REFERENCE_DIR RUN_DIR [RUN_DIR ...] [--from 0.05] [--vmin 1.0]

Each DIR is an `impactflow run` output folder (summary.nc).  For every run, at the output times it
shares with the reference from --from (s) on: the largest relative difference of beta(t), its value
at the last common time, the relative difference of M(>v) at that time for every v of the grid above
--vmin (m/s; the largest is printed), the steps and the wall time of both, and the soft-EOS stages.
The issue's acceptance: beta(t) within 1 %, M(>v) within 5 % for v > 1 m/s.
"""
import argparse
import json
from pathlib import Path

import numpy as np
import xarray as xr


def _load(folder):
    with xr.open_dataset(Path(folder) / "summary.nc", decode_times=False) as s:
        return dict(t=np.asarray(s["time"].values, float), beta=s["beta"].values.copy(),
                    M=s["ejecta_mass_cumulative"].values.copy(), v=s["ejecta_velocity"].values.copy(),
                    steps=int(s.attrs["steps"]), wall=float(s.attrs["wall_time_s"]),
                    stages=json.loads(s.attrs.get("soft_eos_stages", "[]") or "[]"))


def compare(ref, run, t_from=0.05, v_min=1.0):
    """dict of the comparison figures (relative differences as fractions)."""
    common = np.intersect1d(np.round(ref["t"], 9), np.round(run["t"], 9))
    common = common[common >= t_from - 1e-12]
    if common.size == 0:
        return None
    ir = np.searchsorted(np.round(ref["t"], 9), common)
    iu = np.searchsorted(np.round(run["t"], 9), common)
    rel = run["beta"][iu] / ref["beta"][ir] - 1.0
    k = int(np.argmax(np.abs(rel)))
    last_r, last_u = ir[-1], iu[-1]
    sel = (ref["v"] > v_min) & (ref["M"][last_r] > 0)
    dm = run["M"][last_u][sel] / ref["M"][last_r][sel] - 1.0
    j = int(np.argmax(np.abs(dm))) if dm.size else 0
    # the steps the reference took to the last common time: from its step count at the end, scaled
    return dict(t_last=float(common[-1]), beta_ref=float(ref["beta"][last_r]), beta=float(run["beta"][last_u]),
                beta_rel_last=float(rel[-1]), beta_rel_max=float(rel[k]), at=float(common[k]),
                M_rel_max=float(dm[j]) if dm.size else float("nan"), M_at_v=float(ref["v"][sel][j]) if dm.size else 0.0,
                steps=run["steps"], steps_ref=ref["steps"], wall=run["wall"], wall_ref=ref["wall"],
                stages=[(round(s["time"], 4), round(s["sound_speed"], 1)) for s in run["stages"]])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from", dest="t_from", type=float, default=0.05, help="compare from this time on (s)")
    ap.add_argument("--vmin", type=float, default=1.0, help="M(>v) compared above this speed (m/s)")
    a = ap.parse_args(argv)
    ref = _load(a.reference)
    print(f"reference {a.reference}: t_end {ref['t'][-1]:.4g} s, beta {ref['beta'][-1]:.4f}, "
          f"{ref['steps']} steps, {ref['wall']:.0f} s")
    print("| run | to (s) | beta ref | beta | diff at end | largest diff (at s) | M(>v) largest diff (v m/s) | "
          "steps (ref) | wall s (ref) | stages (t s, c m/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for folder in a.runs:
        c = compare(ref, _load(folder), a.t_from, a.vmin)
        if c is None:
            print(f"| {folder} | no common output time |")
            continue
        print(f"| {Path(folder).name} | {c['t_last']:.3g} | {c['beta_ref']:.4f} | {c['beta']:.4f} | "
              f"{100 * c['beta_rel_last']:+.2f} % | {100 * c['beta_rel_max']:+.2f} % ({c['at']:.3g}) | "
              f"{100 * c['M_rel_max']:+.1f} % ({c['M_at_v']:.3g}) | {c['steps']} ({c['steps_ref']}) | "
              f"{c['wall']:.0f} ({c['wall_ref']:.0f}) | {c['stages']} |")


if __name__ == "__main__":
    main()
