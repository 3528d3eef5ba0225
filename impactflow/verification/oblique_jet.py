"""Oblique plate collision: the jet's mass and speed against the steady jet theory of Birkhoff et al. (1948).

Why
---
The fastest ejecta of a hypervelocity impact come from the contact zone, where target and projectile
meet at a small, opening angle and material is squeezed out along the surfaces.  In impactflow's
resolution ladders their momentum follows the artificial viscosity's alpha h, not the particle count
alone (docs/resolution.md).  This problem isolates that flow, a jet from an oblique collision, where
the inviscid answer is known in closed form, and measures what the viscosity takes out of it.

Set-up (2-D plane strain)
-------------------------
Two plates of thickness T (``thickness``, 10 mm) and length L = ``aspect`` T meet symmetrically about
y = 0 at the half-angle beta (``angle``, degrees).  Each moves normal to itself at V_p (``velocity``)
towards the plane y = 0; their inner faces start touching at the origin.  ``resolution`` particles
across T on a square lattice in the plate's own frame (dx = T / resolution, m = rho0 dx^2 per unit
depth).  Material: a strengthless Murnaghan fluid with aluminium's bulk modulus (K0 = 75.2 GPa, the
Tillotson A of Tillotson 1962 / Melosh 1989 Table AII.3), n = 4, rho0 = 2700 kg/m^3 (c0 = 5 278 m/s).

Reference solution (not the engine's)
-------------------------------------
In the frame of the collision point, which runs along y = 0 at V_c = V_p / sin(beta), the plates flow
in along themselves at U_f = V_p / tan(beta) = V_c cos(beta).  For steady, inviscid, shock-free flow
(U_f < c0) with a stress-free far field, Bernoulli's law gives the jet and the slug the inflow speed
U_f (isentropic: the enthalpy returns to its far-field value), and the momentum along y = 0 splits
the inflow mass into (Birkhoff, MacDougall, Pugh & Taylor 1948, J. Appl. Phys. 19, 563;
also Walsh, Shreffler & Willig 1953, J. Appl. Phys. 24, 349, for when it holds):

    jet fraction   f_jet = (1 - cos beta) / 2     (forward, in the lab at V_c (1 + cos beta))
    slug fraction  1 - f_jet                      (in the lab at V_c (1 - cos beta))

The lab speeds bracket V_c symmetrically, so a particle is counted as jet when its lab velocity along
y = 0 exceeds V_c.  Compressibility does not change either result in this subsonic regime (it
changes the near field only).

Measurement
-----------
The collision point has processed a plate length U_f t by time t.  The jet mass is counted at
t1 = ``t_first`` L / U_f and t2 = ``t_last`` L / U_f (after the start-up at the plates' leading corner,
before the processed length nears the plates' far end), so that

    f_jet (measured) = (M_jet(t2) - M_jet(t1)) / (2 rho0 T U_f (t2 - t1)),

and the jet speed is the mass-weighted median lab speed along y = 0, at t2, of the particles that
joined the jet in the first half of that window (those that joined later may still be in the
acceleration zone).  ``jet_mass_error`` and ``jet_speed_error`` are their relative errors against
the theory; ``jet_heat`` is the specific internal energy of that new jet over U_f^2 / 2 (what the
viscosity turned into heat: 0 in the theory); ``energy_error`` the total-energy drift over the
initial kinetic energy.

Measured (one core, NUMBA_NUM_THREADS=1; defaults beta = 45 deg, V_p = 1 000 m/s, U_f = 1 000 m/s,
U_f / c0 = 0.19, f_jet = 0.1464, jet at 2 414 m/s; ``impactflow verify oblique-jet --resolution N
[--set av_alpha=A] [--set balsara=1]``): see docs/verification.md.
"""
import math

import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import murnaghan
from .common import finish, gas_core_physics
from .registry import VerificationError, register

#: aluminium's Tillotson A (Pa) and reference density (kg/m^3), Tillotson 1962 / Melosh 1989 Table AII.3
BULK_MODULUS = 75.2e9
DENSITY = 2700.0

DEFAULTS = dict(resolution=16, angle=45.0, velocity=1000.0, thickness=0.01, aspect=8.0, murnaghan_n=4.0,
                hdx=1.5, kernel="cubic", courant=0.3, av_alpha=1.0, av_beta=2.0, t_first=0.3, t_last=0.6,
                evolve_h=True, balsara=False, av_switch=False, av_alpha_min=0.1, courant_viscosity="maximal")


def jet_theory(angle_deg, velocity):
    """(f_jet, U_f, V_c, jet lab speed, slug lab speed) of the symmetric steady jet (Birkhoff et al. 1948)
    for the half-angle beta (degrees) and the plates' normal speed V_p (m/s); speeds in m/s."""
    b = math.radians(angle_deg)
    v_c = velocity / math.sin(b)
    u_f = v_c * math.cos(b)
    return 0.5 * (1.0 - math.cos(b)), u_f, v_c, v_c + u_f, v_c - u_f


def plates(n_t, n_l, dx, angle_deg, velocity):
    """Positions (m) and velocities (m/s) of the two plates: the upper one on a square lattice in its own
    frame (s along the plate, n across it from its inner face), the lower one its mirror in y = 0."""
    b = math.radians(angle_deg)
    t = np.array([math.cos(b), math.sin(b)])
    m = np.array([-math.sin(b), math.cos(b)])  # the upper plate's outward normal
    S, N = np.meshgrid(dx * (np.arange(n_l) + 0.5), dx * (np.arange(n_t) + 0.5), indexing="ij")
    x_up = S.ravel()[:, None] * t + N.ravel()[:, None] * m
    v_up = np.tile(-velocity * m, (x_up.shape[0], 1))
    flip = np.array([1.0, -1.0])
    return np.vstack([x_up, x_up * flip]), np.vstack([v_up, v_up * flip])


@register("oblique-jet", "symmetric oblique plate collision (plane strain, strengthless): the jet's mass fraction "
          "and speed against Birkhoff et al. (1948), f_jet = (1 - cos beta)/2 at V_c (1 + cos beta)", DEFAULTS)
def run(params):
    beta, v_p = params["angle"], params["velocity"]
    if not 0.0 < beta < 90.0:
        raise VerificationError(f"problem 'oblique-jet': angle must be in (0, 90) degrees (got {beta})")
    if not 0.0 < params["t_first"] < params["t_last"] < 1.0:
        raise VerificationError("problem 'oblique-jet': need 0 < t_first < t_last < 1 (fractions of L / U_f)")
    mat = murnaghan(BULK_MODULUS, params["murnaghan_n"], DENSITY, name="strengthless aluminium (Murnaghan)")
    c0 = math.sqrt(BULK_MODULUS / DENSITY)
    f_jet, u_f, v_c, v_jet, v_slug = jet_theory(beta, v_p)
    if u_f >= c0:
        raise VerificationError(f"problem 'oblique-jet': the inflow U_f = {u_f:.0f} m/s is not subsonic "
                                f"(c0 = {c0:.0f} m/s): the steady jet theory does not hold")
    n_t = max(2, int(params["resolution"]))
    T = params["thickness"]
    dx = T / n_t
    n_l = max(4, int(round(params["aspect"] * n_t)))
    L = n_l * dx
    x, v = plates(n_t, n_l, dx, beta, v_p)
    rho0 = mat.rho0
    p = Particles.create(x, v, rho0 * dx * dx, rho0, 0.0, params["hdx"] * dx,
                         mat=np.zeros(x.shape[0], np.int64))
    phys = Physics(dim=2, kernel=params["kernel"], courant=params["courant"], av_alpha=params["av_alpha"],
                   av_beta=params["av_beta"], strength=False, particle_spacing=dx, **gas_core_physics(params))
    sim = Simulation(p, [mat], phys)
    E0 = sim.totals()[2]
    ke0 = 0.5 * float(np.sum(p.m * np.sum(v * v, axis=1)))

    t1, t2 = params["t_first"] * L / u_f, params["t_last"] * L / u_f
    sim.run(t1)
    in_jet_1 = sim.p.v[:, 0] > v_c
    sim.run(0.5 * (t1 + t2))
    in_jet_mid = sim.p.v[:, 0] > v_c
    sim.run(t2)
    in_jet_2 = sim.p.v[:, 0] > v_c
    mass_1, mass_2 = float(np.sum(sim.p.m[in_jet_1])), float(np.sum(sim.p.m[in_jet_2]))
    f_meas = (mass_2 - mass_1) / (2.0 * rho0 * T * u_f * (t2 - t1))
    # the speed of the jet that formed in the first half of the window: it has left the acceleration zone
    new = in_jet_mid & ~in_jet_1 & in_jet_2
    if np.any(new):
        order = np.argsort(sim.p.v[new, 0])
        w = np.cumsum(sim.p.m[new][order])
        speed = float(sim.p.v[new, 0][order][np.searchsorted(w, 0.5 * w[-1])])
        heat = float(np.sum(sim.p.m[new] * sim.p.e[new]) / np.sum(sim.p.m[new])) / (0.5 * u_f * u_f)
    else:
        speed, heat = 0.0, float("nan")
    errors = dict(jet_mass_error=abs(f_meas / f_jet - 1.0), jet_speed_error=abs(speed / v_jet - 1.0),
                  energy_error=abs(sim.totals()[2] - E0) / ke0)
    attrs = dict(jet_fraction=f_meas, jet_fraction_theory=f_jet, jet_speed=speed, jet_speed_theory=v_jet,
                 slug_speed_theory=v_slug, collision_point_speed=v_c, inflow_speed=u_f, inflow_mach=u_f / c0,
                 jet_heat=heat, jet_mass_first=mass_1, jet_mass_last=mass_2, time_first=t1, time_last=t2,
                 plate_length=L)
    text = (f"f_jet={f_meas:.4f} theory={f_jet:.4f} jet_speed={speed:.0f} theory={v_jet:.0f} m/s "
            f"jet_heat={heat:.3f} ")
    return finish("oblique-jet", sim, params, errors, attrs, text)
