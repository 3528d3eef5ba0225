"""Particle snapshots as xarray Datasets (netCDF), CF-1.10 point features with units on every variable."""
import json

import numpy as np
import xarray as xr

from . import cf

#: material index -> name of an impact scene's particles (impactflow.scene.setup: TARGET = 0, PROJECTILE = 1)
IMPACT_MATERIALS = ("target", "projectile")

AXES = ("x", "y", "z")
#: the axis names of an axisymmetric (RZ) run's particles
RZ_AXES = ("r", "z")


def axis_names(dim, geometry="cartesian"):
    """Names of the position axes: x (y, z), or r, z for geometry 'rz'."""
    return RZ_AXES if geometry == "rz" else AXES[:dim]


def particles_dataset(p, P=None, extra=None, attrs=None, geometry="cartesian", time=None, materials=None,
                      title=None):
    """Dataset of the particles' state on a ``particle`` dimension.

    Variables: x (y, z) m, v_x (v_y, v_z) m s-1, rho kg m-3, e J kg-1, h m,
    m kg, P Pa when given, alpha, damage and S (Pa) when allocated, plus ``extra`` {name: (array, units, long_name)}
    (e.g. S, D, alpha). ``attrs`` values that are not numbers or strings are
    stored as JSON strings.  geometry 'rz': positions r, z and velocities v_r, v_z, m the ring's
    mass, S (r, z, theta) components, and the attribute geometry = "rz".

    CF-1.10 point features (featureType = "point"): every variable on ``particle`` names the
    positions in its ``coordinates`` attribute (in the file; xarray reads them back as coordinates),
    ``material`` has ``flag_values`` and ``flag_meanings`` (``materials``: the names of the indices
    0, 1, ...; default :data:`IMPACT_MATERIALS`).  ``time`` (s): a length-1 ``time`` dimension
    coordinate (CF time, :func:`impactflow.io.cf.time_attrs`), so that
    ``xr.open_mfdataset("snapshots/*.nc", combine="by_coords")`` (or ``combine="nested",
    concat_dim="time"``) stacks snapshots along it; the variables stay on ``particle`` alone (a
    single file reads as before).  Give ``data_vars="all"`` (or use :func:`open_snapshots`): xarray's
    coming defaults would stack only variables that have the time dimension.
    """
    dv = {}
    names = axis_names(p.dim, geometry)
    for d in range(p.dim):
        dv[names[d]] = ("particle", p.x[:, d], {"units": "m", "long_name": f"position {names[d]}"})
    for d in range(p.dim):
        dv[f"v_{names[d]}"] = ("particle", p.v[:, d], {"units": "m s-1", "long_name": f"velocity {names[d]}"})
    dv["rho"] = ("particle", p.rho, {"units": "kg m-3", "long_name": "bulk density"})
    dv["e"] = ("particle", p.e, {"units": "J kg-1", "long_name": "specific internal energy"})
    dv["h"] = ("particle", p.h, {"units": "m", "long_name": "smoothing length"})
    dv["m"] = ("particle", p.m, {"units": "kg", "long_name": "particle mass"})
    names_m = list(IMPACT_MATERIALS if materials is None else materials)
    n_flags = max(len(names_m), int(np.max(p.mat)) + 1 if len(p.mat) else 0)
    names_m += [f"material_{k}" for k in range(len(names_m), n_flags)]
    dv["material"] = ("particle", p.mat, {"long_name": "material index",
                                          "flag_values": np.arange(n_flags, dtype=np.asarray(p.mat).dtype),
                                          "flag_meanings": cf.flag_meanings(names_m)})
    if P is not None:
        dv["P"] = ("particle", np.asarray(P), {"units": "Pa", "long_name": "pressure"})
    if p.alpha is not None:
        dv["alpha"] = ("particle", p.alpha, {"units": "1", "long_name": "distention rho_s/rho"})
    if p.visc_alpha is not None:
        dv["av_alpha"] = ("particle", p.visc_alpha, {"units": "1", "long_name": "artificial viscosity alpha "
                                                                              "(the switch's, engine.viscosity)"})
    if p.D13 is not None:
        dv["damage"] = ("particle", p.D13 ** 3, {"units": "1", "long_name": "damage D"})
    if p.S is not None:
        dv["S"] = (("particle", "row", "col"), p.S, {"units": "Pa", "long_name": "deviatoric stress"})
    for name, (arr, units, long_name) in (extra or {}).items():
        arr = np.asarray(arr)
        dims = ("particle",) + tuple(f"{name}_dim{k}" for k in range(1, arr.ndim))
        dv[name] = (dims, arr, {"units": units, "long_name": long_name})
    if geometry == "rz":
        dv["m"][2]["long_name"] = "ring mass (the particle's ring around the axis)"
    coords = {}
    if time is not None:
        coords["time"] = ("time", np.array([float(time)]), cf.time_attrs())
    ds = xr.Dataset(dv, coords=coords)
    positions = " ".join(names[:p.dim])
    for name, var in ds.data_vars.items():
        if "particle" in var.dims and name not in names[:p.dim]:
            var.encoding["coordinates"] = positions
    ds.attrs.update(clean_attrs(attrs or {}))
    ds.attrs["geometry"] = geometry
    ds.attrs["featureType"] = "point"
    ds.attrs["title"] = title or "impactflow particles"
    return ds


#: xr.open_mfdataset options that stack snapshots along ``time`` whatever xarray's defaults: every
#: variable (positions included) gets the time dimension; xarray's coming defaults (data_vars=None,
#: compat="override") would otherwise take the variables without it from the first file alone
STACK_OPTIONS = dict(combine="nested", concat_dim="time", data_vars="all", coords="all", compat="no_conflicts",
                     join="exact")


def open_snapshots(source, **kwargs):
    """A run's snapshots stacked along ``time``: ``source`` a run folder, its ``snapshots`` folder or a
    list of files (sorted by name, which is time order).  ``kwargs`` go to ``xr.open_mfdataset``."""
    from pathlib import Path
    if isinstance(source, (str, Path)):
        folder = Path(source)
        if (folder / "snapshots").is_dir():
            folder = folder / "snapshots"
        paths = sorted(folder.glob("snap_*.nc"))
    else:
        paths = sorted(map(str, source))
    if not paths:
        raise FileNotFoundError(f"no snapshots (snap_*.nc) in {source}")
    return xr.open_mfdataset(paths, **{**STACK_OPTIONS, **kwargs})


def clean_attrs(attrs):
    """netCDF-safe attributes: numbers and strings as they are, the rest as JSON."""
    out = {}
    for k, v in attrs.items():
        if isinstance(v, (bool, np.bool_)):
            out[k] = int(v)
        elif isinstance(v, (int, float, str, np.integer, np.floating)):
            out[k] = v
        elif v is None:
            out[k] = "none"
        else:
            out[k] = json.dumps(v, default=str)
    return out


def write_netcdf(ds, path, encoding=None, title=None, history=None):
    """Write atomically (a temporary file in the same folder, then rename), CF-1.10 clean.

    :func:`impactflow.io.cf.apply` adds the global attributes (Conventions, title, history,
    source, references; ``title`` unless ``ds`` has one) and no coordinate gets a _FillValue.
    """
    import os
    import tempfile
    ds = cf.apply(ds, title, history)
    encoding = cf.encoding(ds, encoding)
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".nc.tmp", dir=folder)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private (0600); an output file is as readable as any other
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
