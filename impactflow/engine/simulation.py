"""The run loop: second-order predictor-corrector with an adaptive time step.

Integrator (Monaghan 1989; PySPH's PEC): with the rates f^{n-1/2} of the last
step, predict y^{n+1/2} = y^n + dt/2 f^{n-1/2} (positions with v^n), build
the neighbour lists and evaluate f^{n+1/2} there, then correct
y^{n+1} = y^n + dt f^{n+1/2}. One rate evaluation and one neighbour search
per step, second order in dt. The next step is chosen from the criteria of
docs/physics.md section 7 evaluated with f^{n+1/2}; the limiting criterion and
particle of every step are recorded.

Python decides which kernels a scene needs (`Physics`); every kernel it
calls is a jitted loop over arrays.
"""
import math
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..physics import eos as eos_mod
from ..physics.strength import STRENGTH_COLLINS, STRENGTH_VON_MISES
from ..physics.strength.collins import COLLINS_ROW
from . import stepping
from .axis import (
    R_FLOOR_FRACTION,
    R_FLOOR_FRACTION_CONTINUITY,
    MirrorExtension,
    ghost_indices,
    hoop_terms,
    mirror_positions,
    reflect_at_plane,
)
from .body_force import body_force
from .boundary import damp
from .courant_defaults import COURANT_VISCOSITY, DEFAULT_COURANT_VISCOSITY
from .gradh import GRADH_SEARCH, gradh_density
from .kernels import KERNEL_NAMES
from .neighbour_defaults import DEFAULT_NEIGHBOUR_SKIN
from .neighbours import NeighbourSearch, VerletReference
from .particles import EVOLVED, Particles
from .porous import PorosityTable, distention_rates, project_distention
from .rates import gradient_correction, pair_physics, pair_rates, summation_density
from .solid import STRENGTH_DENSITY_LIMIT, artificial_stress, momentum_stress_scale, solid_project, solid_rates
from .viscosity import balsara_factors, switch_floor, switch_rates

#: largest sigma_max dt of the absorbing layer's explicit drag (engine.boundary)
DAMPING_DT_FRACTION = 0.5


class SimulationError(RuntimeError):
    """A run that cannot go on; the message names step, particle, field and criterion."""


class WallCapReached(SimulationError):
    """The run's wall-clock budget (``max_wall_s``) is spent: a checkpoint, not a failure.

    The state is sound; :func:`impactflow.run.run_scene` keeps the results up to the last output
    and a restart continues from there (with a new budget).  ``time`` (s) and ``steps`` are
    where the cap stopped the integration.
    """

    def __init__(self, message, time, steps):
        super().__init__(message)
        self.time, self.steps = time, steps


@dataclass
class Physics:
    """Numerical and physical options of a run (SI units).

    dim: 1, 2 or 3; kernel: 'cubic' or 'wendland_c2'; density: 'continuity'
    (rho integrated with the continuity equation, docs/physics.md section 2: the
    solid-body choice, right at free surfaces and material interfaces) or
    'summation' (rho = sum_j m_j W_ij at every evaluation: the choice for the
    ideal-gas verification problems, where strong expansion, e.g. Sedov's
    evacuated centre, drives continuity densities of hot particles to zero); av_alpha, av_beta,
    av_eta2: artificial viscosity (Monaghan & Gingold 1983, eta^2 in units of
    h^2); courant: C of every dt criterion; evolve_h with h clamped to
    [h_min, h_max] (m; h_max defaults to h_max_factor x the largest initial h, so
    that free-surface particles cannot swell to interact with everything); box: periodic length per axis (m, 0 = open);
    e_floor: X_min of the energy criterion (J/kg, None = 1e-2 of the largest
    initial v^2 + c^2); dt_min (s), max_steps and max_wall_s stop a run that
    no longer progresses, with a clear message.
    """

    dim: int
    kernel: str = "cubic"
    density: str = "continuity"
    av_alpha: float = 1.0
    av_beta: float = 2.0
    av_eta2: float = 0.01
    courant: float = 0.3
    evolve_h: bool = True
    h_min: float = 0.0
    h_max: Optional[float] = None  # None: h_max_factor x the largest initial h
    h_max_factor: float = 4.0
    box: tuple = ()
    e_floor: Optional[float] = None
    dt_min: float = 0.0
    max_steps: int = 10_000_000
    max_wall_s: float = np.inf
    # which physics run (docs/physics.md section 9; the scene decides, see Simulation)
    strength: bool = False
    fracture: bool = False
    porosity: bool = False
    gradient_correction: bool = False
    artificial_stress: float = 0.0
    artificial_stress_n: float = 4.0
    particle_spacing: float = 0.0
    seed: int = 1
    # X_min of the density dt criterion and the lowest density kept (kg/m^3; 0: none)
    rho_floor: float = 0.0
    # uniform gravity along -z, the last axis (m/s^2; 0: none)
    gravity: float = 0.0
    # 'cartesian' (dim 1, 2 plane strain, 3) or 'rz' (dim 2: axisymmetric (r, z), engine.axis)
    geometry: str = "cartesian"
    # 'none' or 'mirror_y' (3-D cartesian: the particles are the half y >= 0, the sums see their mirror
    # images across y = 0, engine.axis.MirrorExtension)
    symmetry: str = "none"
    # artificial conductivity alpha_u (Price 2008; engine.rates.pair_rates); 0: off (the default)
    conductivity: float = 0.0
    # grad-h SPH (engine.gradh): h and the summation density solved together, rho h^d = m h_eta^d,
    # with the Omega terms; needs density = 'summation', evolve_h, no strength, cartesian.
    # h_eta: 0 = the median of h (rho/m)^(1/d) of the initial state
    grad_h: bool = False
    h_eta: float = 0.0
    # viscosity switch (engine.viscosity, Morris & Monaghan 1997): alpha per particle in
    # [av_alpha_min, av_alpha], decaying on h/(av_decay c); balsara: the shear limiter
    av_switch: bool = False
    av_alpha_min: float = 0.1
    av_decay: float = 0.1
    # False (default): the switch is limited in solids, alpha stays av_alpha where a particle carries
    # shear stress (engine.viscosity.switch_floor); True: it acts there too (breaks spall and rings)
    av_switch_solids: bool = False
    balsara: bool = False
    # the Courant criterion's linear viscosity: 'maximal' (default), alpha_AV c everywhere; 'effective',
    # each particle's largest alpha_ij f_ij c_ij over its approaching pairs (the switch's and Balsara's
    # alpha; without them the same as 'maximal').  Not the default: at 100 kPa with the switch in solids
    # and Balsara it moves beta(t) by up to -3.5 % (docs/resolution.md section 8), past a lever's 1 %
    courant_viscosity: str = DEFAULT_COURANT_VISCOSITY
    # Verlet skin, a fraction of h: the neighbour lists reach SUPPORT (1 + skin) h and are reused while
    # no particle has moved more than half the skin (engine.neighbours.VerletReference); 0: rebuilt at
    # every rate evaluation. Not used with grad_h (its lists follow the h solve)
    neighbour_skin: float = DEFAULT_NEIGHBOUR_SKIN

    def active(self):
        """Human-readable list of what runs and what is left out."""
        return {
            "hydro": "on",
            "strength": "on" if self.strength else "off",
            "fracture": "on" if self.fracture else "off",
            "porosity": "on" if self.porosity else "off",
            "gravity": f"on ({self.gravity:g} m/s^2)" if self.gravity > 0.0 else "off",
        }


class MaterialTable:
    """The packed per-material arrays the kernels index by particle material id."""

    def __init__(self, materials):
        self.materials = list(materials)
        nm = len(self.materials)
        self.eos_kind = np.zeros(nm, np.int64)
        self.eos_params = np.zeros((nm, eos_mod.N_EOS_PARAMS))
        # below this (matrix) density a material carries no tension (kg/m^3; engine.stepping.update_eos)
        self.tension_rho_min = np.full(nm, np.inf)
        # below this (matrix) density a material carries no deviatoric stress (kg/m^3; engine.solid.came_apart)
        self.strength_rho_min = np.zeros(nm)
        self.mu = np.zeros(nm)
        self.K = np.zeros(nm)
        self.Y0 = np.zeros(nm)
        self.e_melt = np.full(nm, np.inf)
        # yield model per material (impactflow.physics.registry.STRENGTH_MODELS kinds) and the
        # packed Collins row [Y_0, mu_i, Y_M, Y_d0, mu_d] (zeros for von Mises)
        self.strength_kind = np.full(nm, STRENGTH_VON_MISES, np.int64)
        self.yield_rows = np.zeros((nm, len(COLLINS_ROW)))
        # 1 where damage relieves S in the momentum equation, (1 - D) S (von Mises, Benz & Asphaug
        # 1995); 0 where damage acts through the yield surface (Collins et al. 2004)
        self.damage_relieves_stress = np.ones(nm, np.int64)
        for k, mat in enumerate(self.materials):
            if getattr(mat, "has_strength", False):
                self.mu[k] = mat.shear_modulus
                self.K[k] = mat.bulk_modulus
                if getattr(mat, "strength_model", "von_mises") == "collins":
                    self.strength_kind[k] = STRENGTH_COLLINS
                    self.yield_rows[k] = [getattr(mat, f) for f in COLLINS_ROW]
                    self.Y0[k] = mat.strength_limit  # the stress criterion's scale
                    self.damage_relieves_stress[k] = 0
                else:
                    self.Y0[k] = mat.yield_stress
                if mat.melt_energy:
                    self.e_melt[k] = mat.melt_energy
            kind, params = eos_mod.pack(mat)
            self.eos_kind[k] = kind
            self.eos_params[k] = params
            # strengthless materials carry no tension; nor does a Collins material without
            # fracture parameters (a granular, already damaged solid: nothing else would limit it)
            granular = (getattr(mat, "strength_model", "von_mises") == "collins"
                        and not getattr(mat, "has_fracture", False))
            if getattr(mat, "has_strength", False) and not granular:
                self.tension_rho_min[k] = stepping.TENSION_DENSITY_LIMIT * mat.rho0
            if getattr(mat, "has_strength", False):
                self.strength_rho_min[k] = STRENGTH_DENSITY_LIMIT * mat.rho0


@dataclass
class StepRecord:
    step: int
    time: float
    dt: float
    criterion: str
    particle: int


@dataclass
class RunStats:
    steps: int = 0
    wall_time_s: float = 0.0
    limiting: dict = field(default_factory=dict)  # criterion -> number of steps it limited
    pairs: int = 0  # neighbour-list entries the pair loops visited, summed over all rate evaluations
    neighbour_builds: int = 0  # neighbour lists built (with a Verlet skin: fewer than rate evaluations)
    # wall time (s) by phase of the step: neighbour search (RZ: with the axis's mirror
    # images), pair loops (with the hoop terms), per-particle kernels (EOS, stress scale,
    # strength, damage and porosity rates and projections, dt criteria, body forces),
    # integration (dt choice, updates, h and periodic clamps, finiteness check)
    phase_s: dict = field(default_factory=lambda: dict.fromkeys(PHASES, 0.0))


PHASES = ("neighbours", "pair_loops", "particle_kernels", "integration")


class Simulation:
    """Integrates a `Particles` set with the physics of a `Physics` spec."""

    def __init__(self, particles, materials, physics, v_drive=None, damping=None, h_cap=None):
        """damping: per-particle drag coefficient sigma (1/s) of an absorbing layer
        (engine.boundary), None for none; h_cap: per-particle upper bound of h (m), replacing
        physics.h_max (graded resolution: each particle's cap follows its own spacing)."""
        self.p = particles
        self.mt = materials if isinstance(materials, MaterialTable) else MaterialTable(materials)
        self.ph = physics
        self.dim = particles.dim
        if physics.dim != self.dim:
            raise ValueError(f"physics.dim = {physics.dim} but particles are {self.dim}-D")
        if physics.geometry not in ("cartesian", "rz"):
            raise ValueError(f"physics.geometry must be 'cartesian' or 'rz' (got {physics.geometry!r})")
        self.rz = physics.geometry == "rz"
        if physics.symmetry not in ("none", "mirror_y"):
            raise ValueError(f"physics.symmetry must be 'none' or 'mirror_y' (got {physics.symmetry!r})")
        self.mirror_y = physics.symmetry == "mirror_y"
        # the image extension (engine.axis.MirrorExtension) and the axis its mirror plane is normal to:
        # RZ's r = 0 (axis 0, with ring factors), a 3-D half domain's y = 0 (axis 1); None: no images
        self.axis = None
        self.mirror_axis = 0 if self.rz else (1 if self.mirror_y else None)
        if self.mirror_y:
            if self.rz or self.dim != 3:
                raise ValueError("physics.symmetry = 'mirror_y' needs 3-D cartesian particles")
            if particles.n and float(particles.x[:, 1].min()) < 0.0:
                raise ValueError("physics.symmetry = 'mirror_y': a particle has y < 0 (the half domain is y >= 0)")
            if physics.box:
                raise ValueError("physics.symmetry = 'mirror_y' has no periodic box")
            if physics.grad_h:
                raise ValueError("physics.symmetry = 'mirror_y' does not support grad_h")
            self.axis = MirrorExtension(axis=1, dim=3, ring=False)
        if self.rz:
            if self.dim != 2:
                raise ValueError("physics.geometry = 'rz' needs 2-D (r, z) particles")
            if particles.n and float(particles.x[:, 0].min()) < 0.0:
                raise ValueError("physics.geometry = 'rz': a particle has r < 0")
            if physics.box:
                raise ValueError("physics.geometry = 'rz' has no periodic box")
            if physics.artificial_stress > 0.0:
                raise ValueError("physics.geometry = 'rz' does not support the artificial stress")
            # the least radius in 2 pi r and 1/r depends on the density's form (engine.axis)
            self.axis = MirrorExtension(R_FLOOR_FRACTION if physics.density == "summation"
                                        else R_FLOOR_FRACTION_CONTINUITY)
        self.kernel = KERNEL_NAMES[physics.kernel]
        self._pair_sw = {}  # the pair loop's switch record per dimension (_pair_physics)
        box = tuple(physics.box) if physics.box else (0.0,) * self.dim
        self.box = np.asarray(box, np.float64)
        self.v_drive = None if v_drive is None else np.ascontiguousarray(v_drive, np.float64)
        if damping is not None:
            damping = np.ascontiguousarray(damping, np.float64)
            if damping.shape != (particles.n,) or not np.all(np.isfinite(damping)) or np.any(damping < 0):
                raise ValueError("damping must be one finite sigma >= 0 (1/s) per particle")
            if not np.any(damping > 0):
                damping = None
        self.damping = damping
        # the drag is explicit: stable while sigma dt < 1; keep sigma_max dt <= DAMPING_DT_FRACTION
        self.dt_damping = DAMPING_DT_FRACTION / float(damping.max()) if damping is not None else np.inf
        # momentum (kg m/s) and kinetic energy (J) the absorbing layer has taken out, and their rates
        self.absorbed_momentum = np.zeros(particles.dim)
        self.absorbed_energy = 0.0
        self._absorb_rate_p = np.zeros(particles.dim)
        self._absorb_rate_e = np.zeros(1)
        # gravity (m/s^2) and the constant support of the boundary layer (m/s^2 per particle, None:
        # none); the impulse (kg m/s) and work (J) of these external forces, and their rates
        self.gravity = float(physics.gravity)
        if not (self.gravity >= 0.0 and np.isfinite(self.gravity)):
            raise ValueError(f"physics.gravity must be finite and >= 0 m/s^2 (got {physics.gravity!r})")
        self.support = None
        self.external_momentum = np.zeros(particles.dim)
        self.external_work = 0.0
        self._ext_rate_p = np.zeros(particles.dim)
        self._ext_rate_e = np.zeros(1)
        # what crossed ejecta taken out of the computation carried (`remove_particles`): kg, kg m/s, J
        self.removed_mass = 0.0
        self.removed_momentum = np.zeros(particles.dim)
        self.removed_energy = 0.0
        self.removed_count = 0
        n, d = particles.n, self.dim
        self.P = np.zeros(n)
        self.cs = np.zeros(n)
        self.mu_max = np.zeros(n)
        # per-particle dt limit (s) and the criterion that sets it (an index into
        # stepping.CRITERIA); float32: 7 significant digits of a step are plenty
        self.dt_min = np.full(n, np.inf, np.float32)
        self.dt_crit = np.zeros(n, np.int8)
        # time derivatives of the evolved fields at the last evaluated state; the rate of
        # x is that state's velocity array itself (no copy), see `x_rate`
        self.rates = {"v": np.zeros((n, d)), "rho": np.zeros(n), "e": np.zeros(n), "h": np.zeros(n)}
        self.x_rate = None
        self.neighbours = NeighbourSearch()
        # the late stage (engine.late_stage): reference densities of the soft EOS (kg/m^3, None before
        # the first stage), its stages, and the models it freezes
        self.rho_ref = None
        self.soft_stages = []
        self.porosity_frozen = False
        self.damage_frozen = False
        skin = float(physics.neighbour_skin)
        if not (skin >= 0.0 and np.isfinite(skin)):
            raise ValueError(f"physics.neighbour_skin must be finite and >= 0 (a fraction of h; got {physics.neighbour_skin!r})")
        # reused lists (a skin > 0), except with grad-h, whose lists follow its h solve
        self.verlet = VerletReference(skin, n, d) if skin > 0.0 and not physics.grad_h else None
        self._nbr = None
        self._order_real = None  # (n, the cell order of the real particles) of the current lists (`_real_order`)
        if self.axis is not None and self.verlet is not None:
            self._ext_x = np.zeros((0, d))
            self._ext_h = np.zeros(0)
        self.f_porous = None
        self.porous = bool(physics.porosity) and any(getattr(m, "has_porosity", False) for m in self.mt.materials)
        if not physics.porosity and any(getattr(m, "has_porosity", False) for m in self.mt.materials):
            raise ValueError("a material is porous (alpha_0 > 1) but physics.porosity is off: "
                             + ", ".join(m.name for m in self.mt.materials if getattr(m, "has_porosity", False)))
        if self.porous:
            self._setup_porosity(particles)
        elif particles.alpha is not None:
            if np.any(particles.alpha != 1.0):
                raise ValueError("particles carry a distention alpha != 1 but no material is porous")
            particles.alpha = None  # alpha = 1 everywhere: the non-porous model, no porosity code
        if physics.strength:
            self._setup_strength(particles)
        # the mid-step state shares every field that is not integrated in time
        # (the active-flaw count is monotone state updated at the mid-step)
        self.half = Particles(**{name: (val.copy() if name in EVOLVED and val is not None else val)
                                 for name, val in particles.__dict__.items() if name != "extra"})
        self.time = 0.0
        self.dt = None
        self.stats = RunStats()
        self.last_record = None  # the last step's StepRecord (no per-step list: a run takes 1e5-1e6 steps)
        if physics.e_floor is None:
            P0, c0 = self._eos(particles)
            vmax2 = float((particles.v ** 2).sum(axis=1).max()) if n else 0.0
            self.e_floor = 1e-2 * max(vmax2 + float((c0 ** 2).max()), 1e-30)
        else:
            self.e_floor = physics.e_floor
        self.rho_floor = float(physics.rho_floor)
        self._have_rates = False
        if physics.density not in ("continuity", "summation"):
            raise ValueError(f"physics.density must be 'continuity' or 'summation' (got {physics.density!r})")
        self.summation = physics.density == "summation"
        self._setup_gas_core(particles)
        self.fields = [f for f in particles.evolved() if not (self.summation and f == "rho")]
        self.h_max = physics.h_max if physics.h_max is not None else (
            physics.h_max_factor * float(particles.h.max()) if n else np.inf)
        self.h_cap = None if h_cap is None else np.ascontiguousarray(h_cap, np.float64)

    def _setup_gas_core(self, p):
        """Grad-h (engine.gradh) and the viscosity switch (engine.viscosity): their checks and arrays."""
        ph, n, d = self.ph, p.n, self.dim
        self.omega = None
        self.balsara = None
        self.gradv_hydro = None
        if ph.grad_h:
            why = [w for w, bad in (("density = 'summation'", not self.summation), ("evolve_h", not ph.evolve_h),
                                    ("no strength", ph.strength), ("cartesian geometry", self.rz),
                                    ("no mirror symmetry", self.mirror_y)) if bad]
            if why:
                raise ValueError("physics.grad_h needs " + ", ".join(why))
            if ph.h_eta > 0.0:
                self.h_eta = float(ph.h_eta)
            else:
                self.h_eta = float(np.median(p.h * (p.rho / p.m) ** (1.0 / d))) if n else 1.0
            self.omega = np.ones(n)
            self._h_built = np.empty(n)  # the h the grad-h neighbour lists are built for (m)
        if ph.av_switch:
            if not (0.0 <= ph.av_alpha_min <= ph.av_alpha and ph.av_alpha > 0.0 and ph.av_decay > 0.0):
                raise ValueError(f"physics.av_switch needs 0 <= av_alpha_min ({ph.av_alpha_min}) <= av_alpha "
                                 f"({ph.av_alpha}), av_alpha > 0 and av_decay > 0 ({ph.av_decay})")
            if p.visc_alpha is None:
                p.visc_alpha = np.full(n, float(ph.av_alpha))  # every particle starts fully viscous
            self.half.visc_alpha = p.visc_alpha.copy()
            self.rates["visc_alpha"] = np.zeros(n)
            # the level alpha decays to: av_alpha_min, or av_alpha where a particle carries shear
            # stress (set per evaluation by switch_floor unless the switch acts in solids too)
            self.alpha_floor = np.full(n, float(ph.av_alpha_min))
            self._floor_varies = bool(ph.strength and not ph.av_switch_solids)
        elif p.visc_alpha is not None:
            p.visc_alpha = None
            self.half.visc_alpha = None
        # the effective linear viscosity of the Courant criterion (rates.pair_rates' visc_c): only where
        # the switch or Balsara's limiter lowers alpha below alpha_AV
        if ph.courant_viscosity not in COURANT_VISCOSITY:
            raise ValueError(f"physics.courant_viscosity must be one of {', '.join(COURANT_VISCOSITY)}, "
                             f"not {ph.courant_viscosity!r}")
        # ('effective_late': allocated by the first soft-EOS stage, `soften`)
        self._visc_c_lowered = bool(ph.av_switch or ph.balsara)
        self.visc_c = np.zeros(n) if self._visc_c_lowered and ph.courant_viscosity == "effective" else None
        if ph.balsara:
            self.balsara = np.ones(n)
            if not ph.strength:  # RZ: (r, z, theta), L_tt = v_r/r from the hoop terms
                self.gradv_hydro = np.zeros((n, 3, 3) if self.rz else (n, d, d))

    def _gradh_density(self, p):
        """Solve h and rho of p together (engine.gradh), building the neighbour lists with
        GRADH_SEARCH x h and rebuilding while a solved h outgrows them; returns the lists."""
        h_built = self._h_built
        for attempt in range(6):
            np.multiply(p.h, GRADH_SEARCH, out=h_built)
            nbr_start, nbr_idx = self._neighbour_lists(p, h=h_built)
            flags = gradh_density(self.dim, self.kernel, p.x, p.m, p.h, self.h_eta, self.box, nbr_start,
                                  nbr_idx, self.neighbours.order, h_built, p.rho, self.omega)
            if flags >= 1_000_000_000:
                k = int(np.argmin(self.omega))
                raise SimulationError(
                    f"grad-h: h and rho did not converge for {flags // 1_000_000_000} particles at step "
                    f"{self.stats.steps}, t = {self.time:.6g} s (e.g. particle {k}: h = {p.h[k]:.4g} m, "
                    f"Omega = {self.omega[k]:.4g})")
            if flags == 0:
                return nbr_start, nbr_idx
        raise SimulationError(f"grad-h: smoothing lengths still growing after 6 neighbour searches at step "
                              f"{self.stats.steps}, t = {self.time:.6g} s")

    def _setup_porosity(self, p):
        """Per-material alpha(rho) tables and crush rows; alpha starts at each material's alpha_0."""
        self.pt = PorosityTable(self.mt.materials, self.mt.eos_kind, self.mt.eos_params)
        if p.alpha is None:
            p.alpha = self.pt.alpha_0[p.mat].copy()
        self.rates["alpha"] = np.zeros(p.n)
        self.f_porous = np.ones(p.n) if self.ph.strength else None

    def _setup_strength(self, p):
        """Allocate the solid-mechanics fields (docs/physics.md section 1) and seed flaws."""
        n, d = p.n, self.dim
        if self.rz:
            d = 3  # (r, z, theta): the hoop component S_tt is a stress of its own
        if p.S is None:
            p.S = np.zeros((n, d, d))
        self.rates["S"] = np.zeros((n, d, d))
        # the momentum equation's (1 - D)/alpha; ones (not None) without damage or porosity, so that every
        # solid scene calls one compiled variant of the pair loop (see _pair_physics)
        self.stress_scale = np.ones(n)
        self._scale_varies = bool(self.ph.fracture or self.porous)
        self.gradv = np.zeros((n, d, d))
        self.art = np.zeros((n, d, d)) if self.ph.artificial_stress > 0.0 else None
        self.corr = np.zeros((n, d, d)) if self.ph.gradient_correction else None
        if self.ph.fracture or self.porous:
            # a damage field for tensile fracture, or for compaction damage alone (eq 3.14-3.16:
            # crushed porous rock is damaged whether or not its flaws are modelled)
            if p.D13 is None:
                p.D13 = np.zeros(n)
            if p.flaw_start is None and self.ph.fracture:
                self.seed_flaws(p, self.ph.seed)
            elif p.flaw_start is None:
                p.flaw_start, p.flaw_eps = np.zeros(n + 1, np.int64), np.zeros(0, np.float32)
            if p.n_active is None:
                p.n_active = np.zeros(n, np.int32)
            self.rates["D13"] = np.zeros(n)

    def seed_flaws(self, p, seed):
        """Weibull flaws per material with fracture parameters (Benz & Asphaug 1995).

        Thresholds are stored as float32 (4 B per flaw, N ln N flaws): seven
        significant digits of a Weibull strain threshold are far below what
        k and m are known to, and the table is the largest per-particle field
        of a fractured solid after the stress tensors.
        """
        from ..physics import fracture
        n = p.n
        tables = []
        n_flaws = np.zeros(n, np.int64)
        for k, mat in enumerate(self.mt.materials):
            sel = np.nonzero(p.mat == k)[0]
            if sel.size == 0 or not getattr(mat, "has_fracture", False):
                continue
            vols = p.m[sel] / p.rho[sel]
            volume = float(np.sum(vols))
            if np.ptp(vols) > 1e-9 * float(np.mean(vols)):
                # unequal particles (graded resolution): each draws from its own volume
                table = fracture.seed_flaws_by_volume(vols, mat.weibull_k, mat.weibull_m, seed + k)
            else:
                table = fracture.seed_flaws(sel.size, volume, mat.weibull_k, mat.weibull_m, seed + k)
            n_flaws[sel] = table.n_flaws_per_particle
            tables.append((sel, table))
        flaw_start = np.zeros(n + 1, np.int64)
        np.cumsum(n_flaws, out=flaw_start[1:])
        flaw_eps = np.zeros(int(flaw_start[-1]), np.float32)
        for sel, table in tables:
            local_start = table.flaw_start[:-1]
            dest = np.repeat(flaw_start[sel] - local_start, table.n_flaws_per_particle) + np.arange(
                table.flaw_eps.size)
            flaw_eps[dest] = table.flaw_eps
        p.flaw_start, p.flaw_eps = flaw_start, flaw_eps

    # ------------------------------------------------------------------ pieces
    def _update_eos(self, p, P, cs):
        """P (Pa) and cs (m/s) of state p from the material table (and, after a late stage, the
        reference densities of its soft EOS)."""
        stepping.update_eos(p.mat, self.mt.eos_kind, self.mt.eos_params, self.mt.tension_rho_min,
                            p.rho, p.e, p.alpha, p.D13, P, cs, self.rho_ref)

    def _eos(self, p):
        P = np.empty(p.n)
        cs = np.empty(p.n)
        self._update_eos(p, P, cs)
        return P, cs

    def _pair_physics(self, dim):
        """The pair loop's switches (rates.PairPhysics) in ``dim`` dimensions.  The artificial conductivity's
        arrays (e, material) are passed to the loop either way and alpha_u = 0 turns it off: with None the loop
        would be compiled once more for every other combination of its optional inputs (a cold suite compiled
        13 variants of pair_rates, 5-23 s each), and the runtime test of alpha_u costs nothing measurable."""
        sw = self._pair_sw.get(dim)
        if sw is None:  # built once per run (the physics is fixed), not per evaluation
            ph = self.ph
            sw = self._pair_sw[dim] = pair_physics(dim, self.kernel, ph.av_alpha, ph.av_beta, ph.av_eta2,
                                                   ph.artificial_stress_n, ph.particle_spacing,
                                                   ph.conductivity or 0.0)
        return sw

    def evaluate_rates(self, p):
        """All time derivatives at state p, into self.rates; returns the pair count."""
        ph = self.ph
        phase = self.stats.phase_s
        t0 = time.perf_counter()
        nbr_s0 = phase["neighbours"]
        kern_s0 = phase["particle_kernels"]
        r = self.rates
        if self.rz:
            n_pairs = self._pair_loops_rz(p, t0)
        elif self.axis is not None:  # a 3-D half domain: the images across y = 0, no ring terms
            n_pairs, gradv, _ = self._pair_loops_mirrored(p, t0)
            self._cartesian_tail(p, gradv)
        else:
            if ph.grad_h:
                nbr_start, nbr_idx = self._gradh_density(p)
            else:
                nbr_start, nbr_idx = self._lists(p)
            t1 = time.perf_counter()
            phase["neighbours"] += t1 - t0
            if self.summation and not ph.grad_h:
                summation_density(self.dim, self.kernel, p.x, p.m, p.h, self.box, nbr_start, nbr_idx, p.rho,
                                  self.neighbours.order)
            t_k = time.perf_counter()
            self._update_eos(p, self.P, self.cs)
            if ph.strength:
                if self._scale_varies:
                    momentum_stress_scale(p.D13, p.alpha, self.stress_scale, p.mat, self.mt.damage_relieves_stress)
                if self.art is not None:
                    artificial_stress(self.P, p.S, self.stress_scale, p.rho, ph.artificial_stress, self.art)
            phase["particle_kernels"] += time.perf_counter() - t_k
            if ph.strength:
                if self.corr is not None:
                    gradient_correction(self.dim, self.kernel, p.x, p.m, p.rho, p.h, self.box, nbr_start,
                                        nbr_idx, self.corr, self.neighbours.order)
                pair_rates(self._pair_physics(self.dim), (p.x, p.v, p.m, p.rho, p.h, self.P, self.cs),
                           (self.box, nbr_start, nbr_idx, self.neighbours.order),
                           (r["rho"], r["v"], r["e"], self.mu_max), stress=p.S, stress_scale=self.stress_scale,
                           grad_corr=self.corr, art_stress=self.art, gradv=self.gradv, energy=p.e, mat=p.mat,
                           visc_alpha=p.visc_alpha, balsara=self.balsara, visc_c=self.visc_c)
                gradv = self.gradv
            else:
                pair_rates(self._pair_physics(self.dim), (p.x, p.v, p.m, p.rho, p.h, self.P, self.cs),
                           (self.box, nbr_start, nbr_idx, self.neighbours.order),
                           (r["rho"], r["v"], r["e"], self.mu_max), gradv=self.gradv_hydro, energy=p.e, mat=p.mat,
                           omega=self.omega, visc_alpha=p.visc_alpha, balsara=self.balsara, visc_c=self.visc_c)
                gradv = self.gradv_hydro
            self._cartesian_tail(p, gradv)
            n_pairs = int(nbr_start[-1])
        t2 = time.perf_counter()
        phase["pair_loops"] += (t2 - t0) - (phase["neighbours"] - nbr_s0) - (phase["particle_kernels"] - kern_s0)
        if self.gravity > 0.0 or self.support is not None:
            body_force(self.gravity, self.support, p.m, p.v, r["v"], p.driven, self._ext_rate_p, self._ext_rate_e)
        if p.driven is not None:
            stepping.hold_driven(p.driven, self.v_drive, p.v, r["v"])
        if self.damping is not None:
            damp(self.damping, p.m, p.v, r["v"], self._absorb_rate_p, self._absorb_rate_e)
        self.x_rate = p.v
        # the hydro criteria first: they set each particle's limit, the others lower it
        stepping.hydro_timesteps(self.dim, p.h, self.cs, self.mu_max, r["v"], p.e, r["e"], p.rho,
                                 r["rho"], ph.av_alpha, ph.av_beta, ph.courant, self.e_floor,
                                 p.driven, self.dt_min, self.dt_crit, self.rho_floor, self.visc_c)
        if self.porous and not self.porosity_frozen:
            pt = self.pt
            distention_rates(p.mat, pt.evolution, pt.alpha_0, pt.crush_kind, pt.crush_rows, pt.tab_start,
                             pt.rho_grid, pt.alpha_grid, pt.dalpha_grid, self.mt.eos_kind, self.mt.eos_params,
                             p.rho, p.e, p.alpha, self.P, r["rho"], r["e"], ph.courant, r["alpha"],
                             self.f_porous, self.dt_min, self.dt_crit)
        if ph.strength:
            alpha_0 = self.pt.alpha_0 if self.porous else None
            solid_rates(p.mat, self.mt.mu, self.mt.K, self.mt.Y0, self.mt.e_melt, self.mt.strength_kind,
                        self.mt.yield_rows, p.e, p.rho, p.h, self.P, p.S,
                        self.gradv, r["S"], self.f_porous, p.D13, p.n_active, p.flaw_start,
                        p.flaw_eps, r.get("D13"), p.alpha, r.get("alpha"), alpha_0,
                        ph.courant, self.dt_min, self.dt_crit, self.mt.strength_rho_min)
            if self.damage_frozen and "D13" in r:  # the late stage: no new damage (engine.late_stage)
                r["D13"][:] = 0.0
        phase["particle_kernels"] += time.perf_counter() - t2
        return n_pairs

    def _cartesian_tail(self, p, gradv):
        """After a cartesian evaluation's pair loops: the next shear limiter, the switch's rates, dh/dt."""
        ph, r = self.ph, self.rates
        if self.balsara is not None:  # the next evaluation's shear limiter
            balsara_factors(self.dim, gradv, self.cs, p.h, self.balsara)
        if ph.av_switch:
            self._switch_rates(p)
        if ph.evolve_h:
            stepping.smoothing_length_rate(self.dim, p.h, p.rho, r["rho"], r["h"])
        else:
            r["h"][:] = 0.0

    def _pair_loops_mirrored(self, p, t0):
        """The pair loops over the particles and their mirror images (engine.axis.MirrorExtension: RZ's
        axis with its ring factors, or a 3-D half domain's plane y = 0); the real particles' rates into
        self.rates.  Returns (pair count, the velocity gradient written (None: none), the stress scale)."""
        ph, r, ax = self.ph, self.rates, self.axis
        phase = self.stats.phase_s
        nbr_start, nbr_idx = self._mirror_lists(p)
        n, d = p.n, self.dim
        order = self._real_order(n)  # the images are neighbours only: their own sums are not needed
        phase["neighbours"] += time.perf_counter() - t0
        if self.summation:
            summation_density(d, self.kernel, ax.x, ax.mu, ax.h, self.box, nbr_start, nbr_idx, ax.rho, order)
            p.rho[:] = ax.rho[:n]
        t_k = time.perf_counter()
        self._update_eos(p, self.P, self.cs)
        scale = None
        if ph.strength:
            if self._scale_varies:
                momentum_stress_scale(p.D13, p.alpha, self.stress_scale, p.mat, self.mt.damage_relieves_stress)
            scale = self.stress_scale
        phase["particle_kernels"] += time.perf_counter() - t_k
        ax.fill_state(p, self.P, self.cs, scale, conduction=True, balsara=self.balsara)  # see _pair_physics
        art = None
        if ph.strength and self.art is not None:  # of the images' mirrored S (RZ refuses the artificial stress)
            art = ax.art_buffer()
            artificial_stress(ax.P, ax.S, ax.scale, ax.rho, ph.artificial_stress, art)
        corr = None
        if ph.strength and self.corr is not None:
            gradient_correction(d, self.kernel, ax.x, ax.mu, ax.rho, ax.h, self.box, nbr_start, nbr_idx,
                                ax.corr, order)
            corr = ax.corr
        pair_rates(self._pair_physics(d), (ax.x, ax.v, ax.m, ax.rho, ax.h, ax.P, ax.cs),
                   (self.box, nbr_start, nbr_idx, order), (ax.drho, ax.dv, ax.de, ax.mu_max),
                   stress=ax.S, stress_scale=ax.scale, grad_corr=corr, art_stress=art,
                   gradv=ax.gradv if (ph.strength or self.balsara is not None) else None,
                   ring=ax.ring, ring_grad=ax.ring_grad, drho_area=ax.drho_area, energy=ax.e, mat=ax.mat,
                   visc_alpha=ax.visc_alpha, balsara=ax.balsara, visc_c=None if self.visc_c is None else ax.visc_c)
        r["rho"][:] = ax.drho[:n]
        r["v"][:] = ax.dv[:n]
        r["e"][:] = ax.de[:n]
        self.mu_max[:] = ax.mu_max[:n]
        if self.visc_c is not None:
            self.visc_c[:] = ax.visc_c[:n]
        if art is not None:
            self.art[:] = art[:n]
        gradv = None
        if ph.strength:
            self.gradv[:, :d, :d] = ax.gradv[:n]
            gradv = self.gradv
        elif self.balsara is not None:
            self.gradv_hydro[:, :d, :d] = ax.gradv[:n]
            gradv = self.gradv_hydro
        return int(nbr_start[n]), gradv, scale

    def _real_order(self, n):
        """The neighbour search's cell order of the extended set restricted to the real particles (< n): taken
        once per list build (reused lists reuse it), not at every evaluation."""
        cached = self._order_real
        if cached is None or cached[0] != n:
            order = self.neighbours.order
            cached = self._order_real = (n, order[order < n])
        return cached[1]

    def _pair_loops_rz(self, p, t0):
        """The pair loops of an RZ evaluation over the particles and their mirror images across
        the axis (`_pair_loops_mirrored`), then the hoop terms; returns the pair count."""
        ph, r, ax = self.ph, self.rates, self.axis
        n = p.n
        n_pairs, gradv, scale = self._pair_loops_mirrored(p, t0)
        hoop_terms(p.x, p.v, p.rho, p.h, self.P, p.S, scale, ax.drho_area[:n], ax.ring_grad[:n], r["rho"],
                   r["v"], r["e"], gradv, r["h"] if ph.evolve_h else None, ax.floor_fraction)
        if not ph.evolve_h:
            r["h"][:] = 0.0
        if self.balsara is not None:  # the next evaluation's shear limiter: div v with v_r/r, the (r, z) curl
            balsara_factors(3, gradv, self.cs, p.h, self.balsara)
        if ph.av_switch:  # with the hoop terms' v_r/r in the compression rate
            self._switch_rates(p)
        return n_pairs

    def _switch_rates(self, p):
        """The viscosity switch's d alpha/dt (engine.viscosity), its floor per particle first."""
        ph = self.ph
        if self._floor_varies:
            switch_floor(p.mat, self.mt.mu, self.mt.e_melt, self.mt.strength_kind, p.e, p.D13,
                         float(ph.av_alpha_min), float(ph.av_alpha), self.alpha_floor)
        switch_rates(p.h, self.cs, p.rho, self.rates["rho"], p.visc_alpha, self.alpha_floor, ph.av_alpha,
                     ph.av_decay, self.rates["visc_alpha"])

    def _lists(self, p):
        """Neighbour lists valid for state p (cartesian): rebuilt from p when the skin is used up, else
        the last ones (Verlet lists); without a skin, rebuilt every time."""
        vl = self.verlet
        if vl is None:
            self.stats.neighbour_builds += 1
            return self._neighbour_lists(p)
        if vl.update(p.x, p.h, self.box, p.v, self.dt):
            self._nbr = self._neighbour_lists(p, vl.x, vl.build_h())
            vl.built = True
            self.stats.neighbour_builds += not vl.restored
        return self._nbr

    def _mirror_lists(self, p):
        """The image extension of p (engine.axis.MirrorExtension) and its neighbour lists: with a skin, the
        mirrored particles and the lists are those of the reference state until its skin is used up."""
        ax, vl = self.axis, self.verlet
        if vl is None:
            ax.build(p)
            self.stats.neighbour_builds += 1
            return self._neighbour_lists(p, ax.x, ax.h)
        if vl.update(p.x, p.h, self.box, p.v, self.dt):
            hb = vl.build_h()
            g = ghost_indices(vl.x, hb, ax.axis)
            ne = p.n + g.size
            if self._ext_h.size < ne:
                cap = int(1.1 * ne) + 16
                self._ext_x = np.empty((cap, self.dim))
                self._ext_h = np.empty(cap)
            xe, he = mirror_positions(vl.x, g, ax.axis, self._ext_x[:ne]), self._ext_h[:ne]
            he[:p.n] = hb
            he[p.n:] = hb[g]
            self._nbr = self._neighbour_lists(p, xe, he)
            vl.ghosts = g
            vl.built = True
            self.stats.neighbour_builds += not vl.restored
        ax.build(p, vl.ghosts)
        return self._nbr

    def neighbour_reference(self):
        """(x_ref, h_ref, skins) the reused lists were built for (a restart saves them), or None."""
        vl = self.verlet
        if vl is None or not vl.valid:
            return None
        return vl.x, vl.h, vl.s

    def restore_neighbour_reference(self, x, h, s=None):
        """A restart: the next evaluation builds the lists from the saved reference (s: its skins; None
        for a restart written before they were saved), as the uninterrupted run had them."""
        if self.verlet is not None:
            self.verlet.restore(x, h, s)

    def _neighbour_lists(self, p, x=None, h=None):
        """Neighbour lists of p (or of the positions x and smoothing lengths h given: RZ's extended set)."""
        self._order_real = None  # the new lists' cell order (`_real_order`)
        try:
            return self.neighbours.build(p.x if x is None else x, p.h if h is None else h, self.box)
        except ValueError as exc:
            raise SimulationError(f"{exc}, at step {self.stats.steps}, t = {self.time:.6g} s; stopping instead "
                                  f"of writing NaN") from None

    def _rate(self, name):
        return self.x_rate if name == "x" else self.rates[name]

    def saved_rates(self):
        """The rates a restart needs (x's rate, the last evaluated velocity, included)."""
        out = dict(self.rates)
        if self.x_rate is not None:
            out["x"] = self.x_rate
        return out

    def restore_rates(self, saved):
        """Rates from `saved_rates` (a restart): x's rate goes into the mid-step state's v,
        which the next predictor reads before overwriting it."""
        for k, a in self.rates.items():
            a[...] = saved[k]
        if "x" in saved:
            self.half.v[...] = saved["x"]
            self.x_rate = self.half.v

    def _check_finite(self, p, step):
        for name in p.evolved():
            arr = getattr(p, name)
            k = stepping.first_nonfinite(arr.reshape(-1))
            if k >= 0:
                part = k // max(1, arr.size // p.n)
                crit = self.last_record.criterion if self.last_record is not None else "none"
                raise SimulationError(
                    f"non-finite {name} at step {step}, t = {self.time:.6g} s, particle {part} "
                    f"(last dt {self.dt:.3g} s limited by {crit}); stopping instead of writing NaN")

    def _next_dt(self):
        dt, crit, part = stepping.min_timestep(self.dt_min, self.dt_crit)
        return dt, stepping.CRITERIA[crit], int(part)

    # ------------------------------------------------------------------ stepping
    def step(self, dt_max=np.inf):
        """Advance one step (at most dt_max); returns the StepRecord."""
        p, half = self.p, self.half
        if not self._have_rates:
            self.stats.pairs += self.evaluate_rates(p)
            self._have_rates = True
        t_a = time.perf_counter()
        kern_s0 = self.stats.phase_s["particle_kernels"]
        dt, crit, part = self._next_dt()
        if dt > self.dt_damping:
            dt, crit, part = self.dt_damping, "damping", int(np.argmax(self.damping))
        if dt > dt_max:
            dt, crit = dt_max, "output"
        if not (dt > self.ph.dt_min) or not np.isfinite(dt):
            raise SimulationError(
                f"time step {dt:.3g} s at step {self.stats.steps}, t = {self.time:.6g} s is below "
                f"the floor dt_min = {self.ph.dt_min:.3g} s (limited by {crit} at particle {part})")
        fields = self.fields
        # predictor: half step with the last rates (positions with current velocities)
        for name in fields:  # x first: its rate (the last state's v) is read before half.v changes
            y = getattr(p, name)
            stepping.axpy(getattr(half, name).reshape(-1), y.reshape(-1), 0.5 * dt, self._rate(name).reshape(-1))
        self._project(half)
        t_b = time.perf_counter()
        kern_b = self.stats.phase_s["particle_kernels"]
        self.stats.pairs += self.evaluate_rates(half)
        t_c = time.perf_counter()
        kern_c = self.stats.phase_s["particle_kernels"]
        # corrector: full step with the mid-step rates
        for name in fields:
            y = getattr(p, name)
            stepping.axpy(y.reshape(-1), y.reshape(-1), dt, self._rate(name).reshape(-1))
        self._project(p)
        if self.damping is not None:  # what the mid-step drag took out over this step
            self.absorbed_momentum += dt * self._absorb_rate_p
            self.absorbed_energy += dt * float(self._absorb_rate_e[0])
        if self.gravity > 0.0 or self.support is not None:  # what gravity and the support put in
            self.external_momentum += dt * self._ext_rate_p
            self.external_work += dt * float(self._ext_rate_e[0])
        self.time += dt
        self.dt = dt
        self.stats.steps += 1
        self.stats.limiting[crit] = self.stats.limiting.get(crit, 0) + 1
        rec = StepRecord(self.stats.steps, self.time, dt, crit, part)
        self.last_record = rec
        self._check_finite(p, self.stats.steps)
        # the projections inside _project are particle kernels (timed there)
        self.stats.phase_s["integration"] += ((t_b - t_a) + (time.perf_counter() - t_c) - (kern_b - kern_s0)
                                              - (self.stats.phase_s["particle_kernels"] - kern_c))
        return rec

    def _project(self, p):
        """Constraints after an update: h bounds, periodic wrap, prescribed velocities."""
        if self.ph.evolve_h:
            if self.h_cap is not None:
                stepping.clamp_each(p.h, self.ph.h_min, self.h_cap)
            else:
                stepping.clamp_array(p.h, self.ph.h_min, self.h_max)
        if self.rho_floor > 0.0 and not self.summation:
            # debris expanded past the floor keeps the floor density (docs/physics.md section 7's X_min for rho)
            stepping.clamp_array(p.rho, self.rho_floor, np.inf)
        if p.visc_alpha is not None:  # the switch's alpha stays in [av_alpha_min, av_alpha]
            stepping.clamp_array(p.visc_alpha, self.ph.av_alpha_min, self.ph.av_alpha)
        if self.box.any():
            stepping.wrap_periodic(p.x, self.box)
        if self.rz:
            reflect_at_plane(p.x, p.v, 0)
        elif self.mirror_y:  # the image's state: y, v_y, S_xy and S_yz flipped
            reflect_at_plane(p.x, p.v, 1, p.S)
        if p.driven is not None:
            stepping.hold_driven(p.driven, self.v_drive, p.v, self.rates["v"])
        t_k = time.perf_counter()
        if self.porous and not self.porosity_frozen:
            pt = self.pt
            project_distention(p.mat, pt.evolution, pt.alpha_0, pt.crush_kind, pt.crush_rows, pt.tab_start,
                               pt.rho_grid, pt.alpha_grid, self.mt.eos_kind, self.mt.eos_params, p.rho, p.e,
                               p.alpha)
        if self.ph.strength:
            solid_project(p.mat, self.mt.Y0, self.mt.e_melt, self.mt.strength_kind, self.mt.yield_rows, self.P,
                          p.e, p.S, p.D13, p.n_active, p.flaw_start,
                          p.alpha, self.pt.alpha_0 if self.porous else None, p.rho, self.mt.strength_rho_min)
        self.stats.phase_s["particle_kernels"] += time.perf_counter() - t_k

    def run(self, t_end, callback=None, every=None, on_step=None):
        """Integrate to t_end (s). callback(sim) is called at t = 0, every `every` s and at t_end;
        on_step(sim, record) after every step (progress reporting)."""
        t0 = time.perf_counter()
        next_out = self.time + every if every else np.inf
        last_cb = self.time
        if callback is not None:
            callback(self)
        eps = 1e-12 * max(t_end, 1e-300)
        while self.time < t_end - eps:
            if self.stats.steps >= self.ph.max_steps:
                raise SimulationError(
                    f"step cap max_steps = {self.ph.max_steps} reached at t = {self.time:.6g} s "
                    f"of {t_end:.6g} s (last dt {self.dt:.3g} s limited by {self.last_record.criterion})")
            # the cap is on this process's whole run: every earlier call's wall time counts
            if self.stats.wall_time_s + (time.perf_counter() - t0) > self.ph.max_wall_s:
                raise WallCapReached(
                    f"wall-clock cap max_wall_s = {self.ph.max_wall_s:.4g} s reached at step "
                    f"{self.stats.steps}, t = {self.time:.6g} s of {t_end:.6g} s", self.time, self.stats.steps)
            target = min(t_end, next_out)
            rec = self.step(dt_max=target - self.time)
            if on_step is not None:
                on_step(self, rec)
            if callback is not None and self.time >= next_out - eps:
                self.refresh()
                callback(self)
                last_cb = self.time
                next_out += every
        self.refresh()
        if callback is not None and self.time > last_cb:
            callback(self)
        self.stats.wall_time_s += time.perf_counter() - t0
        return self

    def refresh(self):
        """Make the derived fields of the current state current: P and cs (and
        rho in summation mode), which the step leaves at the mid-step state."""
        p = self.p
        if self.ph.grad_h:
            self._gradh_density(p)
        elif self.summation:
            self._summation_density(p)
        self._update_eos(p, self.P, self.cs)

    def set_summation_density(self):
        """Replace rho by the SPH summation density of the current positions (with grad-h: h and
        rho solved together)."""
        if self.ph.grad_h:
            self._gradh_density(self.p)
        else:
            self._summation_density(self.p)
        self._have_rates = False

    def _summation_density(self, p):
        """p.rho = the SPH summation density of the current positions (RZ: of the area masses; RZ and a
        half domain: with the mirror images)."""
        if self.axis is not None:
            nbr_start, nbr_idx = self._mirror_lists(p)
            ax = self.axis
            summation_density(self.dim, self.kernel, ax.x, ax.mu, ax.h, self.box, nbr_start, nbr_idx, ax.rho,
                              self._real_order(p.n))
            p.rho[:] = ax.rho[:p.n]
            return
        nbr_start, nbr_idx = self._lists(p)
        summation_density(self.dim, self.kernel, p.x, p.m, p.h, self.box, nbr_start, nbr_idx, p.rho,
                          self.neighbours.order)

    # ------------------------------------------------------------------ diagnostics
    def soften(self, sound_speed, rho_ref=None):
        """A late stage (engine.late_stage): every material becomes linear, P_s = c^2 (rho_s - rho_ref)
        for c = ``sound_speed`` (m/s), bulk modulus K = rho0 c^2 (rho0 the material's matrix density), the
        shear modulus scaled with K, S kept, distention and damage frozen, the absorbing layer's drag scaled
        with the wave speed.  rho_ref (kg/m^3 per particle): computed so that P is continuous (None),
        or given (a restart).  Returns the stage's record (dict, SI)."""
        from . import late_stage
        p, mt = self.p, self.mt
        if np.any(mt.eos_kind == eos_mod.EOS_IDEAL_GAS):
            raise ValueError("the late stage's soft EOS needs a solid EOS with a reference density (not the ideal gas)")
        self.refresh()  # P of the present state, from the present EOS
        P_before = self.P.copy()
        c_before = float(self.cs.max()) if p.n else 0.0
        K_new = mt.eos_params[:, 0] * float(sound_speed) ** 2  # rho0 is slot 0 of Tillotson and Murnaghan rows
        K_old = np.where(mt.K > 0.0, mt.K, K_new)
        if rho_ref is None:
            rho_ref = np.empty(p.n)
            c2 = np.full(len(mt.materials), float(sound_speed) ** 2)
            late_stage.soft_reference_density(p.mat, c2, p.rho, p.alpha, self.P, p.D13,
                                              np.ascontiguousarray(mt.eos_params[:, 0]), mt.tension_rho_min, rho_ref)
        # the absorbing layer's wave speed scales as sqrt(K) (the Poisson ratio is kept)
        k_layer = int(p.mat[int(np.argmax(self.damping))]) if self.damping is not None else 0
        wave_ratio = (math.sqrt(float(K_new[k_layer] / K_old[k_layer])) if mt.K[k_layer] > 0.0
                      else float(sound_speed) / max(c_before, 1e-300))
        for k in range(len(mt.materials)):
            rho0 = mt.eos_params[k, 0]
            mt.eos_kind[k] = eos_mod.EOS_MURNAGHAN
            mt.eos_params[k, :] = 0.0
            mt.eos_params[k, 0], mt.eos_params[k, 1], mt.eos_params[k, 2] = rho0, K_new[k], 1.0
            if mt.K[k] > 0.0:
                mt.mu[k] *= K_new[k] / mt.K[k]
                mt.K[k] = K_new[k]
        self.rho_ref = np.ascontiguousarray(rho_ref, np.float64)
        if (self.visc_c is None and self._visc_c_lowered and self.ph.courant_viscosity == "effective_late"):
            # the shock has decayed: from here on the Courant criterion pays the viscosity the switch leaves
            # (docs/resolution.md section 8: the lever's error arises before the late stage)
            self.visc_c = np.zeros(p.n)
        self.porosity_frozen = self.porous
        if self.porous:
            self.rates["alpha"][:] = 0.0
        self.damage_frozen = "D13" in self.rates
        if self.damping is not None:
            self.damping *= min(1.0, wave_ratio)
            self.dt_damping = DAMPING_DT_FRACTION / float(self.damping.max())
        self.refresh()
        jump = float(np.max(np.abs(self.P - P_before))) if p.n else 0.0
        self._have_rates = False
        rec = dict(time=self.time, sound_speed=float(sound_speed), sound_speed_before=c_before,
                   bulk_modulus={m.name: float(K_new[k]) for k, m in enumerate(mt.materials)},
                   pressure_jump_max=jump, pressure_max=float(np.max(np.abs(P_before))) if p.n else 0.0,
                   damping_scale=min(1.0, wave_ratio))
        self.soft_stages.append(rec)
        return rec

    # per-particle arrays of the simulation (not of the Particles): what `remove_particles` subsets
    _PER_PARTICLE = ("P", "cs", "mu_max", "visc_c", "dt_min", "dt_crit", "damping", "h_cap", "support", "rho_ref", "omega",
                     "_h_built", "balsara", "gradv_hydro", "f_porous", "stress_scale", "gradv", "art", "corr",
                     "alpha_floor")

    def remove_particles(self, gone):
        """Take the particles of the boolean mask ``gone`` out of the computation (crossed ejecta, booked
        by the caller): every per-particle array is subset, their mass, momentum and energy (kinetic plus
        internal, J) go to ``removed_*`` and stay in `totals_with_absorbed`, and the next step builds its
        neighbour lists anew.  The remaining particles keep their state and last rates, so the step
        pipeline goes on as before.  Returns the index array of the particles kept."""
        gone = np.asarray(gone, bool)
        p, n = self.p, self.p.n
        if gone.shape != (n,):
            raise ValueError(f"remove_particles: a mask of {n} particles is needed (got shape {gone.shape})")
        keep = np.flatnonzero(~gone)
        if keep.size == n:
            return keep
        m, v, e = p.m[gone], p.v[gone], p.e[gone]
        mom = np.sum(m[:, None] * v, axis=0)
        if self.mirror_axis is not None:
            mom[self.mirror_axis] = 0.0  # a ring's net radial momentum is zero; a pair's p_y too
        self.removed_mass += float(np.sum(m))
        self.removed_momentum += mom
        self.removed_energy += float(np.sum(m * (0.5 * np.sum(v * v, axis=1) + e)))
        self.removed_count += int(gone.sum())
        self._keep_only(keep)
        return keep

    def _keep_only(self, keep):
        """Subset every per-particle array (Particles, the mid-step state, rates, `_PER_PARTICLE`) to the
        index array ``keep``; the next step builds its neighbour lists anew."""
        p, n = self.p, self.p.n
        x_rate_is_half = self.x_rate is self.half.v
        _subset_particles(p, keep)
        _subset_particles(self.half, keep)
        # the mid-step state shares every field that is not integrated in time
        for name, val in p.__dict__.items():
            if name not in EVOLVED and name != "extra":
                setattr(self.half, name, val)
        self.rates = {k: np.ascontiguousarray(a[keep]) for k, a in self.rates.items()}
        self.x_rate = None if self.x_rate is None else (self.half.v if x_rate_is_half else p.v)
        for name in self._PER_PARTICLE:
            a = getattr(self, name, None)
            if isinstance(a, np.ndarray) and a.shape[:1] == (n,):
                setattr(self, name, np.ascontiguousarray(a[keep]))
        if self.verlet is not None:
            self.verlet = VerletReference(self.verlet.skin, keep.size, self.dim, self.verlet.travel_steps)
            self._nbr = None

    def merge_particles(self, labels):
        """Coarsen (engine.coarsen): each group of ``labels`` (0..G-1 per particle, -1: left as it is)
        becomes one particle in its first member's slot, with the group's mass, momentum, total energy,
        volume, matrix volume, damage and flaws (`coarsen.merged_state`, `coarsen.merged_flaws`); its h cap
        is combined as h is, its soft-EOS reference density (a late stage) set so that its pressure is the
        members' volume-weighted mean.  Mass, momentum and energy totals are unchanged.  Returns (keep, the
        index array of the particles that remain, in the old numbering; heat J, the kinetic energy of the
        members' relative motion that became internal energy)."""
        from . import coarsen, late_stage
        p = self.p
        labels = np.asarray(labels, np.int64)
        if labels.shape != (p.n,):
            raise ValueError(f"merge_particles: a label per particle is needed ({p.n}; got shape {labels.shape})")
        if not np.any(labels >= 0):
            return np.arange(p.n), 0.0
        dim = p.dim
        rep, keep = coarsen.representatives(labels)
        if np.any(p.mat[rep][labels[labels >= 0]] != p.mat[labels >= 0]):
            raise ValueError("merge_particles: a group mixes materials")
        vol_k = p.m / p.rho  # the members' volumes, before the merged state overwrites the representatives
        new = coarsen.merged_state(labels, p.x, p.v, p.m, p.rho, p.e, p.h, dim, S=p.S, D13=p.D13,
                                   alpha=p.alpha, visc_alpha=p.visc_alpha)
        # the Lagrangian records of p.extra: the initial position (centre of mass) and spacing (as h); ids stay
        if "x0" in p.extra:
            new["x0"] = coarsen.group_sums(labels, p.m[:, None] * p.extra["x0"]) / new["m"][:, None]
        if "spacing0" in p.extra:
            new["spacing0"] = coarsen.group_sums(labels, p.extra["spacing0"] ** dim) ** (1.0 / dim)
        for name in ("x", "v", "m", "rho", "e", "h", "S", "D13", "alpha", "visc_alpha"):
            if name in new:
                getattr(p, name)[rep] = new[name]
        for name in ("x0", "spacing0"):
            if name in new:
                p.extra[name][rep] = new[name]
        if p.flaw_start is not None:
            p.flaw_start, p.flaw_eps, n_act = coarsen.merged_flaws(labels, rep, p.flaw_start, p.flaw_eps,
                                                                  p.n_active)
            p.n_active[...] = n_act
        if self.h_cap is not None:
            self.h_cap[rep] = coarsen.group_sums(labels, self.h_cap ** dim) ** (1.0 / dim)
        if self.rho_ref is not None:  # a late stage: the merged particle's pressure is its members' mean
            P_mean = coarsen.group_sums(labels, vol_k * self.P) / coarsen.group_sums(labels, vol_k)
            c2 = self.mt.eos_params[:, 1] / self.mt.eos_params[:, 0]  # the soft rows: K0 / rho0 (m^2/s^2)
            rr = np.empty(rep.size)
            late_stage.soft_reference_density(np.ascontiguousarray(p.mat[rep]), c2, np.ascontiguousarray(p.rho[rep]),
                                              None if p.alpha is None else np.ascontiguousarray(p.alpha[rep]),
                                              np.ascontiguousarray(P_mean),
                                              None if p.D13 is None else np.ascontiguousarray(p.D13[rep]),
                                              np.ascontiguousarray(self.mt.eos_params[:, 0]), self.mt.tension_rho_min, rr)
            self.rho_ref[rep] = rr
        self._keep_only(keep)
        self._have_rates = False
        self.refresh()
        return keep, float(np.sum(new["heat"]))

    def totals(self):
        """(mass kg, momentum kg m/s, energy J) of the particles (a half domain: of the half, whose p_y
        with its images' is zero: reported as 0)."""
        mass, mom, energy = stepping.conserved_totals(self.p.m, self.p.v, self.p.e)
        if self.mirror_axis is not None:  # a ring's net radial momentum is zero: only p_z is a momentum in RZ
            mom = np.array(mom, dtype=float)
            mom[self.mirror_axis] = 0.0
        return mass, mom, energy

    def totals_with_absorbed(self):
        """`totals` plus what the absorbing layer and the removed ejecta took out, minus what gravity
        and the boundary support put in: conserved to the scheme's accuracy."""
        mass, mom, energy = self.totals()
        extra = self.absorbed_momentum - self.external_momentum + self.removed_momentum
        if self.mirror_axis is not None:
            extra[self.mirror_axis] = 0.0
        return (mass + self.removed_mass, np.asarray(mom) + extra,
                energy + self.absorbed_energy - self.external_work + self.removed_energy)

    def support_boundary(self, mask):
        """Hold the particles of ``mask`` (the boundary layer) in the present equilibrium: each gets
        the constant acceleration that cancels its net acceleration now (gravity plus the pressure
        gradient truncated at the boundary).  Call at the initial lithostatic state, at rest."""
        mask = np.asarray(mask, bool)
        self.support = None
        self.evaluate_rates(self.p)
        support = np.zeros_like(self.rates["v"])
        support[mask] = -self.rates["v"][mask]
        self.support = support
        self._have_rates = False


def _subset_particles(p, keep):
    """Keep the particles of index array ``keep`` in ``p`` (in place): every per-particle field, the
    flaws (CSR) and the per-particle arrays of ``p.extra``."""
    n = p.n
    if p.flaw_start is not None:
        counts = np.diff(p.flaw_start)
        if p.flaw_eps is not None and p.flaw_eps.size:
            kept = np.zeros(n, bool)
            kept[keep] = True
            p.flaw_eps = np.ascontiguousarray(p.flaw_eps[np.repeat(kept, counts)])
        p.flaw_start = np.concatenate([[0], np.cumsum(counts[keep])]).astype(p.flaw_start.dtype)
    for name, val in list(p.__dict__.items()):
        if name in ("flaw_start", "flaw_eps", "extra") or not isinstance(val, np.ndarray):
            continue
        if val.shape[:1] == (n,):
            setattr(p, name, np.ascontiguousarray(val[keep]))
    for name, val in list(p.extra.items()):
        if isinstance(val, np.ndarray) and val.shape[:1] == (n,):
            p.extra[name] = np.ascontiguousarray(val[keep])
