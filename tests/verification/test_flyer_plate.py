"""The contact stage in 1-D: a porous aluminium flyer (alpha_0 2.7) on porous basalt (alpha_0 1.1), both
epsilon-alpha (Raducan et al. 2019's parameters), against the impedance match of the published laws'
Hugoniots (impactflow.verification.strain_hugoniot, independent of the engine's kernels)."""
import pytest

from impactflow.verification import run_problem
from impactflow.verification import strain_hugoniot as sh
from impactflow.verification.flyer_plate import impedance_match


def test_impedance_match_of_a_body_on_itself_is_half_the_speed():
    """Symmetric impact: the interface moves at V/2 whatever the Hugoniot."""
    law = sh.StrainLaw(alpha_0=1.5, eps_e0=-1.88e-7, kappa=0.86)
    side = (law, "murnaghan", dict(K0=2.67e10, n=4.0), 2650.0)
    u, a, b = impedance_match(3000.0, side, side)
    assert u == pytest.approx(1500.0, rel=1e-9)
    assert a.P == pytest.approx(b.P, rel=1e-9)


@pytest.mark.parametrize("velocity", [3000.0, 7000.0])
def test_flyer_plate_plateaus_on_the_impedance_match(velocity):
    r = run_problem("flyer-plate", {"resolution": 300, "velocity": velocity})
    print(r.summary)
    # reference (2026-12-25, resolution 300 and 800 the same to 3 digits): 7 km/s: u 2319 / 2327 m/s, target
    # P 36.35 / 36.27 GPa (0.23 %), flyer P +2.3 %, flyer alpha 1.161 / 1.178; 3 km/s: flyer P +1.0 %
    for tag in ("target", "projectile"):
        for q in ("P", "rho", "alpha", "u"):
            assert r.errors[f"{tag}_{q}_error"] < 0.03, (tag, q, r.errors)
    assert r.errors["target_P_error"] < 0.01 and r.errors["target_u_error"] < 0.01
