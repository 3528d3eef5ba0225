"""Taylor bar (plane strain, aluminium at 220 m/s onto a rigid wall): final length vs Taylor (1948)."""
import math

from impactflow.verification import run_problem


def test_taylor_bar_final_length_within_10_percent_of_taylor():
    r = run_problem("taylor-bar", resolution=10)
    print(r.summary)
    a = r.dataset.attrs
    for key in ("final_length", "final_length_taylor", "initial_length", "undeformed_length",
                "yield_stress_effective", "length_error", "velocity", "resolution"):
        assert key in a
    assert a["came_to_rest"] == 1 and a["kinetic_energy_fraction"] < 0.01
    assert 0.7 < a["final_length"] / a["initial_length"] < 0.95  # shortened noticeably
    assert a["undeformed_length"] < a["final_length"]
    assert math.isclose(a["yield_stress_effective"], 2.0 * a["yield_stress_used"] / math.sqrt(3.0))
    # reference (resolution 10): L1/L0 = 0.860 vs Taylor 0.855, length error 0.6 %, yield error 4 %
    assert r.errors["length_error"] < 0.10
    assert r.errors["yield_stress_error"] < 0.10  # the same relation on the shortening (~7x more sensitive)
    # total (kinetic + internal, wall included) energy; 0.11 when the stress work used the corrected gradient
    assert r.errors["energy_error"] < 1e-3


def test_higher_yield_stress_gives_a_longer_rod():
    base = run_problem("taylor-bar", {"resolution": 8})
    strong = run_problem("taylor-bar", {"resolution": 8, "yield_stress": 1.5 * 2.76e8})
    print(base.summary)
    print(strong.summary)
    L0 = base.dataset.attrs["initial_length"]
    L1, L1_strong = base.dataset.attrs["final_length"], strong.dataset.attrs["final_length"]
    assert L1_strong > L1 + 0.02 * L0  # reference: 0.894 vs 0.860 L0
    # Taylor: the shortening scales about as 1/Y; 1.5 x Y gives about 2/3 of it (0.75 measured)
    assert 0.55 < (L0 - L1_strong) / (L0 - L1) < 0.85
    assert strong.errors["length_error"] < 0.10


def test_frictionless_mirror_wall_agrees():
    r = run_problem("taylor-bar", {"resolution": 6, "wall": "mirror"})
    print(r.summary)
    assert r.errors["length_error"] < 0.10
    assert r.errors["energy_error"] < 1e-3
