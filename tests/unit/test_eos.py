"""EOS kernels against hand values, finite differences and continuity."""
import math

import numpy as np
import pytest
from numba import njit

from impactflow.materials import Material, get, ideal_gas, murnaghan
from impactflow.physics import eos

# A Tillotson set with round numbers so the hand values below are checkable.
TEST_PARAMS = dict(A=1.0e9, B=2.0e9, a=0.5, b=1.5, alpha=5.0, beta=5.0, E0=1.0e6, E_iv=1.0e5, E_cv=4.0e5)
TEST = Material(name="test", eos="tillotson", rho0=1000.0, eos_params=TEST_PARAMS)
KIND, PT = eos.pack(TEST)


def P_of(mat, rho, e):
    kind, p = eos.pack(mat)
    return eos.pressure_derivatives(kind, p, rho, e)[0]


# ---------------------------------------------------------------------------
# hand values
# ---------------------------------------------------------------------------


def test_tillotson_compressed_hand_value():
    # rho = 2000: eta = 2, mu = 1; e = 4e6: omega = 1 + 4e6/(1e6 * 2^2) = 2
    # P = (0.5 + 1.5/2) * 2000 * 4e6 + 1e9 * 1 + 2e9 * 1^2 = 1.25 * 8e9 + 3e9
    expected = 1.25 * 8.0e9 + 3.0e9
    assert expected == 1.3e10
    P, cs = eos.pressure_soundspeed(KIND, PT, 2000.0, 4.0e6)
    assert P == pytest.approx(expected, rel=1e-14)


def test_tillotson_cold_expanded_hand_value_keeps_B_term_and_tension():
    # rho = 800: eta = 0.8, mu = -0.2; e = 6.4e4 <= E_iv: omega = 1 + 6.4e4/(1e6 * 0.64) = 1.1
    # P = (0.5 + 1.5/1.1) * 800 * 6.4e4 + 1e9 * (-0.2) + 2e9 * 0.04
    expected = (0.5 + 1.5 / 1.1) * 5.12e7 - 2.0e8 + 8.0e7
    assert expected == pytest.approx(-2.4581818181818e7, rel=1e-12)
    P, _ = eos.pressure_soundspeed(KIND, PT, 800.0, 6.4e4)
    assert P == pytest.approx(expected, rel=1e-13)
    assert P < 0.0  # the raw EOS does not clamp tension


def test_tillotson_hot_expanded_hand_value():
    # rho = 500: eta = 0.5, mu = -0.5, z = 1/eta - 1 = 1; e = 1e6 >= E_cv:
    # omega = 1 + 1e6/(1e6 * 0.25) = 5
    # P = 0.5*500*1e6 + [1.5*500*1e6/5 + 1e9*(-0.5)*exp(-5*1)] * exp(-5*1^2)
    e5 = math.exp(-5.0)
    expected = 2.5e8 + (1.5e8 - 5.0e8 * e5) * e5
    P, _ = eos.pressure_soundspeed(KIND, PT, 500.0, 1.0e6)
    assert P == pytest.approx(expected, rel=1e-13)


def test_tillotson_blended_hand_value():
    # rho = 500 (eta 0.5, mu -0.5, z 1), e = 2.5e5, halfway between E_iv = 1e5 and E_cv = 4e5
    # omega = 1 + 2.5e5/(1e6 * 0.25) = 2
    # P_c = (0.5 + 1.5/2) * 500 * 2.5e5 + 1e9*(-0.5) + 2e9*0.25 = 1.5625e8
    # P_e = 0.5*500*2.5e5 + [1.5*500*2.5e5/2 - 5e8 exp(-5)] exp(-5)
    e5 = math.exp(-5.0)
    Pc = 1.25 * 1.25e8 - 5.0e8 + 5.0e8
    Pe = 6.25e7 + (9.375e7 - 5.0e8 * e5) * e5
    expected = ((2.5e5 - 1.0e5) * Pe + (4.0e5 - 2.5e5) * Pc) / (4.0e5 - 1.0e5)
    P, _ = eos.pressure_soundspeed(KIND, PT, 500.0, 2.5e5)
    assert P == pytest.approx(expected, rel=1e-13)
    assert P == pytest.approx(0.5 * (Pc + Pe), rel=1e-13)


def test_ideal_gas_hand_values():
    gas = ideal_gas(1.4)
    kind, p = eos.pack(gas)
    assert kind == eos.EOS_IDEAL_GAS
    P, dPdrho, dPde = eos.pressure_derivatives(kind, p, 2.0, 3.0)
    assert P == pytest.approx(0.4 * 2.0 * 3.0, rel=1e-15)
    assert dPdrho == pytest.approx(0.4 * 3.0, rel=1e-15)
    assert dPde == pytest.approx(0.4 * 2.0, rel=1e-15)
    P, cs = eos.pressure_soundspeed(kind, p, 2.0, 3.0)
    assert cs == pytest.approx(math.sqrt(1.4 * 0.4 * 3.0), rel=1e-15)
    # e = 0 is a valid cold gas: cs = 0, not NaN
    assert eos.pressure_soundspeed(kind, p, 2.0, 0.0) == (0.0, 0.0)


def test_murnaghan_hand_values():
    mat = murnaghan(K0=1.0e10, n=4.0, rho0=1000.0)
    kind, p = eos.pack(mat)
    assert kind == eos.EOS_MURNAGHAN
    # P = (1e10/4) (1.1^4 - 1) = 2.5e9 * 0.4641; cs^2 = (1e10/1000) 1.1^3
    P, dPdrho, dPde = eos.pressure_derivatives(kind, p, 1100.0, 123.0)
    assert P == pytest.approx(2.5e9 * 0.4641, rel=1e-13)
    assert dPdrho == pytest.approx(1.0e7 * 1.331, rel=1e-13)
    assert dPde == 0.0
    assert eos.pressure_soundspeed(kind, p, 1100.0, 1e9)[1] == pytest.approx(math.sqrt(1.331e7), rel=1e-13)
    assert eos.pressure_derivatives(kind, p, 1000.0, 0.0)[0] == 0.0


# ---------------------------------------------------------------------------
# finite differences, every branch
# ---------------------------------------------------------------------------

# (material, rho, e, branch) -- points well inside each branch
FD_STATES = [
    (TEST, 2000.0, 4.0e6, "compressed hot"),
    (TEST, 1300.0, 5.0e4, "compressed cold"),
    (TEST, 800.0, 6.4e4, "cold expanded"),
    (TEST, 500.0, 1.0e6, "hot expanded"),
    (TEST, 700.0, 2.5e5, "blended"),
    (get("basalt"), 3200.0, 2.0e6, "compressed"),
    (get("basalt"), 2300.0, 1.0e6, "cold expanded"),
    (get("basalt"), 1500.0, 5.0e7, "hot expanded"),
    (get("basalt"), 2000.0, 1.0e7, "blended"),
    (get("ice"), 800.0, 1.5e6, "blended"),
    (get("water"), 400.0, 8.0e6, "hot expanded"),
    (ideal_gas(5.0 / 3.0), 0.3, 2.0, "gas"),
    (murnaghan(3.57e10, 3.94, 2630.0), 2900.0, 0.0, "murnaghan"),
]


def _fd(mat, rho, e):
    kind, p = eos.pack(mat)
    hr = 1e-6 * rho
    he = 1e-6 * abs(e) if e != 0.0 else 1.0
    f = lambda r, u: eos.pressure_derivatives(kind, p, r, u)[0]  # noqa: E731
    dPdrho = (f(rho + hr, e) - f(rho - hr, e)) / (2 * hr)
    dPde = (f(rho, e + he) - f(rho, e - he)) / (2 * he)
    return dPdrho, dPde


@pytest.mark.parametrize("mat, rho, e, branch", FD_STATES, ids=[f"{s[0].name}-{s[3]}" for s in FD_STATES])
def test_derivatives_match_finite_differences(mat, rho, e, branch):
    kind, p = eos.pack(mat)
    P, dPdrho, dPde = eos.pressure_derivatives(kind, p, rho, e)
    num_drho, num_de = _fd(mat, rho, e)
    # scales: |P|/rho for dP/drho, rho for dP/de (plus the magnitudes themselves)
    s1 = abs(P) / rho + abs(dPdrho) + (mat.bulk_modulus or 0.0) / mat.rho0 * 1e-3
    assert abs(num_drho - dPdrho) <= 1e-6 * s1, (num_drho, dPdrho)
    s2 = rho + abs(dPde)
    assert abs(num_de - dPde) <= 1e-6 * s2, (num_de, dPde)


@pytest.mark.parametrize("mat, rho, e, branch", FD_STATES, ids=[f"{s[0].name}-{s[3]}" for s in FD_STATES])
def test_soundspeed_consistent_with_pressure(mat, rho, e, branch):
    # without the floor, cs^2 must be dP/drho + P/rho^2 dP/de from finite differences
    kind, p = eos.pack(mat, cs_floor_fraction=0.0)
    P, cs = eos.pressure_soundspeed(kind, p, rho, e)
    num_drho, num_de = _fd(mat, rho, e)
    cs2_num = num_drho + P / rho**2 * num_de
    assert cs2_num > 0.0
    assert cs**2 == pytest.approx(cs2_num, rel=1e-5)
    # with the default floor: the same where it is above the floor, else the floor
    kind, p = eos.pack(mat)
    P2, cs2 = eos.pressure_soundspeed(kind, p, rho, e)
    assert P2 == P
    assert cs2 == max(cs, p[eos.IDX_CS_MIN])


def test_soundspeed_floor_in_tension():
    # eta = 0.5, e = 0: P = A mu + B mu^2 = -5e8 + 5e8 = 0 and dP/drho = (A + 2B mu)/rho0 < 0
    P, dPdrho, dPde = eos.pressure_derivatives(KIND, PT, 500.0, 0.0)
    assert dPdrho + P / 500.0**2 * dPde < 0.0
    P, cs = eos.pressure_soundspeed(KIND, PT, 500.0, 0.0)
    floor = eos.CS_FLOOR_FRACTION * math.sqrt(1.0e9 / 1000.0)
    assert eos.CS_FLOOR_FRACTION == 0.5
    assert PT[eos.IDX_CS_MIN] == pytest.approx(floor, rel=1e-15)
    assert cs == pytest.approx(floor, rel=1e-15)
    assert math.isfinite(cs) and cs > 0.0


def test_nonpositive_density_is_safe():
    assert eos.pressure_soundspeed(KIND, PT, 0.0, 1.0e5) == (0.0, PT[eos.IDX_CS_MIN])


def test_unknown_kind_gives_nan():
    P, d1, d2 = eos.pressure_derivatives(99, PT, 1000.0, 0.0)
    assert math.isnan(P) and math.isnan(d1) and math.isnan(d2)


# ---------------------------------------------------------------------------
# continuity
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["test", "basalt", "ice", "water", "iron", "granite", "aluminium"])
def test_pressure_continuous_across_Eiv_Ecv_and_rho0(name):
    mat = TEST if name == "test" else get(name)
    kind, p = eos.pack(mat)
    prm, rho0 = mat.eos_params, mat.rho0
    f = lambda r, u: eos.pressure_derivatives(kind, p, r, u)[0]  # noqa: E731
    tol = 1e-6 * prm["A"]  # pressure scale; jumps between forms are ~A |mu|
    for eta in (0.3, 0.6, 0.9):
        rho = eta * rho0
        for E in (prm["E_iv"], prm["E_cv"]):
            d = 1e-9 * E
            assert abs(f(rho, E + d) - f(rho, E - d)) < tol
            assert abs(f(rho, E) - f(rho, E + d)) < tol
    for e in (0.5 * prm["E_iv"], 0.5 * (prm["E_iv"] + prm["E_cv"]), 3.0 * prm["E_cv"]):
        assert abs(f(rho0 * (1 - 1e-12), e) - f(rho0, e)) < tol
        assert abs(f(rho0 * (1 + 1e-12), e) - f(rho0 * (1 - 1e-12), e)) < tol


def test_branch_forms_really_differ():
    # guards the continuity test: the cold and hot forms disagree away from the
    # blend, so continuity is a property of the blend, not of identical forms
    rho, Eiv = 0.6 * 1000.0, 1.0e5
    cold = eos.pressure_derivatives(KIND, PT, rho, Eiv)[0]
    pk = PT.copy()
    pk[8] = 0.0  # E_iv -> 0: the same e is now in the blend
    pk[9] = 1.0  # E_cv tiny: the same e is now hot
    hot = eos.pressure_derivatives(KIND, pk, rho, Eiv)[0]
    assert abs(hot - cold) > 1e-3 * 1.0e9


def test_clamp_tension():
    assert eos.clamp_tension(-3.0) == 0.0
    assert eos.clamp_tension(2.5) == 2.5
    assert eos.clamp_tension(0.0) == 0.0
    assert math.isnan(eos.clamp_tension(math.nan))


# ---------------------------------------------------------------------------
# Python-side API
# ---------------------------------------------------------------------------


def test_evaluate_broadcasts_and_matches_kernel():
    rho = np.array([[500.0], [1000.0], [2000.0]])
    e = np.array([0.0, 6.4e4, 2.5e5, 1.0e6])
    P, cs = eos.evaluate(TEST, rho, e)
    assert P.shape == cs.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            Pk, ck = eos.pressure_soundspeed(KIND, PT, rho[i, 0], e[j])
            assert P[i, j] == Pk and cs[i, j] == ck
    P1, cs1 = eos.evaluate(get("Basalt"), 2700.0, 0.0)
    assert isinstance(P1, float) and P1 == 0.0
    assert cs1 == pytest.approx(math.sqrt(2.67e10 / 2700.0), rel=1e-12)
    P2, d1, d2 = eos.evaluate_derivatives(TEST, [800.0, 500.0], 6.4e4)
    assert P2.shape == (2,) and P2[0] == pytest.approx(-2.4581818181818e7, rel=1e-12)


def test_pack_layout_round_trip():
    for name in ("basalt", "ice", "water"):
        mat = get(name)
        kind, p = eos.pack(mat)
        assert kind == eos.EOS_TILLOTSON and p.dtype == np.float64 and p.shape == (eos.N_EOS_PARAMS,)
        back = eos.unpack(kind, p)
        assert back.pop("rho0") == mat.rho0
        cs_min = back.pop("cs_min")
        assert cs_min == pytest.approx(eos.CS_FLOOR_FRACTION * math.sqrt(mat.eos_params["A"] / mat.rho0))
        assert back == dict(mat.eos_params)
        assert list(p[:10]) == [mat.rho0] + [mat.eos_params[k] for k in
                                            ("A", "B", "a", "b", "alpha", "beta", "E0", "E_iv", "E_cv")]
    kind, p = eos.pack(ideal_gas(1.4))
    assert kind == eos.EOS_IDEAL_GAS and p[0] == 1.4 and p[eos.IDX_CS_MIN] == 0.0
    assert eos.unpack(kind, p) == {"gamma": 1.4, "cs_min": 0.0}
    kind, p = eos.pack(murnaghan(1e10, 4.0, 1000.0))
    assert eos.unpack(kind, p) == {"rho0": 1000.0, "K0": 1e10, "n": 4.0, "cs_min": 0.0}
    with pytest.raises(ValueError):
        eos.unpack(7, p)


def test_reference_bulk_modulus():
    assert eos.reference_bulk_modulus(get("basalt")) == 2.67e10
    assert eos.reference_bulk_modulus(murnaghan(1e10, 4.0, 1000.0)) == 1e10
    assert eos.reference_bulk_modulus(ideal_gas(1.4)) is None


def test_kernels_callable_from_jitted_code():
    @njit
    def loop(kinds, params, rho, e):
        out = 0.0
        for i in range(rho.shape[0]):
            P, cs = eos.pressure_soundspeed(kinds[i], params[i], rho[i], e[i])
            out += eos.clamp_tension(P) + cs
        return out

    kinds = np.array([eos.EOS_TILLOTSON, eos.EOS_IDEAL_GAS])
    params = np.vstack([PT, eos.pack(ideal_gas(1.4))[1]])
    rho = np.array([2000.0, 2.0])
    e = np.array([4.0e6, 3.0])
    expected = sum(eos.clamp_tension(eos.pressure_soundspeed(kinds[i], params[i], rho[i], e[i])[0])
                   + eos.pressure_soundspeed(kinds[i], params[i], rho[i], e[i])[1] for i in range(2))
    assert loop(kinds, params, rho, e) == pytest.approx(expected, rel=1e-15)


def test_tillotson_negative_energy_is_evaluated_as_cold():
    """Below e = -E0 eta^2 the raw formula's omega changes sign and P diverges; a negative e (an
    integration error) is evaluated at e = 0, the cold reference state (hand check: same P)."""
    iron = get("iron")
    rho = 0.5 * iron.rho0
    P_cold, _, _ = eos.evaluate_derivatives(iron, np.array([rho]), np.array([0.0]))
    for e in (-1e3, -2.4e6, -4.4e6, -1e8):
        P, dPdrho, dPde = eos.evaluate_derivatives(iron, np.array([rho]), np.array([e]))
        assert np.isfinite(P).all() and P[0] == P_cold[0]


def _engine_pressure(materials, mat, rho, e, alpha=None, D13=None):
    from impactflow.engine.simulation import MaterialTable
    from impactflow.engine.stepping import update_eos
    mt = MaterialTable(materials)
    n = rho.size
    P, cs = np.empty(n), np.empty(n)
    update_eos(np.asarray(mat, np.int64), mt.eos_kind, mt.eos_params, mt.tension_rho_min, rho, e, alpha, D13, P, cs)
    return P


def test_engine_tension_cut_below_the_density_limit():
    """A solid carries Tillotson tension down to TENSION_DENSITY_LIMIT rho0 (0.8, Melosh 1989) and
    none below it; a strengthless material never does.  Hand values: cold iron (e = 0) at
    eta = 0.85 has P = A mu + B mu^2 = 1.28e11 (-0.15) + 1.05e11 (0.0225) = -1.68375e10 Pa."""
    from impactflow.engine.stepping import TENSION_DENSITY_LIMIT
    assert TENSION_DENSITY_LIMIT == 0.8
    iron = get("iron").with_overrides(yield_stress=6.8e8)
    fluid = murnaghan(1e10, 4.0, 1000.0)  # no strength: P >= 0
    rho = np.array([0.85, 0.79, 0.3, 1.1]) * iron.rho0
    P = _engine_pressure([iron], [0, 0, 0, 0], rho, np.zeros(4))
    assert P[0] == pytest.approx(-1.68375e10, rel=1e-12)
    assert P[1] == 0.0 and P[2] == 0.0
    A, B, mu = 1.28e11, 1.05e11, 0.1
    assert P[3] == pytest.approx(A * mu + B * mu * mu, rel=1e-12)  # compression untouched
    Pf = _engine_pressure([fluid], [0], np.array([900.0]), np.zeros(1))
    assert Pf[0] == 0.0


def test_engine_tension_cut_uses_the_matrix_density_of_a_porous_solid():
    """alpha rho, not rho, is compared with 0.8 rho0: a porous basalt at its initial bulk density
    rho0/alpha (matrix at rho0 * 0.85) keeps its tension P_s(0.85 rho0)/alpha."""
    basalt = get("basalt")
    alpha = np.array([2.0])
    rho = np.array([0.85 * basalt.rho0 / 2.0])
    P = _engine_pressure([basalt], [0], rho, np.zeros(1), alpha=alpha)
    mu = -0.15
    assert P[0] == pytest.approx((basalt.eos_params["A"] * mu + basalt.eos_params["B"] * mu * mu) / 2.0, rel=1e-12)
    rho_low = np.array([0.7 * basalt.rho0 / 2.0])
    assert _engine_pressure([basalt], [0], rho_low, np.zeros(1), alpha=alpha)[0] == 0.0
