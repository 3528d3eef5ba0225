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
        start = job.scene["physics"].get("soft_eos_start")
        if start is not None and start < t_end:
            # the late stage's soft EOS: steps at about twice its floor speed after the start (the
            # porosity_cohesion job at alpha_0 = 1.3, 1 kPa, cppr 4, from 0.1 s to 1 s: 59 183 steps; this gives 62 000)
            from ..engine.late_stage import DEFAULT_SOUND_SPEED
            c_soft = 2.0 * (job.scene["physics"].get("soft_eos_sound_speed") or DEFAULT_SOUND_SPEED)
            dt_soft = courant * float(p.h.min()) / (2.2 * c_soft)
            steps = factor * (start / dt + (t_end - start) / dt_soft)
        else:
            steps = factor * t_end / dt
        est.append(p.n * steps / rate)
    return est
