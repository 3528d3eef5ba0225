"""The 2-D granular column collapse (impactflow verify column-collapse): physical bounds that hold
whatever the calibration, and, at 60 particles across, Lube et al. 2005's runout.  Measured
2026-12-17 (docs/verification.md, the Collins surface on sqrt(J2)): runout (L - L0)/L0 0.317 /
0.521 / 0.572 at 20 / 40 / 60 particles across against Lube's 1.2 a = 0.600 (Richardson: order 1.5,
limit 0.633); flank 23.1 / 27.3 / 26.3 deg against arctan(mu) = 31.0 and the plane-strain matched
angle 39.8.  (With the surface on sqrt(3 J2), sqrt(3) weaker: 0.46 / 0.85 at 20 / 40.)"""
import math

import pytest

from impactflow.verification import run_problem


@pytest.mark.slow  # 20-110 s
def test_column_collapses_and_comes_to_rest_below_its_friction_angle():
    r = run_problem("column-collapse", resolution=20)
    print(r.summary)
    a = r.dataset.attrs
    assert a["final_speed_ratio"] < 0.05                    # at rest after 8 sqrt(H0/g)
    assert a["runout"] > 0.1                                 # it collapsed (a strong column would stand)
    assert a["final_height"] <= a["initial_height"] * 1.01  # it did not grow
    # no heap stands steeper than its friction angle (a frictionless material would spread flat)
    assert 5.0 < a["slope_deg"] < a["friction_angle_deg"] + 3.0
    assert a["friction_angle_deg"] == pytest.approx(math.degrees(math.atan(math.sqrt(3.24 / 4.68))))


@pytest.mark.slow  # 85 s alone (2 367 particles, 28 883 steps)
def test_column_runout_at_60_across_lies_within_lube_2005():
    """Lube et al. 2005: (L - L0)/L0 = 1.2 a for a < 1.8, here 0.600.  Measured 0.572 (4.6 % short)
    and a flank of 26.3 deg (arctan mu 31.0).  The runout bound is 10 % of Lube's fit; the flank
    bound, within 6 deg below arctan(mu), is the issue's "a few degrees" with a degree of margin."""
    r = run_problem("column-collapse", resolution=60)
    print(r.summary)
    a = r.dataset.attrs
    assert a["final_speed_ratio"] < 0.05
    assert abs(a["runout"] - 0.6) < 0.06
    assert math.degrees(math.atan(0.6)) - 6.0 < a["slope_deg"] < math.degrees(math.atan(0.6)) + 3.0


@pytest.mark.slow  # 75 s alone (1 187 particles, 19 206 steps)
def test_switch_with_balsara_gives_lubes_runout_at_40_across():
    """The linear viscosity (alpha = 1) acts as a viscosity of order alpha c h in a slow granular flow and
    stops the runout short (0.521 at 40 across); the Morris-Monaghan switch acting in solids
    (alpha 0-1) with Balsara's shear limiter leaves the slow flow alone: measured 0.593 against Lube's
    0.600 (1.2 %), flank 23.4 deg, at rest (speed 3.9 % of sqrt(g H0)).  alpha = 0 gives 0.567 but does
    not come to rest (8.5 %).  At 20 across: 0.475 against 0.317."""
    r = run_problem("column-collapse", {"resolution": 40, "av_switch": True, "av_switch_solids": True,
                                        "av_alpha_min": 0.0, "balsara": True})
    print(r.summary)
    a = r.dataset.attrs
    assert a["final_speed_ratio"] < 0.05
    assert abs(a["runout"] - 0.6) < 0.03
    assert 5.0 < a["slope_deg"] < a["friction_angle_deg"] + 3.0
