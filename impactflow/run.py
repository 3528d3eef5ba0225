"""`impactflow run SCENE.toml --output DIR`: one impact, its diagnostics, restartable.

Writes into DIR:

- ``summary.nc``: the diagnostics on a ``time`` dimension (and M(>v) on
  ``ejecta_velocity``), rewritten atomically at every output, so a killed
  run keeps everything up to its last output; its ``provenance`` attribute
  (JSON) records what campaign.nc's does (:mod:`impactflow.io.provenance`:
  the python, numpy, numba, ... versions, the platform, ``git_revision``,
  ``git_dirty`` and ``git_changes``), with the scene, seed and threads;
- ``ejecta.nc``: every crossing of the ejecta detection surface (particle,
  time, mass, position, velocity, speed, material, is_ejecta), the particles
  that beta and the ejecta mass are made of;
- ``restart.npz``: the complete state at the last output (particles, flaws,
  the last rates and dt table, the integrator's counters, the diagnostics so
  far); ``--restart`` continues from it and reproduces the uninterrupted run
  exactly (same thread count).  ``--restart --set run.end_time=LATER``
  extends a finished or interrupted run (no other key may change): bit for bit
  the run to LATER when the old end time is a multiple of run.output_every,
  else within the truncation error of one shortened step (the old end time was
  an extra output the uninterrupted run does not stop at);
- ``log.txt``: the active physics and why the others are off, the resolved
  scene, progress lines and the final figures;
- ``snapshots/snap_NNNN.nc`` every ``run.snapshot_every`` outputs (not set:
  the first, the middle and the last output, :func:`snapshot_outputs`),
  decimated by ``run.snapshot_stride``: CF point features with a length-1
  ``time`` coordinate, so ``xr.open_mfdataset("snapshots/*.nc",
  combine="by_coords", data_vars="all")`` (or ``impactflow.io.particles.open_snapshots(DIR)``)
  stacks them along time;
- ``snapshots/snap_NNNN.vtu`` beside each, the same particles for ParaView
  and VisIt (VTK XML, one vertex cell per particle), and ``snapshots.pvd``,
  their time series: ``paraview DIR/snapshots.pvd``.

Output times are k * output_every (k = 1, 2, ...), computed by
multiplication so that a restarted run steps to the same targets.
"""
from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__
from . import diagnostics as dg
from .engine import late_stage
from .engine.particles import Particles
from .engine.porous import EVOLUTION_STRAIN
from .engine.simulation import PHASES, RunStats, Simulation, WallCapReached
from .engine.stepping import CRITERIA
from .io import cf
from .io.particles import IMPACT_MATERIALS, axis_names, clean_attrs, particles_dataset, write_netcdf
from .io.provenance import git_state
from .io.provenance import provenance as environment_provenance
from .io.vtk import update_pvd, write_vtu
from .scene import SCHEMA
from .scene.load import coarsen_factor
from .scene.setup import H_CAP_FACTOR, PROJECTILE, TARGET, build

SUMMARY_VARIABLES = {
    "beta": ("1", "momentum transfer efficiency 1 + p_ej,z / p_proj,n from the ejecta that crossed the "
                  "detection surface (surface normal)"),
    "beta_along_impact": ("1", "momentum transfer efficiency along the incoming direction (crossed ejecta)"),
    "beta_ejecta_direction": ("1", "DART definition (Cheng et al. 2023): M dv = m U + m (beta - 1)(E.U) E, "
                                   "E the net crossed-ejecta momentum direction"),
    "beta_ejecta_direction_flag": ("1", "why beta_ejecta_direction has a value or not (flag_meanings): defined; "
                                        "no_crossed_ejecta (it is 1 by convention); "
                                        "ejecta_momentum_not_against_impact (E.U >= 0: the net crossed-ejecta "
                                        "momentum leans downrange, the DART formula has no value, NaN)"),
    "ejecta_momentum_elevation": ("degree", "angle of the net crossed-ejecta momentum above the target surface "
                                            "(90: straight up)"),
    "ejecta_momentum_azimuth": ("degree", "direction of the net crossed-ejecta momentum's horizontal part from the "
                                          "downrange direction +x (0 downrange, 180 uprange; NaN where it has none, "
                                          "as in RZ and at normal incidence)"),
    "beta_instantaneous": ("1", "NOT a momentum transfer: 1 + sum m v_z / p_proj,n over every particle with "
                                "v_z >= escape velocity now (counts rebound below the surface)"),
    "ejecta_mass": ("kg", "mass that crossed the ejecta detection surface with speed >= escape velocity "
                          "(2-D: kg per m of depth)"),
    "ejecta_mass_instantaneous": ("kg", "NOT the ejecta: the mass of every particle with v_z >= escape velocity "
                                        "now, wherever it is (the reference's 'potentially ejected' mass, Benz & "
                                        "Jutzi 2007 section 4.2; 2-D: kg per m of depth)"),
    "ejecta_mass_cumulative": ("kg", "cumulative ejecta mass M(>v): crossed mass with crossing speed >= "
                                     "ejecta_velocity"),
    "beta_in_flight": ("1", "ejecta on their way, not yet booked: the z momentum of the material between the "
                            "pre-impact surface and the detection surface that has not crossed it, moves outward "
                            "and is as fast as a crossing must be to count (escape speed), over p_proj,n; material "
                            "still below the surface is not in it (run.beta_tolerance waits until it is "
                            "below the tolerance x beta)"),
    "beta_change_last_fifth": ("1", "relative change of beta over the last fifth of the run so far, "
                                    "(beta(t) - beta(0.8 t)) / beta(t) (run.beta_tolerance stops on it)"),
    "crater_depth": ("m", "crater depth below the original surface"),
    "crater_radius": ("m", "crater radius at the original surface level"),
    "absorbed_momentum_z": ("kg m s-1", "z momentum taken out by the absorbing boundary layer"),
    "absorbed_energy": ("J", "kinetic energy taken out by the absorbing boundary layer"),
    "mass_error": ("1", "relative error of the total mass"),
    "momentum_error": ("1", "relative error of the total momentum, absorbed momentum included, gravity's impulse subtracted (vector norm "
                            "over |p_0|)"),
    "energy_error": ("1", "relative error of the total (kinetic + internal) energy, absorbed energy included, the work of gravity subtracted"),
}


#: what a time step's limiter is reported by: its criterion (engine.stepping.CRITERIA, and the absorbing
#: layer's drag), and the limiting particle's group.  Groups: the projectile; the target within the fine
#: zone (the whole target when the resolution is uniform); the target outside it (graded zone); the absorbing
#: layer; any particle above the ejecta detection surface (an ejectum; checked first)
LIMITER_CRITERIA = CRITERIA + ("damping",)
LIMITER_GROUPS = ("projectile", "target_fine", "target_graded", "absorbing_layer", "above_ejecta_surface")
_GROUP_PROJECTILE, _GROUP_FINE, _GROUP_GRADED, _GROUP_LAYER, _GROUP_EJECTUM = range(len(LIMITER_GROUPS))
#: the per-output cost variables of summary.nc (over the steps since the previous output): units, long name.
#: The dt_limiter* flags name the (criterion, material, group) that limited most of those steps (steps cut
#: short to land on an output time are not counted); -1 where no step was taken (the initial state)
COST_VARIABLES = {
    "interval_steps": ("1", "time steps taken since the previous output"),
    "neighbour_builds": ("1", "neighbour lists built since the previous output (Verlet lists: fewer than the "
                              "rate evaluations, one per step)"),
    "dt_mean": ("s", "mean time step since the previous output"),
    "dt_smallest": ("s", "smallest time step since the previous output (steps cut short for an output excluded)"),
    "dt_limiter": ("1", "time-step criterion that limited most steps since the previous output"),
    "dt_limiter_material": ("1", "material (0 target, 1 projectile) of the particle that limited most steps "
                                 "since the previous output, with dt_limiter"),
    "dt_limiter_group": ("1", "particle group of the particle that limited most steps since the previous "
                              "output, with dt_limiter"),
    "dt_limiter_fraction": ("1", "fraction of the steps since the previous output limited by this "
                                 "(dt_limiter, dt_limiter_material, dt_limiter_group)"),
    "wall_per_step": ("s", "wall time per step since the previous output (whole loop: phases, diagnostics, "
                           "progress)"),
    "wall_neighbours": ("s", "wall time per step in the neighbour search (RZ: with the axis mirror images)"),
    "wall_pair_loops": ("s", "wall time per step in the pair loops (and the RZ hoop terms)"),
    "wall_particle_kernels": ("s", "wall time per step in the per-particle kernels (EOS, strength, damage, "
                                   "porosity, dt criteria)"),
    "wall_integration": ("s", "wall time per step in the integration (updates, clamps, finiteness check)"),
}
_COST_FLAGS = {"dt_limiter": LIMITER_CRITERIA, "dt_limiter_material": IMPACT_MATERIALS,
               "dt_limiter_group": LIMITER_GROUPS}
#: summary.nc variables that measure wall time: they differ between otherwise identical runs
WALL_VARIABLES = ("wall_per_step",) + tuple(f"wall_{k}" for k in PHASES)


class StepCost:
    """What sets the cost of a run between two outputs: the limiter (criterion, material, particle
    group) of every step and the wall time per step by engine phase (RunStats.phase_s).

    ``on_step`` costs a few microseconds (a step of a 1 226-particle scene takes about 2 ms).
    """

    def __init__(self, setup):
        p = setup.particles
        self.mat = np.asarray(p.mat)
        # the library names ('basalt_rubble', 'aluminium'), without the parameters a material's name appends
        self.names = [str(getattr(m, "name", k)).split("(")[0].strip() or str(k) for k, m in enumerate(setup.materials)]
        group = np.where(self.mat == PROJECTILE, _GROUP_PROJECTILE, _GROUP_FINE).astype(np.int8)
        target = self.mat == TARGET
        if setup.graded and setup.h_cap is not None and np.any(target):
            h0 = setup.h_cap / H_CAP_FACTOR  # the initial h (m), hdx x the local spacing
            group[target & (h0 > 1.001 * float(h0[target].min()))] = _GROUP_GRADED
        if setup.damping is not None:
            group[setup.damping > 0.0] = _GROUP_LAYER
        self.group0 = group
        self.height, self.shape = setup.ejecta_height, setup.ejecta_shape
        self.centre, self.radius = setup.ejecta_centre, setup.ejecta_radius
        self.total = np.zeros((len(LIMITER_CRITERIA), len(IMPACT_MATERIALS), len(LIMITER_GROUPS)), np.int64)
        self.start(None)

    def start(self, sim):
        """Begin an interval at sim's present state (None: counters only)."""
        self.counts = np.zeros_like(self.total)
        self.steps = 0
        self.dt_small = math.inf
        self.t0 = sim.time if sim is not None else 0.0
        self.phase0 = dict(sim.stats.phase_s) if sim is not None else None
        self.builds0 = sim.stats.neighbour_builds if sim is not None else 0
        self.wall0 = time.perf_counter()

    def subset(self, keep):
        """Particles taken out of the computation: keep the per-particle arrays of the index array ``keep``."""
        self.mat = self.mat[keep]
        self.group0 = self.group0[keep]

    def group(self, x, part):
        """Group index (LIMITER_GROUPS) of particle part at positions x (m)."""
        if self.shape == "plane":
            level = float(x[part, -1])
        else:
            level = float(np.sqrt(np.sum((x[part] - self.centre) ** 2))) - self.radius
        return _GROUP_EJECTUM if level > self.height else int(self.group0[part])

    def describe(self, crit, part, x):
        """'material group' of the particle that limited a step, for the progress line."""
        if crit == "output" or part < 0:
            return ""
        return f"; {self.names[int(self.mat[part])]} {LIMITER_GROUPS[self.group(x, part)]}"

    def on_step(self, sim, rec):
        self.steps += 1
        if rec.criterion == "output" or rec.particle < 0:
            return
        c = LIMITER_CRITERIA.index(rec.criterion)
        g = self.group(sim.p.x, rec.particle)
        self.counts[c, int(self.mat[rec.particle]), g] += 1
        if rec.dt < self.dt_small:
            self.dt_small = rec.dt

    def interval(self, sim):
        """The COST_VARIABLES values of the interval that ends now (sim's state); starts the next."""
        now = time.perf_counter()
        n = self.steps
        vals = dict.fromkeys(COST_VARIABLES, math.nan)
        vals.update(interval_steps=float(n), dt_limiter=-1, dt_limiter_material=-1, dt_limiter_group=-1)
        if n > 0 and self.phase0 is not None:
            vals["dt_mean"] = (sim.time - self.t0) / n
            vals["wall_per_step"] = (now - self.wall0) / n
            for k in PHASES:
                vals[f"wall_{k}"] = (sim.stats.phase_s[k] - self.phase0[k]) / n
            vals["neighbour_builds"] = float(sim.stats.neighbour_builds - self.builds0)
        counted = int(self.counts.sum())
        if counted:
            c, m, g = np.unravel_index(int(np.argmax(self.counts)), self.counts.shape)
            vals.update(dt_limiter=int(c), dt_limiter_material=int(m), dt_limiter_group=int(g),
                        dt_limiter_fraction=float(self.counts[c, m, g]) / counted, dt_smallest=self.dt_small)
        self.total += self.counts
        self.last_counts = self.counts
        self.start(sim)
        return vals

    def line(self, k, vals):
        """The '# cost' log line of output k."""
        if not vals["interval_steps"]:
            return f"# cost output {k}: no step"
        ms = {key: 1e3 * vals[f"wall_{key}"] for key in PHASES}
        other = 1e3 * vals["wall_per_step"] - sum(ms.values())
        out = (f"# cost output {k}: {1e3 * vals['wall_per_step']:.3g} ms/step (search {ms['neighbours']:.3g}, "
               f"pairs {ms['pair_loops']:.3g}, kernels {ms['particle_kernels']:.3g}, integrate "
               f"{ms['integration']:.3g}, other {other:.3g} ms), {int(vals['interval_steps'])} steps, "
               f"{int(vals['neighbour_builds'])} neighbour builds, dt mean "
               f"{vals['dt_mean']:.3e} s, smallest {vals['dt_smallest']:.3e} s")
        counted = int(self.last_counts.sum())
        if counted:
            top = np.argsort(self.last_counts, axis=None)[::-1][:3]
            parts = []
            for flat in top:
                c, m, g = np.unravel_index(int(flat), self.last_counts.shape)
                if self.last_counts[c, m, g]:
                    parts.append(f"{LIMITER_CRITERIA[c]} {self.names[m]} {LIMITER_GROUPS[g]} "
                                 f"{100.0 * self.last_counts[c, m, g] / counted:.0f} %")
            out += ", limited by " + ", ".join(parts)
        return out

    def totals(self):
        """{'criterion material group': steps} over the whole run (for summary.nc's limiting_groups)."""
        return {f"{LIMITER_CRITERIA[c]} {self.names[m]} {LIMITER_GROUPS[g]}": int(self.total[c, m, g])
                for c, m, g in zip(*np.nonzero(self.total))}


def snapshot_outputs(every, n_out):
    """The output indices (0: the initial state, ..., n_out: the last output) that write a snapshot.

    ``every`` (run.snapshot_every) > 0: every that many outputs, 0 included.  Not set (the schema's
    default): the first, the middle and the last output.  0 where the schema's default is another
    value (None): none.  Snapshots are cosmetic for a job's id (campaign.spec.COSMETIC_KEYS) and read
    the state only, so the default changes no job id and no result.
    """
    if every is None or every == SCHEMA["run"]["snapshot_every"].default:
        return {0, (n_out + 1) // 2, n_out}
    if every <= 0:
        return set()
    return {k for k in range(n_out + 1) if k % every == 0}


class RunError(RuntimeError):
    """A run that cannot start or continue (bad output folder, mismatched restart)."""


class RunCapped(RuntimeError):
    """The run stopped at its wall-clock cap (run.max_wall_s): a checkpoint, not a failure.

    summary.nc and ejecta.nc hold every output up to ``t_reached`` (s, the last output; its
    ``end_reason`` attribute is ``wall_cap``), restart.npz the state there; ``--restart``
    continues it with a new cap.  ``beta`` and ``beta_change_last_fifth`` are the values at
    ``t_reached``; ``outputs_done`` of ``outputs`` were written; the cap itself struck at
    ``cap_time`` (s), the steps after ``t_reached`` are done again by the continuation.
    """

    def __init__(self, message, t_reached, outputs_done, outputs, beta, beta_change_last_fifth, cap_time):
        super().__init__(message)
        self.t_reached, self.outputs_done, self.outputs = t_reached, outputs_done, outputs
        self.beta, self.beta_change_last_fifth, self.cap_time = beta, beta_change_last_fifth, cap_time


def _mark_capped(outdir, wall_s):
    """summary.nc says the run stopped at its wall cap (end_reason = wall_cap, complete = 0, the wall time
    spent including the steps past the last output), and restart.npz counts that wall time too, so that
    a continued run's wall_time_s is the whole cost.  Both are rewritten atomically."""
    summary = outdir / "summary.nc"
    with xr.open_dataset(summary, decode_times=False) as ds:
        ds = ds.load()
    ds.attrs.update(end_reason="wall_cap", complete=0, wall_time_s=wall_s)
    write_netcdf(ds, summary)
    restart = outdir / "restart.npz"
    saved = _load_restart(restart)
    meta = json.loads(str(saved["meta"]))
    meta["wall_s"] = wall_s
    saved["meta"] = np.array(json.dumps(meta))
    tmp = restart.with_name(restart.name + ".tmp.npz")
    np.savez(tmp, **saved)
    os.replace(tmp, restart)
    return ds


def git_revision():
    """The commit the package runs from ('unknown' outside a git checkout; :func:`impactflow.io.provenance.git_state`)."""
    return git_state()["git_revision"]


def _threads():
    import numba
    return int(numba.get_num_threads())


#: target material below this fraction of the target's initial bulk density is not part of the crater's
#: surface (diagnostics.crater: the cavity's vapour and the ejecta curtain's dilated debris)
CRATER_RHO_FRACTION = 0.5


def _subset_setup(setup, keep):
    """The set-up's per-particle arrays (absorbing drag, h cap, supported layer) of the particles ``keep``
    (indices into the present arrays) once crossed ejecta have left the computation."""
    for name in ("damping", "h_cap", "support_mask"):
        a = getattr(setup, name)
        if a is not None:
            setattr(setup, name, a[keep])


class Recorder:
    """Diagnostics time series of one run, and the ejecta detector (updated every step)."""

    def __init__(self, setup, v_esc, totals0, n):
        self.setup = setup
        self.v_esc = v_esc
        self.totals0 = totals0
        # the one place that turns the simulated particles' figures into the whole body's (a half domain
        # mirrored in y = 0: masses x 2, a pair's p_y 0; RZ: a ring's p_r 0), diagnostics.symmetry
        self.whole = dg.WholeBody(setup.symmetry, setup.physics.geometry)
        self.detector = dg.EjectaDetector(n, setup.particles.dim, setup.ejecta_height, setup.ejecta_shape,
                                          setup.ejecta_centre, setup.ejecta_radius, mass_factor=self.whole.factor)
        self.rows = {k: [] for k in SUMMARY_VARIABLES if k != "ejecta_mass_cumulative"}
        self.rows.update({k: [] for k in COST_VARIABLES})
        self.cost = StepCost(setup)
        self.cost_vals = None
        self.cumulative = []
        self.time = []
        self.beta_then = 1.0  # beta at 0.8 t of the last output (the settling test's guard)
        # mass (kg) and velocity (m/s) of the crossed particles taken out of the computation, at removal
        self.removed_m = np.zeros(0)
        self.removed_v = np.zeros((0, setup.particles.dim))

    def on_step(self, sim, rec=None):
        p = sim.p
        self.detector.update(p.x, p.v, p.m, sim.time, p.extra.get("id"), p.mat)
        if rec is not None:
            self.cost.on_step(sim, rec)

    def remove_crossed(self, sim):
        """Take the crossed particles that can no longer reach the target out of the computation
        (``run.remove_crossed_ejecta``; diagnostics.ejecta.EjectaDetector.removable): their crossings
        stay booked, with the time they left and their ballistic fate, and their mass, momentum and
        energy stay in the conservation totals.  Returns (how many, how many of them land)."""
        p, st, det = sim.p, self.setup, self.detector
        gone = det.removable(p.x, p.v, p.h)
        if not gone.any():
            return 0, 0
        fate = det.book_removal(gone, p.extra["id"], p.x, p.v, sim.time, sim.gravity, self.v_esc, st.impact_point)
        self.removed_m = np.concatenate([self.removed_m, p.m[gone]])
        self.removed_v = np.concatenate([self.removed_v, p.v[gone]])
        keep = sim.remove_particles(gone)
        self.cost.subset(keep)
        _subset_setup(st, keep)
        return int(gone.sum()), int(np.sum(fate == dg.FATE_LANDS))

    def coarsen(self, sim, factor):
        """The coarsening lever (``resolution.coarsen_at``, engine.coarsen): the particles below the ejecta
        surface that have not crossed it, outside the absorbing and supported layers and not driven, merge in
        their Lagrangian cells of ``factor`` x the finest spacing.  Returns the record (dict, SI) for the log
        and summary.nc."""
        from .engine import coarsen
        p, st, det = sim.p, self.setup, self.detector
        eligible = (det.state == det.BELOW) & det.below(p.x, p.v)
        if sim.damping is not None:
            eligible &= sim.damping == 0.0
        if sim.support is not None:
            eligible &= ~np.any(sim.support != 0.0, axis=1)
        if p.driven is not None:
            eligible &= ~p.driven.astype(bool)
        labels = coarsen.lattice_groups(p.extra["x0"], p.extra["spacing0"], p.mat, eligible, factor)
        labels, n_split = coarsen.split_loose_groups(labels, p.x, p.m, p.h, p.dim)
        n_lagrangian = coarsen.group_count(labels)
        labels = coarsen.proximity_groups(p.x, p.extra["spacing0"], p.mat, eligible, factor, labels)
        labels = coarsen.attach_singles(p.x, p.m, p.extra["spacing0"], p.mat, eligible, factor, labels)
        n_before = p.n
        ke = float(self.whole.factor * np.sum(0.5 * p.m * np.sum(p.v * p.v, axis=1)))
        mass0, mom0, energy0 = self.whole.totals(sim.totals())
        keep, heat = sim.merge_particles(labels)
        det.state = det.state[keep]
        self.cost.subset(keep)
        _subset_setup(st, keep)
        if sim.h_cap is not None:
            st.h_cap = sim.h_cap
        mass1, mom1, energy1 = self.whole.totals(sim.totals())
        heat = float(self.whole.mass(heat))
        return dict(time=float(sim.time), factor=int(factor), particles_before=int(n_before), particles_after=int(p.n),
                    groups=coarsen.group_count(labels), groups_split=int(n_split),
                    groups_by_position=coarsen.group_count(labels) - n_lagrangian,
                    heat=heat, heat_share_of_kinetic=heat / ke if ke > 0.0 else 0.0,
                    mass_change=float(mass1 - mass0), momentum_z_change=float(mom1[-1] - mom0[-1]),
                    energy_change=float(energy1 - energy0))

    def record(self, sim):
        p, st, det = sim.p, self.setup, self.detector
        det.update(p.x, p.v, p.m, sim.time, p.extra.get("id"), p.mat)
        whole = self.whole
        # the crossings book whole-body masses; a ring's net radial momentum, a mirrored pair's p_y, is zero
        p_ej = whole.cancel(det.momentum(self.v_esc))
        beta, beta_u, beta_e = dg.crossing_momentum_transfer(p_ej, st.projectile_mass, st.impact_velocity)
        elevation, azimuth, e_flag = dg.ejecta_momentum_direction(p_ej, st.impact_velocity)
        # every particle with v_z >= v_esc now: those taken out of the computation with their velocity then
        m_all, v_all = whole.mass(np.concatenate([p.m, self.removed_m])), np.concatenate([p.v, self.removed_v])
        beta_i, _ = dg.momentum_transfer(m_all, v_all, self.v_esc, st.projectile_mass * np.linalg.norm(st.impact_velocity),
                                         st.direction)
        mass_i = dg.ejecta_mass(m_all, v_all, self.v_esc)
        ej = det.ejecta(self.v_esc)
        p_normal = st.projectile_mass * float(-st.impact_velocity[-1])
        _, beta_then, change = dg.beta_change_over_last_fraction(det.time, det.mass, det.velocity[:, -1],
                                                                 np.sqrt(np.sum(det.velocity ** 2, axis=1)),
                                                                 self.v_esc, p_normal, sim.time)
        self.beta_then = beta_then
        p_flight, _ = det.in_flight(p.x, p.v, p.m, self.v_esc)
        # per-particle initial spacing (graded targets): h_cap = H_CAP_FACTOR x the initial h = hdx x spacing, and
        # the target particle that started nearest the impact point has st.spacing (the fine core)
        r0 = np.where(p.mat == TARGET, np.sum((p.extra.get("x0", p.x) - st.impact_point) ** 2, axis=1), np.inf)
        if "spacing0" in p.extra and st.h_cap is not None:  # each particle's own spacing (merged ones coarser)
            sp = p.extra["spacing0"]
        else:
            sp = None if st.h_cap is None else st.spacing * st.h_cap / st.h_cap[int(np.argmin(r0))]
        # the crater of the whole body: a half domain's particles with their mirror images
        xc, vc, target_c, gone_c, sp_c, rho_c = whole.images(p.x, p.v, p.mat == TARGET, det.gone, sp, p.rho)
        depth, radius = dg.crater(xc, vc, target_c, self.v_esc, st.spacing, st.impact_point, gone_c,
                                  spacing=sp_c, rho=rho_c, rho_min=CRATER_RHO_FRACTION * st.materials[0].bulk_density,
                                  lining=~target_c)
        mass_e, mom_e, en_e = dg.conservation_errors(whole.totals(self.totals0), whole.totals(sim.totals_with_absorbed()))
        vals = dict(beta=beta, beta_in_flight=p_flight / p_normal, beta_change_last_fifth=change,
                    beta_along_impact=beta_u, beta_ejecta_direction=beta_e, beta_instantaneous=beta_i,
                    beta_ejecta_direction_flag=e_flag, ejecta_momentum_elevation=elevation,
                    ejecta_momentum_azimuth=azimuth,
                    ejecta_mass=float(np.sum(det.mass[ej])), ejecta_mass_instantaneous=mass_i, crater_depth=depth, crater_radius=radius,
                    absorbed_momentum_z=float(whole.factor * sim.absorbed_momentum[-1]),
                    absorbed_energy=float(whole.mass(sim.absorbed_energy)),
                    mass_error=mass_e, momentum_error=mom_e, energy_error=en_e)
        for k, v in vals.items():
            self.rows[k].append(float(v))
        self.cost_vals = self.cost.interval(sim)
        for k, v in self.cost_vals.items():
            self.rows[k].append(float(v))
        speed = np.sqrt(np.sum(det.velocity[ej] ** 2, axis=1))
        self.cumulative.append(dg.crossing_cumulative_mass(det.mass[ej], speed))
        self.time.append(float(sim.time))
        return vals

    def state(self):
        out = dict(time=np.array(self.time), cumulative=np.array(self.cumulative).reshape(len(self.time), -1),
                   **{k: np.array(v) for k, v in self.rows.items()})
        out.update({f"ej_{k}": a for k, a in self.detector.state_arrays().items()})
        out["cost_total"] = self.cost.total
        out["removed_m"], out["removed_v"] = self.removed_m, self.removed_v
        return out

    def restore(self, arrays, mat=None):
        self.time = list(arrays["time"])
        self.cumulative = list(arrays["cumulative"])
        for k in self.rows:  # a restart file written before a variable existed: NaN for its past outputs
            self.rows[k] = list(arrays[k]) if k in arrays else [float("nan")] * len(self.time)
        self.detector.restore({k[3:]: a for k, a in arrays.items() if k.startswith("ej_")}, mat)
        if "removed_m" in arrays:
            self.removed_m, self.removed_v = np.array(arrays["removed_m"]), np.array(arrays["removed_v"])
        if "cost_total" in arrays and arrays["cost_total"].shape == self.cost.total.shape:
            self.cost.total[...] = arrays["cost_total"]

    def dataset(self, attrs):
        grid = dg.EJECTA_VELOCITY_GRID
        dv = {}
        for k, (units, long_name) in SUMMARY_VARIABLES.items():
            if k == "ejecta_mass_cumulative":
                dv[k] = (("time", "ejecta_velocity"), np.array(self.cumulative).reshape(len(self.time), grid.size),
                         {"units": units, "long_name": long_name})
            elif k == "beta_ejecta_direction_flag":  # -1: an output written before the flag existed (a restart)
                codes, flags = cf.flag_codes(self.rows[k], ("unknown",) + dg.EJECTA_DIRECTION_FLAGS)
                dv[k] = ("time", codes, {"units": units, "long_name": long_name, **flags})
            else:
                dv[k] = ("time", np.array(self.rows[k]), {"units": units, "long_name": long_name})
        for k, (units, long_name) in COST_VARIABLES.items():
            a = np.array(self.rows[k], dtype=float)
            if k in _COST_FLAGS:
                codes, flags = cf.flag_codes(a, ("none",) + _COST_FLAGS[k])
                dv[k] = ("time", codes, {"units": units, "long_name": long_name, **flags})
                if k == "dt_limiter_material":
                    dv[k][2]["material_names"] = " ".join(self.cost.names)
            else:
                dv[k] = ("time", a, {"units": units, "long_name": long_name})
        ds = xr.Dataset(dv, coords={
            "time": ("time", np.array(self.time), cf.time_attrs()),
            "ejecta_velocity": ("ejecta_velocity", grid, {"units": "m s-1",
                                                          "long_name": "ejecta speed threshold at crossing"}),
        })
        ds.attrs.update(clean_attrs(attrs))
        ds.attrs.update(self.whole.describe())
        ds.attrs["title"] = "impactflow run: diagnostics time series (beta, ejecta mass, crater, conservation)"
        return ds

    def crossings_dataset(self, v_esc):
        """Every crossing of the ejecta detection surface: which particle, when, its mass, position, velocity;
        for a crossing taken out of the computation, when it left and its ballistic fate."""
        det = self.detector
        dim = det.velocity.shape[1]
        axes = axis_names(dim, self.setup.physics.geometry)  # the snapshots' names (2-D: x and y, y the vertical)
        speed = np.sqrt(np.sum(det.velocity ** 2, axis=1))
        mat = det.material
        dv = {"particle": ("crossing", det.index, {"units": "1", "long_name": "particle index"}),
              "time": ("crossing", det.time, {"units": "s", "long_name": "time of crossing since the start of the run"}),
              "mass": ("crossing", det.mass, {"units": "kg", "long_name": "particle mass" if not self.whole.mirror_y
                                              else "mass of the particle and its mirror image in y = 0"}),
              "material": ("crossing", mat, {"long_name": "material index (0 target, 1 projectile)",
                                             "flag_values": np.arange(len(IMPACT_MATERIALS), dtype=mat.dtype),
                                             "flag_meanings": cf.flag_meanings(IMPACT_MATERIALS)}),
              "speed": ("crossing", speed, {"units": "m s-1", "long_name": "speed at crossing"}),
              "is_ejecta": ("crossing", (speed >= v_esc).astype(np.int8),
                            {"long_name": "1: speed at crossing >= escape velocity",
                             "flag_values": np.array([0, 1], np.int8),
                             "flag_meanings": "below_escape_speed ejecta"}),
              "removed_time": ("crossing", det.removed_time,
                               {"units": "s", "long_name": "time the particle left the computation (run.remove_crossed_"
                                                           "ejecta; NaN: still in it)"}),
              "fate": ("crossing", det.fate, {"long_name": "ballistic fate once out of the computation",
                                              "flag_values": np.arange(-1, len(dg.FATE_NAMES) - 1, dtype=np.int8),
                                              "flag_meanings": cf.flag_meanings(dg.FATE_NAMES)}),
              "landing_time": ("crossing", det.landing_time,
                               {"units": "s", "long_name": "ballistic landing time on the pre-impact surface "
                                                           "(fate lands; NaN otherwise)"}),
              "landing_distance": ("crossing", det.landing_distance,
                                   {"units": "m", "long_name": "ballistic landing distance from the impact point "
                                                               "(fate lands; NaN otherwise)"})}
        for k, a in enumerate(axes):
            dv[a] = ("crossing", det.position[:, k], {"units": "m", "long_name": f"{a} at crossing"})
            dv[f"v_{a}"] = ("crossing", det.velocity[:, k], {"units": "m s-1", "long_name": f"v_{a} at crossing"})
        ds = xr.Dataset(dv)
        ds.attrs.update(detection_surface=det.shape, ejecta_height=det.height, ejecta_height_units="m",
                        escape_velocity=v_esc, escape_velocity_units="m s-1",
                        title="impactflow run: crossings of the ejecta detection surface")
        ds.attrs.update(self.whole.describe())
        return ds


_STATE_FIELDS = ("x", "v", "m", "rho", "e", "h", "mat", "S", "D13", "alpha", "n_active",
                 "flaw_start", "flaw_eps", "driven", "visc_alpha")


def _save_restart(path, sim, rec, k_out, wall_s, scene, coarsened=None):
    arrays = {}
    for f in _STATE_FIELDS:
        a = getattr(sim.p, f)
        if a is not None:
            arrays[f"p_{f}"] = a
    arrays["p_x0"] = sim.p.extra["x0"]
    arrays["p_id"] = sim.p.extra["id"]
    if "spacing0" in sim.p.extra:
        arrays["p_spacing0"] = sim.p.extra["spacing0"]
    if sim.h_cap is not None:  # merged particles (the coarsening lever) carry a combined cap
        arrays["h_cap"] = sim.h_cap
    for k, a in sim.saved_rates().items():
        arrays[f"rate_{k}"] = a
    if sim.support is not None:
        arrays["support"] = sim.support
    arrays["dt_min"] = sim.dt_min
    arrays["dt_crit"] = sim.dt_crit
    if sim.rho_ref is not None:
        arrays["rho_ref"] = sim.rho_ref
    ref = sim.neighbour_reference()
    if ref is not None:  # the state the reused neighbour lists were built for: the restart rebuilds them
        arrays["nbr_ref_x"], arrays["nbr_ref_h"], arrays["nbr_ref_skin"] = ref
    for k, a in rec.state().items():
        arrays[f"rec_{k}"] = a
    meta = dict(time=sim.time, dt=sim.dt, steps=sim.stats.steps, pairs=sim.stats.pairs,
                limiting=sim.stats.limiting, k_out=k_out, wall_s=wall_s, e_floor=sim.e_floor,
                totals0=[rec.totals0[0], list(map(float, rec.totals0[1])), rec.totals0[2]],
                scene=scene, have_rates=sim._have_rates,
                absorbed_momentum=list(map(float, sim.absorbed_momentum)), absorbed_energy=sim.absorbed_energy,
                external_momentum=list(map(float, sim.external_momentum)), external_work=sim.external_work,
                removed_mass=sim.removed_mass, removed_momentum=list(map(float, sim.removed_momentum)),
                removed_energy=sim.removed_energy, removed_count=sim.removed_count,
                soft_stages=sim.soft_stages, coarsened=coarsened or [])
    arrays["meta"] = np.array(json.dumps(meta))
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def _load_restart(path):
    with np.load(path, allow_pickle=False) as f:
        return {k: f[k] for k in f.files}


def _restart_scene_change(old, new, outdir):
    """The end time a restart extends from (None: the same scene); RunError for any other change.

    A restart may raise run.end_time (continue a finished or interrupted run to a later time) and
    change run.max_wall_s (the budget of the continuation: a run stopped at its cap continues with
    a new one); every other key, cosmetic ones included, must be the one the run was started with.
    """
    if old == new:
        return None
    # a key the old run's file does not have (added since) and the new scene leaves unset is no change
    changed = sorted(f"{t}.{k}" for t in set(old) | set(new) for k in set(old.get(t, {})) | set(new.get(t, {}))
                     if old.get(t, {}).get(k) != new.get(t, {}).get(k))
    others = [c for c in changed if c not in ("run.end_time", "run.max_wall_s")]
    if others:
        detail = ", ".join(f"{c} ({_key(old, c)!r} -> {_key(new, c)!r})" for c in others)
        raise RunError(f"--restart: the scene differs from the one {outdir} was started with in {detail}; "
                       f"a restart may change run.end_time (to a later time) and run.max_wall_s only")
    t_old, t_new = old["run"]["end_time"], new["run"]["end_time"]
    if t_new == t_old:
        return None
    if not t_new > t_old:
        raise RunError(f"--restart: run.end_time = {t_new:g} s is not later than the {t_old:g} s {outdir} was "
                       f"started with; a restart may only extend a run")
    return t_old


def _late_stage(sim, rec, physics, state, say):
    """At an output: the next soft-EOS stage where the admissibility rule allows one (engine.late_stage),
    logged; ``state`` remembers whether a stage is waiting for compaction to end (logged once)."""
    start = physics.get("soft_eos_start")
    if start is None or sim.time < start * (1.0 - 1e-12):
        return None
    floor = physics.get("soft_eos_sound_speed") or late_stage.DEFAULT_SOUND_SPEED
    p = sim.p
    below = rec.detector.below(p.x, p.v)
    c_req, v_flow, s_speed = late_stage.required_sound_speed(p.v, sim.P, p.S, p.rho, below)
    if sim.soft_stages:
        c_now = sim.soft_stages[-1]["sound_speed"]
    else:
        c_now = float(sim.cs[below].max()) if below.any() else float(sim.cs.max())
    c_new = late_stage.stage_speed(c_now, c_req, floor)
    if c_new is None:
        return None
    if not sim.soft_stages and sim.porous:
        onset = late_stage.crush_onset(sim.pt.alpha_0, sim.pt.crush_kind, sim.pt.crush_rows)
        n = late_stage.compacting(p.alpha, sim.P, p.mat, onset)
        n += late_stage.compacting_by_strain(sim.rates.get("alpha"), p.alpha, p.mat, sim.pt.alpha_0,
                                             sim.pt.evolution == EVOLUTION_STRAIN, sim.time)
        if n:
            if not state["waiting"]:
                say(f"# late stage: the soft EOS waits at t = {sim.time:.6g} s: {n} porous particle(s) at or above "
                    f"their crush pressure (distention is frozen at the first stage)")
            state["waiting"] = True
            return None
    stage = sim.soften(c_new)
    stage.update(required=c_req, flow_speed=v_flow, stress_speed=s_speed, floor=floor)
    say(f"# late stage {len(sim.soft_stages)}: soft EOS at t = {sim.time:.6g} s, sound speed {c_now:.4g} -> "
        f"{c_new:.4g} m/s (rule: {late_stage.FACTOR:g} x max(flow speed {v_flow:.3g} m/s, sqrt(stress/rho) "
        f"{s_speed:.3g} m/s) = {c_req:.4g} m/s, floor {floor:g} m/s); K = "
        + ", ".join(f"{v:.4g} Pa ({k.split(' ')[0]})" for k, v in stage["bulk_modulus"].items())
        + f"; distention and damage frozen, deviator kept, shear moduli scaled with K; largest pressure "
          f"jump {stage['pressure_jump_max']:.3g} Pa (of |P| <= {stage['pressure_max']:.3g} Pa); absorbing "
          f"drag x {stage['damping_scale']:.3g}")
    return stage


def _key(scene, dotted):
    t, k = dotted.split(".", 1)
    return scene.get(t, {}).get(k, "<unset>")


def run_scene(scene, outdir, restart=False, echo=None, progress_every_s=2.0, stop_after=None):
    """Run a validated scene (impactflow.scene.load_scene) into outdir; returns the summary Dataset.

    stop_after: stop (as if killed) after this many outputs in this call; the
    run is then continued with restart=True.
    """
    outdir = Path(outdir)
    restart_file = outdir / "restart.npz"
    if restart:
        if not restart_file.is_file():
            raise RunError(f"--restart: {restart_file} not found (nothing to continue)")
    elif outdir.exists() and ((outdir / "summary.nc").exists() or restart_file.exists()):
        raise RunError(f"output folder {outdir} holds a run already; use --restart to continue it "
                       f"or choose another --output")
    setup = build(scene)
    p = setup.particles
    n_built = p.n  # before a restart replaces the state (which may hold fewer particles)
    saved = None
    if restart:
        saved = _load_restart(restart_file)
        meta = json.loads(str(saved["meta"]))
        extended_from = _restart_scene_change(meta["scene"], json.loads(json.dumps(scene)), outdir)
        for f in _STATE_FIELDS:
            key = f"p_{f}"
            setattr(p, f, saved[key].copy() if key in saved else None)
        p.extra["x0"] = saved["p_x0"].copy()
        ids = saved["p_id"].copy() if "p_id" in saved else np.arange(p.n)
        p.extra["id"] = ids
        if "p_spacing0" in saved:
            p.extra["spacing0"] = saved["p_spacing0"].copy()
        else:  # a restart file from before the coarsening lever: nothing was merged, the ids name the spacings
            p.extra["spacing0"] = p.extra["spacing0"][ids]
        if p.n != n_built:  # crossed ejecta left the computation (or particles merged) before the restart point
            _subset_setup(setup, ids)
        if "h_cap" in saved:
            setup.h_cap = saved["h_cap"].copy()
        setup.physics.e_floor = meta["e_floor"]
    else:
        p.extra["id"] = np.arange(p.n)  # each particle's index in the initial set (crossings name it)
    outdir.mkdir(parents=True, exist_ok=True)
    log = open(outdir / "log.txt", "a")

    def say(line, live=False):
        log.write(line + "\n")
        log.flush()
        if echo is not None:
            echo(line, live)

    sim = Simulation(p, setup.materials, setup.physics, damping=setup.damping, h_cap=setup.h_cap)
    if setup.support_mask is not None:  # under gravity: the boundary layer holds the target's weight
        if restart and "support" in saved:
            sim.support = saved["support"].copy()
        else:
            sim.support_boundary(setup.support_mask)
    run = scene["run"]
    v_esc, every, t_end = run["escape_velocity"], run["output_every"], run["end_time"]
    n_out = int(math.floor(t_end / every * (1 + 1e-12)))
    out_times = [every * k for k in range(1, n_out + 1)]
    if out_times[-1] < t_end * (1 - 1e-12):
        out_times.append(t_end)
    snapshots = snapshot_outputs(run["snapshot_every"], len(out_times))
    # versions, platform, git revision and dirty flag: the same record as campaign.nc's (io.provenance);
    # a restarted run records the process that continued it
    env = environment_provenance()
    if restart:
        stages = meta.get("soft_stages", [])
        for stage in stages:  # the material tables, drag and frozen models of every late stage so far
            sim.soften(stage["sound_speed"], rho_ref=saved["rho_ref"])
        sim.soft_stages = list(stages)
        sim.restore_rates({k[5:]: saved[k] for k in saved if k.startswith("rate_")})
        if "dt_table" in saved:  # restart files before the compact dt limit: one column per criterion
            sim.dt_min[...] = saved["dt_table"].min(axis=1)
            sim.dt_crit[...] = saved["dt_table"].argmin(axis=1)
        else:
            sim.dt_min[...] = saved["dt_min"]
            sim.dt_crit[...] = saved["dt_crit"]
        sim._have_rates = meta["have_rates"]
        if "nbr_ref_x" in saved:
            sim.restore_neighbour_reference(saved["nbr_ref_x"], saved["nbr_ref_h"],
                                            saved["nbr_ref_skin"] if "nbr_ref_skin" in saved else None)
        sim.absorbed_momentum[...] = meta.get("absorbed_momentum", 0.0)
        sim.absorbed_energy = float(meta.get("absorbed_energy", 0.0))
        sim.external_momentum[...] = meta.get("external_momentum", 0.0)
        sim.external_work = float(meta.get("external_work", 0.0))
        sim.removed_mass = float(meta.get("removed_mass", 0.0))
        sim.removed_momentum[...] = meta.get("removed_momentum", 0.0)
        sim.removed_energy = float(meta.get("removed_energy", 0.0))
        sim.removed_count = int(meta.get("removed_count", 0))
        sim.time, sim.dt = meta["time"], meta["dt"]
        # P and cs of the restored state, as the uninterrupted run had them from its refresh at this output: the
        # first step's projections (the yield return reads P) use them before any rate evaluation (they were
        # zero, and an RZ impact restarted at 1e-4 s took 154 steps instead of 153).  The density was saved
        # after that refresh: only the EOS is evaluated again (a summation or grad-h density is not re-solved)
        sim._update_eos(p, sim.P, sim.cs)
        sim.stats = RunStats(steps=meta["steps"], pairs=meta["pairs"], limiting=dict(meta["limiting"]))
        t0 = meta["totals0"]
        rec = Recorder(setup, v_esc, (t0[0], np.array(t0[1]), t0[2]), p.n)
        rec.restore({k[4:]: saved[k] for k in saved if k.startswith("rec_")}, p.mat)
        k_start, wall_before = meta["k_out"], meta["wall_s"]
        if extended_from is not None:
            # the new output times up to now are done (the same k * output_every; an old end time off that
            # grid was one extra output, and the run goes on from it to the next point of the grid)
            k_start = sum(1 for t in out_times if t <= sim.time + 1e-9 * every)
            say(f"# restart: run.end_time extended from {extended_from:g} s to {t_end:g} s")
        say(f"# restart from t = {sim.time:.6g} s (output {k_start} of {len(out_times)}, step {sim.stats.steps})")
    else:
        say(f"# impactflow {__version__} (git {env['git_revision']}{', dirty' if env['git_dirty'] else ''}), "
            f"{_threads()} threads")
        for r in setup.reasons:
            say(f"# {r}")
        say(f"# particles: {int(np.sum(p.mat == TARGET))} target + {int(np.sum(p.mat == PROJECTILE))} projectile, "
            f"spacing {setup.spacing:.4g} m (projectile {setup.projectile_spacing:.4g} m), "
            f"projectile mass {setup.projectile_mass:.4g} kg, radius {setup.projectile_radius:.4g} m")
        say("# scene " + json.dumps(scene, sort_keys=True))
        for w in setup.warnings:
            say(f"# WARNING: {w}")
        rec = Recorder(setup, v_esc, sim.totals(), p.n)
        rec.record(sim)
        k_start, wall_before = 0, 0.0
    t_wall0 = time.perf_counter()
    last_print = [time.perf_counter()]
    rec.cost.start(sim)

    first_step = {}

    def on_step(s, r):
        rec.on_step(s, r)
        now = time.perf_counter()
        if "s" not in first_step:
            # the first step of this process includes loading (or compiling) the kernels
            first_step["s"] = now - t_wall0
        if now - last_print[0] >= progress_every_s:
            last_print[0] = now
            elapsed = wall_before + now - t_wall0
            frac = s.time / t_end
            eta = elapsed * (1 - frac) / frac if frac > 0 else math.inf
            say(f"t = {s.time:.4e} s  step {s.stats.steps}  dt = {r.dt:.3e} s ({r.criterion}"
                f"{rec.cost.describe(r.criterion, r.particle, s.p.x)})  "
                f"{100 * frac:5.1f} %  ETA {eta:.0f} s", live=True)

    attrs_base = dict(impactflow_version=__version__, git_revision=env["git_revision"], git_dirty=env["git_dirty"],
                      scene=scene, seed=run["seed"],
                      threads=_threads(), physics_active=setup.reasons, particles=p.n,
                      projectile_mass=setup.projectile_mass, projectile_mass_units="kg",
                      impact_speed=float(np.linalg.norm(setup.impact_velocity)), impact_speed_units="m s-1",
                      escape_velocity=v_esc, escape_velocity_units="m s-1", spacing=setup.spacing,
                      ejecta_height=setup.ejecta_height, ejecta_height_units="m",
                      detection_surface=setup.ejecta_shape, target_boundary=setup.boundary,
                      target_particles=int(np.sum(p.mat == TARGET)),
                      projectile_particles=int(np.sum(p.mat == PROJECTILE)),
                      projectile_cppr=setup.projectile_cppr, projectile_radius=setup.projectile_radius,
                      projectile_radius_units="m", coarse_spacing=setup.coarse_spacing,
                      coarse_spacing_units="m",
                      spacing_units="m", dimension=setup.physics.dim, symmetry=setup.symmetry)
    provenance = dict(version=__version__, **env, scene=scene, seed=run["seed"], threads=attrs_base["threads"])
    attrs_base["provenance"] = provenance

    tolerance = run.get("beta_tolerance") or 0.0
    res = scene["resolution"]
    coarsen_at, factor = res.get("coarsen_at"), coarsen_factor(res)
    # the coarsening done (engine.coarsen): at most one, at the first output from resolution.coarsen_at on
    coarsened = list(meta.get("coarsened", [])) if restart else []

    def write(k, settled=False):
        wall = wall_before + time.perf_counter() - t_wall0
        attrs = dict(attrs_base, wall_time_s=wall, steps=sim.stats.steps, limiting_criteria=sim.stats.limiting,
                     limiting_groups=rec.cost.totals(),
                     first_step_s=first_step.get("s", float("nan")), first_step_s_units="s",
                     outputs_done=k, complete=int(k == len(out_times) or settled),
                     end_reason="beta_settled" if settled else ("end_time" if k == len(out_times) else "running"),
                     beta_tolerance=tolerance, soft_eos_stages=sim.soft_stages, coarsened=coarsened)
        write_netcdf(rec.dataset(attrs), outdir / "summary.nc")
        write_netcdf(rec.crossings_dataset(v_esc), outdir / "ejecta.nc")
        if k in snapshots:  # before the restart point: a run stopped in between writes this one again
            stride = run["snapshot_stride"]
            sl = slice(None, None, stride)
            sub = Particles(x=p.x[sl], v=p.v[sl], m=p.m[sl], rho=p.rho[sl], e=p.e[sl], h=p.h[sl], mat=p.mat[sl],
                            S=None if p.S is None else p.S[sl], D13=None if p.D13 is None else p.D13[sl],
                            alpha=None if p.alpha is None else p.alpha[sl])
            (outdir / "snapshots").mkdir(exist_ok=True)
            snap_attrs = dict(time=sim.time, stride=stride)
            if setup.symmetry == "mirror_y":  # the simulated half; ParaView's Reflect filter (plane Y) shows the whole
                snap_attrs.update(symmetry="mirror_y", symmetry_description="the half y >= 0 of a body mirror "
                                  "symmetric about y = 0 (masses are the half's particles')")
            snap = particles_dataset(sub, sim.P[sl], attrs=snap_attrs,
                                     geometry=sim.ph.geometry, time=sim.time, title="impactflow run: particle snapshot")
            write_netcdf(snap, outdir / "snapshots" / f"snap_{k:04d}.nc")
            vtu = write_vtu(snap, outdir / "snapshots" / f"snap_{k:04d}.vtu")
            update_pvd(outdir / "snapshots.pvd", vtu, sim.time)
        _save_restart(restart_file, sim, rec, k, wall, scene, coarsened)
        return wall

    if not restart:
        write(0)
    capped = None
    late = {"waiting": False}
    try:
        k_stop = len(out_times) if stop_after is None else min(len(out_times), k_start + stop_after)
        for k in range(k_start, k_stop):
            try:
                sim.run(out_times[k], on_step=on_step)
            except WallCapReached as exc:
                capped = (k, exc)
                break
            vals = rec.record(sim)
            settled = dg.beta_settled(rec.beta_then, vals["beta_change_last_fifth"], tolerance, outputs=k + 1,
                                      in_flight=vals["beta_in_flight"], beta_now=vals["beta"])
            if not settled:
                if coarsen_at is not None and factor > 1 and not coarsened and sim.time >= coarsen_at * (1.0 - 1e-9):
                    c = rec.coarsen(sim, factor)
                    coarsened.append(c)
                    say(f"# coarsened at t = {c['time']:.6g} s (resolution.coarsen_at, factor {c['factor']}): "
                        f"{c['groups']} groups merged, {c['particles_before']} -> {c['particles_after']} particles "
                        f"({c['groups_split']} Lagrangian groups had come apart; {c['groups_by_position']} groups by "
                        f"present position); {c['heat']:.4g} J of relative "
                        f"motion became heat ({100 * c['heat_share_of_kinetic']:.3g} % of the kinetic energy); "
                        f"totals changed by mass {c['mass_change']:.3g} kg, p_z {c['momentum_z_change']:.3g} kg m/s, "
                        f"energy {c['energy_change']:.3g} J")
                _late_stage(sim, rec, scene["physics"], late, say)
                if run.get("remove_crossed_ejecta"):
                    n_gone, n_land = rec.remove_crossed(sim)
                    if n_gone:
                        say(f"# {n_gone} crossed particle(s) left the computation at t = {sim.time:.6g} s "
                            f"({n_land} of them land, the rest escape; {sim.removed_count} in all, "
                            f"{sim.p.n} remain)")
            wall = write(k + 1, settled)
            say(f"output {k + 1}/{len(out_times)} t = {sim.time:.4e} s step {sim.stats.steps} "
                f"beta = {vals['beta']:.4f} ejecta = {vals['ejecta_mass']:.4g} kg "
                f"crater depth = {vals['crater_depth']:.3g} m energy error = {vals['energy_error']:.2e} "
                f"wall {wall:.1f} s beta_instantaneous = {vals['beta_instantaneous']:.4f}")
            say(rec.cost.line(k + 1, rec.cost_vals))
            if settled:
                say(f"# beta settled at t = {sim.time:.4g} s: it changed by {100 * vals['beta_change_last_fifth']:.3g} % "
                    f"over the last fifth (run.beta_tolerance = {100 * tolerance:g} %); the run is complete")
                say(f"# in flight below the detection surface then: {vals['beta_in_flight']:.3g} of p_proj,n "
                    f"(below {100 * tolerance:g} % of beta)")
                break
        if capped is not None:
            k, exc = capped
            ds = _mark_capped(outdir, wall_before + time.perf_counter() - t_wall0)
            t_reached = float(cf.seconds(ds["time"])[-1])
            beta = float(ds["beta"].values[-1])
            change = float(ds["beta_change_last_fifth"].values[-1]) if "beta_change_last_fifth" in ds else math.nan
            message = (f"stopped at its wall-clock cap (run.max_wall_s = {run['max_wall_s']:g} s) at t = {exc.time:.6g} s; "
                       f"the results stand at output {k} of {len(out_times)}, t = {t_reached:.6g} s "
                       f"(beta = {beta:.4f}, change over the last fifth {100 * change:.3g} %); "
                       f"a restart continues from there with a new cap")
            say(f"# capped: {message}")
            capped = RunCapped(message, t_reached, k, len(out_times), beta, change, exc.time)
    finally:
        log.close()
    if capped is not None:
        raise capped
    return rec.dataset(dict(attrs_base, wall_time_s=wall_before + time.perf_counter() - t_wall0,
                            steps=sim.stats.steps))
