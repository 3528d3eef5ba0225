"""Dry-run cost estimate of a campaign (core-seconds), calibrated on measured runs."""
from __future__ import annotations

import numpy as np

#: particle updates per second of one job thread, and the steps per Courant estimate, calibrated on
#: campaigns/beta_convergence.toml (2026-12-15: 3-D solid/porous with fracture, 2 300-13 800 particles,
#: 1.1e5-3.2e4 updates/s, 1.3-2.8x the Courant steps as the damage criterion binds); within ~3x
UPDATES_PER_S = 5.0e4

STEPS_PER_COURANT = 2.5

#: the same for axisymmetric (RZ) scenes, calibrated on campaigns/porosity_cohesion.toml (2026-12-24, cppr 4,
#: 1 226 particles, 1 thread): 2.3e5 particle updates/s, and the Courant criterion on the projectile binds
#: (10 202 steps to 20 ms against 10 500 estimated): 1.0x
RZ_UPDATES_PER_S = 2.3e5
RZ_STEPS_PER_COURANT = 1.0


def cost_estimate(camp, updates_per_s=None):
    """Rough cost per job (core-s) from particle count x estimated steps / measured update rate, to
    run.end_time (a job that settles first, run.beta_tolerance, costs less)."""
    from ..scene.load import coarsen_factor
    from ..scene.setup import build
    est = []
    for job in camp.jobs:
        st = build(job.scene)
        p = st.particles
        c = 5000.0
        v = float(np.linalg.norm(st.impact_velocity))
        rz = job.scene["run"]["dimension"] == "rz"
        rate = updates_per_s or (RZ_UPDATES_PER_S if rz else UPDATES_PER_S)
        factor = RZ_STEPS_PER_COURANT if rz else STEPS_PER_COURANT
        courant, t_end = job.scene["physics"]["courant"], job.scene["run"]["end_time"]
        dt = courant * float(p.h.min()) / (c + 1.2 * 2.0 * v)
        # the coarsening lever (resolution.coarsen_at): from then on fewer particles, the fine zone's cells merged
        # f^d into one, at f times the step (measured: porosity_cohesion at alpha_0 = 1.1, 100 kPa, cppr 8 merged to
        # 4 at 10 ms, 14 095 -> 4 286 particles, the step from 1.2e-6 to 2.0-2.5e-6 s, a cppr-4 run's)
        f_c = coarsen_factor(job.scene["resolution"]) or 1
        t_c = job.scene["resolution"].get("coarsen_at") if f_c > 1 else None
        n_after = p.n
        if t_c is not None:
            sp0 = p.extra["spacing0"]
            fine = sp0 < 0.75 * f_c * float(sp0.min())
            n_after = p.n - float(np.sum(fine)) * (1.0 - 1.0 / f_c ** p.dim)
        start = job.scene["physics"].get("soft_eos_start")
        if start is not None and start < t_end:
            # the late stage's soft EOS: steps at about twice its floor speed after the start (the
            # porosity_cohesion job at alpha_0 = 1.3, 1 kPa, cppr 4, from 0.1 s to 1 s: 59 183 steps; this gives 62 000)
            from ..engine.late_stage import DEFAULT_SOUND_SPEED
            c_soft = 2.0 * (job.scene["physics"].get("soft_eos_sound_speed") or DEFAULT_SOUND_SPEED)
            dt_soft = courant * float(p.h.min()) / (2.2 * c_soft)
            def steps_to(t):
                return factor * (min(t, start) / dt + max(t - start, 0.0) / dt_soft)
        else:
            def steps_to(t):
                return factor * t / dt
        if t_c is None:
            est.append(p.n * steps_to(t_end) / rate)
        else:
            est.append((p.n * steps_to(t_c) + n_after * (steps_to(t_end) - steps_to(t_c)) / f_c) / rate)
    return est
