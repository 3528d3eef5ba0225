"""Outer-boundary verification: the damping layer's reflection, and the reflection by a graded zone.

Both problems run a 1-D elastic bar in uniaxial strain: linear elastic
material (Murnaghan with n = 1, P = K (rho/rho0 - 1), shear modulus mu, no
yield), c_l = sqrt((K + 4 mu/3)/rho0), impedance Z = rho0 c_l.  A smooth
right-running compressive pulse is launched in the interior,

    strain(x) = A sin^2(pi (x - x_c)/W)   for |x - x_c| < W/2, else 0,

(compressive strain = (rho - rho0)/rho0), with the exact right-running
state v = c_l strain, rho = rho0 (1 + strain), S_xx = -4/3 mu strain (as in
``elastic-wave``).  W is the pulse's full width (its half-amplitude width is
W/2); its spectrum lies at wavelengths >= about W/2.

**Measurement.**  A probe region of Lagrangian particles lies between the
pulse's start and the boundary under test, well inside the uniform, fine
part of the bar.  There the motion is split into its right- and left-running
parts with the linear characteristics (sigma_xx = -P + S_xx the axial stress)

    v_R = (v - sigma_xx/Z)/2,    v_L = (v + sigma_xx/Z)/2

(a right-running wave has sigma_xx = -Z v, so v_L = 0 in it exactly).  The
incident amplitude is the peak |v_R| at the probe (over its particles and the
samples, one every spacing/c_l), the reflected amplitude the peak |v_L| at
the probe over the measurement window, and ``reflection`` their ratio.  The
split makes the measurement independent of the incident wave still passing
the probe; the pulse's own start-up error is left-running from where it is
launched, away from the probe.

``absorbing-boundary``: a bar [0, x_end].  Lengths in units of W: the pulse
occupies [3, 4], the probe [4.5, 5.5], the right end's layer (or, for
``boundary=free``, the same particles undamped) spans [7, 7 + L/W] where
L = layers x spacing, and x_end = 7 + L/W.  ``boundary=absorbing`` gives the
last L of the bar sigma = engine.boundary.damping_profile(x_end - x0, L,
strength c_l / L).  The run lasts until the pulse's rear has gone to x_end
and back to the probe's left edge plus 3 W/c_l (for the layer's slow tail);
the first echo of the left end (3 W away) cannot reach the probe as a
left-running wave before the end.  ``resolution`` is the number of spacings
per pulse width, W/dx (W = 1 m, so dx = 1/resolution m); ``layers`` is the
layer thickness in spacings, so the layer is layers/resolution pulse widths
thick.  The defaults are engine.boundary's DEFAULT_LAYERS and
DEFAULT_STRENGTH, whose guarantee is set here (see boundary.py):
reflection <= 5 % for pulse widths of 10 to 20 spacings, i.e. for a layer
from 0.4 to 0.8 pulse widths thick (reference numbers in
tests/verification/test_boundaries.py).  A free end reflects the
compressive pulse as a tensile pulse of about the same amplitude
(reflection ~ 1): the measurement does see reflections.

``graded-zone``: a row made by impactflow.grading.graded_line: uniform fine
spacing s_f = W/resolution on [0, 5 W], then cells growing by ``ratio`` per
cell up to ``coarse`` x s_f (the graded target's outer shells), then that
coarse spacing for ``coarse_length`` W, ending in a damping layer of
``layers`` coarse spacings (sigma_max = strength c_l / L).  Each particle
owns its cell: m = rho0 x spacing, h = hdx x spacing.  The pulse starts on
[3, 4] W, the probe is [4 - 1.5 W... ] -- see `run_graded` -- in the fine
part.  The reported ``reflection`` is the peak left-running amplitude at the
probe during the window in which only the grading can have reflected
(until the earliest echo of the far layer can arrive, from c_l and the
geometry); ``end_reflection`` is the peak |v_L| after that window, the
layer's echo of what the grading let through, for information.

Numerics (both): cubic spline kernel, hdx = 1.3 (the 3-D scenes' default),
continuity density, evolve_h = False (h stays hdx x the particle's own
spacing: no smoothing-length adaptation across the grading that would blur
the measurement), artificial viscosity av_alpha = 1, av_beta = 2 (the
default: it damps the compressive front a little, equally for the incident
and the reflected wave), Courant 0.3, strength on (no yield).  Energy: kinetic
+ internal + absorbed (Simulation.totals_with_absorbed) must stay at its
initial value; ``energy_error`` is the largest |E(t) - E(0)| / E(0) over the
samples (E(0) is the pulse's kinetic energy: the initial strain energy is
not in e, which changes only by the work done on each particle).

Pass ``figure=PATH`` to write a PNG: velocity along the bar at a few times,
and the incident (v_R) and reflected (v_L) signals at the probe's centre.
"""
import math

import numpy as np

from ..engine.boundary import DEFAULT_LAYERS, DEFAULT_STRENGTH, damping_profile
from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..grading import graded_line
from ..materials import murnaghan
from .common import finish
from .registry import VerificationError, register

_COMMON = dict(shape="bump", K=1.0, mu=0.3, rho0=1.0, amplitude=1e-4, hdx=1.3, courant=0.3, av_alpha=1.0, av_beta=2.0,
               kernel="cubic", figure="")

ABSORBING_DEFAULTS = dict(resolution=10, layers=float(DEFAULT_LAYERS), strength=float(DEFAULT_STRENGTH),
                          boundary="absorbing", **_COMMON)

GRADED_DEFAULTS = dict(resolution=20, ratio=1.05, coarse=4.0, coarse_length=3.0, layers=float(DEFAULT_LAYERS),
                       strength=float(DEFAULT_STRENGTH), **_COMMON)

# geometry in pulse widths (W = 1 m, the pulse's full width at half maximum)
_PULSE = (4.0, 6.0)  # the sin^2 bump's support (2 W)
_PROBE = (7.0, 8.0)
_INNER = 10.0  # inner edge of the right end's layer (absorbing-boundary)


def _material(params):
    K, mu, rho0 = params["K"], params["mu"], params["rho0"]
    mat = murnaghan(K, 1.0, rho0, name="linear-elastic", shear_modulus=mu, yield_stress=1e30 * max(K, 1.0))
    return mat, math.sqrt((K + 4.0 * mu / 3.0) / rho0)


def _pulse_strain(x, a, b, amplitude, shape="bump"):
    """Compressive strain of the pulse on [a, b]: 'bump', A sin^2(pi u), or 'wavelet', its zero-mean
    derivative A sin(2 pi u) (compression leading, then tension), u = (x - a)/(b - a)."""
    u = (x - a) / (b - a)
    if shape == "bump":
        s = np.sin(math.pi * u) ** 2
    elif shape == "wavelet":
        s = -np.sin(2.0 * math.pi * u)
    else:
        raise VerificationError(f"pulse shape must be 'bump' or 'wavelet' (got {shape!r})")
    return np.where((u > 0.0) & (u < 1.0), amplitude * s, 0.0)


def _simulation(params, x, spacing, sigma):
    mat, c_l = _material(params)
    rho0, mu = params["rho0"], params["mu"]
    strain = _pulse_strain(x, _PULSE[0], _PULSE[1], params["amplitude"], params["shape"])
    n = x.size
    p = Particles.create(x[:, None], (c_l * strain)[:, None], rho0 * spacing, rho0 * (1.0 + strain), 0.0,
                         params["hdx"] * spacing)
    p.S = (-(4.0 / 3.0) * mu * strain).reshape(n, 1, 1).copy()
    phys = Physics(dim=1, kernel=params["kernel"], courant=params["courant"], av_alpha=params["av_alpha"],
                   av_beta=params["av_beta"], strength=True, evolve_h=False)
    return Simulation(p, [mat], phys, damping=sigma), c_l


class _Probe:
    """Callback: split v at the probe particles into right/left-running parts; energy; snapshots."""

    def __init__(self, sim, c_l, probe, snapshot_times):
        self.Z = sim.p.rho[0] / (1.0 + 0.0) if False else None
        self.c_l = c_l
        self.probe = probe
        self.centre = probe[np.argmin(np.abs(sim.p.x[probe, 0] - np.mean(sim.p.x[probe, 0])))]
        self.t, self.vR, self.vL, self.vRc, self.vLc, self.E = [], [], [], [], [], []
        self.snap_t = sorted(snapshot_times)
        self.snaps = []
        self.x0 = sim.p.x[:, 0].copy()

    def __call__(self, s):
        Z = s.mt.materials[0].rho0 * self.c_l
        i = self.probe
        sxx = -s.P[i] + s.p.S[i, 0, 0]
        v = s.p.v[i, 0]
        vR = 0.5 * (v - sxx / Z)
        vL = 0.5 * (v + sxx / Z)
        self.t.append(s.time)
        self.vR.append(np.max(np.abs(vR)))
        self.vL.append(np.max(np.abs(vL)))
        k = int(np.searchsorted(i, self.centre))
        self.vRc.append(vR[k])
        self.vLc.append(vL[k])
        self.E.append(s.totals_with_absorbed()[2])
        while len(self.snaps) < len(self.snap_t) and s.time >= self.snap_t[len(self.snaps)] - 1e-12:
            self.snaps.append((s.time, s.p.x[:, 0].copy(), s.p.v[:, 0].copy()))

    def arrays(self):
        return (np.array(self.t), np.array(self.vR), np.array(self.vL), np.array(self.E))


def _energy_error(E):
    E = np.asarray(E)
    return float(np.max(np.abs(E - E[0])) / abs(E[0]))


def _figure(path, title, rec, amplitude_v, layer_edge=None, window=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 7.0))
    for t, x, v in rec.snaps:
        a1.plot(x, v / amplitude_v, lw=1.2, label=f"t = {t:.2f} W/c_l" if False else f"t = {t:.3g} s")
    pr = rec.x0[rec.probe]
    a1.axvspan(pr.min(), pr.max(), color="0.85", label="probe")
    if layer_edge is not None:
        a1.axvspan(layer_edge[0], layer_edge[1], color="tab:red", alpha=0.15, label="layer")
    a1.set_xlabel("x / W")
    a1.set_ylabel("v / v_incident")
    a1.legend(fontsize=8)
    a1.set_title(title, fontsize=10)
    t = np.array(rec.t)
    a2.plot(t, np.array(rec.vRc) / amplitude_v, label="right-running v_R (incident)")
    a2.plot(t, np.array(rec.vLc) / amplitude_v, label="left-running v_L (reflected)")
    a2.plot(t, 10.0 * np.array(rec.vLc) / amplitude_v, ":", label="10 x v_L")
    if window is not None:
        a2.axvline(window, color="k", lw=0.8, ls="--", label="end of window")
    a2.set_xlabel("t (s)")
    a2.set_ylabel("v at probe centre / v_incident")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@register("absorbing-boundary",
          "1-D elastic pulse into the right end: free (reflects ~1) or damping layer (reflection <= 5 %)",
          ABSORBING_DEFAULTS)
def run_absorbing(params):
    n_w = params["resolution"]
    boundary = params["boundary"]
    if boundary not in ("absorbing", "free"):
        raise VerificationError(f"absorbing-boundary: boundary must be 'absorbing' or 'free' (got {boundary!r})")
    if params["layers"] <= 0 or params["strength"] < 0:
        raise VerificationError("absorbing-boundary: layers must be > 0 and strength >= 0")
    dx = 1.0 / n_w
    L = params["layers"] * dx
    inner = _INNER
    x_end = inner + L
    n = int(round(x_end / dx))
    x_end = n * dx
    L = x_end - inner
    x = dx * (np.arange(n) + 0.5)
    _, c_l = _material(params)
    sigma = None
    if boundary == "absorbing":
        sigma = damping_profile(x_end - x, L, params["strength"] * c_l / L)
    sim, c_l = _simulation(params, x, np.full(n, dx), sigma)
    probe = np.flatnonzero((x > _PROBE[0]) & (x < _PROBE[1]))
    t_end = ((x_end - _PULSE[0]) + (x_end - _PROBE[0]) + 3.0) / c_l
    xc = 0.5 * (_PULSE[0] + _PULSE[1])
    snaps = [0.0, (inner - _PULSE[1]) / c_l, (x_end - xc) / c_l, (x_end - xc + 2.0) / c_l, t_end]
    rec = _Probe(sim, c_l, probe, snaps)
    sim.run(t_end, callback=rec, every=dx / c_l)
    t, vR, vL, E = rec.arrays()
    v_inc = float(vR.max())
    # reflected: after the incident pulse's front could first come back (x_end and back to the probe)
    after = t >= ((inner - _PULSE[1]) + (inner - _PROBE[1])) / c_l
    v_ref = float(vL[after].max())
    refl = v_ref / v_inc
    errors = dict(reflection=refl, energy_error=_energy_error(E))
    extra = dict(incident_amplitude=v_inc, reflected_amplitude=v_ref, c_l=c_l, layer_thickness=L,
                 sigma_max=(params["strength"] * c_l / L) if sigma is not None else 0.0,
                 absorbed_energy=sim.absorbed_energy, pulse_kinetic_energy=float(E[0]),
                 spurious_left_before=float(vL[~after].max()))
    if params["figure"]:
        _figure(params["figure"], f"absorbing-boundary: boundary={boundary}, W = {n_w} dx, layer = "
                f"{params['layers']:g} dx, strength = {params['strength']:g}: reflection = {refl:.3g}",
                rec, c_l * params["amplitude"], (inner, x_end))
    r = finish("absorbing-boundary", sim, params, errors, extra,
               f"boundary={boundary} W={n_w}dx layers={params['layers']:g} strength={params['strength']:g} ")
    r.extra.update(extra)
    return r


@register("graded-zone",
          "1-D elastic pulse from a uniform fine zone into a graded (growing-spacing) zone: reflection <= 2 %",
          GRADED_DEFAULTS)
def run_graded(params):
    n_w = params["resolution"]
    ratio, coarse = params["ratio"], params["coarse"]
    if not ratio > 1.0 or not coarse > 1.0:
        raise VerificationError("graded-zone: ratio and coarse must be > 1")
    s_f = 1.0 / n_w
    fine = _INNER
    s_c = coarse * s_f
    # length of the grading itself (cells s_f r, s_f r^2, ... up to s_c), then the coarse zone and the layer
    k = math.ceil(math.log(coarse) / math.log(ratio))
    grade_len = float(np.sum(np.minimum(s_f * ratio ** np.arange(1, k + 1), s_c)))
    length = fine + grade_len + params["coarse_length"] + params["layers"] * s_c
    x, sp = graded_line(length, s_f, fine, ratio, s_max=s_c)
    _, c_l = _material(params)
    L = params["layers"] * sp[-1]
    x_end = float(x[-1] + 0.5 * sp[-1])
    sigma = damping_profile(x_end - x, L, params["strength"] * c_l / L)
    sim, c_l = _simulation(params, x, sp, sigma)
    probe = np.flatnonzero((x > _PROBE[0]) & (x < _PROBE[1]))
    inner = x_end - L
    # the far layer's earliest echo at the probe: the pulse's front to the layer's inner edge and back
    window = ((inner - _PULSE[1]) + (inner - _PROBE[1])) / c_l
    t_end = window + (_PULSE[1] - _PULSE[0] + _PROBE[1] - _PROBE[0] + 3.0) / c_l
    snaps = [0.0, (fine - _PULSE[1]) / c_l, (fine + grade_len - 5.0) / c_l, window, t_end]
    rec = _Probe(sim, c_l, probe, snaps)
    sim.run(t_end, callback=rec, every=s_f / c_l)
    t, vR, vL, E = rec.arrays()
    v_inc = float(vR.max())
    # the grading's echo can arrive once the front has reached the first graded cell and come back
    start = ((fine - _PULSE[1]) + (fine - _PROBE[1])) / c_l
    win = (t >= start) & (t < window)
    v_ref = float(vL[win].max())
    refl = v_ref / v_inc
    errors = dict(reflection=refl, energy_error=_energy_error(E))
    extra = dict(incident_amplitude=v_inc, reflected_amplitude=v_ref, c_l=c_l,
                 end_reflection=float(vL[t >= window].max()) / v_inc if np.any(t >= window) else math.nan,
                 grading_length=grade_len, coarse_spacing=s_c, graded_cells=k, window_end=window,
                 absorbed_energy=sim.absorbed_energy, pulse_kinetic_energy=float(E[0]))
    if params["figure"]:
        _figure(params["figure"], f"graded-zone: ratio={ratio:g}, W = {n_w} s_f, coarse = {coarse:g} s_f: "
                f"reflection = {refl:.3g}", rec, c_l * params["amplitude"], (inner, x_end), window)
    r = finish("graded-zone", sim, params, errors, extra,
               f"ratio={ratio:g} W={n_w}dx coarse={coarse:g} end_reflection={extra['end_reflection']:.3g} ")
    r.extra.update(extra)
    return r
