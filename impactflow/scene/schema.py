"""Impact scene files (TOML): the schema, defaults, units and validation.

A scene is a projectile into a target (docs/physics.md section 8: the target's
flat free surface is z = 0, its normal +z; the projectile arrives at angle
theta from the horizontal, moving along +x and down).  Every key, its unit,
its default and its allowed values are in `SCHEMA`; `impactflow run --help`
and `describe_schema()` print them.  `load_scene` reads a file, applies
``--set table.key=value`` overrides and checks everything before any
compute; errors are `SceneError` with the file, the dotted key path, the
allowed values and a "did you mean".

Units: SI (m, kg, s, kg/m^3, m/s); angles in degrees from the horizontal.
"""
from __future__ import annotations

import copy
import difflib
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..engine.boundary_defaults import DEFAULT_LAYERS, DEFAULT_STRENGTH
from ..engine.courant_defaults import COURANT_VISCOSITY, DEFAULT_COURANT_VISCOSITY
from ..engine.neighbour_defaults import DEFAULT_NEIGHBOUR_SKIN
from ..physics.registry import CRUSH_CURVES, EVOLUTION_MODELS, POROSITY_MODELS, STRENGTH_MODELS

#: impact speeds above this are rejected (m/s): beyond the range the Tillotson sets are fitted to
MAX_IMPACT_SPEED = 1.0e5


class SceneError(ValueError):
    """Bad scene input: the message names the file, the dotted key and the allowed values."""


@dataclass(frozen=True)
class Key:
    kind: type            # float, int, str, bool, list
    default: object       # None: required or "derived" (see doc)
    unit: str
    doc: str
    choices: tuple = ()
    check: str = ""       # "positive", "nonnegative", ">=1", "angle"


#: the porosity model and the epsilon-alpha law's parameters, for the target and the projectile (unset:
#: P-alpha, and the preset's epsilon-alpha values); left out of a resolved scene when unset
_STRAIN_KEYS = {
    "porosity_model": Key(str, None, "-", "porosity model of a porous material: 'p_alpha' (crush curve alpha(P), "
                          "the default) or 'epsilon_alpha' (alpha of the volumetric strain, Wuennemann et al. 2006, "
                          "Collins et al. 2011; parameters from the material's preset, `impactflow materials`)",
                          tuple(k for k in POROSITY_MODELS if k != "none")),
    "eps_e0": Key(float, None, "-", "epsilon_alpha: volumetric strain at the end of the elastic regime (<= 0; "
                  "default: the preset's)", check="nonpositive"),
    "kappa": Key(float, None, "-", "epsilon_alpha: exponential compaction rate, the fraction of the strain that "
                 "closes pores (0 < kappa <= 1; default: the preset's)", check="positive"),
    "alpha_x": Key(float, None, "-", "epsilon_alpha: distention where the power law takes over (1 <= alpha_x <= "
                   "alpha0; default: the preset's)", check=">=1"),
    "chi": Key(float, None, "-", "epsilon_alpha: porous over matrix sound speed at alpha0, of the elastic regime "
               "(0 < chi <= 1; default: the preset's)", check="positive"),
}

#: the keys of the porosity model choice, for both porous bodies
STRAIN_KEYS = tuple(_STRAIN_KEYS)

SCHEMA = {
    "target": {
        "shape": Key(str, "half-sphere", "-", "target geometry; its top surface is z = 0",
                     ("half-sphere", "sphere", "box")),
        "radius": Key(float, 20.0, "m", "radius of a half-sphere or sphere", check="positive"),
        "size": Key(list, [40.0, 40.0, 20.0], "m", "box edge lengths [x, y, z] (2-D: [x, z])"),
        "material": Key(str, "basalt", "-", "matrix material (`impactflow materials` lists them)"),
        "alpha0": Key(float, 1.0, "-", "initial distention rho_s/rho (1 = non-porous)", check=">=1"),
        "density": Key(float, None, "kg/m^3", "overrides the matrix reference density (e.g. a non-porous "
                       "target of a porous one's bulk density, the reference's Figure 5)", check="positive"),
        "crush_curve": Key(str, "preset", "-",
                           "crush curve: 'preset' (the material's porous preset), "
                           + ", ".join(repr(k) for k in CRUSH_CURVES if k != "tabulated")
                           + ", or a CSV file of (P [Pa], alpha)"),
        "P_e": Key(float, None, "Pa", "crush-curve elastic limit (quadratic/steep; default: the preset's)"),
        "P_s": Key(float, None, "Pa", "full-compaction pressure (quadratic/steep; default: the preset's)"),
        "P_t": Key(float, None, "Pa", "steep curve transition pressure"),
        "alpha_t": Key(float, None, "-", "steep curve transition distention"),
        "n1": Key(float, None, "-", "steep curve exponent 1"),
        "n2": Key(float, None, "-", "steep curve exponent 2"),
        "distention_law": Key(str, "alpha_rho", "-", "alpha evolution: reference eq 3.6 or 3.7",
                              tuple(EVOLUTION_MODELS)),
        **_STRAIN_KEYS,
        "strength": Key(bool, True, "-", "false: the target is strengthless (no shear strength, no fracture)"),
        "strength_model": Key(str, None, "-", "yield model: 'von_mises' (the reference's, pressure-independent) "
                              "or 'collins' (Collins et al. 2004: Lundborg intact, Drucker-Prager damaged); "
                              "default: the material's own",
                              tuple(k for k in STRENGTH_MODELS if k != "none")),
        "intact_cohesion": Key(float, None, "Pa", "Collins Y_0: intact strength at zero pressure (default: the "
                               "material's)", check="nonnegative"),
        "intact_friction": Key(float, None, "-", "Collins mu_i: intact friction coefficient", check="nonnegative"),
        "strength_limit": Key(float, None, "Pa", "Collins Y_M: limiting strength at high pressure", check="positive"),
        "cohesion": Key(float, None, "Pa", "Collins Y_d0: damaged cohesion", check="nonnegative"),
        "friction": Key(float, None, "-", "Collins mu_d: damaged friction coefficient", check="nonnegative"),
        "boundary": Key(str, None, "-", "outer boundary (all but the free top surface): 'absorbing' (a damping "
                        "layer lets outgoing waves leave; default for half-sphere and box) or 'free' (default "
                        "for a sphere)", ("absorbing", "free")),
        "absorbing_layers": Key(float, DEFAULT_LAYERS, "-", "absorbing layer thickness in particle spacings at the boundary",
                                check="positive"),
        "absorbing_strength": Key(float, DEFAULT_STRENGTH, "-", "absorbing layer drag sigma_max = strength c_l / thickness",
                                  check="positive"),
    },
    "projectile": {
        "material": Key(str, "aluminium", "-", "projectile material"),
        "mass": Key(float, None, "kg", "projectile mass (give mass or radius)", check="positive"),
        "radius": Key(float, None, "m", "projectile radius (give mass or radius)", check="positive"),
        "density": Key(float, None, "kg/m^3", "overrides the material's reference density", check="positive"),
        "velocity": Key(float, 5000.0, "m/s", "impact speed", check="positive"),
        "angle": Key(float, 90.0, "deg", "impact angle from the horizontal, in (0, 90]", check="angle"),
        "impact_point": Key(list, [0.0, 0.0], "m", "surface point [x, y] (2-D: [x]) the path aims at"),
        "start_height": Key(float, None, "m", "height of the projectile centre above z = 0 at t = 0 "
                            "(default: just above the surface, radius + one spacing)"),
        "strength": Key(bool, True, "-", "false: the projectile is strengthless"),
        "alpha0": Key(float, None, "-", "initial distention of a porous projectile (unset or 1: solid); its "
                      "matrix density is the material's (or projectile.density) and its crush curve the "
                      "material's porous preset (`impactflow materials`)", check=">=1"),
        **_STRAIN_KEYS,
        "porosity_model": Key(str, None, "-", "porosity model of a porous projectile: 'p_alpha' or 'epsilon_alpha' "
                              "(default: the target's, so that one campaign axis switches both bodies; 'p_alpha' "
                              "for a solid target)", tuple(k for k in POROSITY_MODELS if k != "none")),
    },
    "resolution": {
        "target_particles": Key(int, 20000, "-", "approximate target particle count (ignored if spacing > 0)",
                                check="positive"),
        "spacing": Key(float, 0.0, "m", "target particle spacing (0: from target_particles)", check="nonnegative"),
        "projectile_spacing": Key(float, 0.0, "m", "projectile spacing (0: the target's, with projectile_cppr its fine spacing r_p / projectile_cppr; given "
                                   "with projectile_cppr, the projectile alone is resolved at this spacing)", check="nonnegative"),
        "lattice": Key(str, "cubic", "-", "particle lattice", ("cubic", "hcp")),
        "hdx": Key(float, 1.3, "-", "smoothing length / spacing", check="positive"),
        "projectile_cppr": Key(float, 0.0, "-", "particles per projectile radius; the target's spacing near the "
                               "impact point follows it (0: spacing / target_particles set both, uniform)",
                               check="nonnegative"),
        "fine_radius": Key(float, 4.0, "-", "radius of the fine zone around the impact point, in projectile "
                           "radii (with projectile_cppr)", check="positive"),
        "grading_ratio": Key(float, 1.08, "-", "spacing ratio between neighbouring shells outside the fine zone "
                             "(> 1; with projectile_cppr)"),
        "coarse_spacing": Key(float, 0.0, "m", "largest spacing of the graded zone (0: grow until the boundary)",
                              check="nonnegative"),
        "crater_zone_cppr": Key(float, None, "-", "a crater zone around the fine zone: the shells' spacing stops "
                                "growing at projectile radius / crater_zone_cppr (below projectile_cppr) out to "
                                "crater_zone_radius, then grows again; with coarsen_at, a fine early stage near the "
                                "projectile and, once merged, this resolution over the whole crater (unset: none)",
                                check="positive"),
        "crater_zone_radius": Key(float, None, "-", "outer radius of the crater zone, in projectile radii (> "
                                  "fine_radius; with crater_zone_cppr)", check="positive"),
        "coarsen_at": Key(float, None, "s", "the coarsening lever (engine/coarsen.py, docs/physics.md 7d): at the "
                          "first output from this time on, the fine particles merge in groups of their Lagrangian "
                          "cells (mass, momentum, total energy, volume and matrix volume kept per group), so the late "
                          "stage runs at coarsen_to_cppr; crossed ejecta, particles above the ejecta surface and the "
                          "boundary layers are left as they are; unset: off (the default)", check="positive"),
        "coarsen_to_cppr": Key(float, None, "-", "the resolution after coarsen_at, in particles per projectile radius: "
                               "projectile_cppr / coarsen_to_cppr must be 1 (nothing to merge: the coarsest level of a "
                               "ladder), 2 (4 or 8 particles into one in 2-D or 3-D), 4 or 8 (default: projectile_cppr / 2)",
                               check="positive"),
        "max_particles": Key(int, 2000000, "-", "refuse scenes that would need more particles than this",
                             check="positive"),
        "max_memory_gb": Key(float, None, "GB", "refuse a run (or a sweep, before any job starts) whose estimated "
                             "memory exceeds this (particles x bytes per particle of its physics, plus the "
                             "process); default: half of the machine's physical memory, shared by the jobs a "
                             "local sweep runs at once (impactflow.scene.load.memory_limit)", check="positive"),
        "single_particle_projectile": Key(bool, False, "-", "allow a projectile smaller than its spacing "
                                          "(one particle; not a resolved impact, warned)"),
    },
    "run": {
        "dimension": Key(int, 3, "-", "3 (the reference), 2 (plane-strain cross-section) or \"rz\" "
                         "(axisymmetric (r, z): normal incidence on the axis, particles are rings)", (2, 3, "rz")),
        "symmetry": Key(str, None, "-", "\"mirror_y\": simulate the half y >= 0 of a 3-D scene and let the SPH sums see "
                        "its mirror image across the impact plane y = 0 (about half the particles and the cost; "
                        "beta, the ejecta, the crater and the conservation totals are reported for the whole body; "
                        "snapshots hold the half, docs/physics.md section 6f); \"none\": the whole body. Default: "
                        "\"mirror_y\" where the scene is symmetric about y = 0 (dimension 3, a cubic lattice, "
                        "the impact point at y = 0; every target shape is centred on x = y = 0 and the projectile "
                        "moves in the x-z plane), else \"none\"", ("none", "mirror_y")),
        "end_time": Key(float, 0.01, "s", "simulated time", check="positive"),
        "gravity": Key(float, None, "m/s^2", "uniform gravity along -z (default: none); the target starts "
                       "lithostatic (P = rho g depth) and its absorbing layer supports its weight",
                       check="nonnegative"),
        "output_every": Key(float, 0.001, "s", "diagnostics (and restart point) cadence", check="positive"),
        "snapshot_every": Key(int, None, "-", "particle snapshot every N outputs (0: none; unset: the first, "
                              "middle and last output)", check="nonnegative"),
        "snapshot_stride": Key(int, 1, "-", "keep every k-th particle in snapshots", check="positive"),
        "escape_velocity": Key(float, 1.0, "m/s", "ejecta criterion: speed at crossing the ejecta surface >= "
                               "escape_velocity", check="positive"),
        "ejecta_height": Key(float, None, "m", "height of the ejecta detection surface above the pre-impact "
                             "surface (default: two projectile radii)", check="positive"),
        "seed": Key(int, 1, "-", "RNG seed (flaws)"),
        "allow_unvalidated_rz": Key(bool, None, "-", "no longer needed (RZ impact scenes run without it since "
                                    "2026-12-17); accepted so that older scene files still load"),
        "beta_tolerance": Key(float, None, "-", "stop early, as complete, once beta has changed by less than this "
                              "fraction over the last fifth of the run and the ejecta still in flight below the "
                              "detection surface (summary.nc beta_in_flight) would add less than this fraction of "
                              "beta (checked at each output; end_time is then the longest run; unset: run to "
                              "end_time)", check="positive"),
        "max_wall_s": Key(float, 0.0, "s", "the run's wall-clock budget (0: no limit): once spent, the run stops "
                          "as capped, a checkpoint and not a failure: its results up to the last output stand, and "
                          "a restart (sweep --continue) continues it with a new budget", check="nonnegative"),
        "remove_crossed_ejecta": Key(bool, None, "-", "the late-stage lever: a particle that has crossed the ejecta "
                                     "surface leaves the computation at the next output once it is two kernel supports "
                                     "above it and moving outward (its crossing stays booked, with its ballistic fate "
                                     "in ejecta.nc, and its mass, momentum and energy in the conservation totals); "
                                     "unset or false: every particle stays to the end"),
        "max_steps": Key(int, None, "-", "stop with an error (a failed run) after this many time steps: a guard "
                         "against a collapsing time step (unset: 10 million)", check="positive"),
    },
    "physics": {
        "kernel": Key(str, "cubic", "-", "SPH kernel", ("cubic", "wendland_c2")),
        "courant": Key(float, 0.3, "-", "Courant number of every dt criterion", check="positive"),
        "av_alpha": Key(float, 1.0, "-", "artificial viscosity alpha", check="nonnegative"),
        "av_beta": Key(float, 2.0, "-", "artificial viscosity beta", check="nonnegative"),
        "conductivity": Key(float, None, "-", "artificial conductivity alpha_u (Price 2008), within one material; "
                            "unset or 0: off", check="nonnegative"),
        "av_switch": Key(bool, None, "-", "true: the Morris & Monaghan (1997) viscosity switch, alpha per particle "
                         "between av_alpha_min and av_alpha (docs/physics.md); unset or false: alpha = av_alpha "
                         "everywhere"),
        "av_alpha_min": Key(float, None, "-", "the switch's lowest alpha (default 0.1)", check="nonnegative"),
        "av_switch_solids": Key(bool, None, "-", "true: the switch also lowers alpha in particles that carry "
                                "shear stress; unset or false: it is limited there (alpha = av_alpha in intact, "
                                "unmelted solids; it acts in fluids, melt and fully damaged von Mises rock)"),
        "balsara": Key(bool, None, "-", "true: Balsara's (1995) shear limiter on the viscosity (in RZ with "
                       "the hoop divergence v_r/r); unset or false: off"),
        "courant_viscosity": Key(str, None, "-", "the linear viscosity the Courant criterion pays: 'maximal', "
                                 "alpha_AV c everywhere; 'effective', each particle's largest alpha_ij f_ij c_ij "
                                 "over its approaching pairs (with av_switch or balsara: the alpha they leave, up to "
                                 "2.2x larger steps in smooth flow; without them the same as 'maximal'; not "
                                 "validated for impacts: docs/resolution.md section 8); 'effective_late', "
                                 "'maximal' until the first soft-EOS stage (physics.soft_eos_start), 'effective' "
                                 "from it on (validated: section 9) (unset: 'effective_late' with "
                                 f"physics.soft_eos_start, else '{DEFAULT_COURANT_VISCOSITY}')", COURANT_VISCOSITY),
        "artificial_stress": Key(float, 0.0, "-", "Monaghan artificial stress epsilon (0: off)", check="nonnegative"),
        "gradient_correction": Key(bool, False, "-", "Randles-Libersky correction of the velocity gradient"),
        "fracture": Key(bool, True, "-", "false: no Grady-Kipp fracture even for materials with Weibull flaws"),
        "soft_eos_start": Key(float, None, "s", "the late stage's soft equation of state (engine/late_stage.py, "
                              "docs/physics.md): from this time on, at each output where the admissibility rule allows "
                              "(sound speed >= 10 x the flow speed and sqrt(stress/rho) below the ejecta surface, no "
                              "porous particle at its crush pressure), every material becomes linear with a lower "
                              "sound speed, in stages (each at least 2x lower); distention and damage are frozen, the "
                              "deviator is kept; unset: off (the default)", check="positive"),
        "soft_eos_sound_speed": Key(float, None, "m/s", "the lowest sound speed of any soft-EOS stage (default 100 m/s); "
                                    "at least 10 x sqrt(Y/rho0) of the target's strength at zero pressure",
                                    check="positive"),
        "neighbour_skin": Key(float, None, "-", f"Verlet skin, a fraction of h: neighbour lists reach at least 2 (1 + skin) h (a "
                              f"fast particle's skin is wider, up to 2 h: engine.neighbours.speed_skin) and are reused "
                              f"until a particle has moved half its skin; 0: rebuilt at every rate "
                              f"evaluation (unset: {DEFAULT_NEIGHBOUR_SKIN:g})", check="nonnegative"),
    },
}


def _shown(name):
    """A key or table name as a message shows it: control characters escaped (one line)."""
    return json.dumps(str(name), ensure_ascii=False)[1:-1]


def _suggest(word, choices):
    hint = difflib.get_close_matches(str(word), list(choices), n=1)
    return f" (did you mean '{hint[0]}'?)" if hint else ""


def describe_schema():
    """Every key with its unit, default and allowed values, as text."""
    lines = []
    for table, keys in SCHEMA.items():
        lines.append(f"[{table}]")
        for name, k in keys.items():
            default = "derived" if k.default is None else json.dumps(k.default)
            allowed = f"  allowed: {', '.join(map(str, k.choices))}" if k.choices else ""
            lines.append(f"  {name:<20} {k.unit:<7} default {default:<14} {k.doc}{allowed}")
    return "\n".join(lines)


def defaults():
    return {t: {n: copy.deepcopy(k.default) for n, k in keys.items()} for t, keys in SCHEMA.items()}


def _coerce(where, path, key, value):
    """Value of the key's type, or SceneError naming the path."""
    try:
        if key.kind is bool:
            if isinstance(value, bool):
                return value
            low = str(value).lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if key.kind is int:
            if isinstance(value, bool):
                raise ValueError
            if isinstance(value, str) and value.strip().lower() in map(str, key.choices) and not value.strip().isdigit():
                return value.strip().lower()  # a named choice of an integer key ("rz")
            if isinstance(value, float) and not value.is_integer():
                raise ValueError
            return int(value)
        if key.kind is float:
            if isinstance(value, bool):
                raise ValueError
            v = float(value)
            if not math.isfinite(v):
                raise ValueError
            return v
        if key.kind is list:
            if isinstance(value, str):
                value = json.loads(value)
            if not isinstance(value, (list, tuple)) or any(isinstance(x, bool) for x in value):
                raise ValueError
            out = [float(x) for x in value]
            if not all(math.isfinite(x) for x in out):  # a nan size or impact point passes every comparison
                raise ValueError
            return out
        return str(value)
    except (TypeError, ValueError, OverflowError, json.JSONDecodeError):
        raise SceneError(f"{where}: {path} = {value!r}: expected {key.kind.__name__} ({key.unit}); {key.doc}") from None


def _check(where, path, key, v):
    if v is None:
        return
    if key.choices and v not in key.choices:
        raise SceneError(f"{where}: {path} = {v!r} is not allowed; allowed: "
                         f"{', '.join(map(str, key.choices))}{_suggest(v, map(str, key.choices))}")
    c = key.check
    if c == "positive" and not v > 0:
        raise SceneError(f"{where}: {path} = {v!r} must be > 0 ({key.unit})")
    if c == "nonnegative" and not v >= 0:
        raise SceneError(f"{where}: {path} = {v!r} must be >= 0 ({key.unit})")
    if c == "nonpositive" and not v <= 0:
        raise SceneError(f"{where}: {path} = {v!r} must be <= 0 ({key.unit}: a compression)")
    if c == ">=1" and not v >= 1.0:
        raise SceneError(f"{where}: {path} = {v!r} must be >= 1 (distention alpha_0 = rho_s/rho)")
    if c == "angle" and not (0.0 < v <= 90.0):
        raise SceneError(f"{where}: {path} = {v!r} must be in (0, 90] degrees from the horizontal")


def _merge(where, data, out, allow_unknown_tables=False):
    for table, body in data.items():
        if table not in SCHEMA:
            if allow_unknown_tables:
                continue
            raise SceneError(f"{where}: unknown table [{_shown(table)}]{_suggest(table, SCHEMA)}; "
                             f"allowed: {', '.join(SCHEMA)}")
        if not isinstance(body, dict):
            raise SceneError(f"{where}: '{table}' must be a table [{table}]")
        for name, value in body.items():
            path = f"{table}.{name}"
            if name not in SCHEMA[table]:
                raise SceneError(f"{where}: unknown key '{_shown(path)}'{_suggest(name, SCHEMA[table])}; "
                                 f"allowed in [{table}]: {', '.join(SCHEMA[table])}")
            key = SCHEMA[table][name]
            out[table][name] = _coerce(where, path, key, value)


def parse_overrides(items):
    """'table.key=value' strings -> {table: {key: text}} (TOML values are accepted)."""
    out = {}
    for item in items:
        if "=" not in item:
            raise SceneError(f"--set {item!r}: expected table.key=value")
        path, text = (s.strip() for s in item.split("=", 1))
        if "." not in path:
            matches = [t for t, keys in SCHEMA.items() if path in keys]
            if len(matches) != 1:
                raise SceneError(f"--set {path}: give the dotted key path (table.key); "
                                 + (f"'{path}' is in [{'], ['.join(matches)}]" if matches else
                                    f"unknown key{_suggest(path, [k for t in SCHEMA.values() for k in t])}"))
            path = f"{matches[0]}.{path}"
        table, name = path.split(".", 1)
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        out.setdefault(table, {})[name] = value
    return out


def read_toml(path, where, error=SceneError, what="scene file"):
    """The TOML file at path as a dict; ``error`` (naming ``where``) if it is missing, unreadable, not
    UTF-8 text (binary, or another encoding; a UTF-8 byte-order mark is accepted) or not valid TOML."""
    path = Path(path)
    if not path.is_file():
        raise error(f"{where}: {what} not found")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{where}: {what} cannot be read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise error(f"{where}: not UTF-8 text (a TOML file is UTF-8; is it binary, or saved in another encoding?): "
                    f"byte 0x{raw[exc.start]:02x} at offset {exc.start}, line {line}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{where}: not valid TOML: {exc}") from None


def target_volume(t, dim):
    """Target volume (m^3; 2-D: m^2 per metre of depth)."""
    R = t["radius"]
    R3, R2 = R * R * R, R * R  # products, not powers: a huge radius gives inf, not OverflowError
    if t["shape"] == "half-sphere":
        return (2.0 / 3.0) * math.pi * R3 if dim == 3 else 0.5 * math.pi * R2
    if t["shape"] == "sphere":
        return (4.0 / 3.0) * math.pi * R3 if dim == 3 else math.pi * R2
    return float(math.prod(t["size"]))


def target_extent(t, dim):
    """The target's depth below its top surface (m): the largest sensible ejecta height."""
    if t["shape"] == "box":
        return float(t["size"][-1])
    return float(t["radius"]) * (2.0 if t["shape"] == "sphere" else 1.0)


def _projectile_radius(pr, mats):
    """The projectile's radius (m): projectile.radius, or the sphere of projectile.mass at its bulk density,
    the matrix density (projectile.density or the material's) over projectile.alpha0, as the set-up builds
    it (a porous projectile is alpha0^(1/3) larger than a solid one of the same mass)."""
    if pr["radius"] is not None:
        return pr["radius"]
    rho_p = (pr["density"] or mats.get(pr["material"]).rho0) / (pr.get("alpha0") or 1.0)
    return (3.0 * pr["mass"] / (4.0 * math.pi * rho_p)) ** (1 / 3)
