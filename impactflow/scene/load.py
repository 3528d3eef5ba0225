"""Load a scene: read the TOML, merge defaults and ``--set`` overrides, check every
key against the schema and the semantics (materials, sizes, particle counts)
before any compute.  Errors are :class:`~impactflow.scene.schema.SceneError`."""
from __future__ import annotations

import copy
import math
import os
from pathlib import Path

from .grading import crater_zone
from .schema import (
    MAX_IMPACT_SPEED,
    SCHEMA,
    STRAIN_KEYS,
    SceneError,
    _check,
    _merge,
    _projectile_radius,
    defaults,
    parse_overrides,
    read_toml,
    target_extent,
    target_volume,
)


def load_scene(source, overrides=(), where=None, base_dir=None):
    """Resolved, validated scene dict from a TOML file path or a dict of its tables.

    overrides: '--set' strings or a nested dict.  Relative file names (a
    crush-curve CSV) resolve against the scene file's folder, or ``base_dir``
    for a dict (default: the working directory).  Raises SceneError.
    """
    if isinstance(source, (str, Path)):
        path = Path(source)
        where = where or str(path)
        data = read_toml(path, where)
        base_dir = path.parent
    else:
        data = copy.deepcopy(dict(source))
        where = where or "scene"
        base_dir = Path(base_dir) if base_dir is not None else Path(".")
    scene = defaults()
    _merge(where, data, scene)
    ov = overrides if isinstance(overrides, dict) else parse_overrides(overrides)
    _merge(f"{where} (--set)", ov, scene)
    for table, keys in SCHEMA.items():
        for name, key in keys.items():
            _check(where, f"{table}.{name}", key, scene[table][name])
    _validate_semantics(where, scene, base_dir)
    for table, name in OMITTED_WHEN_UNSET:
        if scene[table][name] is None:
            del scene[table][name]
    return scene


#: keys left out of the resolved scene when not set, so that a scene that does not use them resolves to
#: the same dict as before they existed (job ids, campaign identities and restart files stay valid)
OMITTED_WHEN_UNSET = (("resolution", "max_memory_gb"), ("physics", "neighbour_skin"),
                      ("run", "remove_crossed_ejecta"), ("resolution", "coarsen_at"),
                      ("resolution", "coarsen_to_cppr"), ("resolution", "crater_zone_cppr"),
                      ("resolution", "crater_zone_radius"), ("run", "symmetry")) + tuple(
    (table, key) for table in ("target", "projectile") for key in STRAIN_KEYS)


#: outputs per run at most (run.end_time / run.output_every): each writes the summary and a restart file
MAX_OUTPUTS = 100_000
#: graded zones with more shells than this are refused before their spacings are listed
MAX_SHELLS = 10_000_000


def _count(length, spacing, dim):
    """(length / spacing) ** dim as products: inf (not OverflowError or ZeroDivisionError) when out of range."""
    q = length / spacing if spacing > 0 else math.inf
    n = 1.0
    for _ in range(dim):
        n *= q
    return n


def _in_volume(volume, spacing, dim):
    """volume / spacing ** dim: lattice points of a spacing in a volume (m^dim), inf when out of range."""
    return volume * _count(1.0, spacing, dim)


def _graded_count(dim, R, s_fine, r_core, ratio, coarse, max_particles, zone=None):
    """count_estimate of a graded target, or inf where the zone is too large to list: its core alone
    above max_particles, or more shells than max_particles (each holds at least one particle) or MAX_SHELLS
    (the spacings grow by ``ratio`` per shell, to ``coarse`` or the boundary)."""
    core = _count(r_core, s_fine, dim) * (2.1 if dim == 3 else 1.6)
    if not core <= max_particles:
        return core
    L = R - r_core
    s_max = coarse if coarse > 0 else math.inf
    growing = math.log1p(L * (ratio - 1.0) / s_fine) / math.log(ratio)  # shells until the boundary
    if s_max < math.inf:
        growing = min(growing, math.log(s_max / s_fine) / math.log(ratio) + 1.0) + L / s_max
    if zone is not None:
        growing += zone[1] / zone[0]
    if not growing <= min(max_particles, MAX_SHELLS):
        return math.inf
    import numpy as np

    from .grading import count_estimate
    with np.errstate(all="ignore"):
        n = count_estimate(dim, R, s_fine, r_core, ratio, s_max, zone)
    return n if math.isfinite(n) else math.inf


def _check_rz(where, s):
    """The axisymmetric geometry's own limits: normal incidence on the axis, an axisymmetric target."""
    t, pr = s["target"], s["projectile"]
    if pr["angle"] != 90.0:
        raise SceneError(f"{where}: projectile.angle = {pr['angle']:g} deg: run.dimension = 'rz' is axisymmetric "
                         f"and allows only normal incidence, 90; use dimension 3 for oblique impacts")
    if any(c != 0.0 for c in pr["impact_point"]):
        raise SceneError(f"{where}: projectile.impact_point = {pr['impact_point']}: run.dimension = 'rz' needs "
                         f"the impact point on the axis, [0]")
    pr["impact_point"] = [0.0]
    if t["shape"] not in ("half-sphere", "sphere"):
        raise SceneError(f"{where}: target.shape = {t['shape']!r} is not axisymmetric; run.dimension = 'rz' "
                         f"allows 'half-sphere' or 'sphere'")
    if s["physics"]["artificial_stress"] > 0:
        raise SceneError(f"{where}: physics.artificial_stress is not available with run.dimension = 'rz'")
    # run.allow_unvalidated_rz (sessions 6-8: RZ impacts were refused without it) is still accepted and no
    # longer needed: docs/rz.md, "Validation", gives what RZ impacts were checked against



#: target shapes symmetric about the plane y = 0: every shape of the schema is centred on x = y = 0
#: (scene.setup.target_positions, scene.grading), so only the lattice can break the symmetry
MIRROR_Y_SHAPES = ("half-sphere", "sphere", "box")


def mirror_y_obstacles(s):
    """Why a scene is not symmetric about y = 0: a list of (dotted key, value, reason), empty where run.symmetry =
    'mirror_y' applies (dimension 3, the impact point at y = 0, a target symmetric about y = 0 on a cubic lattice;
    the impact direction (cos theta, 0, -sin theta) lies in the x-z plane by construction)."""
    run, pr, t, res = s["run"], s["projectile"], s["target"], s["resolution"]
    out = []
    if run["dimension"] != 3:
        out.append(("run.dimension", run["dimension"], "dimension 3 (rz is axisymmetric already, 2 is the x-z "
                                                       "plane-strain section: neither has a y axis to mirror)"))
        return out
    if len(pr["impact_point"]) > 1 and pr["impact_point"][1] != 0.0:
        out.append(("projectile.impact_point", pr["impact_point"], "the impact point on the mirror plane, y = 0"))
    if t["shape"] not in MIRROR_Y_SHAPES:
        out.append(("target.shape", t["shape"], "a target symmetric about y = 0 (" + ", ".join(MIRROR_Y_SHAPES) + ")"))
    if res["single_particle_projectile"]:
        out.append(("resolution.single_particle_projectile", True, "a resolved projectile (a one-particle "
                                                                  "projectile sits on y = 0)"))
    if res["lattice"] != "cubic":
        out.append(("resolution.lattice", res["lattice"], "a target symmetric about y = 0: the hcp lattice's "
                                                          "stacking is not mirror symmetric in y; use 'cubic'"))
    return out


def _resolve_symmetry(where, s):
    """run.symmetry: unset becomes 'mirror_y' where it applies (`mirror_y_obstacles`), else stays unset (the
    whole body, 'none'); 'mirror_y' asked for where it does not apply is a SceneError naming the key."""
    run = s["run"]
    why = mirror_y_obstacles(s)
    if run["symmetry"] is None:
        if not why:
            run["symmetry"] = "mirror_y"
        return
    if run["symmetry"] == "mirror_y" and why:
        key, value, reason = why[0]
        raise SceneError(f"{where}: run.symmetry = 'mirror_y' (allowed: none, mirror_y) needs {reason}; got "
                         f"{key} = {value!r}. Set run.symmetry = 'none' to simulate the whole body")


#: the P-alpha keys of the target (their defaults: what "not given" reads as)
P_ALPHA_KEYS = {"crush_curve": "preset", "P_e": None, "P_s": None, "P_t": None, "alpha_t": None, "n1": None,
                "n2": None, "distention_law": "alpha_rho"}


def _check_porosity_model(where, table, body, model):
    """The porosity model's keys (``model``: the table's effective one): epsilon-alpha values only with
    'epsilon_alpha', P-alpha keys only with 'p_alpha', and the bounds that depend on alpha0 or on each other."""
    strain_given = [k for k in STRAIN_KEYS if k != "porosity_model" and body.get(k) is not None]
    if model == "p_alpha" and strain_given:
        raise SceneError(f"{where}: {table}.{strain_given[0]} = {body[strain_given[0]]!r} is an epsilon-alpha "
                         f"parameter, but the {table}'s porosity model is 'p_alpha'; set {table}.porosity_model = "
                         f"'epsilon_alpha' or remove {', '.join(f'{table}.{k}' for k in strain_given)}")
    if model == "epsilon_alpha":
        p_given = [k for k, d in P_ALPHA_KEYS.items() if k in body and body[k] != d]
        if p_given:
            raise SceneError(f"{where}: {table}.{p_given[0]} = {body[p_given[0]]!r} is a P-alpha (crush-curve) "
                             f"key, but {table}.porosity_model is 'epsilon_alpha'; remove it, or set "
                             f"{table}.porosity_model = 'p_alpha'")
        alpha0 = body.get("alpha0") or 1.0
        if body.get("kappa") is not None and body["kappa"] > 1.0:
            raise SceneError(f"{where}: {table}.kappa = {body['kappa']!r} must be in (0, 1]: the fraction of the "
                             f"volumetric strain that closes pores (above 1 the matrix would expand as it compacts)")
        if body.get("chi") is not None and body["chi"] > 1.0:
            raise SceneError(f"{where}: {table}.chi = {body['chi']!r} must be in (0, 1]: the porous sound speed "
                             f"over the matrix's (above 1 the pores would open in compression)")
        if body.get("alpha_x") is not None and alpha0 > 1.0 and not body["alpha_x"] <= alpha0:
            raise SceneError(f"{where}: {table}.alpha_x = {body['alpha_x']!r} must be in [1, {table}.alpha0] = "
                             f"[1, {alpha0:g}]")


def _validate_semantics(where, s, base_dir):
    from .. import materials as mats
    t, pr, res, run = s["target"], s["projectile"], s["resolution"], s["run"]
    for table in ("target", "projectile"):
        try:
            mats.get(s[table]["material"])
        except mats.MaterialError as exc:
            raise SceneError(f"{where}: {table}.material: {exc}") from None
    dim = run["dimension"]
    if dim == "rz":
        _check_rz(where, s)
        dim = 2
    if pr["velocity"] > MAX_IMPACT_SPEED:
        raise SceneError(f"{where}: projectile.velocity = {pr['velocity']:g} m/s is above what the equations of "
                         f"state cover (Tillotson's vapour branch is calibrated to a few 10 km/s; the limit is "
                         f"{MAX_IMPACT_SPEED:g} m/s)")
    if (pr["mass"] is None) == (pr["radius"] is None):
        raise SceneError(f"{where}: projectile: give exactly one of projectile.mass (kg) or projectile.radius (m)")
    if len(pr["impact_point"]) != dim - 1:
        raise SceneError(f"{where}: projectile.impact_point needs {dim - 1} value(s) for dimension {dim} "
                         f"(got {pr['impact_point']})")
    if t["shape"] == "box" and (len(t["size"]) != dim or min(t["size"]) <= 0):
        raise SceneError(f"{where}: target.size needs {dim} positive lengths for dimension {dim} (got {t['size']})")
    if t["shape"] == "box":
        half = [0.5 * L for L in t["size"][:-1]]
    else:
        half = [t["radius"]] * (dim - 1)
    if t["shape"] != "sphere" and any(abs(c) >= hw for c, hw in zip(pr["impact_point"], half)):
        raise SceneError(f"{where}: projectile.impact_point = {pr['impact_point']} is off the target's top "
                         f"surface (|x| < {half[0]:g} m)")
    if pr["start_height"] is not None:
        r_p = _projectile_radius(pr, mats)
        if pr["start_height"] <= r_p:
            raise SceneError(f"{where}: projectile.start_height = {pr['start_height']} m: the projectile "
                             f"(radius {r_p:.4g} m) would start inside the target; it must exceed the radius")
    if t["boundary"] == "absorbing" and t["shape"] == "sphere":
        raise SceneError(f"{where}: target.boundary = 'absorbing' needs a half-sphere or box target (a sphere's "
                         f"whole surface is free and holds the impact point); use 'free'")
    if res["grading_ratio"] <= 1.0:
        raise SceneError(f"{where}: resolution.grading_ratio = {res['grading_ratio']:g} must be > 1 (the spacing "
                         f"ratio between neighbouring shells of the graded zone)")
    size = target_extent(t, dim)
    r_p_eff = _projectile_radius(pr, mats)
    if run["ejecta_height"] is not None and run["ejecta_height"] > size:
        raise SceneError(f"{where}: run.ejecta_height = {run['ejecta_height']:g} m is above the target's size "
                         f"({size:g} m); it must be in (0, {size:g}] m above the surface")
    if 0 < res["projectile_cppr"] < 1:
        raise SceneError(f"{where}: resolution.projectile_cppr = {res['projectile_cppr']:g} must be >= 1 particle "
                         f"per projectile radius (or 0 for the uniform spacing / target_particles set-up)")
    if res["projectile_cppr"] > 0 and s["physics"]["artificial_stress"] > 0 and t["shape"] == "half-sphere":
        raise SceneError(f"{where}: physics.artificial_stress needs one particle spacing, but "
                         f"resolution.projectile_cppr grades the target; use a uniform set-up (projectile_cppr = 0)")
    if res["projectile_cppr"] > 0:
        dxf = r_p_eff / res["projectile_cppr"]
        if t["shape"] == "half-sphere":
            r_core = res["fine_radius"] * r_p_eff
            if r_core >= t["radius"]:
                raise SceneError(f"{where}: resolution.fine_radius = {res['fine_radius']:g} projectile radii "
                                 f"({r_core:.4g} m) is beyond the target (radius {t['radius']:g} m); it must be "
                                 f"below {t['radius'] / r_p_eff:.4g}")
            off = math.hypot(*pr["impact_point"]) if pr["impact_point"] else 0.0
            if off + r_p_eff > r_core:
                raise SceneError(f"{where}: projectile.impact_point = {pr['impact_point']} m: the projectile must "
                                 f"land inside the fine zone (resolution.fine_radius = {res['fine_radius']:g} "
                                 f"projectile radii = {r_core:.4g} m around the target's centre)")
            if 0 < res["coarse_spacing"] < dxf:
                raise SceneError(f"{where}: resolution.coarse_spacing = {res['coarse_spacing']:.4g} m is below the "
                                 f"fine spacing ({dxf:.4g} m = projectile radius / projectile_cppr); the graded "
                                 f"zone's largest spacing must be at least its finest, or 0 (grow to the boundary)")
            _check_crater_zone(where, res, r_p_eff, t["radius"])
            n_est = _graded_count(dim, t["radius"], dxf, r_core, res["grading_ratio"], res["coarse_spacing"],
                                  res["max_particles"], crater_zone(res, r_p_eff))
        else:
            n_est = _in_volume(target_volume(t, dim), dxf, dim)
        n_est += _count(res["projectile_cppr"], 1.0, dim) * (4.19 if dim == 3 else 3.14)
        if res["spacing"] > 0 and not _in_volume(target_volume(t, dim), res["spacing"], dim) <= res["max_particles"]:
            # projectile_cppr sets the spacing and resolution.spacing is ignored: silently running at the
            # graded resolution would hide that the spacing asked for cannot run at all
            raise SceneError(f"{where}: resolution.spacing = {res['spacing']:.4g} m would need about "
                             f"{_in_volume(target_volume(t, dim), res['spacing'], dim):.3g} target particles, more than "
                             f"resolution.max_particles = {res['max_particles']}; and it is ignored here: "
                             f"resolution.projectile_cppr = {res['projectile_cppr']:g} sets the spacing "
                             f"({dxf:.4g} m near the impact point). Remove resolution.spacing, or set "
                             f"projectile_cppr = 0 and a feasible spacing")
        if not n_est <= res["max_particles"]:  # nan too
            raise SceneError(f"{where}: resolution.projectile_cppr = {res['projectile_cppr']:g} would need about "
                             f"{n_est:.3g} particles, more than resolution.max_particles = "
                             f"{res['max_particles']}; lower projectile_cppr or fine_radius, or raise "
                             f"grading_ratio or max_particles")
    else:
        dx = res["spacing"] if res["spacing"] > 0 else (target_volume(t, dim) / res["target_particles"]) ** (1 / dim)
        if not _in_volume(target_volume(t, dim), dx, dim) <= res["max_particles"]:
            raise SceneError(f"{where}: resolution.spacing = {dx:.4g} m would need about "
                             f"{_in_volume(target_volume(t, dim), dx, dim):.3g} target particles, more than "
                             f"resolution.max_particles = {res['max_particles']}")
        dxp = res["projectile_spacing"] if res["projectile_spacing"] > 0 else dx
        n_p = _count(r_p_eff, dxp, dim) * (4.19 if dim == 3 else 3.14)
        if not n_p <= res["max_particles"]:
            raise SceneError(f"{where}: resolution.projectile_spacing = {dxp:.4g} m would need about {n_p:.3g} "
                             f"projectile particles (radius {r_p_eff:.4g} m), more than resolution.max_particles = "
                             f"{res['max_particles']}")
        from .setup import projectile_positions
        if (dxp > 0.5 * r_p_eff and not res["single_particle_projectile"]
                and projectile_positions(res["lattice"], dim, dxp, r_p_eff).shape[0] == 1):
            raise SceneError(f"{where}: the projectile (radius {r_p_eff:.4g} m) is smaller than its spacing "
                             f"({dxp:.4g} m): it would be a single particle. Set resolution.projectile_cppr "
                             f"(particles per projectile radius) to resolve it, or "
                             f"resolution.single_particle_projectile = true to accept one particle")
    if run["output_every"] > run["end_time"]:
        raise SceneError(f"{where}: run.end_time = {run['end_time']} s is shorter than the first output "
                         f"(run.output_every = {run['output_every']} s)")
    if not run["end_time"] / run["output_every"] <= MAX_OUTPUTS:
        raise SceneError(f"{where}: run.output_every = {run['output_every']:g} s gives "
                         f"{run['end_time'] / run['output_every']:.3g} outputs up to run.end_time = "
                         f"{run['end_time']:g} s; at most {MAX_OUTPUTS} (each writes the diagnostics and a restart file)")
    cc = t["crush_curve"]
    if cc not in ("preset", "quadratic", "steep"):
        path = Path(cc) if Path(cc).is_absolute() else base_dir / cc
        if not path.is_file():
            raise SceneError(f"{where}: target.crush_curve = {cc!r}: not 'preset', 'quadratic', 'steep' "
                             f"nor an existing CSV file")
        t["crush_curve"] = str(path)
    _check_strength_model(where, t)
    from .setup import projectile_porosity_model
    _check_porosity_model(where, "target", t, t.get("porosity_model") or "p_alpha")
    _check_porosity_model(where, "projectile", pr, projectile_porosity_model(s))
    if (run.get("gravity") or 0.0) > 0.0:
        if t["shape"] == "sphere":
            raise SceneError(f"{where}: run.gravity = {run['gravity']:g} m/s^2 with target.shape = 'sphere': uniform "
                             f"gravity along -z is for half-space targets (half-sphere, box); a sphere's own gravity "
                             f"is radial")
        if t["boundary"] == "free":
            raise SceneError(f"{where}: run.gravity = {run['gravity']:g} m/s^2 with target.boundary = 'free': nothing "
                             f"would hold the target's weight; use target.boundary = 'absorbing'")
    # materials (porous variant and crush curve) are built here so that every
    # material error is raised before compute
    from .setup import scene_materials
    try:
        target, projectile = scene_materials(s)
    except (mats.MaterialError, ValueError) as exc:
        raise SceneError(f"{where}: target: {exc}") from None
    _check_soft_eos(where, s, target, projectile)
    _check_coarsening(where, s)
    _resolve_symmetry(where, s)


def _check_crater_zone(where, res, r_p, R):
    """The crater zone (resolution.crater_zone_cppr, crater_zone_radius): both or neither, coarser than the
    fine zone, beyond it and inside the target."""
    c, r = res["crater_zone_cppr"], res["crater_zone_radius"]
    if (c is None) != (r is None):
        given, missing = ("crater_zone_cppr", "crater_zone_radius") if r is None else ("crater_zone_radius",
                                                                                       "crater_zone_cppr")
        raise SceneError(f"{where}: resolution.{given} is given without resolution.{missing}: the crater zone "
                         f"needs both")
    if c is None:
        return
    if not c <= res["projectile_cppr"]:
        raise SceneError(f"{where}: resolution.crater_zone_cppr = {c:g} must be at most projectile_cppr = "
                         f"{res['projectile_cppr']:g} (the crater zone is not finer than the fine zone)")
    if not res["fine_radius"] < r < R / r_p:
        raise SceneError(f"{where}: resolution.crater_zone_radius = {r:g} projectile radii must lie between "
                         f"fine_radius = {res['fine_radius']:g} and the target's radius ({R / r_p:.4g} projectile "
                         f"radii)")


def _contact_time(pr):
    """When the projectile reaches the surface (s): 0 unless projectile.start_height is given."""
    if pr["start_height"] is None:
        return 0.0
    from .. import materials as mats
    r_p = _projectile_radius(pr, mats)  # a porous projectile (projectile.alpha0): its bulk density
    return max(0.0, (pr["start_height"] - r_p) / (pr["velocity"] * math.sin(math.radians(pr["angle"]))))


def coarsen_factor(res):
    """The coarsening's factor (new cell over the finest spacing: 1, 2, 4 or 8) of resolution.coarsen_at and
    coarsen_to_cppr (default projectile_cppr / 2), or None without coarsen_at."""
    if res.get("coarsen_at") is None:
        return None
    to = res.get("coarsen_to_cppr")
    if to is None:
        return 2
    ratio = res["projectile_cppr"] / to
    return int(round(ratio)) if abs(ratio - round(ratio)) < 1e-3 * ratio else ratio


def _check_after_contact(where, dotted, t, pr, why):
    """A late-stage time ``t`` (s) of key ``dotted`` must come after the projectile (table ``pr``) touches."""
    t_contact = _contact_time(pr)
    if not t > t_contact:
        raise SceneError(f"{where}: {dotted} = {t:g} s is not after the impact (contact at t = {t_contact:.4g} s): "
                         f"{why}")


def _check_coarsening(where, s):
    """The coarsening lever (engine.coarsen): a time after the impact and before the end, a graded or
    projectile-resolved set-up, and a resolution after it that the lattice's cells give."""
    from ..engine.coarsen import FACTORS
    res, run = s["resolution"], s["run"]
    at, to = res["coarsen_at"], res["coarsen_to_cppr"]
    if at is None:
        if to is not None:
            raise SceneError(f"{where}: resolution.coarsen_to_cppr = {to:g} is given without resolution.coarsen_at "
                             f"(the time of the coarsening)")
        return
    if not res["projectile_cppr"] > 0:
        raise SceneError(f"{where}: resolution.coarsen_at needs resolution.projectile_cppr > 0 (the coarsening merges "
                         f"the cells of the lattice that the projectile's resolution sets)")
    factor = coarsen_factor(res)
    if factor != 1 and factor not in FACTORS:
        raise SceneError(f"{where}: resolution.coarsen_to_cppr = {to:g}: projectile_cppr / coarsen_to_cppr = "
                         f"{res['projectile_cppr']:g} / {to:g} must be 1, " + ", ".join(map(str, FACTORS))
                         + "; allowed values here: " + ", ".join(f"{res['projectile_cppr'] / k:g}" for k in (1,) + FACTORS))
    _check_after_contact(where, "resolution.coarsen_at", at, s["projectile"], "the coarsening is for the late stage")
    if not at < run["end_time"]:
        raise SceneError(f"{where}: resolution.coarsen_at = {at:g} s is not before run.end_time = "
                         f"{run['end_time']:g} s")


def _check_soft_eos(where, s, target, projectile):
    """The late stage's soft EOS (engine.late_stage): after the impact, a solid EOS for every material,
    and a lowest sound speed that the admissibility rule allows for the target's strength at zero
    pressure, c >= 10 sqrt(Y(0)/rho) (rho its bulk density).  The projectile is left to the run-time
    rule (its actual stresses): melted and hot late in the run, its cold yield strength says nothing."""
    from ..engine.late_stage import DEFAULT_SOUND_SPEED, FACTOR
    ph, pr = s["physics"], s["projectile"]
    start, c = ph["soft_eos_start"], ph["soft_eos_sound_speed"]
    if start is None:
        if ph.get("courant_viscosity") == "effective_late":
            raise SceneError(f"{where}: physics.courant_viscosity = 'effective_late' lowers the Courant criterion's "
                             f"viscosity from the late stage's first soft-EOS stage on, and this scene has none: "
                             f"set physics.soft_eos_start, or use 'maximal' or 'effective'")
        if c is not None:
            raise SceneError(f"{where}: physics.soft_eos_sound_speed = {c:g} m/s is given without "
                             f"physics.soft_eos_start (the time from which the soft EOS may start)")
        return
    c = DEFAULT_SOUND_SPEED if c is None else c
    for table, mat in (("target", target), ("projectile", projectile)):
        if mat.eos not in ("tillotson", "murnaghan"):
            raise SceneError(f"{where}: physics.soft_eos_start: the soft EOS replaces a solid EOS with a reference "
                             f"density (tillotson, murnaghan); {table}.material {mat.name!r} has {mat.eos!r}")
    _check_after_contact(where, "physics.soft_eos_start", start, pr,
                         "the soft EOS is for the late stage, after the shock has decayed")
    y0 = 0.0
    if getattr(target, "has_strength", False):
        if getattr(target, "strength_model", "von_mises") == "collins":
            y0 = max(float(target.intact_cohesion), float(target.cohesion))
        else:
            y0 = float(target.yield_stress)
    alpha0 = s["target"]["alpha0"] or 1.0
    c_min = FACTOR * math.sqrt(y0 / (target.rho0 / alpha0))
    if c < c_min:
        raise SceneError(f"{where}: physics.soft_eos_sound_speed = {c:g} m/s is too low for the target: the soft EOS "
                         f"needs c >= {FACTOR:g} x sqrt(Y/rho) = {c_min:.4g} m/s (Y = {y0:.4g} Pa, its strength at "
                         f"zero pressure, rho = {target.rho0 / alpha0:.4g} kg/m^3), so that elastic strains stay "
                         f"below 1 %")


def _check_strength_model(where, t):
    """The target's yield-model keys: Collins parameters need strength_model 'collins' (given or the
    material's), none of them with strength = false, Y_M > Y_0 and Y_d0 <= Y_M."""
    from .. import materials as mats
    given = [k for k in mats.COLLINS_FIELDS if t[k] is not None]
    try:
        own = mats.get(t["material"]).strength_model
    except mats.MaterialError:
        return  # the material check names it
    model = t["strength_model"] or own
    if not t["strength"] and (given or t["strength_model"]):
        keys = ", ".join(f"target.{k}" for k in given + (["strength_model"] if t["strength_model"] else []))
        raise SceneError(f"{where}: {keys} given with target.strength = false (a strengthless target)")
    if given and model != "collins":
        raise SceneError(f"{where}: target.{given[0]} is a parameter of the Collins strength model; set "
                         f"target.strength_model = 'collins' (material {t['material']!r} uses {own!r})")
    if model != "collins":
        return
    from .setup import collins_overrides
    m = mats.get(t["material"])
    val = {k: getattr(m, k) for k in mats.COLLINS_FIELDS}
    val.update(collins_overrides(m, t))
    missing = [k for k, v in val.items() if v is None]
    if missing:
        raise SceneError(f"{where}: target.strength_model = 'collins' needs "
                         + ", ".join(f"target.{k}" for k in missing)
                         + f" (material {t['material']!r} has no Collins parameters)")
    if val["strength_limit"] <= val["intact_cohesion"]:
        raise SceneError(f"{where}: target.strength_limit = {val['strength_limit']:g} Pa must exceed "
                         f"target.intact_cohesion (Y_0 = {val['intact_cohesion']:g} Pa)")
    if val["cohesion"] > val["strength_limit"]:
        raise SceneError(f"{where}: target.cohesion = {val['cohesion']:g} Pa must not exceed "
                         f"target.strength_limit (Y_M = {val['strength_limit']:g} Pa)")


# ---------------------------------------------------------------- resource guard

#: what a process holds before its particles (python, numpy, numba and the loaded kernels, xarray,
#: netCDF4): measured 266 MB peak RSS for the quickstart scene at 3685 particles (3-D, 1 thread)
PROCESS_BASELINE_BYTES = 300e6
#: the field tally below misses step temporaries, the recorder and the output buffers: measured
#: 1092 B per particle of peak RSS growth against a tally of 1004 B (quickstart scene, uniform
#: spacing 0.1147 m: 299 847 particles, 3-D strength + fracture, 10 steps, peak RSS 582 MB; the
#: estimate with this factor and the baseline: 646 MB); the tally is scaled by this
TEMPORARIES_FACTOR = 1.15
#: the share of the machine's memory that the jobs running at once on it may use by default
DEFAULT_MEMORY_FRACTION = 0.5


def particle_estimate(s):
    """(target, projectile) particle counts a resolved scene would build, estimated without building it."""
    from .. import materials as mats
    t, pr, res = s["target"], s["projectile"], s["resolution"]
    dim = 2 if s["run"]["dimension"] == "rz" else int(s["run"]["dimension"])
    r_p = _projectile_radius(pr, mats)
    ball = 4.0 / 3.0 * math.pi if dim == 3 else math.pi
    if res["projectile_cppr"] > 0:
        dxf = r_p / res["projectile_cppr"]
        if t["shape"] == "half-sphere":
            n_t = _graded_count(dim, t["radius"], dxf, res["fine_radius"] * r_p, res["grading_ratio"],
                                res["coarse_spacing"], math.inf, crater_zone(res, r_p))
        else:
            n_t = _in_volume(target_volume(t, dim), dxf, dim)
        n_p = ball * _count(res["projectile_cppr"] if res["projectile_spacing"] <= 0 else r_p / res["projectile_spacing"],
                            1.0, dim)
    else:
        dx = res["spacing"] if res["spacing"] > 0 else (target_volume(t, dim) / res["target_particles"]) ** (1 / dim)
        dxp = res["projectile_spacing"] if res["projectile_spacing"] > 0 else dx
        n_t = _in_volume(target_volume(t, dim), dx, dim)
        n_p = max(1.0, ball * _count(r_p, dxp, dim))
    if s["run"].get("symmetry") == "mirror_y":  # the half y >= 0 (its mirror images are not stored)
        n_t, n_p = 0.5 * n_t, max(1.0, 0.5 * n_p)
    return float(n_t), float(n_p)


def bytes_per_particle(s, n=None):
    """Peak memory per particle (bytes) of a resolved scene's run: the engine's arrays for its physics
    (impactflow/engine/particles.py and simulation.py: the state, its mid-step copy and the rates, the
    neighbour search and its int32 lists of ~(2 hdx)^d x unit-ball neighbours), times TEMPORARIES_FACTOR.
    n: the particle count (the flaw table grows as ln n)."""
    from .setup import scene_materials, select_physics
    flags, _ = select_physics(s, *scene_materials(s))
    rz = s["run"]["dimension"] == "rz"
    d = 2 if rz else int(s["run"]["dimension"])
    ds = 3 if rz else d                    # the stress tensor's size ((r, z, theta) in RZ)
    f8 = 8
    b = (2 * d + 5) * f8                   # x, v, m, rho, e, h, mat
    b += (2 * d + 3) * f8                  # the mid-step copy of x, v, rho, e, h
    b += (d + 3) * f8                      # rates of v, rho, e, h
    b += 3 * f8 + 4 + 1                    # P, cs, mu_max; dt_min (float32), dt_crit (int8)
    b += d * f8 + f8                       # x0 (the crater diagnostics), h_cap (graded spacing)
    b += 8 + 3 * f8 + f8 + f8 + 4          # neighbour search: order, xs (3-D), hs, start, nrev
    # the lists reach (1 + skin) of the support where they are reused (physics.neighbour_skin), and keep the
    # state they were built for (x_ref, h_ref, h at the build, each particle's skin:
    # engine.neighbours.VerletReference).  A fast particle's skin is wider (speed_skin, up to SKIN_MAX = 2 h):
    # its list holds up to ((1 + 2) / (1 + skin))^d more entries; the estimate counts the least skin
    from ..engine.neighbour_defaults import DEFAULT_NEIGHBOUR_SKIN
    skin = s["physics"].get("neighbour_skin")
    skin = DEFAULT_NEIGHBOUR_SKIN if skin is None else skin
    if skin > 0:
        b += (d + 3) * f8
    support = 2.0 * s["resolution"]["hdx"] * (1.0 + skin)
    neighbours = (4.0 / 3.0 * math.pi if d == 3 else math.pi) * _count(support, 1.0, d)
    if n is not None:
        neighbours = min(neighbours, n)  # a smoothing length beyond the body: everything is a neighbour
    b += 1.02 * neighbours * 4             # the int32 neighbour lists (LIST_SLACK 1.02)
    if flags["strength"]:
        b += 3 * ds * ds * f8 + ds * ds * f8 + f8   # S, its copy and rate; the velocity gradient; stress scale
        if s["physics"]["artificial_stress"] > 0:
            b += ds * ds * f8
        if s["physics"]["gradient_correction"]:
            b += ds * ds * f8
        if flags["fracture"] or flags["porosity"]:
            b += 3 * f8 + 4 + f8           # D13, its copy and rate; n_active; flaw_start
        if flags["fracture"]:
            b += 4 * max(1.0, math.log(max(n or 1e6, 2.0)))   # float32 flaw thresholds, n ln n in all
    if flags["porosity"]:
        b += 3 * f8 + (f8 if flags["strength"] else 0)       # alpha, its copy and rate; f_porous
    return TEMPORARIES_FACTOR * b


def memory_estimate(s):
    """dict(particles, bytes_per_particle, bytes): a resolved scene's estimated peak memory (the
    process baseline included)."""
    n = sum(particle_estimate(s))
    bpp = bytes_per_particle(s, n)
    return dict(particles=n, bytes_per_particle=bpp, bytes=PROCESS_BASELINE_BYTES + n * bpp)


def machine_memory():
    """(bytes, description) of the memory this process may use: the physical memory (os.sysconf), or a
    smaller cgroup limit (a container or a batch job's allocation)."""
    try:
        phys = float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        phys = math.nan
    what = "physical memory"
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and (not math.isfinite(phys) or int(text) < phys):
            phys, what = float(text), "cgroup memory limit"
        break
    return phys, what


def memory_limit(s, share=1, machine=None):
    """(bytes, where it comes from): the most memory one job of scene ``s`` may use.

    ``resolution.max_memory_gb`` when set; otherwise DEFAULT_MEMORY_FRACTION (half) of ``machine``
    (bytes, description; default :func:`machine_memory`, this machine's) divided among ``share`` jobs
    that run at once on it (a local sweep's workers).
    """
    gb = s["resolution"].get("max_memory_gb")
    if gb is not None:
        return gb * 1e9, f"resolution.max_memory_gb = {gb:g}"
    total, what = machine if machine is not None else machine_memory()
    if not math.isfinite(total):
        return math.inf, "no limit: the machine's memory is unknown"
    share = max(1, int(share))
    per = f", shared by {share} jobs running at once" if share > 1 else ""
    return (DEFAULT_MEMORY_FRACTION * total / share,
            f"half of this machine's {total / 1e9:.3g} GB {what}{per}")


def memory_refusal(s, share=1, machine=None):
    """None if scene ``s`` fits its memory limit, else the reason (estimate and limit) as text."""
    est = memory_estimate(s)
    limit, source = memory_limit(s, share, machine)
    if est["bytes"] <= limit:
        return None
    return (f"would need about {est['bytes'] / 1e9:.3g} GB ({est['particles']:.3g} particles x "
            f"{est['bytes_per_particle']:.0f} B + {PROCESS_BASELINE_BYTES / 1e9:.2g} GB for the process), more than "
            f"{limit / 1e9:.3g} GB ({source}); lower the resolution, or raise resolution.max_memory_gb")


def check_memory(s, where, share=1, machine=None):
    """Raise SceneError (naming ``where``) if scene ``s``'s estimated memory exceeds its limit."""
    why = memory_refusal(s, share, machine)
    if why:
        raise SceneError(f"{where}: {why}")
