"""From a validated scene (impactflow.scene) to particles, materials and physics.

Geometry (docs/physics.md section 8): the last axis is z, the target's top
surface is z = 0 with normal +z; 2-D scenes are the (x, z) plane-strain
cross-section, with masses and momenta per metre of depth.

- half-sphere: |x| <= R, z <= 0; sphere: |x - (0, -R)| <= R; box: |x_k| <=
  size_k/2 (k < d-1), -size_z <= z <= 0.  The top lattice layer is at
  z = -dx/2.
- Lattices: 'cubic', or 'hcp' (3-D hexagonal close packing, 2-D hexagonal),
  both scaled so that each particle owns a volume dx^d: target masses are
  rho_bulk dx^d with rho_bulk = rho_s0/alpha_0 (the porous bulk density).
- Projectile: a sphere (disk in 2-D) of the given mass or radius on its own
  lattice (spacing projectile_spacing, default the target's; a projectile
  smaller than its spacing is one particle), masses scaled to the exact
  projectile mass, placed just above the surface on its incoming path,
  velocity v (cos theta, 0, -sin theta).
- 3-D cubic lattices (target, graded core and shells, projectile) are mirror symmetric about y = 0
  with no particle on it (y layers at (k + 1/2) dx); with run.symmetry = 'mirror_y' only the
  particles with y > 0 are built (the engine's sums see their mirror images, engine.axis), each with
  the mass it has in the whole body (the projectile's: M / its whole particle count).

`select_physics` decides what runs (docs/physics.md section 9) and says why.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .. import materials as mats
from ..engine.boundary import damping_profile
from ..engine.courant_defaults import scene_courant_viscosity
from ..engine.neighbour_defaults import DEFAULT_NEIGHBOUR_SKIN
from ..engine.particles import Particles
from ..engine.simulation import Physics
from ..physics.porosity import CrushCurve, StrainCompaction
from .grading import crater_zone, graded_half_ball
from .lattice import lattice
from .schema import target_volume

TARGET, PROJECTILE = 0, 1
def collins_overrides(matrix, t):
    """The Collins parameters the scene's target table sets on ``matrix`` ({field: value}).

    A granular material (its intact and damaged Collins branches coincide, as in basalt_rubble)
    stays granular: target.cohesion and target.friction then set the intact values too, unless
    those are given themselves."""
    given = {k: t[k] for k in mats.COLLINS_FIELDS if t.get(k) is not None}
    granular = (matrix.intact_cohesion is not None and matrix.intact_cohesion == matrix.cohesion
                and matrix.intact_friction == matrix.friction)
    if granular:
        if "cohesion" in given and "intact_cohesion" not in given:
            given["intact_cohesion"] = given["cohesion"]
        if "friction" in given and "intact_friction" not in given:
            given["intact_friction"] = given["friction"]
    return given


def _with_strength_model(matrix, t):
    """The target matrix with the scene's yield model and Collins parameters (target.strength_model,
    intact_cohesion, intact_friction, strength_limit, cohesion, friction; see `collins_overrides`)."""
    given = collins_overrides(matrix, t)
    model = t.get("strength_model") or matrix.strength_model
    if model == matrix.strength_model and not given:
        return matrix
    label = ", ".join(f"{k}={v:g}" for k, v in given.items())
    name = f"{matrix.name} ({model}" + (f": {label})" if label else ")")
    return matrix.with_overrides(strength_model=model, name=name, **given)


def projectile_porosity_model(s):
    """The projectile's porosity model: projectile.porosity_model, else the target's (one campaign axis
    switches both bodies), else 'p_alpha'."""
    return s["projectile"].get("porosity_model") or s["target"].get("porosity_model") or "p_alpha"


def strain_overrides(body):
    """{key: value} of the epsilon-alpha parameters a scene table sets (target or projectile)."""
    return {k: body[k] for k in StrainCompaction.KEYS if body.get(k) is not None}


def scene_materials(s):
    """(target, projectile) Materials of a scene: porous variant, density and strength overrides."""
    t, pr = s["target"], s["projectile"]
    matrix = mats.get(t["material"])
    if t["density"] is not None:
        matrix = matrix.with_overrides(rho0=t["density"], name=f"{matrix.name} (rho0={t['density']:g})")
    if not t["strength"] and matrix.has_strength:
        matrix = matrix.strengthless()
    matrix = _with_strength_model(matrix, t)
    a0 = t["alpha0"]
    if a0 == 1.0:
        target = dataclasses.replace(matrix, porosity=None) if matrix.porosity is not None else matrix
    elif (t.get("porosity_model") or "p_alpha") == "epsilon_alpha":
        target = mats.porous(matrix, a0, model="epsilon_alpha", preset=mats.preset_for(t["material"]),
                             strain=strain_overrides(t), name=f"{matrix.name}(alpha_0={a0:g})")
    else:
        cc = t["crush_curve"]
        preset = mats.preset_for(t["material"])
        pre_curve = mats.get(preset).porosity.crush if preset else None
        crush = None  # the preset, with its c_e and source
        if cc == "preset":
            if preset is None:
                raise mats.MaterialError(f"material {t['material']!r}: no porous preset; set target.crush_curve "
                                         f"to 'quadratic', 'steep' or a CSV file")
            if t["P_e"] is not None or t["P_s"] is not None:
                crush = dataclasses.replace(pre_curve, P_e=t["P_e"] if t["P_e"] is not None else pre_curve.P_e,
                                            P_s=t["P_s"] if t["P_s"] is not None else pre_curve.P_s)
        elif cc == "quadratic":
            P_e = t["P_e"] if t["P_e"] is not None else (pre_curve.P_e if pre_curve else None)
            P_s = t["P_s"] if t["P_s"] is not None else (pre_curve.P_s if pre_curve else None)
            crush = CrushCurve("quadratic", alpha_0=a0, P_e=P_e, P_s=P_s)
        elif cc == "steep":
            crush = CrushCurve("steep", alpha_0=a0, P_e=t["P_e"], P_s=t["P_s"], P_t=t["P_t"],
                               alpha_t=t["alpha_t"], n1=t["n1"], n2=t["n2"])
        else:
            crush = CrushCurve.from_csv(cc, a0)
        target = mats.porous(matrix, a0, crush=crush, evolution=t["distention_law"], preset=preset,
                             name=f"{matrix.name}(alpha_0={a0:g})")
    proj = mats.get(pr["material"])
    if proj.porosity is not None:
        proj = dataclasses.replace(proj, porosity=None)
    if pr["density"] is not None:
        proj = proj.with_overrides(rho0=pr["density"], name=f"{proj.name} (rho0={pr['density']:g})")
    if not pr["strength"] and proj.has_strength:
        proj = proj.strengthless()
    a0p = pr.get("alpha0") or 1.0
    if a0p > 1.0:
        # a porous projectile (e.g. Raducan et al. 2019's 63 % porous aluminium): the matrix's
        # porous preset, its crush curve rescaled to alpha_0 like a target's
        preset = mats.preset_for(pr["material"])
        model = projectile_porosity_model(s)
        law_given = model == "epsilon_alpha" and strain_overrides(pr).keys() >= {"eps_e0", "kappa"}
        if preset is None and not law_given:  # an epsilon-alpha law given in full needs no preset
            raise mats.MaterialError(f"projectile.alpha0 = {a0p:g}: material {pr['material']!r} has no porous "
                                     f"preset (presets exist for: {mats.porous_matrices()})")
        proj = mats.porous(proj, a0p, preset=preset, name=f"{proj.name}(alpha_0={a0p:g})", model=model,
                           strain=strain_overrides(pr))
    return target, proj


def select_physics(s, target, proj):
    """(flags, reasons): which physics run and why the others are left out."""
    any_strength = target.has_strength or proj.has_strength
    reasons = []
    porous = [(who, m) for who, m in (("target", target), ("projectile", proj)) if m.has_porosity]
    for who, m in porous:
        law = (f"epsilon_alpha: {m.porosity.crush.describe()}" if m.porosity.model == "epsilon_alpha"
               else f"{m.porosity.crush.kind} crush curve, {m.porosity.evolution}")
        reasons.append(f"porosity on: {who} alpha_0 = {m.alpha_0:g} ({law})")
    if not porous:
        reasons.append("porosity off: alpha_0 = 1")
    for who, m in (("target", target), ("projectile", proj)):
        if not m.has_strength:
            reasons.append(f"strength off for the {who}: material {m.name!r} is strengthless")
    if any_strength:
        reasons.append("strength on: " + ", ".join(m.name for m in (target, proj) if m.has_strength))
    fracture = any_strength and s["physics"]["fracture"] and any(
        m.has_fracture and m.has_strength for m in (target, proj))
    if not any_strength:
        reasons.append("fracture off: no material has strength")
    elif not s["physics"]["fracture"]:
        reasons.append("fracture off: physics.fracture = false")
    elif not fracture:
        reasons.append("fracture off: no material has Weibull flaw parameters")
    else:
        reasons.append("fracture on: " + ", ".join(m.name for m in (target, proj) if m.has_fracture and m.has_strength))
    if s["physics"]["artificial_stress"] > 0:
        reasons.append(f"artificial stress on: epsilon = {s['physics']['artificial_stress']:g}")
    g = s["run"].get("gravity") or 0.0
    reasons.append(f"gravity on: {g:g} m/s^2 along -z, lithostatic initial state" if g > 0.0
                   else "gravity off: no body force in the scene")
    return dict(strength=any_strength, fracture=fracture, porosity=bool(porous)), reasons


def symmetric_y_lattice(dim, kind):
    """True where the scene's lattices are built mirror symmetric about y = 0 (3-D cubic, `lattice.lattice`)."""
    return dim == 3 and kind == "cubic"


def target_positions(t, dim, dx, kind, axisymmetric=False):
    """Lattice points (m) of the target; axisymmetric: the meridian half-plane r >= 0 only."""
    R = t["radius"]
    sym = symmetric_y_lattice(dim, kind)
    if t["shape"] == "box":
        size = np.asarray(t["size"], float)
        lo = np.concatenate([-0.5 * size[:-1], [-size[-1]]])
        hi = np.concatenate([0.5 * size[:-1], [0.0]])
        return lattice(kind, dim, dx, lo, hi, symmetric_y=sym)
    depth = R if t["shape"] == "half-sphere" else 2.0 * R
    x = lattice(kind, dim, dx, [0.0 if axisymmetric else -R] * (dim - 1) + [-depth], [R] * (dim - 1) + [0.0],
                symmetric_y=sym)
    centre = np.zeros(dim)
    if t["shape"] == "sphere":
        centre[-1] = -R
    keep = np.sum((x - centre) ** 2, axis=1) <= R * R
    if t["shape"] == "half-sphere":
        keep &= x[:, -1] <= 0.0
    return x[keep]


@dataclasses.dataclass
class SceneSetup:
    particles: Particles
    materials: list
    physics: Physics
    reasons: list
    spacing: float                  # m, the target's (fine) spacing at the impact point
    projectile_spacing: float       # m
    projectile_mass: float          # kg (2-D: kg per metre of depth)
    projectile_radius: float        # m
    impact_velocity: np.ndarray     # m/s, vector
    impact_point: np.ndarray        # m, on z = 0
    direction: np.ndarray           # unit vector of the incoming path
    boundary: str = "free"          # the target's outer boundary: 'absorbing' or 'free'
    damping: np.ndarray = None      # per-particle drag sigma (1/s) of the absorbing layer, None if free
    ejecta_height: float = 0.0      # m above the pre-impact surface
    ejecta_shape: str = "plane"     # 'plane' or 'sphere' (engine.diagnostics.EjectaDetector)
    ejecta_centre: np.ndarray = None
    ejecta_radius: float = 0.0      # m, the sphere target's radius
    coarse_spacing: float = 0.0     # m, the largest target spacing (= spacing when uniform)
    projectile_cppr: float = 0.0    # projectile particles per radius, as built (r_p / projectile spacing)
    graded: bool = False
    warnings: list = dataclasses.field(default_factory=list)
    h_cap: np.ndarray = None        # per-particle upper bound of h (m): H_CAP_FACTOR x its initial h
    support_mask: np.ndarray = None  # under gravity: the particles whose weight the boundary supports
    symmetry: str = "none"          # 'mirror_y': the particles are the half y > 0 of the body (run.symmetry)


#: a particle's smoothing length may grow to this many times its initial value (expanding ejecta)
H_CAP_FACTOR = 4.0
#: X_min of the density dt criterion in impact scenes, as a fraction of the smallest initial density
#: (material expanded 100-fold is debris or vapour; its density no longer limits the step)
RHO_FLOOR_FRACTION = 0.01
#: the absorbing layer is at most this fraction of the distance from the impact point to the boundary
MAX_LAYER_FRACTION = 0.3


def longitudinal_speed(material):
    """Elastic longitudinal wave speed of the (matrix) material at its reference state (m/s):
    sqrt((K + 4 mu/3) / rho_s0); the P-alpha bulk has the matrix sound speed (eq 3.3)."""
    K = material.bulk_modulus or 0.0
    mu = material.shear_modulus if material.has_strength else 0.0
    return math.sqrt((K + 4.0 * mu / 3.0) / material.rho0)


def projectile_positions(kind, dim, dxp, r_p, axisymmetric=False):
    """Lattice points of spacing dxp inside the projectile sphere (disk) of radius r_p, centred on 0;
    axisymmetric: the meridian half-disc r >= 0 (centred in z only)."""
    sym = symmetric_y_lattice(dim, kind)
    g = lattice(kind, dim, dxp, [0.0 if axisymmetric else -r_p] + [-r_p] * (dim - 1), [r_p] * dim, symmetric_y=sym)
    if g.shape[0]:
        g[:, -1] -= np.mean(g[:, -1])  # centre the lattice vertically
    xp = g[np.sum(g ** 2, axis=1) <= r_p * r_p]
    if xp.shape[0] == 0:
        xp = np.zeros((1, dim))
    if axisymmetric:
        return xp
    centre = xp.mean(axis=0)
    if sym:
        centre[1] = 0.0  # symmetric about y = 0 already: keep the mirror images exact
    return xp - centre


def boundary_distance(t, dim, x):
    """Distance (m) of points x inside the target from its outer boundary (all but the top z = 0)."""
    if t["shape"] == "half-sphere":
        return t["radius"] - np.sqrt(np.sum(x ** 2, axis=1))
    if t["shape"] == "box":
        size = np.asarray(t["size"], float)
        d = [0.5 * size[k] - np.abs(x[:, k]) for k in range(dim - 1)] + [size[-1] + x[:, -1]]
        return np.min(np.stack(d, axis=1), axis=1)
    c = np.zeros(dim)
    c[-1] = -t["radius"]
    return t["radius"] - np.sqrt(np.sum((x - c) ** 2, axis=1))


def lithostatic_density(material, rho_bulk0, depth, g, iterations=8):
    """Bulk density (kg/m^3) at which the material's EOS gives the overburden P = rho_bulk0 g depth [Pa].

    Newton on P_s(alpha_0 rho, 0)/alpha_0 = rho_bulk0 g depth (cold, e = 0; alpha stays alpha_0,
    the elastic part of the crush curve).  depth (m, >= 0) per particle; g (m/s^2)."""
    from ..physics import eos
    a0 = material.alpha_0
    target = rho_bulk0 * g * np.maximum(np.asarray(depth, float), 0.0)
    rho = np.full(target.shape, float(rho_bulk0))
    for _ in range(iterations):
        P_s, dP_drho, _ = eos.evaluate_derivatives(material, a0 * rho, np.zeros_like(rho))
        rho = rho - (P_s / a0 - target) / dP_drho
    return rho


def build(s):
    """Particles, materials and physics of a validated scene (impactflow.scene.load_scene)."""
    t, pr, res, run, ph = s["target"], s["projectile"], s["resolution"], s["run"], s["physics"]
    rz = run["dimension"] == "rz"  # axisymmetric: (r, z) particles standing for rings (engine.axis)
    dim = 2 if rz else run["dimension"]
    mirror = run.get("symmetry") == "mirror_y"  # the half y > 0, mirrored in y = 0 (engine.axis)
    sym_y = symmetric_y_lattice(dim, res["lattice"])  # lattices built mirror symmetric about y = 0
    if mirror and not sym_y:
        raise ValueError("run.symmetry = 'mirror_y' needs a 3-D cubic lattice (scene.load refuses the rest)")
    target, proj = scene_materials(s)
    flags, reasons = select_physics(s, target, proj)
    warnings = []
    # projectile
    rho_p = proj.bulk_density  # a porous projectile: its matrix density over alpha_0
    if pr["radius"] is not None:
        r_p = pr["radius"]
        M = (4.0 / 3.0) * math.pi * r_p ** 3 * rho_p
    else:
        M = pr["mass"]
        r_p = (3.0 * M / (4.0 * math.pi * rho_p)) ** (1.0 / 3.0)
    M_eff = M if (dim == 3 or rz) else math.pi * r_p ** 2 * rho_p  # plane strain: per metre of depth
    cppr = res["projectile_cppr"]
    graded = cppr > 0 and t["shape"] == "half-sphere"
    if cppr > 0:
        # the target's fine spacing follows the projectile's; resolution.projectile_spacing, when given, sets the
        # projectile's own (a projectile resolved differently from the target's fine zone)
        dx = r_p / cppr
        dxp = res["projectile_spacing"] if res["projectile_spacing"] > 0 else dx
    else:
        area = 0.5 * target_volume(t, dim) if rz else target_volume(t, dim)  # rz: the meridian half
        dx = res["spacing"] if res["spacing"] > 0 else (area / res["target_particles"]) ** (1.0 / dim)
        dxp = res["projectile_spacing"] if res["projectile_spacing"] > 0 else dx
    # target
    if graded:
        r_core = res["fine_radius"] * r_p
        coarse = res["coarse_spacing"] if res["coarse_spacing"] > 0 else math.inf
        xt, vol_t, sp_t = graded_half_ball(dim, t["radius"], dx, r_core, res["grading_ratio"], coarse,
                                           lambda d, step, lo, hi: lattice(res["lattice"], d, step, lo, hi,
                                                                           symmetric_y=sym_y),
                                           seed=run["seed"], axisymmetric=rz, zone=crater_zone(res, r_p),
                                           symmetric_y=sym_y)
        reasons.append(f"graded resolution: spacing {dx:.4g} m within {r_core:.4g} m of the impact point "
                       f"({res['fine_radius']:g} projectile radii), growing by {res['grading_ratio']:g} per shell "
                       f"to {float(sp_t.max()):.4g} m at the boundary"
                       + ("" if crater_zone(res, r_p) is None else
                          f", held at {crater_zone(res, r_p)[0]:.4g} m out to {crater_zone(res, r_p)[1]:.4g} m "
                          f"(the crater zone, {res['crater_zone_cppr']:g} per projectile radius)"))
    else:
        xt = target_positions(t, dim, dx, res["lattice"], axisymmetric=rz)
        vol_t = np.full(xt.shape[0], dx ** dim)
        sp_t = np.full(xt.shape[0], dx)
    if rz:
        vol_t = vol_t * 2.0 * math.pi * xt[:, 0]  # each particle's ring (m^3)
    rho_t = target.bulk_density
    xp = projectile_positions(res["lattice"], dim, dxp, r_p, axisymmetric=rz)
    if xp.shape[0] == 1:
        msg = (f"the projectile (radius {r_p:.3g} m) is below its spacing {dxp:.3g} m: ONE particle, not a "
               f"resolved impact (resolution.single_particle_projectile = true)")
        reasons.append(msg)
        warnings.append(msg)
    theta = math.radians(pr["angle"])
    d = np.zeros(dim)
    d[0] = 0.0 if rz else math.cos(theta)
    d[-1] = -math.sin(theta)
    impact = np.zeros(dim)
    impact[:dim - 1] = pr["impact_point"]
    top = float(np.max(xp[:, -1])) if xp.shape[0] > 1 else 0.0
    r_eff = max(float(np.max(np.sqrt(np.sum(xp ** 2, axis=1)))), top) + 0.5 * dxp
    gap = 0.5 * (dx + dxp)
    height = pr["start_height"] if pr["start_height"] is not None else r_eff + gap
    centre = impact - d * height / math.sin(theta)
    xp = xp + centre
    v_imp = pr["velocity"] * d
    n_t, n_p = xt.shape[0], xp.shape[0]
    x = np.concatenate([xt, xp])
    v = np.concatenate([np.zeros((n_t, dim)), np.repeat(v_imp[None], n_p, axis=0)])
    if rz:  # rings of the projectile's meridian half-disc, scaled to the sphere's mass exactly
        m_p = 2.0 * math.pi * (xp[:, 0] - centre[0]) * dxp ** 2 * rho_p
        m_p *= M_eff / float(np.sum(m_p))
    else:
        m_p = np.full(n_p, M_eff / n_p)
    m = np.concatenate([rho_t * vol_t, m_p])
    rho = np.concatenate([np.full(n_t, rho_t), np.full(n_p, rho_p)])
    h_p = res["hdx"] * (dxp if rz else max(dxp, (M_eff / n_p / rho_p) ** (1.0 / dim)))
    h = np.concatenate([res["hdx"] * sp_t, np.full(n_p, h_p)])
    mat = np.concatenate([np.full(n_t, TARGET), np.full(n_p, PROJECTILE)])
    g = run["gravity"] or 0.0
    if g > 0.0 and n_t:
        # lithostatic initial state: P = rho_0 g depth, at rest (S = 0 is inside every yield surface)
        rho[:n_t] = lithostatic_density(target, rho_t, -xt[:, -1], g)
        m[:n_t] = rho[:n_t] * vol_t
        P_bottom = rho_t * g * float(np.max(-xt[:, -1]))
        reasons.append(f"lithostatic target: P = rho g depth, {P_bottom:.4g} Pa at its deepest particle")
        if (target.has_porosity and getattr(target.porosity.crush, "P_e", None) is not None
                and P_bottom > target.porosity.crush.P_e):
            warnings.append(f"the overburden ({P_bottom:.4g} Pa at depth) exceeds the crush curve's P_e = "
                            f"{target.porosity.crush.P_e:.4g} Pa: the deep target starts at alpha_0, not crushed")
    spacing0 = np.concatenate([np.asarray(sp_t, float), np.full(n_p, float(dxp))])
    if mirror:
        # the half y > 0 of the whole body's particles (none lie on y = 0), masses unchanged
        n_full = x.shape[0]
        keep = x[:, 1] > 0.0
        x, v, m, rho, h, mat, spacing0 = (a[keep] for a in (x, v, m, rho, h, mat, spacing0))
        n_t, n_p = int(np.sum(mat == TARGET)), int(np.sum(mat == PROJECTILE))
        xt, sp_t = x[:n_t], spacing0[:n_t]
        reasons.append(f"symmetry: mirror_y (half domain y >= 0, {x.shape[0]} particles instead of about {n_full}): "
                       f"the sums see their mirror images across y = 0; beta, the ejecta, the crater and the "
                       f"conservation totals are reported for the whole body")
    elif dim == 3:
        reasons.append("symmetry: none (the whole body; run.symmetry = 'mirror_y' halves it where the scene is "
                       "symmetric about y = 0)")
    p = Particles.create(x, v, m, rho, 0.0, h, mat=mat)
    p.extra["x0"] = p.x.copy()
    # each particle's initial lattice spacing (m): what the coarsening lever (engine.coarsen) bins by
    p.extra["spacing0"] = spacing0
    # outer boundary
    boundary = t["boundary"] or ("free" if t["shape"] == "sphere" else "absorbing")
    c_l = longitudinal_speed(target)
    damping = None
    if boundary == "absorbing":
        dist = boundary_distance(t, dim, xt)
        s_b = float(sp_t[np.argmin(dist)]) if n_t else dx
        reach = float(np.min(boundary_distance(t, dim, impact[None])))
        thickness = min(t["absorbing_layers"] * s_b, MAX_LAYER_FRACTION * reach)
        if thickness < t["absorbing_layers"] * s_b:
            reasons.append(f"absorbing layer capped at {MAX_LAYER_FRACTION:g} of the {reach:.4g} m from the impact "
                           f"point to the boundary ({thickness / s_b:.3g} spacings of {s_b:.4g} m)")
        sigma_max = t["absorbing_strength"] * c_l / thickness
        damping = np.concatenate([damping_profile(dist, thickness, sigma_max), np.zeros(n_p)])
        reasons.append(f"absorbing boundary: damping layer {thickness:.4g} m thick ({t['absorbing_layers']:g} "
                       f"spacings of {s_b:.4g} m asked), sigma_max = {sigma_max:.4g} 1/s = "
                       f"{t['absorbing_strength']:g} c_l / thickness (c_l = {c_l:.4g} m/s), "
                       f"{int(np.sum(damping > 0))} particles in it")
    else:
        # the nearest boundary other than the top surface (a sphere: its far side)
        reach = 2.0 * t["radius"] if t["shape"] == "sphere" else float(boundary_distance(t, dim, impact[None])[0])
        t_back = 2.0 * reach / c_l
        reasons.append(f"free outer boundary: the first reflection returns to the impact point after about "
                       f"{t_back:.4g} s (2 x {reach:.4g} m / c_l = {c_l:.4g} m/s)")
        if run["end_time"] > t_back:
            warnings.append(f"target.boundary = 'free' and run.end_time = {run['end_time']:g} s exceeds the return "
                            f"of the first reflection from the target's outer boundary (about {t_back:.4g} s): "
                            f"beta and the ejecta after it include reflected waves; use target.boundary = "
                            f"'absorbing' or a larger target")
    # ejecta detection surface
    H = run["ejecta_height"] if run["ejecta_height"] is not None else 2.0 * r_p
    if t["shape"] == "sphere":
        shape_e, c_e, R_e = "sphere", np.r_[np.zeros(dim - 1), -t["radius"]], t["radius"]
    else:
        shape_e, c_e, R_e = "plane", np.zeros(dim), 0.0
    reasons.append(f"ejecta: crossings of the {'plane z' if shape_e == 'plane' else 'sphere r - R'} = {H:.4g} m "
                   f"above the pre-impact surface with speed >= {run['escape_velocity']:g} m/s")
    physics = Physics(dim=dim, kernel=ph["kernel"], courant=ph["courant"], av_alpha=ph["av_alpha"],
                      av_beta=ph["av_beta"], conductivity=ph["conductivity"] or 0.0,
                      av_switch=bool(ph["av_switch"]), av_switch_solids=bool(ph["av_switch_solids"]),
                      balsara=bool(ph["balsara"]),
                      courant_viscosity=scene_courant_viscosity(ph.get("courant_viscosity"), ph.get("soft_eos_start")),
                      av_alpha_min=0.1 if ph["av_alpha_min"] is None else ph["av_alpha_min"],
                      artificial_stress=ph["artificial_stress"],
                      particle_spacing=dx, gradient_correction=ph["gradient_correction"], seed=run["seed"],
                      max_wall_s=run["max_wall_s"] if run["max_wall_s"] > 0 else np.inf,
                      max_steps=run["max_steps"] or Physics.max_steps,
                      dt_min=1e-12 * run["end_time"], h_max=4.0 * max(float(h.max()), h_p),
                      rho_floor=RHO_FLOOR_FRACTION * float(rho.min()), gravity=g,
                      geometry="rz" if rz else "cartesian", symmetry="mirror_y" if mirror else "none",
                      neighbour_skin=DEFAULT_NEIGHBOUR_SKIN if ph.get("neighbour_skin") is None else ph["neighbour_skin"],
                      **flags)
    if physics.av_switch or physics.balsara:
        reasons.append(f"viscosity: {'the switch' if physics.av_switch else 'alpha_AV'}"
                       f"{' (in solids too)' if physics.av_switch and physics.av_switch_solids else ''}, alpha_min = "
                       f"{physics.av_alpha_min:g}{', Balsara' if physics.balsara else ''}; the Courant criterion pays "
                       f"'{physics.courant_viscosity}' (physics.courant_viscosity)")
    return SceneSetup(p, [target, proj], physics, reasons, dx, dxp, M_eff, r_p, v_imp, impact, d,
                      boundary=boundary, damping=damping, ejecta_height=H, ejecta_shape=shape_e,
                      ejecta_centre=c_e, ejecta_radius=R_e, coarse_spacing=float(sp_t.max()) if n_t else dx,
                      projectile_cppr=r_p / dxp, graded=graded, warnings=warnings, h_cap=H_CAP_FACTOR * h,
                      support_mask=(damping > 0.0) if (g > 0.0 and damping is not None) else None,
                      symmetry="mirror_y" if mirror else "none")
