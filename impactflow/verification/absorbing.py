"""Outer-boundary verification: how much the damping layer, and a graded zone, reflect.

Both problems run a 1-D elastic bar in uniaxial strain: linear elastic
material (Murnaghan with n = 1, P = K (rho/rho0 - 1), shear modulus mu, no
yield), c_l = sqrt((K + 4 mu/3)/rho0), impedance Z = rho0 c_l.  A smooth
right-running pulse is launched in the interior with the exact right-running
state of ``elastic-wave``: v = c_l strain, rho = rho0 (1 + strain),
S_xx = -4/3 mu strain (strain = (rho - rho0)/rho0, compressive > 0), and

    shape=bump:     strain = A sin^2(pi u)      (a compressive pulse)
    shape=wavelet:  strain = -A sin(2 pi u)     (zero mean: compression ahead, tension behind)

for 0 < u = (x - 4 W)/(2 W) < 1.  W = 1 m is the pulse width: the bump's
full width at half maximum (its support is 2 W).  ``resolution`` is the
number of particle spacings per pulse width, W/dx (so dx = 1/resolution m);
every length below is in W.

**Measurement.**  A probe region [7, 8] of Lagrangian particles lies between
the pulse's start and the boundary under test, in the uniform bar.  There the
motion is split with the linear characteristics (sigma_xx = -P + S_xx)

    v_R = (v - sigma_xx/Z)/2  (right-running),    v_L = (v + sigma_xx/Z)/2  (left-running);

a right-running wave has sigma_xx = -Z v, hence v_L = 0 in it.  The incident
amplitude is the peak |v_R| at the probe (over its particles and the
samples, one per dx/c_l), the reflected amplitude the peak |v_L| there once
a reflection can have arrived (the pulse's front to the boundary and back
to the probe's right edge; by then the incident pulse has passed the probe),
and ``reflection`` = reflected/incident.  The pulse's own start-up error is
left-running from where it starts, away from the probe, and the left end
(4 W behind the pulse) does not send a left-running wave to the probe before
the end of the run.  The incident amplitude is measured at the probe, so the
pulse's damping by the artificial viscosity on the way to the probe does not
count, but its damping on the way from the probe to the boundary and back
(about 2 x 2.5 W) lowers the reflected amplitude: the free end reads about
0.82 (W = 10 dx) and 0.88 (W = 20 dx) with the default viscosity, 0.93 and
1.01 with av_alpha = av_beta = 0 (reference values: the tests and
engine/boundary.py).  The absorbing layer is therefore checked both ways.

``absorbing-boundary``: the bar [0, 10 + L] (L = layers x dx); the right end
is ``boundary=free`` (nothing: the compressive pulse comes back as a tensile
one of about the same amplitude, reflection ~ 1) or ``boundary=absorbing``:
the last L of the bar gets sigma = engine.boundary.damping_profile(x_end - x,
L, strength c_l / L), i.e. sigma_max (1 - d/L)^2 with d the initial distance
from the end.  ``layers`` and ``strength`` default to engine.boundary's
DEFAULT_LAYERS and DEFAULT_STRENGTH, which this problem set: see that
module for the tuning and the range the guarantee (reflection <= 5 %) holds
for.  The run lasts until the pulse's rear has gone to the end and back to
the probe's left edge, plus 3 W/c_l (the layer's slow tail).

``graded-zone``: the row of impactflow.scene.grading.graded_line: uniform fine
spacing s_f = W/resolution on [0, 10], then cells growing by ``ratio`` per
cell up to ``coarse`` x s_f (the graded target's outer shells), then that
coarse spacing for ``coarse_length`` W, and a damping layer of ``layers``
coarse spacings (sigma_max = strength c_l / L) at the far end.  Each particle
owns its cell: m = rho0 x spacing, h = hdx x spacing.  ``reflection`` is the
peak |v_L| at the probe (in the fine zone, 2 W before the grading starts)
between the time the grading's first cell can reflect and the time the far
layer's earliest echo can arrive (front to the layer's inner edge and back,
at c_l), over the incident peak; ``end_reflection`` is the peak |v_L| after
that window (the layer's echo of what the grading let through), for
information.

Numerics (both): cubic spline kernel, hdx = 1.3 (the scenes' default),
continuity density, evolving h (the default of every problem since 2026-12-18;
``--set evolve_h=0`` keeps h at hdx x the particle's own spacing, also across the
grading: the reflections agree to 1e-5), Courant 0.3,
strength on (no yield), and the default artificial viscosity av_alpha = 1,
av_beta = 2 (what the impact runs use; ``--set av_alpha=0 av_beta=0``
measures without its damping of the pulse); one numba thread (the bars
have 50 to 500 particles).  Energy: kinetic + internal +
absorbed (Simulation.totals_with_absorbed) must keep its initial value;
``energy_error`` is the largest |E(t) - E(0)|/E(0) over the samples (E(0) is
the pulse's kinetic energy: its initial strain energy is not in e, which
changes only by the work done on each particle, so E(0) is what must stay).

``figure=PATH`` writes a PNG: v along the bar at a few times, and the
incident (v_R) and reflected (v_L) signals at the probe's centre.
"""
import math

import numpy as np

from ..engine.boundary import DEFAULT_LAYERS, DEFAULT_STRENGTH, damping_profile
from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import murnaghan
from ..scene.grading import graded_line
from .common import finish, gas_core_physics
from .registry import VerificationError, register

_COMMON = dict(shape="bump", amplitude=1e-4, K=1.0, mu=0.3, rho0=1.0, hdx=1.3, courant=0.3, av_alpha=1.0,
               av_beta=2.0, kernel="cubic", figure="")

ABSORBING_DEFAULTS = dict(evolve_h=True, resolution=10, boundary="absorbing", layers=float(DEFAULT_LAYERS),
                          strength=float(DEFAULT_STRENGTH), **_COMMON)

GRADED_DEFAULTS = dict(evolve_h=True, resolution=20, ratio=1.05, coarse=4.0, coarse_length=3.0, layers=float(DEFAULT_LAYERS),
                       strength=float(DEFAULT_STRENGTH), **_COMMON)

# geometry, in pulse widths W = 1 m
_PULSE = (4.0, 6.0)  # the pulse's support
_PROBE = (7.0, 8.0)  # the probe region
_INNER = 10.0  # absorbing-boundary: inner edge of the end layer; graded-zone: end of the uniform fine zone


def _material(params):
    K, mu, rho0 = params["K"], params["mu"], params["rho0"]
    if not (K > 0 and mu > 0 and rho0 > 0):
        raise VerificationError("K, mu and rho0 must be positive")
    mat = murnaghan(K, 1.0, rho0, name="linear-elastic", shear_modulus=mu, yield_stress=1e30 * max(K, 1.0))
    return mat, math.sqrt((K + 4.0 * mu / 3.0) / rho0)


def pulse_strain(x, a, b, amplitude, shape="bump"):
    """Compressive strain of the pulse with support [a, b] (see the module docstring)."""
    u = (np.asarray(x, float) - a) / (b - a)
    if shape == "bump":
        s = np.sin(math.pi * u) ** 2
    elif shape == "wavelet":
        s = -np.sin(2.0 * math.pi * u)
    else:
        raise VerificationError(f"pulse shape must be 'bump' or 'wavelet' (got {shape!r})")
    return np.where((u > 0.0) & (u < 1.0), amplitude * s, 0.0)


def _simulation(params, x, spacing, sigma):
    """The bar: particles at x with their spacings, the right-running pulse, drag sigma (or None)."""
    mat, c_l = _material(params)
    rho0, mu = params["rho0"], params["mu"]
    strain = pulse_strain(x, _PULSE[0], _PULSE[1], params["amplitude"], params["shape"])
    n = x.size
    p = Particles.create(x[:, None], (c_l * strain)[:, None], rho0 * spacing, rho0 * (1.0 + strain), 0.0,
                         params["hdx"] * spacing)
    p.S = (-(4.0 / 3.0) * mu * strain).reshape(n, 1, 1).copy()
    phys = Physics(dim=1, kernel=params["kernel"], courant=params["courant"], av_alpha=params["av_alpha"],
                   av_beta=params["av_beta"], strength=True, **gas_core_physics(params))
    sim = Simulation(p, [mat], phys, damping=sigma)
    sim.refresh()  # P of the initial state, for the t = 0 sample
    return sim, c_l


def _run_serial(sim, t_end, callback, every):
    """sim.run on one numba thread (restored after): at a few hundred particles a parallel loop's
    fork/join costs more than its work, and on a shared machine a descheduled thread stalls each loop."""
    import numba

    n_threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        sim.run(t_end, callback=callback, every=every)
    finally:
        numba.set_num_threads(n_threads)


class _Probe:
    """Run callback: peak |v_R| and |v_L| over the probe particles, the signals at the probe's
    centre, total energy with the absorbed part, and velocity snapshots at given times."""

    def __init__(self, sim, c_l, probe, snapshot_times):
        self.Z = sim.mt.materials[0].rho0 * c_l
        self.probe = probe
        x0 = sim.p.x[probe, 0]
        self.centre = int(np.argmin(np.abs(x0 - 0.5 * (_PROBE[0] + _PROBE[1]))))
        self.x_probe = (float(x0.min()), float(x0.max()))
        self.t, self.vR, self.vL, self.vRc, self.vLc, self.E = [], [], [], [], [], []
        self.snap_t = sorted(snapshot_times)
        self.snaps = []

    def __call__(self, s):
        i = self.probe
        sxx = -s.P[i] + s.p.S[i, 0, 0]
        v = s.p.v[i, 0]
        vR = 0.5 * (v - sxx / self.Z)
        vL = 0.5 * (v + sxx / self.Z)
        self.t.append(s.time)
        self.vR.append(float(np.max(np.abs(vR))))
        self.vL.append(float(np.max(np.abs(vL))))
        self.vRc.append(float(vR[self.centre]))
        self.vLc.append(float(vL[self.centre]))
        self.E.append(float(s.totals_with_absorbed()[2]))
        while len(self.snaps) < len(self.snap_t) and s.time >= self.snap_t[len(self.snaps)] * (1 - 1e-9):
            self.snaps.append((s.time, s.p.x[:, 0].copy(), s.p.v[:, 0].copy()))

    def arrays(self):
        return np.array(self.t), np.array(self.vR), np.array(self.vL), np.array(self.E)


def _energy_error(E):
    return float(np.max(np.abs(E - E[0])) / abs(E[0]))


def _figure(path, title, rec, c_l, v_scale, layer, window=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8.0, 7.5))
    for t, x, v in rec.snaps:
        a1.plot(x, v / v_scale, lw=1.2, label=f"t = {t * c_l:.3g} W/c_l")
    a1.axvspan(*rec.x_probe, color="0.85", label="probe")
    a1.axvspan(*layer, color="tab:red", alpha=0.2, label="damping layer")
    a1.set_xlabel("x / W")
    a1.set_ylabel("v / (c_l A)")
    a1.legend(fontsize=8, loc="lower left")
    a1.set_title(title, fontsize=9)
    t = np.array(rec.t) * c_l
    a2.plot(t, np.array(rec.vRc) / v_scale, label="v_R, right-running (incident)")
    a2.plot(t, np.array(rec.vLc) / v_scale, label="v_L, left-running (reflected)")
    a2.plot(t, 10.0 * np.array(rec.vLc) / v_scale, ":", label="10 x v_L")
    if window is not None:
        a2.axvline(window[0] * c_l, color="k", lw=0.8, ls="--", label="measurement window")
        a2.axvline(window[1] * c_l, color="k", lw=0.8, ls="--")
    a2.set_xlabel("t c_l / W")
    a2.set_ylabel("v at the probe's centre / (c_l A)")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _reflection(rec, window):
    """(incident amplitude, reflected amplitude, reflection, energy series) at the probe: the
    largest right-running v overall, the largest left-running v where `window(t)` is True."""
    t, vR, vL, E = rec.arrays()
    v_inc = float(vR.max())
    v_ref = float(vL[window(t)].max())
    return v_inc, v_ref, v_ref / v_inc, t, vL, E


def _result(name, sim, params, rec, c_l, errors, extra, title, layer, window, summary):
    """The figure (when asked for) and the VerificationResult of a pulse problem."""
    if params["figure"]:
        _figure(params["figure"], title, rec, c_l, c_l * params["amplitude"], layer, window)
    r = finish(name, sim, params, errors, extra, summary)
    r.extra.update(extra)
    return r


def _check(params):
    if not params["layers"] > 0 or not params["strength"] >= 0:
        raise VerificationError("layers must be > 0 and strength >= 0")
    if not params["amplitude"] > 0:
        raise VerificationError("amplitude must be > 0")


@register("absorbing-boundary",
          "1-D elastic pulse into the bar's end: free (reflection ~ 1) or a damping layer (reflection <= 5 %)",
          ABSORBING_DEFAULTS)
def run_absorbing(params):
    _check(params)
    boundary = params["boundary"]
    if boundary not in ("absorbing", "free"):
        raise VerificationError(f"absorbing-boundary: boundary must be 'absorbing' or 'free' (got {boundary!r})")
    dx = 1.0 / params["resolution"]
    n = int(round((_INNER + params["layers"] * dx) / dx))
    x_end = n * dx
    L = x_end - _INNER
    x = dx * (np.arange(n) + 0.5)
    _, c_l = _material(params)
    sigma_max = params["strength"] * c_l / L
    sigma = damping_profile(x_end - x, L, sigma_max) if boundary == "absorbing" else None
    sim, c_l = _simulation(params, x, np.full(n, dx), sigma)
    probe = np.flatnonzero((x > _PROBE[0]) & (x < _PROBE[1]))
    t_first = ((_INNER - _PULSE[1]) + (_INNER - _PROBE[1])) / c_l  # earliest reflection at the probe
    t_end = ((x_end - _PULSE[0]) + (x_end - _PROBE[0]) + 3.0) / c_l
    xc = 0.5 * (_PULSE[0] + _PULSE[1])
    rec = _Probe(sim, c_l, probe, [0.0, (_INNER - xc - 1.0) / c_l, (x_end - xc) / c_l,
                                   (x_end - xc + 2.0) / c_l, t_end])
    _run_serial(sim, t_end, rec, dx / c_l)
    v_inc, v_ref, refl, t, vL, E = _reflection(rec, lambda t: t >= t_first)
    errors = dict(reflection=refl, energy_error=_energy_error(E))
    extra = dict(incident_amplitude=v_inc, reflected_amplitude=v_ref, c_l=c_l, layer_thickness=L,
                 sigma_max=sigma_max if sigma is not None else 0.0, absorbed_energy=sim.absorbed_energy,
                 initial_energy=float(E[0]), left_running_before=float(vL[t < t_first].max()) / v_inc)
    return _result("absorbing-boundary", sim, params, rec, c_l, errors, extra,
                   f"absorbing-boundary: boundary={boundary}, shape={params['shape']}, W = "
                   f"{params['resolution']} dx, layer {params['layers']:g} dx, strength {params['strength']:g}, "
                   f"av_alpha {params['av_alpha']:g}\nreflection {refl:.3g}, energy error {errors['energy_error']:.2g}",
                   (_INNER, x_end), (t_first, t_end),
                   f"boundary={boundary} shape={params['shape']} W={params['resolution']}dx "
                   f"layers={params['layers']:g} strength={params['strength']:g} av_alpha={params['av_alpha']:g} ")


@register("graded-zone",
          "1-D elastic pulse from a uniform fine zone into a graded (growing-spacing) zone: reflection <= 2 %",
          GRADED_DEFAULTS)
def run_graded(params):
    _check(params)
    ratio, coarse = params["ratio"], params["coarse"]
    if not ratio > 1.0 or not coarse > 1.0 or not params["coarse_length"] >= 0.0:
        raise VerificationError("graded-zone: ratio and coarse must be > 1, coarse_length >= 0")
    s_f = 1.0 / params["resolution"]
    s_c = coarse * s_f
    k = math.ceil(math.log(coarse) / math.log(ratio))
    grade_len = float(np.sum(np.minimum(s_f * ratio ** np.arange(1, k + 1), s_c)))  # the growing cells
    x, sp = graded_line(_INNER + grade_len + params["coarse_length"] + params["layers"] * s_c, s_f, _INNER,
                        ratio, s_max=s_c)
    _, c_l = _material(params)
    x_end = float(x[-1] + 0.5 * sp[-1])
    L = params["layers"] * sp[-1]
    inner = x_end - L
    sigma = damping_profile(x_end - x, L, params["strength"] * c_l / L)
    sim, c_l = _simulation(params, x, sp, sigma)
    probe = np.flatnonzero((x > _PROBE[0]) & (x < _PROBE[1]))
    start = ((_INNER - _PULSE[1]) + (_INNER - _PROBE[1])) / c_l  # the first graded cell's echo
    window = ((inner - _PULSE[1]) + (inner - _PROBE[1])) / c_l  # the far layer's earliest echo
    t_end = window + (_PULSE[1] - _PULSE[0] + _PROBE[1] - _PROBE[0] + 3.0) / c_l
    rec = _Probe(sim, c_l, probe, [0.0, (_INNER - 5.0) / c_l, (_INNER + grade_len - 5.0) / c_l, window, t_end])
    _run_serial(sim, t_end, rec, s_f / c_l)
    v_inc, v_ref, refl, t, vL, E = _reflection(rec, lambda t: (t >= start) & (t < window))
    end_refl = float(vL[t >= window].max()) / v_inc
    errors = dict(reflection=refl, energy_error=_energy_error(E))
    extra = dict(incident_amplitude=v_inc, reflected_amplitude=v_ref, end_reflection=end_refl, c_l=c_l,
                 grading_length=grade_len, graded_cells=k, coarse_spacing=s_c, window_start=start, window_end=window,
                 absorbed_energy=sim.absorbed_energy, initial_energy=float(E[0]))
    return _result("graded-zone", sim, params, rec, c_l, errors, extra,
                   f"graded-zone: ratio {ratio:g} up to {coarse:g} s_f, shape={params['shape']}, "
                   f"W = {params['resolution']} s_f, av_alpha {params['av_alpha']:g}\nreflection {refl:.3g} "
                   f"(far layer's echo {end_refl:.3g}), energy error {errors['energy_error']:.2g}",
                   (inner, x_end), (start, window),
                   f"ratio={ratio:g} coarse={coarse:g} shape={params['shape']} W={params['resolution']}s_f "
                   f"av_alpha={params['av_alpha']:g} end_reflection={end_refl:.3g} ")
