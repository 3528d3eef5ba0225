"""Colliding elastic rings (Gray, Monaghan & Swift 2001, CMAME 190, 6641).

Set-up (the paper's dimensionless units, rho0 = K = 1, so c0 = sqrt(K/rho0) = 1):
two 2-D annuli of inner radius 3 and outer radius 4, centred at x = -5 and
x = +5 (y = 0), the left one moving with v_x = +0.059, the right one with
-0.059; linear elastic material P = K (rho/rho0 - 1) (Murnaghan n = 1),
shear modulus mu = 0.22 (Poisson ratio 0.3975), no yield;
artificial stress eps = 0.3, n = 4 with f_ij = W(r_ij)/W(dp), dp the
particle spacing. Particles on a square lattice of spacing
dp = (r_outer - r_inner)/resolution (the paper: dp = 0.1, resolution 10;
default here 5, dp = 0.2), m = rho0 dp^2, constant h = hdx dp (hdx = 1.5), cubic
kernel, continuity density, Monaghan-Gingold viscosity alpha = 1, beta = 1
(PySPH's settings for this problem, whose version also moves the particles
with XSPH, eps = 0.5, which this engine does not have).

What must happen: the rings touch (their particles come within the kernel
support 2h) at t ~ 15, flatten against each other, and bounce apart (the
lowest ovalisation mode of a free ring, n = 2, has a period ~ 125 by the
thin-ring estimate, so the contact lasts ~ 125-150); with the artificial stress they leave whole,
ovalised and ringing, with kinetic + internal energy conserved. Without it
(eps = 0) the tensile instability clumps the particles in the stretched
fibres and the rings tear into pieces (as the paper reports for its run
without artificial stress); here they also stay stuck together.

Metrics (errors: the first two):

- ``energy_error``: max over the samples (every ``output_every``) of
  |E(t) - E(0)|/E(0), E = sum m (v^2/2 + e) (``Simulation.totals``); E(0) is
  the rings' kinetic energy.
- ``broken_bond_fraction``: of the initial lattice bonds (pairs at distance
  dp in one ring, ~2 per particle), those longer than ``bond_stretch`` (1.5)
  x dp at t_end. Elastic strains here are a few per cent, so a whole ring
  keeps ~all of them; torn or clumped material breaks many. Its largest
  value over the run is ``broken_bond_fraction_max``.
- ``fragments`` (extra): connected sets of particles linked by neighbours
  closer than bond_stretch x dp at t_end (2: both rings whole);
  ``clumped_fraction``: particles whose nearest neighbour is closer than
  dp/2 (the instability's pairing).
- bounce: ``v_left_final``, the left ring's centre-of-mass x-velocity at
  t_end (< 0: moving apart), ``restitution`` = -v_left_final / speed;
  ``contact_time``: first sample with the rings within 2h; ``separation_time``:
  the sample from which they stay farther apart than 2h to t_end (nan: still
  in contact). The gap is taken between particles that keep an intact bond,
  so the odd particle carried off by the other ring (``stray_particles``;
  SPH has no contact surface between two bodies of one material) does not
  count as contact.

Measured (numba; the artificial-stress work and the exactly conservative
stress work, S_i/rho_i^2 : sum_j m_j (v_j - v_i) (x) grad W, in the energy
equation, rates.py):

  resolution 5 (dp = 0.2, 1096 particles, t_end = 180, ~4500 steps, ~10 s):
    eps = 0.3: energy_error 2.2e-5, broken_bond_fraction 0.007, 2 fragments,
               clumped 0, contact t = 14, separation t = 164,
               v_left_final = -0.040 (restitution 0.68)
    eps = 0:   energy_error 2.2e-5, broken_bond_fraction 0.15, 10 fragments,
               clumped 0.19, still in contact at t_end, v_left_final = -0.001
  resolution 10 (dp = 0.1 as in the paper, 4392 particles, ~9000 steps, ~3 min):
    eps = 0.3: broken 0.029, 2 fragments (2 stray particles), separation
               t = 140, v_left_final = -0.045 (0.76)
    eps = 0:   broken 0.16, 10 fragments, clumped 0.19, still in contact,
               v_left_final = -0.009
"""
import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..engine.particles import Particles
from ..engine.simulation import Physics, Simulation
from ..materials import murnaghan
from .common import finish, gas_core_physics
from .registry import VerificationError, register

DEFAULTS = dict(evolve_h=True, resolution=5, r_inner=3.0, r_outer=4.0, centre=5.0, speed=0.059, rho0=1.0, K=1.0, mu=0.22,
                artificial_stress=0.3, artificial_stress_n=4.0, t_end=180.0, output_every=2.0, hdx=1.5,
                courant=0.3, av_alpha=1.0, av_beta=1.0, gradient_correction=False, kernel="cubic",
                bond_stretch=1.5, av_switch=False, av_switch_solids=False)


def ring_lattice(r_inner, r_outer, dp):
    """Square-lattice points (spacing dp, cell-centred on the ring's bounding square) in the annulus."""
    n = int(math.ceil(2.0 * r_outer / dp))
    g = dp * (np.arange(n) - 0.5 * (n - 1))
    X, Y = np.meshgrid(g, g, indexing="ij")
    r2 = X ** 2 + Y ** 2
    keep = (r2 >= r_inner ** 2) & (r2 < r_outer ** 2)
    return np.stack([X[keep], Y[keep]], axis=1)


@register("rings", "colliding elastic rings (Gray, Monaghan & Swift 2001): bounce intact with artificial "
          "stress, energy conserved; tear and stick without it", DEFAULTS)
def run_rings(params):
    ri, ro = params["r_inner"], params["r_outer"]
    if not 0.0 <= ri < ro:
        raise VerificationError(f"problem 'rings': need 0 <= r_inner < r_outer (got {ri}, {ro})")
    dp = (ro - ri) / params["resolution"]
    rho0, v0, xc = params["rho0"], params["speed"], params["centre"]
    ring = ring_lattice(ri, ro, dp)
    n1 = ring.shape[0]
    x = np.concatenate([ring - [xc, 0.0], ring + [xc, 0.0]])
    v = np.zeros_like(x)
    v[:n1, 0] = v0
    v[n1:, 0] = -v0
    h = params["hdx"] * dp
    p = Particles.create(x, v, rho0 * dp * dp, rho0, 0.0, h)
    mat = murnaghan(params["K"], 1.0, rho0, name="linear-elastic", shear_modulus=params["mu"],
                    yield_stress=1e30)
    phys = Physics(dim=2, kernel=params["kernel"], courant=params["courant"], av_alpha=params["av_alpha"],
                   av_beta=params["av_beta"], strength=True,
                   gradient_correction=params["gradient_correction"],
                   artificial_stress=params["artificial_stress"],
                   artificial_stress_n=params["artificial_stress_n"], particle_spacing=dp, **gas_core_physics(params))
    sim = Simulation(p, [mat], phys)

    # lattice bonds: pairs at distance dp within one ring
    one = np.array(sorted(cKDTree(ring).query_pairs(1.01 * dp)), dtype=np.int64).reshape(-1, 2)
    bonds = np.concatenate([one, one + n1])
    stretch = params["bond_stretch"]
    reach = 2.0 * h  # kernel support: the rings interact when closer than this
    E0 = sim.totals()[2]
    rec = dict(t=[], E=[], v_left=[], gap=[], broken=[])

    def record(s):
        xs, vs = s.p.x, s.p.v
        d = np.linalg.norm(xs[bonds[:, 0]] - xs[bonds[:, 1]], axis=1)
        intact = d <= stretch * dp
        # a particle belongs to its ring while it keeps an intact bond; one that has lost
        # them all (torn off, or carried away by the other ring) does not count for the gap
        held = np.zeros(2 * n1, bool)
        held[bonds[intact, 0]] = True
        held[bonds[intact, 1]] = True
        left, right = xs[:n1][held[:n1]], xs[n1:][held[n1:]]
        gap = float(cKDTree(right).query(left, k=1)[0].min()) if len(left) and len(right) else math.nan
        rec["t"].append(s.time)
        rec["E"].append(s.totals()[2])
        rec["v_left"].append(float(np.mean(vs[:n1, 0])))  # equal masses: the centre-of-mass velocity
        rec["gap"].append(gap)
        rec["broken"].append(float(1.0 - np.mean(intact)))
        rec["stray"] = int(2 * n1 - held.sum())

    sim.run(params["t_end"], callback=record, every=params["output_every"])
    t = np.array(rec["t"])
    gap = np.array(rec["gap"])
    touching = np.nonzero(gap < reach)[0]
    contact_time = separation_time = math.nan
    if touching.size:
        contact_time = float(t[touching[0]])
        # separated from the last sample in contact on to t_end (nan: still in contact at t_end)
        if touching[-1] + 1 < t.size and np.all(gap[touching[-1] + 1:] > reach):
            separation_time = float(t[touching[-1] + 1])
    tree = cKDTree(sim.p.x)
    nn = tree.query(sim.p.x, k=2)[0][:, 1]
    # bodies: connected sets of particles with a neighbour closer than bond_stretch x dp
    links = tree.query_pairs(stretch * dp, output_type="ndarray")
    graph = coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(2 * n1, 2 * n1))
    fragments, label = connected_components(graph, directed=False)
    v_left = rec["v_left"][-1]
    errors = dict(energy_error=float(np.max(np.abs(np.array(rec["E"]) - E0)) / E0),
                  broken_bond_fraction=rec["broken"][-1])
    extra = dict(particle_spacing=dp, smoothing_length=h, bonds=int(bonds.shape[0]),
                 broken_bond_fraction_max=float(max(rec["broken"])),
                 clumped_fraction=float(np.mean(nn < 0.5 * dp)), fragments=int(fragments),
                 largest_fragment_fraction=float(np.bincount(label).max() / (2 * n1)),
                 v_left_final=v_left, v_left_min=float(min(rec["v_left"])), restitution=-v_left / v0,
                 contact_time=contact_time, separation_time=separation_time,
                 min_gap=float(np.nanmin(gap)), final_gap=float(gap[-1]), stray_particles=rec["stray"],
                 energy_initial=E0)
    summary = (f"v_left_final={v_left:.4g} restitution={-v_left / v0:.3g} contact_t={contact_time:.4g} "
               f"separation_t={separation_time:.4g} clumped={extra['clumped_fraction']:.3g} fragments={fragments} ")
    return finish("rings", sim, params, errors, extra, summary)
