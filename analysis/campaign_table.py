"""Every job of a campaign folder as a table row, finished or not: how far it got and at what cost.

    python3 analysis/campaign_table.py campaigns/porosity_cohesion [--at 0.03,0.1]

campaign.nc holds the jobs that finished (status ok); a job stopped by its wall-clock cap
(run.max_wall_s) or killed has its outputs so far in its own summary.nc, which this reads.  Per
job: the swept parameters (job.toml's header), state, end reason, the time reached (s), beta and
the ejecta mass (kg) there, beta's change over the last fifth of the run (the settling criterion,
run.beta_tolerance), beta at the times --at (s), particles, particles per projectile radius,
steps, wall time (s) and threads.
"""
import argparse
import json
from pathlib import Path

import numpy as np
import xarray as xr


def job_rows(folder, at=()):
    rows = []
    for d in sorted((Path(folder) / "jobs").iterdir()):
        summary, toml = d / "summary.nc", d / "job.toml"
        if not toml.is_file():
            continue
        params = json.loads(toml.read_text().splitlines()[0].split(":", 1)[1])
        status = json.loads((d / "status.json").read_text()) if (d / "status.json").is_file() else {}
        row = dict(**params, job=d.name, state=status.get("state", "pending"))
        if summary.is_file():
            with xr.open_dataset(summary, decode_times=False) as s:
                t = np.asarray(s["time"].values, float)
                beta = s["beta"].values
                change = s["beta_change_last_fifth"].values if "beta_change_last_fifth" in s else [np.nan]
                row.update(end_reason=s.attrs.get("end_reason", "-") if row["state"] == "ok" else
                           ("wall cap" if "max_wall_s" in status.get("reason", "") else status.get("reason", "-")[:40]),
                           t_reached=float(t[-1]), beta=float(beta[-1]), change_last_fifth=float(change[-1]),
                           ejecta_mass=float(s["ejecta_mass"].values[-1]), particles=int(s.attrs["particles"]),
                           cppr=float(s.attrs.get("projectile_cppr", np.nan)), steps=int(s.attrs["steps"]),
                           wall_s=float(s.attrs["wall_time_s"]), threads=int(s.attrs["threads"]))
                for ta in at:
                    row[f"beta({ta:g} s)"] = float(np.interp(ta, t, beta)) if ta <= t[-1] + 1e-12 else np.nan
        rows.append(row)
    return sorted(rows, key=lambda r: [(-v if k == "cohesion" else v) for k, v in r.items()
                                      if isinstance(v, (int, float)) and k != "job"][:len(params)])


def markdown(rows):
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    fmt = {"t_reached": "{:.3f}", "beta": "{:.4f}", "change_last_fifth": "{:.2%}", "ejecta_mass": "{:.4g}",
           "cppr": "{:g}", "wall_s": "{:.0f}"}
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        cells = []
        for k in keys:
            v = r.get(k, "")
            if isinstance(v, float):
                v = "-" if not np.isfinite(v) else fmt.get(k, "{:.4f}" if k.startswith("beta(") else "{:g}").format(v)
            cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="campaign folder (holds jobs/)")
    ap.add_argument("--at", default="", help="comma-separated times (s) at which to give beta too")
    a = ap.parse_args(argv)
    at = [float(x) for x in a.at.split(",") if x]
    print(markdown(job_rows(a.folder, at)))


if __name__ == "__main__":
    main()
