"""Taylor bar: a metal rod striking a rigid wall; final length vs Taylor (1948).

Set-up (2-D plane strain)
-------------------------
A rod of width W (``width``, 10 mm) and length L0 = ``aspect`` W (50 mm) on
a square lattice of ``resolution`` particles across W (dx = W/resolution,
m = rho0 dx^2), moving at U (``velocity``) in -x onto a wall whose face is
x = 0. The rod starts touching it (first row at dx/2). ``wall``:

- ``particles`` (default): ``wall_layers`` rows of driven particles
  (``p.driven``, v held at 0) at x < 0, 2 x ``wall_half_width`` W wide, of
  a strengthless Murnaghan material with the rod's bulk modulus and density
  (P >= 0: the wall pushes, never pulls). The wall is kinematically rigid;
  it is not frictionless, since the rod's velocity gradient sees the wall's
  v = 0 (a sticking contact, as in most experiments).
- ``mirror``: a second, mirror-image rod at +U (a symmetric rod-on-rod
  impact), which is exactly a frictionless rigid wall at x = 0.

Material: ``aluminium`` from `impactflow.materials` (Tillotson EOS after
Tillotson 1962 / Melosh 1989 Table AII.3, rho0 = 2700 kg/m^3, A = 75.2 GPa;
Al 6061-T6 shear modulus 26 GPa and yield stress Y = 276 MPa, ASM Handbook
Vol. 2). ``yield_stress`` > 0 replaces Y. Taylor's analysis assumes a
constant flow stress, so the melt softening Y (1 - e/e_melt) is switched
off unless ``melt_softening`` (the plastic work heats the rod by 2e4 J/kg
on average and the mushroom by up to 2e5 J/kg, 20 % of e_melt = 1.01 MJ/kg;
switched on, it shortens the rod by a further 0.2 % of L0). Physics: von Mises strength, the Randles &
Libersky gradient correction, no fracture, constant h (plastic flow is
isochoric).

The run goes on until the rod has come to rest: the rod's kinetic energy
has stayed below ``ke_stop`` x its initial value for ``settle`` x t_T,
with t_T = rho0 L0 U / Y_eff (the time the stress Y_eff needs to stop the
whole rod), at most ``t_max`` x t_T. (The rod comes to rest at ~0.6 t_T
against the wall; it does not rebound, as the SPH contact does not let go.)

Measurements (final state). Rows of particles that were at the same x at
t = 0 are followed: L1 is the distance between the mean x of the last and
the first row plus half a (local) spacing at each end (= L0 at t = 0). The
undeformed length X is measured as Taylor measured it on recovered
specimens: the rear part whose width (row extent + dx) exceeds W by less
than ``undeformed_strain`` (1 %; in plane strain the plastic lateral strain
equals minus the axial one).

Reference relation
------------------
Taylor (1948), Proc. R. Soc. A 194, 289, one-dimensional analysis: the
undeformed rear part decelerates under the flow stress at the plastic front
while the material behind the front is at rest, which gives

    Y_eff / (rho U^2) = (L0 - X) / (2 (L0 - L1) ln(L0 / X)),

so, for given Y_eff and the measured X, the predicted final length is

    L1_Taylor = L0 - rho U^2 (L0 - X) / (2 Y_eff ln(L0 / X)).

``length_error`` = |L1 - L1_Taylor| / L1_Taylor. ``yield_stress_error`` is
the same relation used as Taylor used it, to infer the dynamic flow stress
from (L0, L1, X): |Y_Taylor / Y_eff - 1| (much more sensitive: it is an
error in the shortening L0 - L1, not in L1). Also written: the
rigid-plastic limit with a vanishing plastic zone (X -> L1, Taylor's own
first approximation; the form of Wilkins & Guinan 1973, J. Appl. Phys.
44, 1200, L1/L0 = h/L0 + (1 - h/L0) exp(-rho U^2/(2 Y)), with h = 0),
L1/L0 = exp(-rho U^2 / (2 Y_eff)), as ``final_length_rigid_plastic``: it
ignores the length of the mushroom and under-predicts L1 (by ~5 % here).

Plane-strain factor: Y_eff = 2 Y / sqrt(3). Taylor's rod is in uniaxial
stress, where the axial flow stress is Y. In plane strain (eps_zz = 0,
free lateral faces sigma_yy = 0) isochoric plastic flow sets
sigma_zz = sigma_xx / 2, so the deviator is (1/2, -1/2, 0) sigma_xx,
sqrt(3 J2) = (sqrt(3)/2) |sigma_xx| and the von Mises surface is reached at
|sigma_xx| = 2 Y / sqrt(3) = 1.155 Y (the plane-strain flow stress). (At
first yield from the elastic state, sigma_zz = nu sigma_xx, the factor is
1/sqrt(1 - nu + nu^2) = 1.137 for this aluminium, nu = 0.345.) The engine
stores the 2 x 2 block with S_zz = -(S_xx + S_yy) and J2 of the full 3-D
deviator (`impactflow.physics.strength`), i.e. it is this plane-strain von Mises
model. rho U^2 / Y_eff = 0.41 at the default U = 220 m/s.

Measured (one core, NUMBA_NUM_THREADS=1, numba cache warm; aluminium,
U = 220 m/s, rho U^2 / Y_eff = 0.41, L0 = 50 mm, W = 10 mm;
``impactflow verify taylor-bar --resolution N [--set wall=mirror]``):

    N   wall       particles  steps  L1/L0   L1_Taylor/L0  length_error  X/L0   yield_error  wall_s
    6   particles    276      1275   0.8626  0.8611        0.0018        0.433  0.011          2
    10  particles    660      1930   0.8601  0.8548        0.0062        0.479  0.038          7
    20  particles   2320      3933   0.8574  0.8496        0.0091        0.519  0.055         53
    30  particles   4980      5949   0.8558  0.8487        0.0083        0.526  0.049        156
    10  mirror      1000      2077   0.8612  0.8496        0.0137        0.519  0.084         10
    20  mirror      4000      5688   0.8438  0.8471        0.0038        0.539  0.021         92

The rigid-plastic limit gives 0.8146 L0 for all of them (length error
5-6 %). Total energy (kinetic + internal, wall included) is conserved to
< 5e-4 of the impact energy (``energy_error``). Other settings at N = 10:
1.5 x Y gives L1/L0 = 0.895 (Taylor 0.900); U = 150 m/s 0.925 (0.928);
U = 300 m/s (rho U^2/Y_eff = 0.76) 0.773 (0.756, 2.3 %); iron (ParaSPH
Y = 680 MPa) 0.838 (0.833); the gradient correction, hdx 1.3-2.0 and
melt softening change L1 by < 0.6 %. X, and so L1_Taylor, depends on the
``undeformed_strain`` threshold (0.3 % gives X/L0 = 0.440 and
L1_Taylor/L0 = 0.860 at N = 10), which moves L1_Taylor by < 1 %.
"""
import math

import numpy as np

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import get, murnaghan
from .common import finish, gas_core_physics
from .registry import VerificationError, register

DEFAULTS = dict(evolve_h=True, resolution=10, material="aluminium", velocity=220.0, width=0.01, aspect=5.0, yield_stress=0.0,
                melt_softening=False, wall="particles", wall_layers=4, wall_half_width=2.0, hdx=1.5,
                kernel="cubic", gradient_correction=True, artificial_stress=0.0, courant=0.3, av_alpha=1.0,
                av_beta=2.0, ke_stop=0.01, settle=0.15, t_max=2.0, undeformed_strain=0.01, av_switch=False, av_switch_solids=False,
                geometry="plane")


def taylor_final_length(L0, X, rho, U, Y_eff):
    """Taylor (1948): L1 = L0 - rho U^2 (L0 - X) / (2 Y_eff ln(L0/X)) (m); X -> L0 taken as the limit."""
    ratio = rho * U * U / (2.0 * Y_eff)
    if X >= L0:
        return L0 - ratio * L0
    return L0 - ratio * (L0 - X) / math.log(L0 / X)


def taylor_yield_stress(L0, L1, X, rho, U):
    """Taylor's dynamic flow stress from the final lengths: rho U^2 (L0 - X) / (2 (L0 - L1) ln(L0/X)) (Pa)."""
    if not (L1 < L0) or not (0.0 < X < L0):
        return math.inf
    return rho * U * U * (L0 - X) / (2.0 * (L0 - L1) * math.log(L0 / X))


def _row_lengths(axial, weights, row, n_rows, dx, extent, half_width, threshold):
    """L1 (m), X (m) and each initial row's lateral strain, from the particles' axial coordinate,
    their weights in the row means, and each row's lateral extent over the initial half_width."""
    rm = np.bincount(row, weights * axial, minlength=n_rows) / np.bincount(row, weights, minlength=n_rows)
    lateral = extent / half_width - 1.0
    front = 0.5 * (rm[1] - rm[0]) if n_rows > 1 else 0.5 * dx
    L1 = rm[-1] - rm[0] + 0.5 * dx + front
    rear = rm[-1] + 0.5 * dx
    deformed = np.nonzero(lateral > threshold)[0]
    if deformed.size == 0:
        X = L1
    else:
        k = deformed[-1]
        X = rear - (0.5 * (rm[k] + rm[k + 1]) if k + 1 < n_rows else rm[k])
    return float(L1), float(X), lateral


def rod_lengths(x, row, n_rows, n_across, dx, width, threshold):
    """Final length L1 (m), undeformed rear length X (m) and the lateral strain of every initial row
    (plane strain, along x: rows are unweighted means, the width is the row's y extent + dx)."""
    ymax = np.full(n_rows, -np.inf)
    ymin = np.full(n_rows, np.inf)
    np.maximum.at(ymax, row, x[:, 1])
    np.minimum.at(ymin, row, x[:, 1])
    return _row_lengths(x[:, 0], np.ones(x.shape[0]), row, n_rows, dx, ymax - ymin + dx, width, threshold)


def rod_lengths_rz(x, m, row, n_rows, dx, width, threshold):
    """`rod_lengths` of an RZ rod (x = (r, z), along z): row positions are mass-weighted means of z
    (each ring's 3-D mass), the lateral strain is the row's outer radius + dx/2 over W/2, minus 1."""
    rmax = np.full(n_rows, -np.inf)
    np.maximum.at(rmax, row, x[:, 0])
    return _row_lengths(x[:, 1], m, row, n_rows, dx, rmax + 0.5 * dx, 0.5 * width, threshold)


def _settle(sim, lengths, ke, t_T, params):
    """Run until the rod has come to rest (module docstring): (L1 averaged over the settled window,
    the last kinetic-energy fraction, came to rest?).  lengths() -> (L1, X, lateral) of the rod now;
    ke() -> the rod's kinetic energy now over its initial one."""
    chunk = t_T / 40.0
    n_settle = max(1, int(math.ceil(params["settle"] * t_T / chunk)))
    history = []  # (t, L1, ke/ke0)
    while sim.time < params["t_max"] * t_T * (1.0 - 1e-12):
        sim.run(min(sim.time + chunk, params["t_max"] * t_T))
        history.append((sim.time, lengths()[0], ke()))
        recent = history[-n_settle:]
        if len(recent) == n_settle and max(h[2] for h in recent) < params["ke_stop"]:
            break
    recent = history[-n_settle:]
    L1 = float(np.mean([h[1] for h in recent]))  # averaged over the settled window (elastic ringing)
    return L1, history[-1][2], all(h[2] < params["ke_stop"] for h in recent)


def _finish_rod(sim, params, E0, L0, L1, X, lateral, ke_final, rest, rho0, U, Y, Y_eff, t_T, extra, summary=""):
    """Taylor's predictions for the measured X, the errors and the result (both geometries)."""
    L1_T = taylor_final_length(L0, X, rho0, U, Y_eff)
    L1_rp = L0 * math.exp(-rho0 * U * U / (2.0 * Y_eff))
    Y_T = taylor_yield_stress(L0, L1, X, rho0, U)
    errors = dict(length_error=abs(L1 - L1_T) / L1_T, yield_stress_error=abs(Y_T / Y_eff - 1.0),
                  energy_error=abs(sim.totals()[2] - E0) / E0)
    attrs = dict(initial_length=L0, final_length=L1, final_length_taylor=L1_T, final_length_rigid_plastic=L1_rp,
                 undeformed_length=X, yield_stress_used=Y, yield_stress_effective=Y_eff,
                 yield_stress_taylor=Y_T, rho_u2_over_y=rho0 * U * U / Y_eff, t_taylor=t_T,
                 kinetic_energy_fraction=ke_final, came_to_rest=rest, max_lateral_strain=float(lateral.max()))
    attrs.update(extra)
    text = (f"L1/L0={L1 / L0:.4f} L1_taylor/L0={L1_T / L0:.4f} X/L0={X / L0:.3f} "
            f"L1_rigid_plastic/L0={L1_rp / L0:.4f} {summary}ke={ke_final:.1e} ")
    return finish("taylor-bar", sim, params, errors, attrs, text)


@register("taylor-bar", "Taylor bar: aluminium rod onto a rigid wall, final length vs Taylor (1948); 2-D plane "
          "strain (Y_eff = 2Y/sqrt(3)), or the real axisymmetric rod with geometry=rz (Y_eff = Y)", DEFAULTS)
def run(params):
    n_w = params["resolution"]
    if params["wall"] not in ("particles", "mirror"):
        raise VerificationError(f"problem 'taylor-bar': wall must be 'particles' or 'mirror' (got {params['wall']!r})")
    if params["geometry"] not in ("plane", "rz"):
        raise VerificationError(f"problem 'taylor-bar': geometry must be 'plane' or 'rz' (got {params['geometry']!r})")
    if params["geometry"] == "rz":
        return _run_rz(params)
    mat = _rod_material(params)
    W, U, rho0 = params["width"], params["velocity"], mat.rho0
    dx = W / n_w
    n_l = max(2, int(round(params["aspect"] * n_w)))
    L0 = n_l * dx
    X0, Y0 = np.meshgrid(dx * (np.arange(n_l) + 0.5), -0.5 * W + dx * (np.arange(n_w) + 0.5), indexing="ij")
    x_rod = np.stack([X0.ravel(), Y0.ravel()], axis=1)
    row = np.repeat(np.arange(n_l), n_w)
    n_rod = x_rod.shape[0]
    v_rod = np.zeros_like(x_rod)
    v_rod[:, 0] = -U
    materials = [mat]
    if params["wall"] == "particles":
        half = params["wall_half_width"] * W
        n_y = int(math.ceil(half / dx))
        yw = dx * (np.arange(-n_y, n_y) + 0.5)
        xw = -dx * (np.arange(params["wall_layers"]) + 0.5)
        XW, YW = np.meshgrid(xw, yw, indexing="ij")
        x_wall = np.stack([XW.ravel(), YW.ravel()], axis=1)
        x = np.vstack([x_rod, x_wall])
        v = np.vstack([v_rod, np.zeros_like(x_wall)])
        mat_id = np.concatenate([np.zeros(n_rod, np.int64), np.ones(x_wall.shape[0], np.int64)])
        materials.append(murnaghan(mat.bulk_modulus, 1.0, rho0, name="rigid wall"))
        driven = mat_id == 1
    else:
        x = np.vstack([x_rod, x_rod * np.array([-1.0, 1.0])])
        v = np.vstack([v_rod, -v_rod])
        mat_id = np.zeros(2 * n_rod, np.int64)
        driven = None
    p = Particles.create(x, v, rho0 * dx * dx, rho0, 0.0, params["hdx"] * dx, mat=mat_id)
    p.driven = driven
    phys = Physics(dim=2, kernel=params["kernel"], courant=params["courant"], av_alpha=params["av_alpha"],
                   av_beta=params["av_beta"], strength=True, gradient_correction=params["gradient_correction"],
                   artificial_stress=params["artificial_stress"], particle_spacing=dx,
                   **gas_core_physics(params))
    sim = Simulation(p, materials, phys, v_drive=None if driven is None else np.zeros_like(x))

    Y = mat.yield_stress
    Y_eff = 2.0 * Y / math.sqrt(3.0)
    t_T = rho0 * L0 * U / Y_eff
    ke0 = 0.5 * rho0 * L0 * W * U * U
    rod = slice(0, n_rod)
    E0 = sim.totals()[2]

    def lengths():
        return rod_lengths(sim.p.x[rod], row, n_l, n_w, dx, W, params["undeformed_strain"])

    def ke():
        return 0.5 * float(np.sum(sim.p.m[rod] * np.sum(sim.p.v[rod] ** 2, axis=1))) / ke0

    L1, ke_final, rest = _settle(sim, lengths, ke, t_T, params)
    _, X, lateral = lengths()
    return _finish_rod(sim, params, E0, L0, L1, X, lateral, ke_final, rest, rho0, U, Y, Y_eff, t_T,
                       dict(rod_particles=n_rod, plane_strain_factor=2.0 / math.sqrt(3.0)))


def _rod_material(params):
    """The rod's material: ``material`` with the ``yield_stress`` override (Pa, when > 0) and without
    melt softening unless ``melt_softening``; refused without strength."""
    mat = get(params["material"])
    if not mat.has_strength:
        raise VerificationError(f"problem 'taylor-bar': material {mat.name!r} has no strength")
    if params["yield_stress"] > 0.0:
        mat = mat.with_overrides(yield_stress=params["yield_stress"])
    if not params["melt_softening"] and mat.melt_energy is not None:
        mat = mat.with_overrides(melt_energy=None)
    return mat

def _run_rz(params):
    """The axisymmetric rod (engine.axis): a cylinder of diameter W and length L0 along z, rings of
    spacing dx = W/resolution (resolution/2 rings across the radius), moving at -U onto a
    frictionless rigid wall at z = 0 (``wall = mirror``: a mirror-image rod at +U; ``particles``: the
    driven wall rings of the plane set-up, a sticking wall).  Uniaxial stress, so Y_eff = Y, and
    the plastic lateral strain is half the axial one: the undeformed length X uses half the
    ``undeformed_strain`` threshold on the radius."""
    from .common import ring_lattice
    mat = _rod_material(params)
    if params["artificial_stress"] > 0.0:
        raise VerificationError("problem 'taylor-bar': geometry=rz has no artificial stress")
    W, U, rho0 = params["width"], params["velocity"], mat.rho0
    n_r = max(1, params["resolution"] // 2)
    dx = 0.5 * W / n_r
    n_l = max(2, int(round(params["aspect"] * W / dx)))
    L0 = n_l * dx
    x_rod, vol = ring_lattice(dx, n_r, 0.0, n_l)
    row = np.tile(np.arange(n_l), n_r)  # ring_lattice is r-major: index = i_r * n_z + i_z
    n_rod = x_rod.shape[0]
    v_rod = np.zeros_like(x_rod)
    v_rod[:, 1] = -U
    materials = [mat]
    m_rod = rho0 * vol
    if params["wall"] == "particles":
        n_wr = int(math.ceil(params["wall_half_width"] * W / dx))
        x_wall, vol_w = ring_lattice(dx, n_wr, -params["wall_layers"] * dx, params["wall_layers"])
        x = np.vstack([x_rod, x_wall])
        v = np.vstack([v_rod, np.zeros_like(x_wall)])
        m = np.concatenate([m_rod, rho0 * vol_w])
        mat_id = np.concatenate([np.zeros(n_rod, np.int64), np.ones(x_wall.shape[0], np.int64)])
        materials.append(murnaghan(mat.bulk_modulus, 1.0, rho0, name="rigid wall"))
        driven = mat_id == 1
    else:
        x = np.vstack([x_rod, x_rod * np.array([1.0, -1.0])])
        v = np.vstack([v_rod, -v_rod])
        m = np.concatenate([m_rod, m_rod])
        mat_id = np.zeros(2 * n_rod, np.int64)
        driven = None
    p = Particles.create(x, v, m, rho0, 0.0, params["hdx"] * dx, mat=mat_id)
    p.driven = driven
    phys = Physics(dim=2, geometry="rz", kernel=params["kernel"], courant=params["courant"],
                   av_alpha=params["av_alpha"], av_beta=params["av_beta"], strength=True,
                   gradient_correction=params["gradient_correction"], particle_spacing=dx,
                   **gas_core_physics(params))
    sim = Simulation(p, materials, phys, v_drive=None if driven is None else np.zeros_like(x))

    Y = mat.yield_stress
    Y_eff = Y
    t_T = rho0 * L0 * U / Y_eff
    rod = slice(0, n_rod)
    mass_rod = float(np.sum(m_rod))
    ke0 = 0.5 * mass_rod * U * U
    threshold = 0.5 * params["undeformed_strain"]
    E0 = sim.totals()[2]

    def lengths():
        return rod_lengths_rz(sim.p.x[rod], m_rod, row, n_l, dx, W, threshold)

    def ke():
        return 0.5 * float(np.sum(m_rod * np.sum(sim.p.v[rod] ** 2, axis=1))) / ke0

    L1, ke_final, rest = _settle(sim, lengths, ke, t_T, params)
    _, X, lateral = lengths()
    outer = np.nonzero(row == 0)[0]  # the impact face's rings: the mushroom
    mushroom = float(sim.p.x[rod][outer, 0].max() + 0.5 * dx)
    return _finish_rod(sim, params, E0, L0, L1, X, lateral, ke_final, rest, rho0, U, Y, Y_eff, t_T,
                       dict(mushroom_radius=mushroom, mushroom_radius_ratio=mushroom / (0.5 * W), rod_particles=n_rod),
                       f"mushroom/R0={mushroom / (0.5 * W):.3f} ")
