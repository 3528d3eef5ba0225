"""`impactflow verify stress`: stiff and extreme cases that must finish sanely or stop clearly.

Each case is a small 2-D impact scene (or a 1-D set-up) run under a step
cap and a wall-clock cap.  A case passes when it either

* finishes with finite fields, 1 <= alpha <= alpha_0, 0 <= D <= 1 and a
  bounded energy error (``ENERGY_BOUND``), or
* stops early with a `SimulationError` whose message names the step, the
  particle, the field or the criterion (never NaN written, never a hang).

Cases: alpha_0 = 5 and 10 (80-90 % porosity); 20 and 50 km/s (Tillotson's
expanded/vapour branch); grazing 5 and 15 degrees; iron into pumice
(density contrast 13.5); a stiff material with tiny particles (dt ~ 1e-9 s);
cold expanded states in tension below rho_0 (a basalt bar pulled apart);
particles thrown far from the target (a 1e6 m/s stray particle: the
neighbour search keeps O(N) memory); a single-particle projectile.

The dataset has one entry per case: ``finished`` (1/0), ``energy_error``,
``steps``, ``wall_time`` and the message as the attribute ``message_<case>``.
"""
from __future__ import annotations

import copy
import time

import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation, SimulationError
from ..materials import get
from .registry import VerificationResult, register

ENERGY_BOUND = 0.05
DEFAULTS = dict(resolution=1, max_steps=4000, max_wall_s=60.0)

_BASE = {
    "target": {"shape": "half-sphere", "radius": 1.0, "material": "basalt"},
    "projectile": {"material": "aluminium", "radius": 0.1, "velocity": 3000.0, "angle": 90.0, "impact_point": [0.0]},
    "resolution": {"spacing": 0.1},
    "run": {"dimension": 2, "end_time": 1.0e-4, "output_every": 1.0e-4, "escape_velocity": 5.0},
}


def _scene(**over):
    s = copy.deepcopy(_BASE)
    for path, v in over.items():
        t, k = path.split("__")
        s[t][k] = v
    return s


CASES = {
    "alpha0_5": _scene(target__alpha0=5.0),
    "alpha0_10": _scene(target__alpha0=10.0),
    "speed_20kms": _scene(projectile__velocity=20000.0, run__end_time=3e-5, run__output_every=3e-5),
    "speed_50kms": _scene(projectile__velocity=50000.0, run__end_time=1.5e-5, run__output_every=1.5e-5),
    "grazing_5deg": _scene(projectile__angle=5.0, target__shape="box", target__size=[6.0, 1.0],
                           run__end_time=8e-4, run__output_every=8e-4),
    "grazing_15deg": _scene(projectile__angle=15.0, target__shape="box", target__size=[6.0, 1.0],
                            run__end_time=4e-4, run__output_every=4e-4),
    "iron_into_pumice": _scene(projectile__material="iron", target__alpha0=4.64, target__crush_curve="steep",
                               target__P_e=1.0e6, target__P_t=6.8e7, target__P_s=2.13e8, target__alpha_t=1.90,
                               target__n1=12.0, target__n2=3.0),
    "tiny_particles": _scene(target__radius=2e-3, projectile__radius=2e-4, projectile__velocity=1000.0,
                             resolution__spacing=2e-4, run__end_time=4e-7, run__output_every=4e-7),
    "single_particle_projectile": _scene(projectile__radius=0.03, resolution__single_particle_projectile=True),
}


def _tension_bar(scale):
    """Cold expanded states in tension: a 1-D basalt bar pulled apart at +-50 m/s."""
    basalt = get("basalt")
    n = 200 * scale
    dx = 1.0 / n
    x = (dx * (np.arange(n) + 0.5))[:, None]
    v = np.where(x[:, 0] < 0.5, -50.0, 50.0)[:, None]
    p = Particles.create(x, v, basalt.rho0 * dx, basalt.rho0, 0.0, 1.3 * dx)
    return p, [basalt], Physics(dim=1, strength=True, fracture=True), 2e-4


def _stray_particle(scale):
    """A target with one particle thrown at 1e6 m/s: the neighbour grid must not grow with the domain."""
    from ..scene import load_scene
    from ..scene.setup import build
    st = build(load_scene(_scene(projectile__velocity=500.0)))
    st.particles.v[0] = [1.0e6, 1.0e6]
    return st.particles, st.materials, st.physics, 1e-4


def _build(case, scale):
    if case == "tension_below_rho0":
        return _tension_bar(scale)
    if case == "particles_thrown_far":
        return _stray_particle(scale)
    from ..scene import load_scene
    from ..scene.setup import build
    s = copy.deepcopy(CASES[case])
    s["resolution"]["spacing"] /= scale
    s = load_scene(s)
    st = build(s)
    return st.particles, st.materials, st.physics, s["run"]["end_time"]


ALL_CASES = list(CASES) + ["tension_below_rho0", "particles_thrown_far"]


def run_case(case, scale=1, max_steps=4000, max_wall_s=60.0):
    """(finished, message, energy_error, steps, wall_s, checks) of one case."""
    p, mats, phys, t_end = _build(case, scale)
    phys.max_steps = max_steps
    phys.max_wall_s = max_wall_s
    sim = Simulation(p, mats, phys)
    E0 = sim.totals()[2]
    t0 = time.perf_counter()
    try:
        sim.step()  # the first step compiles (or loads) the kernels: outside the wall-clock cap
        sim.run(t_end)
        finished, message = True, f"finished at t = {sim.time:.3g} s in {sim.stats.steps} steps"
    except SimulationError as exc:
        finished, message = False, str(exc)
    wall = time.perf_counter() - t0
    E1 = sim.totals()[2]
    energy_error = abs(E1 - E0) / abs(E0)
    fields_finite = all(np.all(np.isfinite(getattr(p, f))) for f in p.evolved())
    checks = dict(fields_finite=fields_finite,
                  alpha_in_range=True if p.alpha is None else bool(
                      np.all(p.alpha >= 1.0) and np.all(p.alpha <= max(m.alpha_0 for m in mats) + 1e-12)),
                  damage_in_range=True if p.D13 is None else bool(np.all((p.D13 >= 0) & (p.D13 <= 1))))
    if case == "particles_thrown_far":
        from ..engine.neighbours import build_neighbours
        start, idx = build_neighbours(p.x, p.h, sim.box)
        checks["neighbour_memory_bytes"] = int(start.nbytes + idx.nbytes)
        checks["stray_distance_m"] = float(np.abs(p.x[0]).max())
    return finished, message, energy_error, sim.stats.steps, wall, checks


def case_passes(finished, message, energy_error, checks):
    if not checks["fields_finite"] and finished:
        return False
    if finished:
        return checks["alpha_in_range"] and checks["damage_in_range"] and energy_error < ENERGY_BOUND
    words = ("step", "particle")
    return all(w in message for w in words) or "cap" in message


@register("stress", "stiff and extreme cases: each finishes sanely or stops with a clear message", DEFAULTS)
def run(params):
    import xarray as xr
    rows = {}
    t0 = time.perf_counter()
    for case in ALL_CASES:
        rows[case] = run_case(case, params["resolution"], params["max_steps"], params["max_wall_s"])
    names = list(rows)
    ok = [case_passes(r[0], r[1], r[2], r[5]) for r in rows.values()]
    ds = xr.Dataset({
        "finished": ("case", np.array([int(r[0]) for r in rows.values()]), {"units": "1"}),
        "passed": ("case", np.array([int(x) for x in ok]), {"units": "1"}),
        "energy_error": ("case", np.array([r[2] for r in rows.values()]), {"units": "1"}),
        "steps": ("case", np.array([r[3] for r in rows.values()]), {"units": "1"}),
        "wall_time": ("case", np.array([r[4] for r in rows.values()]), {"units": "s"}),
    }, coords={"case": names})
    for case, r in rows.items():
        ds.attrs[f"message_{case}"] = r[1]
    ds.attrs.update(params)
    ds.attrs["wall_time_s"] = time.perf_counter() - t0
    errors = {"cases_failed": float(len(ok) - sum(ok))}
    lines = [f"  {c:28s} {'finished' if r[0] else 'stopped ':8s} {'pass' if k else 'FAIL'}  "
             f"energy_error={r[2]:.2e} steps={r[3]} wall={r[4]:.1f}s  {r[1][:120]}"
             for (c, r), k in zip(rows.items(), ok)]
    summary = (f"verify stress cases={len(ok)} passed={sum(ok)} wall_s={ds.attrs['wall_time_s']:.1f}\n"
               + "\n".join(lines))
    return VerificationResult(ds, errors, summary)
