"""The epsilon-alpha model in the engine against the Rankine-Hugoniot state of the published law.

The reference (`impactflow.verification.strain_hugoniot`) is written from the papers' formulas and a
Tillotson formula of its own; it imports nothing of the engine or of `impactflow.physics` (checked
below).  Bounds: the issue's 3 % on rho, P and alpha for alpha_0 in {1.1, 1.5, 2.0} and pistons of 300
and 800 m/s (800 particles).  Measured 2026-12-24: rho within 0.22 %, P within 0.48 %, alpha within
0.19 %, the shock position within 1.7 %, 1.4-1.6 s each on one thread.

Matched by construction: on a matrix whose pressure does not depend on the energy (Murnaghan), a
P-alpha run whose crush curve is the law tabulated through the cold EOS (P_k = P_s(alpha_k rho_k)/
alpha_k) follows the same alpha(rho), so both models give the same Hugoniot (measured: the same
plateau to 1e-5).  On Tillotson basalt the two differ: shock heating raises P at a given density, and
P-alpha's alpha(P) then compacts further while epsilon-alpha's alpha(eps) does not see temperature
(alpha_0 = 1.5, 500 m/s: alpha 1.076 against 1.151)."""
import ast
import inspect

import pytest

from impactflow.verification import run_problem, strain_hugoniot

CASES = [(a, u) for a in (1.1, 1.5, 2.0) for u in (300.0, 800.0)]


def _run(**kw):
    res = run_problem("compaction-strain", [f"{k}={v}" for k, v in kw.items()])
    print(res.summary)
    return res


def test_the_reference_shares_nothing_with_the_engine():
    tree = ast.parse(inspect.getsource(strain_hugoniot))
    imported = [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    imported += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    assert all("impactflow" not in m and not m.startswith(".") for m in imported), imported


def test_the_reference_satisfies_the_jumps():
    law = strain_hugoniot.StrainLaw(alpha_0=1.5, eps_e0=-1.88e-7, kappa=0.86)
    par = dict(A=2.67e10, B=2.67e10, a=0.5, b=1.5, E0=4.87e8)
    s = strain_hugoniot.solve(law, "tillotson", par, 2650.0, 500.0)
    u = 500.0
    assert s.rho * (s.U - u) == pytest.approx(s.rho_0 * s.U, rel=1e-12)  # mass
    assert s.P == pytest.approx(s.rho_0 * s.U * u, rel=1e-10)  # momentum
    assert s.e == pytest.approx(0.5 * s.P * (1 / s.rho_0 - 1 / s.rho), rel=1e-10)  # energy
    # the closure by hand: alpha = 1.5 exp(0.86 ln(rho_0/rho)), P = P_s(alpha rho, e)/alpha
    import math
    a = 1.5 * math.exp(0.86 * (math.log(s.rho_0 / s.rho) + 1.88e-7))
    mu = a * s.rho / 2650.0 - 1.0
    eta = mu + 1.0
    Ps = (0.5 + 1.5 / (s.e / (4.87e8 * eta * eta) + 1.0)) * a * s.rho * s.e + 2.67e10 * (mu + mu * mu)
    assert s.alpha == pytest.approx(a, rel=1e-12) and s.P == pytest.approx(Ps / a, rel=1e-9)
    assert s.precursor_pressure < 1e-5 * s.P


@pytest.mark.parametrize("alpha0, u", CASES)
def test_piston_plateau_on_the_published_hugoniot(alpha0, u):
    e = _run(alpha0=alpha0, piston_velocity=u).errors
    assert e["rho_plateau_error"] < 0.03 and e["P_plateau_error"] < 0.03 and e["alpha_plateau_error"] < 0.03, e
    assert e["shock_position_error"] < 0.05, e


@pytest.mark.parametrize("alpha0", [pytest.param(1.5, marks=pytest.mark.slow), 2.0])  # 25 s each
def test_p_alpha_matched_by_construction_gives_the_same_hugoniot(alpha0):
    ea = _run(alpha0=alpha0, matrix="murnaghan", model="epsilon_alpha").dataset.attrs
    pa = _run(alpha0=alpha0, matrix="murnaghan", model="p_alpha_matched").dataset.attrs
    for key in ("rho_plateau", "P_plateau", "alpha_plateau"):
        assert pa[key] == pytest.approx(ea[key], rel=1e-3), key
        assert ea[key] == pytest.approx(ea[key + "_exact"], rel=0.03), key


@pytest.mark.slow  # 24 s; the matched-Hugoniot and piston checks stay in the default suite
def test_on_a_hot_matrix_the_models_part():
    """Tillotson basalt: the same cold match, but P-alpha compacts further behind the hot shock."""
    ea = _run(alpha0=1.5, model="epsilon_alpha").dataset.attrs
    pa = _run(alpha0=1.5, model="p_alpha_matched").dataset.attrs
    assert pa["alpha_plateau"] < ea["alpha_plateau"] - 0.03
