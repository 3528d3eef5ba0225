"""Rebuild the beta-versus-distention figure from a campaign.nc with xarray and matplotlib alone.

    python3 analysis/beta_vs_distention.py campaigns/quickstart/campaign.nc beta_vs_distention.png
"""
import itertools
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import xarray as xr  # noqa: E402


def main(nc, png):
    ds = xr.open_dataset(nc)
    others = [d for d in ds["beta"].dims if d != "alpha0"]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for values in itertools.product(*[ds[d].values for d in others]):
        sel = dict(zip(others, values))
        label = ", ".join(f"{k} = {v:g} {ds[k].attrs.get('units', '')}" for k, v in sel.items())
        err = None
        if "beta_error" in ds:
            err = ds["beta_error"].sel({k: v for k, v in sel.items() if k in ds["beta_error"].dims})
        ax.errorbar(ds["alpha0"], ds["beta"].sel(sel), yerr=err, fmt="o-", capsize=3, label=label or None)
    ax.set_xlabel("initial distention alpha_0")
    ax.set_ylabel("momentum transfer beta")
    if "beta_error" not in ds:
        ax.set_title("UNCONVERGED: one resolution, no error estimate", color="tab:red", fontsize=9)
    else:
        ax.set_title("error bars: beta_error of the finest level", fontsize=9)
    if others:
        ax.legend(fontsize=8)
    fig.savefig(png, dpi=120, bbox_inches="tight")
    print(png)


if __name__ == "__main__":
    main(*sys.argv[1:3])
