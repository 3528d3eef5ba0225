"""The oblique campaign's answer (issue 31): beta and the ejecta direction against the impact angle, per
resolution level with the ladder's error, the angle trend against point-source scaling, and the
90-degree 3-D jobs against RZ runs of the same scene at matched resolution.

    python3 analysis/oblique_table.py campaigns/oblique/campaign.nc [--rz RUN_DIR ...]

Printed, per alpha_0:

1. per angle and projectile_cppr: beta (surface normal), beta_along_impact, beta_ejecta_direction (its flag
   where it has no value), the net ejecta momentum's elevation and azimuth, the ejecta mass, the time the job
   reached, whether beta settled, and the wall time; then the ladder's extrapolation and error (campaign.nc
   <var>_extrapolated / _error / _order: with two levels the error at an assumed first order);
2. the trend against the angle theta: (beta(theta) - 1) / (beta(90) - 1) and M(theta) / M(90) per level,
   against point-source scaling on the normal velocity component U sin(theta) (Housen & Holsapple 2011's
   coupling with U -> U sin theta, as in Chapman & McKinnon 1986): beta - 1 over p_normal scales as
   sin(theta)^(3 mu - 1) and the ejected mass as sin(theta)^(3 mu), for HH2011's mu of 0.55 (rock), 0.40
   (sand / fly ash) and 0.35 (perlite / sand);
3. where beta - 1 comes from, per angle at the finest finished level (from each job's ejecta.nc): the projectile's
   own material (campaign.nc beta_projectile_ejecta: its rebound, which point-source scaling does not describe)
   and the target's ejecta slower than 100 m/s, 100-300 m/s and faster, each over the normal momentum
   M U sin(theta), and the target's slow part against 90 degrees;
4. with --rz (and --three-d): the 90-degree ladders per alpha_0, 3-D (the campaign's jobs and further 3-D runs of
   the scene) beside RZ (`impactflow run` folders of the same scene with run.dimension = 'rz'), RZ against 3-D where
   the cppr matches, and each against iSALE-2D's beta for the scene's cohesion (--peer, default
   campaigns/reference/raducan2019_isale_beta.csv: Raducan et al. 2019, 40 cells per projectile radius).
"""
import argparse
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from impactflow.diagnostics.ejecta_analysis import share_by_bins
from impactflow.diagnostics.scaling import SCALING_CLASSES

CLASSES = ("rock", "sand_fly_ash", "perlite_sand")


def _flag_name(ds, code):
    names = str(ds["beta_ejecta_direction_flag"].attrs.get("flag_meanings", "")).split()
    values = list(np.atleast_1d(ds["beta_ejecta_direction_flag"].attrs.get("flag_values", range(len(names)))))
    return names[values.index(code)] if code in values else str(code)


def table(ds):
    angles, levels = ds["angle"].values, ds["projectile_cppr"].values
    for a0 in ds["alpha0"].values:
        print(f"\n## alpha_0 = {a0:g}\n")
        print("| angle | cppr | beta | beta_along_impact | beta_ejecta_direction | elevation (deg) | azimuth (deg) "
              "| ejecta (kg) | reached (s) | settled | wall (s) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for th in angles:
            for c in levels:
                pt = ds.sel(alpha0=a0, angle=th, projectile_cppr=c)
                if str(pt["status"].values) not in ("ok", "capped"):
                    print(f"| {th:g} | {c:g} | {pt['status'].values} |")
                    continue
                flag = int(pt["beta_ejecta_direction_flag"])
                dart = f"{float(pt['beta_ejecta_direction']):.4f}" if np.isfinite(pt["beta_ejecta_direction"]) \
                    else f"- ({_flag_name(ds, flag)})"
                print(f"| {th:g} | {c:g} | {float(pt['beta']):.4f} | {float(pt['beta_along_impact']):.4f} | {dart} | "
                      f"{float(pt['ejecta_momentum_elevation']):.1f} | {float(pt['ejecta_momentum_azimuth']):.0f} | "
                      f"{float(pt['ejecta_mass']):.4g} | {float(pt['end_time']):.3f} | {int(pt['beta_settled'])} | "
                      f"{float(pt['wall_time']):.0f} |")
        print("\nThe ladder (finest level, extrapolated / error / observed order):\n")
        print("| angle | beta | beta_along_impact | beta_ejecta_direction | elevation (deg) | ejecta (kg) |")
        print("|---|---|---|---|---|---|")
        for th in angles:
            cells = []
            for var in ("beta", "beta_along_impact", "beta_ejecta_direction", "ejecta_momentum_elevation",
                        "ejecta_mass"):
                if f"{var}_error" not in ds:
                    cells.append("-")
                    continue
                pt = ds.sel(alpha0=a0, angle=th)
                ext, err, order = (float(pt[f"{var}_{k}"]) for k in ("extrapolated", "error", "order"))
                fine = float(pt[var].sel(projectile_cppr=levels.max()))
                cells.append(f"{fine:.4g} +- {err:.2g}" + (f" (ext. {ext:.4g}, order {order:.2f})"
                                                           if np.isfinite(ext) else ""))
            print(f"| {th:g} | " + " | ".join(cells) + " |")


def trend(ds):
    angles, levels = ds["angle"].values, ds["projectile_cppr"].values
    if 90.0 not in angles:
        return
    print("\n## The angle trend against point-source scaling on U sin(theta)\n")
    head = " | ".join(f"sin^(3mu-1), mu {SCALING_CLASSES[k].mu:g}" for k in CLASSES)
    print(f"| alpha_0 | angle | (beta - 1) / (beta(90) - 1), cppr {' / '.join(f'{c:g}' for c in levels)} | {head} "
          f"| M / M(90), cppr {' / '.join(f'{c:g}' for c in levels)} | "
          + " | ".join(f"sin^(3mu), mu {SCALING_CLASSES[k].mu:g}" for k in CLASSES) + " |")
    print("|---|---|---|" + "---|" * len(CLASSES) + "---|" + "---|" * len(CLASSES))
    for a0 in ds["alpha0"].values:
        for th in angles:
            if th == 90.0:
                continue
            s = math.sin(math.radians(th))
            rb, rm = [], []
            for c in levels:
                pt, ref = ds.sel(alpha0=a0, angle=th, projectile_cppr=c), ds.sel(alpha0=a0, angle=90.0, projectile_cppr=c)
                rb.append((float(pt["beta"]) - 1.0) / (float(ref["beta"]) - 1.0))
                rm.append(float(pt["ejecta_mass"]) / float(ref["ejecta_mass"]))
            sb = " | ".join(f"{s ** (3 * SCALING_CLASSES[k].mu - 1):.3f}" for k in CLASSES)
            sm = " | ".join(f"{s ** (3 * SCALING_CLASSES[k].mu):.3f}" for k in CLASSES)
            print(f"| {a0:g} | {th:g} | {' / '.join(f'{r:.3f}' for r in rb)} | {sb} | "
                  f"{' / '.join(f'{r:.3f}' for r in rm)} | {sm} |")


#: the speed bands (m/s) of `origin`: the slow ejecta that point-source scaling describes, and the near field's
BANDS = ((0.0, 100.0), (100.0, 300.0), (300.0, np.inf))


def origin(ds, folder):
    """Where beta - 1 comes from at the finest finished level, per alpha_0 and angle (section 3 of the docstring)."""
    angles, levels = ds["angle"].values, ds["projectile_cppr"].values
    print("\n## Where beta - 1 comes from (finest finished level; each part over M U sin(theta))\n")
    if "beta_projectile_ejecta" not in ds or not (Path(folder) / "jobs").is_dir():
        print(f"(skipped: needs campaign.nc's beta_projectile_ejecta and the job folders under {folder}/jobs)")
        return
    print("| alpha_0 | angle | cppr | beta - 1 | projectile's own material | target < 100 m/s | target 100-300 m/s | "
          "target > 300 m/s | target < 100 m/s / its 90-degree value |")
    print("|---|---|---|---|---|---|---|---|---|")
    for a0 in ds["alpha0"].values:
        slow90, rows = None, []
        for th in sorted(angles, reverse=True):
            done = [c for c in levels if str(ds["status"].sel(alpha0=a0, angle=th, projectile_cppr=c).values) == "ok"]
            if not done:
                continue
            c = max(done)
            pt = ds.sel(alpha0=a0, angle=th, projectile_cppr=c)
            job = Path(folder) / "jobs" / str(pt["job_id"].values)
            if not (job / "ejecta.nc").is_file() or not (job / "summary.nc").is_file():
                print(f"| {a0:g} | {th:g} | {c:g} | (no ejecta.nc or summary.nc in {job}) |")
                continue
            with xr.open_dataset(Path(folder) / "jobs" / str(pt["job_id"].values) / "ejecta.nc") as e:
                ej = e["is_ejecta"].values == 1
                mass, v_z, speed, mat = (e[k].values[ej] for k in ("mass", "v_z", "speed", "material"))
            with xr.open_dataset(Path(folder) / "jobs" / str(pt["job_id"].values) / "summary.nc",
                                 decode_times=False) as su:
                p_n = float(su.attrs["projectile_mass"]) * float(su.attrs["impact_speed"]) * math.sin(math.radians(th))
            target = mat == 0
            edges = [BANDS[0][0]] + [hi for _, hi in BANDS]
            bands = [float(b) for b in share_by_bins(speed[target], mass[target], v_z[target], p_n,
                                                     edges)["beta_minus_one"]]
            if th == 90.0:
                slow90 = bands[0]
            rows.append((th, c, float(pt["beta"]) - 1.0, float(pt["beta_projectile_ejecta"]), bands))
        for th, c, bm1, own, bands in sorted(rows):
            ratio = f"{bands[0] / slow90:.3f}" if slow90 else "-"
            print(f"| {a0:g} | {th:g} | {c:g} | {bm1:.3f} | {own:.3f} | " + " | ".join(f"{b:.3f}" for b in bands)
                  + f" | {ratio} |")


def _run_figures(run):
    """(alpha_0, cppr, final beta, target cohesion Pa) of one `impactflow run` folder."""
    with xr.open_dataset(Path(run) / "summary.nc", decode_times=False) as s:
        scene = json.loads(str(s.attrs["scene"]))
        return (float(scene["target"]["alpha0"]), float(s.attrs["projectile_cppr"]), float(s["beta"][-1]),
                float(scene["target"].get("cohesion", float("nan"))))


def _peer_beta(path, alpha0, cohesion):
    """iSALE-2D's beta (campaigns/reference/raducan2019_isale_beta.csv) at (alpha_0, cohesion Pa); NaN if absent."""
    import pandas as pd
    if path is None or not Path(path).is_file():
        return float("nan")
    ref = pd.read_csv(path, comment="#")
    row = ref[np.isclose(ref["alpha0"], alpha0) & np.isclose(ref["cohesion"], cohesion)]
    return float(row["beta"].iloc[0]) if len(row) else float("nan")


def _num(x):
    return f"{x:.4f}" if np.isfinite(x) else "-"


def _rel(x, ref):
    return f"{x / ref - 1:+.1%}" if np.isfinite(x) and np.isfinite(ref) else "-"


def against_rz(ds, rz_runs, three_d_runs=(), peer_csv=None):
    """90 degrees, per alpha_0: the 3-D ladder (the campaign's jobs and any further 3-D runs of the scene) beside the
    RZ ladder, RZ against 3-D only where the cppr matches (within 1 %), and both against iSALE-2D's beta for the
    scene's cohesion (40 cells per projectile radius, epsilon-alpha: Raducan et al. 2019)."""
    print("\n## 90 degrees: the 3-D (half domain) and RZ ladders, against each other and against iSALE-2D\n")
    ladders = {}  # alpha0 -> cppr -> {"3d": beta, "rz": beta}
    cohesion = float("nan")
    for a0 in ds["alpha0"].values:
        for c in ds["projectile_cppr"].values:
            pt = ds.sel(alpha0=a0, angle=90.0, projectile_cppr=c)
            if str(pt["status"].values) == "ok":
                ladders.setdefault(float(a0), {}).setdefault(float(c), {})["3d"] = float(pt["beta"])
    for kind, runs in (("3d", three_d_runs), ("rz", rz_runs)):
        for run in runs:
            a0, c, beta, coh = _run_figures(run)
            ladders.setdefault(a0, {}).setdefault(c, {})[kind] = beta
            cohesion = coh if np.isfinite(coh) else cohesion
    print(f"(target cohesion {cohesion:g} Pa; iSALE-2D's beta from {peer_csv})\n")
    print("| alpha_0 | cppr | beta 3-D | beta RZ | RZ / 3-D - 1 | 3-D / iSALE-2D - 1 | RZ / iSALE-2D - 1 |")
    print("|---|---|---|---|---|---|---|")
    peers = []
    for a0 in sorted(ladders):
        peer = _peer_beta(peer_csv, a0, cohesion)
        for c in sorted(ladders[a0]):
            b3, brz = ladders[a0][c].get("3d", np.nan), ladders[a0][c].get("rz", np.nan)
            print(f"| {a0:g} | {c:g} | {_num(b3)} | {_num(brz)} | {_rel(brz, b3)} | {_rel(b3, peer)} | "
                  f"{_rel(brz, peer)} |")
        peers.append(f"alpha_0 = {a0:g}: {_num(peer)}")
    print("\niSALE-2D (40 cells per projectile radius, epsilon-alpha porosity): beta " + "; ".join(peers) + ". RZ / 3-D - 1 "
          "only where both ran the same cppr; the campaign's own ladder error is in the table above.")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("campaign_nc")
    ap.add_argument("--rz", nargs="*", default=[], help="RZ run folders of the same scene")
    ap.add_argument("--three-d", nargs="*", default=[], help="further 3-D run folders of the 90-degree scene "
                    "(e.g. a finer level than the campaign's)")
    ap.add_argument("--peer", default=str(Path(__file__).resolve().parent.parent / "campaigns" / "reference"
                                          / "raducan2019_isale_beta.csv"),
                    help="iSALE-2D's betas (alpha0, cohesion, beta)")
    a = ap.parse_args()
    ds = xr.load_dataset(a.campaign_nc, decode_times=False)
    table(ds)
    trend(ds)
    origin(ds, Path(a.campaign_nc).parent)
    if a.rz or a.three_d:
        against_rz(ds, a.rz, a.three_d, a.peer)


if __name__ == "__main__":
    main()
