"""Oblique plate collision (plane strain, strengthless): the jet against the steady jet theory of
Birkhoff, MacDougall, Pugh & Taylor (1948), and what the artificial viscosity takes out of it."""
import math

import pytest

from impactflow.verification import VerificationError, run_problem
from impactflow.verification.oblique_jet import jet_theory


def test_jet_theory_hand_values():
    # beta = 45 deg, V_p = 1000 m/s: f = sin^2(22.5 deg), V_jet = V_p cot(22.5 deg), V_slug = V_p tan(22.5 deg)
    f, u_f, v_c, v_jet, v_slug = jet_theory(45.0, 1000.0)
    assert f == pytest.approx(0.1464466, rel=1e-6)
    assert u_f == pytest.approx(1000.0, rel=1e-12)
    assert v_c == pytest.approx(1414.2136, rel=1e-6)
    assert v_jet == pytest.approx(2414.2136, rel=1e-6)
    assert v_slug == pytest.approx(414.2136, rel=1e-6)
    f60, u60, vc60, vj60, vs60 = jet_theory(60.0, 500.0)
    assert f60 == pytest.approx(0.25, rel=1e-12)
    assert vj60 == pytest.approx(500.0 / math.tan(math.radians(30.0)), rel=1e-12)
    assert vs60 == pytest.approx(500.0 * math.tan(math.radians(30.0)), rel=1e-12)
    # momentum along the symmetry line in the collision frame: -cos(beta) of the inflow = f - (1 - f)
    assert (f60 - (1.0 - f60)) == pytest.approx(-math.cos(math.radians(60.0)), rel=1e-12)


def test_inviscid_jet_matches_birkhoff():
    """Without artificial viscosity the SPH jet has the theory's mass and speed, and stays cold."""
    r = run_problem("oblique-jet", {"resolution": 16, "av_alpha": 0.0, "av_beta": 0.0})
    print(r.summary)
    # reference (2026-12-24): mass fraction 0.1562 against 0.1464 (6.7 %), speed 2339 against 2414 m/s
    # (3.1 %), jet heat -0.004 of U_f^2/2, energy drift 1.0e-3 of the kinetic energy
    assert r.errors["jet_mass_error"] < 0.10
    assert r.errors["jet_speed_error"] < 0.05
    assert abs(r.dataset.attrs["jet_heat"]) < 0.02
    assert r.errors["energy_error"] < 5e-3


@pytest.mark.slow  # 30 s; the inviscid and the switch + Balsara jets stay in the default suite
def test_viscosity_slows_and_heats_the_jet_less_at_finer_resolution():
    """alpha = 1 (the impact scenes' default) turns part of the jet's kinetic energy into heat in a flow
    with no shock: the jet is slow and hot, and the error falls only slowly with resolution."""
    coarse = run_problem("oblique-jet", {"resolution": 8})
    fine = run_problem("oblique-jet", {"resolution": 16})
    print(coarse.summary)
    print(fine.summary)
    # reference: speed error 0.185 / 0.143 / 0.089 at 8 / 16 / 32; mass error 0.33 / 0.13 / 0.008;
    # jet heat 0.72 / 0.64 / 0.44 of U_f^2/2
    assert fine.errors["jet_speed_error"] < coarse.errors["jet_speed_error"] < 0.3
    assert fine.errors["jet_mass_error"] < coarse.errors["jet_mass_error"]
    assert fine.errors["jet_mass_error"] < 0.2
    assert fine.dataset.attrs["jet_heat"] > 0.3  # the viscous heating is real, not a measurement artefact
    assert fine.dataset.attrs["jet_speed"] < fine.dataset.attrs["jet_speed_theory"]
    assert fine.errors["energy_error"] < 1e-4


@pytest.mark.slow  # 39 s; the switch and Balsara are opt-in (no shipped campaign uses them); the inviscid jet stays
def test_switch_with_balsara_recovers_the_jet():
    """The Morris-Monaghan switch (alpha 0-1) with Balsara's limiter: alpha decays in the shock-free
    collision, and the jet leaves at the theory's speed with the theory's mass."""
    r = run_problem("oblique-jet", {"resolution": 16, "av_switch": True, "av_alpha_min": 0.0, "balsara": True})
    print(r.summary)
    # reference (2026-12-24): speed 2397 against 2414 m/s (0.71 %), mass 0.1465 against 0.1464, heat 0.11
    # (8 across: 2.0 % and 11 %); alpha = 1 at 16 across: 14.3 % and 13 %
    assert r.errors["jet_speed_error"] < 0.02
    assert r.errors["jet_mass_error"] < 0.03
    assert r.dataset.attrs["jet_heat"] < 0.2
    assert r.errors["energy_error"] < 1e-4


@pytest.mark.parametrize("key, value, word", [("angle", 90.0, "angle"), ("velocity", 6000.0, "subsonic"),
                                              ("t_first", 0.7, "t_first")])
def test_bad_parameters_are_refused(key, value, word):
    with pytest.raises(VerificationError, match=word):
        run_problem("oblique-jet", {key: value})
