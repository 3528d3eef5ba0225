"""Which particles make a run's energy error: the predictor-corrector's own error, particle by particle
(issue 29; docs/resolution.md section 13).

    python3 analysis/integrator_error.py RUN_DIR --until T [--work DIR] [--top 15]

The step (engine.simulation.Simulation.step) predicts with the last rates a_{n-1} and corrects with the mid-step
rates a_n.  The pair terms conserve energy exactly at the mid-step state, so what one step adds to the total
energy is, particle by particle,

    err_i = m_i dt^2 / 2  a_n . (a_n - a_{n-1})      (J)

(the kinetic energy moves with (v_n + v_{n+1})/2, the work with the predicted v_{n+1/2}).  Smooth flow makes it
O(dt^3) a step; an acceleration that flips from step to step makes it O(dt^2).  The script copies RUN_DIR (an
`impactflow run` folder with restart.npz) to --work, continues the copy to --until seconds with the scene it was
started with, sums err_i per particle (by its index in the initial set), and prints the sum against the run's
own energy change over the same window, and the particles that carry most of it: where they are, their
density, smoothing length, damage and deviatoric stress.  The original run is not touched.
"""
import argparse
import json
import shutil
import tempfile
from pathlib import Path

import numpy as np


def _meta(restart):
    with np.load(restart, allow_pickle=False) as z:
        return json.loads(str(z["meta"]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--until", type=float, required=True, help="continue the copy to this model time (s)")
    ap.add_argument("--work", type=Path, default=None, help="where the copy goes (default: a temporary folder)")
    ap.add_argument("--top", type=int, default=15)
    a = ap.parse_args(argv)

    from impactflow.engine import simulation
    from impactflow.run import run_scene

    work = a.work or Path(tempfile.mkdtemp(prefix="integrator_error_")) / a.run.name
    if work.exists():
        raise SystemExit(f"{work} exists: choose another --work")
    shutil.copytree(a.run, work)
    meta = _meta(work / "restart.npz")
    scene, t0 = meta["scene"], meta["time"]
    if not a.until > t0:
        raise SystemExit(f"--until {a.until:g} s is not after the run's last output ({t0:g} s)")
    scene["run"]["end_time"] = a.until

    # the run's own conservation totals (Simulation.totals_with_absorbed: what left the computation included)
    # before the first step and after the last
    state = {"steps": 0, "err": np.zeros(0), "skipped": 0, "e0": None, "e1": None, "t1": t0}
    step = simulation.Simulation.step

    def counted_step(sim, dt_max=np.inf):
        # the rates the predictor will use (a_{n-1}), for the particles present now (removals happen between steps)
        prev = sim.rates["v"].copy() if sim._have_rates else None
        if state["e0"] is None:
            state["e0"] = sim.totals_with_absorbed()[2]
        rec = step(sim, dt_max)
        state["e1"], state["t1"] = sim.totals_with_absorbed()[2], sim.time
        a_n = sim.rates["v"]
        ids = sim.p.extra["id"]
        if prev is not None and prev.shape == a_n.shape:
            e_i = 0.5 * sim.p.m * rec.dt ** 2 * np.einsum("nd,nd->n", a_n, a_n - prev)
            if state["err"].size <= ids.max():
                state["err"] = np.concatenate([state["err"], np.zeros(int(ids.max()) + 1 - state["err"].size)])
            np.add.at(state["err"], ids, e_i)
        else:
            state["skipped"] += 1
        state["steps"] += 1
        return rec

    simulation.Simulation.step = counted_step  # this process only: a diagnostic wrapper around the real step
    try:
        run_scene(scene, work, restart=True, echo=lambda line, live=False: None)
    finally:
        simulation.Simulation.step = step
    t1, e0, e1 = state["t1"], state["e0"], state["e1"]

    vals = state["err"]
    ids = np.arange(vals.size)
    order = np.argsort(-vals)
    total = float(vals.sum())
    print(f"# {a.run}: {t0:g} -> {t1:g} s, {state['steps']} steps, {state['skipped']} of them without the "
          f"last rates (not counted) (copy in {work})")
    print(f"energy change of the run {(e1 - e0) if state['steps'] else 0.0:.4g} J; the integrator's sum of err_i {total:.4g} J")
    for n in (10, 50, 200):
        share = f" ({100 * vals[order[:n]].sum() / total:.3g} %)" if total else ""
        print(f"  the {n} largest particles: {vals[order[:n]].sum():.4g} J{share}")
    with np.load(work / "restart.npz", allow_pickle=False) as z:
        where = {int(k): i for i, k in enumerate(z["p_id"])}
        x, rho, h, mat = z["p_x"], z["p_rho"], z["p_h"], z["p_mat"]
        alpha = z["p_alpha"] if "p_alpha" in z.files else None
        D13 = z["p_D13"] if "p_D13" in z.files else None
        S = z["p_S"] if "p_S" in z.files else None
    print("| particle | err (J) | material | x, y, z at the end (m) | rho (kg/m^3) | alpha | h (m) | damage | |S| (Pa) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for q in order[:a.top]:
        k = int(ids[q])
        i = where.get(k)
        if i is None:
            print(f"| {k} | {vals[q]:.3g} | left the computation | | | | | | |")
            continue
        print(f"| {k} | {vals[q]:.3g} | {int(mat[i])} | {x[i, 0]:.2f}, {x[i, 1]:.2f}, {x[i, -1]:.2f} | {rho[i]:.4g} | "
              f"{'' if alpha is None else f'{alpha[i]:.3f}'} | {h[i]:.3f} | "
              f"{'' if D13 is None else f'{D13[i] ** 3:.2f}'} | "
              f"{'' if S is None else f'{np.sqrt((S[i] ** 2).sum()):.3g}'} |")


if __name__ == "__main__":
    main()
