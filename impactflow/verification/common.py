"""Shared pieces of the verification problems: lattices, L1 norms, the result."""
import numpy as np

from ..engine.courant_defaults import COURANT_VISCOSITY, DEFAULT_COURANT_VISCOSITY
from ..io.particles import particles_dataset
from .registry import VerificationError, VerificationResult


def line_lattice(a, b, dx):
    """Particle centres on [a, b] with spacing ~dx (cell-centred, end to end)."""
    n = max(1, int(round((b - a) / dx)))
    step = (b - a) / n
    return a + step * (np.arange(n) + 0.5), step


def cubic_lattice(lo, hi, n_per_axis, dim):
    """Cell-centred cubic lattice of n_per_axis^dim points in [lo, hi]^dim."""
    step = (hi - lo) / n_per_axis
    axis = lo + step * (np.arange(n_per_axis) + 0.5)
    grids = np.meshgrid(*([axis] * dim), indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1), step


def ring_lattice(dx, n_r, z0, n_z):
    """An RZ lattice of rings (engine.axis): cell centres r = dx (i + 1/2), i < n_r, and
    z = z0 + dx (k + 1/2), k < n_z, as (n_r n_z, 2) positions (m), and each ring's volume
    2 pi r dx^2 (m^3), the mass of a unit density."""
    r = dx * (np.arange(n_r) + 0.5)
    z = z0 + dx * (np.arange(n_z) + 0.5)
    R, Z = np.meshgrid(r, z, indexing="ij")
    x = np.stack([R.ravel(), Z.ravel()], axis=1)
    return x, 2.0 * np.pi * x[:, 0] * dx * dx


#: the SPH core's switches, as verification parameters (engine.simulation.Physics): density
#: 'continuity' or 'summation'; grad_h (engine.gradh, summation only); av_switch (engine.viscosity,
#: Morris & Monaghan 1997, alpha in [av_alpha_min, av_alpha]); av_switch_solids (the switch acts in
#: particles that carry shear stress too; default: limited there, engine.viscosity.switch_floor);
#: balsara (shear limiter); evolve_h (h follows the density; the default of every problem);
#: courant_viscosity ('effective' or 'maximal': the linear viscosity the Courant criterion pays)
GAS_CORE_KEYS = ("density", "grad_h", "av_switch", "av_alpha_min", "av_switch_solids", "balsara", "evolve_h",
                 "courant_viscosity")
_BOOLEAN_CORE_KEYS = ("grad_h", "av_switch", "av_switch_solids", "balsara", "evolve_h")


def gas_core_physics(params):
    """The Physics keywords of the GAS_CORE_KEYS a problem's parameters carry (0/1 as booleans)."""
    out = {}
    for key in GAS_CORE_KEYS:
        if key in params:
            value = params[key]
            out[key] = bool(value) if key in _BOOLEAN_CORE_KEYS else value
    if out.get("courant_viscosity", DEFAULT_COURANT_VISCOSITY) not in COURANT_VISCOSITY:
        raise VerificationError(f"--set courant_viscosity={out['courant_viscosity']}: expected one of "
                                f"{', '.join(COURANT_VISCOSITY)}")
    if out.get("grad_h") and "hdx" in params:
        out["h_eta"] = float(params["hdx"])
    return out


def l1_norm(values, exact, volume):
    """Volume-weighted L1 error: sum |f - f_exact| V / sum V."""
    volume = np.asarray(volume)
    return float(np.sum(np.abs(values - exact) * volume) / np.sum(volume))


def finish(name, sim, params, errors, extra_attrs=None, summary_extra=""):
    """Dataset of the final particles with every parameter, the run's cost and its errors."""
    p = sim.p
    mass, mom, energy = sim.totals()
    attrs = dict(params)
    attrs.update(problem=name, time=sim.time, steps=sim.stats.steps,
                 wall_time_s=sim.stats.wall_time_s, particles=p.n,
                 limiting_criteria=sim.stats.limiting)
    attrs.update(errors)
    attrs.update(extra_attrs or {})
    ds = particles_dataset(p, sim.P, attrs=attrs, geometry=sim.ph.geometry, time=sim.time,
                           materials=[m.name for m in sim.mt.materials],
                           title=f"impactflow verify {name}: final particles and error norms")
    err_txt = " ".join(f"{k}={v:.4g}" for k, v in errors.items())
    summary = (f"verify {name} resolution={params['resolution']} particles={p.n} steps={sim.stats.steps} "
               f"{err_txt} {summary_extra}wall_s={sim.stats.wall_time_s:.2f}").replace("  ", " ")
    return VerificationResult(ds, dict(errors), summary)
