"""Elastic verification problems: a longitudinal wave in a bar, and a rigidly rotating stressed body.

``elastic-wave``: 1-D uniaxial strain in a periodic bar of length L, linear
elastic material (Murnaghan with n = 1: P = K (rho/rho0 - 1), shear modulus
mu, no yield), a right-running sine wave of small amplitude. The measured
speed (the phase of the bar's first Fourier mode of v against time, fitted
over one crossing) is compared with c_l = sqrt((K + 4 mu/3)/rho0).

``rotation``: a 2-D disk of particles turned rigidly at angular rate omega
(positions and v = omega x r prescribed), carrying a uniform deviatoric
stress S0. The engine's SPH velocity gradient (with the linear gradient
correction) and Hooke-Jaumann rate evolve S; it must co-rotate with the body,
S(t) = Q S0 Q^T, and keep J2 constant over a full turn. A wrong sign of the
rotation terms turns S against the body, which the co-rotation error shows.
"""
import math

import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import murnaghan
from ..physics.strength import second_invariant
from .common import finish, gas_core_physics, ring_lattice
from .registry import register

WAVE_DEFAULTS = dict(evolve_h=True, resolution=100, K=1.0, mu=0.3, rho0=1.0, amplitude=1e-4, length=1.0, crossings=1.0,
                     hdx=2.0, courant=0.3, av_alpha=1.0, av_beta=2.0, kernel="cubic", av_switch=False, av_switch_solids=False)


@register("elastic-wave", "1-D longitudinal elastic wave in a periodic bar; speed vs sqrt((K + 4 mu/3)/rho)",
          WAVE_DEFAULTS)
def run_wave(params):
    n = params["resolution"]
    L, rho0, K, mu = params["length"], params["rho0"], params["K"], params["mu"]
    c_l = math.sqrt((K + 4.0 * mu / 3.0) / rho0)
    dx = L / n
    x = dx * (np.arange(n) + 0.5)
    k = 2.0 * math.pi / L
    strain = params["amplitude"] * np.sin(k * x)  # compressive strain delta = (rho - rho0)/rho0
    rho = rho0 * (1.0 + strain)
    v = c_l * strain
    mat = murnaghan(K, 1.0, rho0, name="linear-elastic", shear_modulus=mu, yield_stress=1e30 * max(K, 1.0))
    p = Particles.create(x[:, None], v[:, None], rho0 * dx, rho, 0.0, params["hdx"] * dx)
    p.S = (-(4.0 / 3.0) * mu * strain).reshape(n, 1, 1).copy()  # S_xx = 4/3 mu eps_xx, eps_xx = -delta
    phys = Physics(dim=1, kernel=params["kernel"], courant=params["courant"], av_alpha=params["av_alpha"],
                   av_beta=params["av_beta"], box=(L,), strength=True, **gas_core_physics(params))
    sim = Simulation(p, [mat], phys)
    times, phases = [], []

    def record(s):
        z = np.sum(s.p.v[:, 0] * np.exp(-1j * k * s.p.x[:, 0]))
        times.append(s.time)
        phases.append(np.angle(z))

    t_end = params["crossings"] * L / c_l
    sim.run(t_end, callback=record, every=t_end / 40)
    ph = np.unwrap(np.array(phases))
    slope = np.polyfit(np.array(times), ph, 1)[0]
    speed = -slope / k
    errors = dict(wave_speed_error=abs(speed - c_l) / c_l)
    extra = dict(wave_speed=speed, wave_speed_exact=c_l, c_l=c_l)
    return finish("elastic-wave", sim, params, errors, extra, f"wave_speed={speed:.6g} c_l={c_l:.6g} ")


ROT_DEFAULTS = dict(evolve_h=True, resolution=20, radius=1.0, omega=1.0, rho0=1.0, K=1.0, mu=1.0, S_xx=1e-3, S_xy=5e-4,
                    turns=1.0, steps_per_turn=400, hdx=1.3, kernel="cubic", av_switch=False, av_switch_solids=False, balsara=False)


@register("rotation", "rigidly rotating pre-stressed 2-D disk: S co-rotates and J2 is conserved (Jaumann terms)",
          ROT_DEFAULTS)
def run_rotation(params):
    n_ax = params["resolution"]
    R = params["radius"]
    dx = 2.0 * R / n_ax
    g = -R + dx * (np.arange(n_ax) + 0.5)
    X, Y = np.meshgrid(g, g, indexing="ij")
    keep = X ** 2 + Y ** 2 <= R * R
    x0 = np.stack([X[keep], Y[keep]], axis=1)
    n = x0.shape[0]
    w = params["omega"]
    mat = murnaghan(params["K"], 1.0, params["rho0"], name="linear-elastic", shear_modulus=params["mu"],
                    yield_stress=1e30)
    S0 = np.array([[params["S_xx"], params["S_xy"]], [params["S_xy"], -params["S_xx"]]])
    p = Particles.create(x0.copy(), np.zeros((n, 2)), params["rho0"] * dx * dx, params["rho0"], 0.0,
                         params["hdx"] * dx)
    p.S = np.repeat(S0[None], n, axis=0)
    sim = Simulation(p, [mat], Physics(dim=2, kernel=params["kernel"], strength=True, gradient_correction=True,
                                       **gas_core_physics(params)))
    period = 2.0 * math.pi / w
    nsteps = int(params["steps_per_turn"] * params["turns"])
    dt = params["turns"] * period / nsteps

    def place(t, part):
        c, s = math.cos(w * t), math.sin(w * t)
        Q = np.array([[c, -s], [s, c]])
        part.x[:] = x0 @ Q.T
        part.v[:, 0] = -w * part.x[:, 1]
        part.v[:, 1] = w * part.x[:, 0]
        return Q

    import time
    t0 = time.perf_counter()
    t = 0.0
    J2_0 = second_invariant(S0)
    half = p.copy()
    for _ in range(nsteps):  # Heun on S with the kinematics prescribed exactly
        place(t, p)
        sim.evaluate_rates(p)
        k1 = sim.rates["S"].copy()
        half.S[:] = p.S + dt * k1
        place(t + dt, half)
        sim.evaluate_rates(half)
        p.S += 0.5 * dt * (k1 + sim.rates["S"])
        t += dt
    Q = place(t, p)
    sim.time = t
    sim.stats.steps = nsteps
    sim.stats.wall_time_s = time.perf_counter() - t0
    expect = Q @ S0 @ Q.T
    J2 = np.array([second_invariant(S) for S in p.S])
    errors = dict(
        j2_drift=float(np.max(np.abs(J2 - J2_0)) / J2_0),
        corotation_error=float(np.max(np.abs(p.S - expect[None])) / np.max(np.abs(S0))),
    )
    extra = dict(J2_initial=J2_0)
    return finish("rotation", sim, params, errors, extra)


RZ_WAVE_DEFAULTS = dict(evolve_h=True, resolution=80, K=1.0, mu=0.3, rho0=1.0, amplitude=1e-4, length=1.0, radius=0.5,
                        width=0.05, travel=0.25, hdx=1.3, courant=0.3, av_alpha=1.0, av_beta=2.0, kernel="cubic")


@register("elastic-wave-rz", "longitudinal elastic pulse along the axis of an RZ cylinder; speed vs "
          "sqrt((K + 4 mu/3)/rho) on and off the axis", RZ_WAVE_DEFAULTS)
def run_wave_rz(params):
    """A right-running Gaussian pulse of uniaxial strain in a cylinder (r < radius, 0 < z < length),
    in RZ (engine.axis): delta = (rho - rho0)/rho0 = amplitude exp(-(z - L/4)^2 / (2 width^2)),
    v_z = c_l delta, S_zz = -(4/3) mu delta, S_rr = S_tt = (2/3) mu delta.  It runs ``travel`` L;
    the lateral surface's release then reaches radius - c_l t, so the rows r < radius - c_l t
    still see the plane wave.  The pulse's position on a row is its v_z^2-weighted mean z; the speed
    (a straight-line fit over 20 outputs) on the axis row (r < dx) and on the row at r = 0.2 radius
    is compared with c_l = sqrt((K + 4 mu/3)/rho0).  Tension-free: the amplitude is tiny and the
    material linear (Murnaghan n = 1)."""
    n = params["resolution"]
    L, R_c, rho0, K, mu = params["length"], params["radius"], params["rho0"], params["K"], params["mu"]
    c_l = math.sqrt((K + 4.0 * mu / 3.0) / rho0)
    dx = L / n
    n_r = int(round(R_c / dx))
    x, vol = ring_lattice(dx, n_r, 0.0, n)
    delta = params["amplitude"] * np.exp(-0.5 * ((x[:, 1] - 0.25 * L) / params["width"]) ** 2)
    rho = rho0 * (1.0 + delta)
    v = np.zeros_like(x)
    v[:, 1] = c_l * delta
    mat = murnaghan(K, 1.0, rho0, name="linear-elastic", shear_modulus=mu, yield_stress=1e30 * max(K, 1.0))
    p = Particles.create(x, v, rho0 * vol, rho, 0.0, params["hdx"] * dx)
    S = np.zeros((x.shape[0], 3, 3))
    S[:, 0, 0] = S[:, 2, 2] = (2.0 / 3.0) * mu * delta
    S[:, 1, 1] = -(4.0 / 3.0) * mu * delta
    p.S = S
    phys = Physics(dim=2, geometry="rz", kernel=params["kernel"], courant=params["courant"],
                   av_alpha=params["av_alpha"], av_beta=params["av_beta"], strength=True, **gas_core_physics(params))
    sim = Simulation(p, [mat], phys)
    r_rows = dx * (np.arange(n_r) + 0.5)
    r_row = r_rows[np.argmin(np.abs(r_rows - 0.2 * R_c))]  # the lattice row nearest r = 0.2 radius
    rows = {"axis": x[:, 0] < dx, "off_axis": np.abs(x[:, 0] - r_row) < 0.25 * dx}
    times, centres = [], {k: [] for k in rows}

    def record(s):
        times.append(s.time)
        for k, sel in rows.items():
            w = s.p.v[sel, 1] ** 2
            centres[k].append(float(np.sum(w * s.p.x[sel, 1]) / np.sum(w)))

    t_end = params["travel"] * L / c_l
    sim.run(t_end, callback=record, every=t_end / 20)
    speeds = {k: float(np.polyfit(np.array(times), np.array(c), 1)[0]) for k, c in centres.items()}
    errors = dict(wave_speed_error_axis=abs(speeds["axis"] - c_l) / c_l,
                  wave_speed_error_off_axis=abs(speeds["off_axis"] - c_l) / c_l)
    extra = dict(wave_speed_axis=speeds["axis"], wave_speed_off_axis=speeds["off_axis"], c_l=c_l)
    return finish("elastic-wave-rz", sim, params, errors, extra,
                  f"speed axis={speeds['axis']:.5g} off axis={speeds['off_axis']:.5g} c_l={c_l:.5g} ")
