"""The crush curve holds in shocked states: the compaction plateau against the Hugoniot whose final
state lies on the crush curve at its (hot) pressure, alpha_2 = crush(P_2), for alpha_0 1.1-3 and
piston speeds 300-800 m/s.  The engine's default law maps the curve to alpha(rho) at e = 0; the
projection onto the curve at the actual energy is what makes a shocked plateau compact.

The bounds are the issue's 3 % on rho, P and alpha, checked at 1600 particles.  With evolving h (the
problem's default since 2026-12-18) the 12-case ladder gives rho and alpha within 0.41 % and P within
1.95 % (alpha_0 = 3, 800 m/s; 2.2 / 800: 1.73 %).  With fixed h (`evolve_h=0`, the old default) the
fully compacted hot plateaus came out 3-5 % low in P at the right density, which did not fall with
resolution.  That fits h's size: fixed, h keeps its uncompressed 1.3 spacings, which is 3.9 spacings
of material compacted 3-fold, at every resolution; evolving, it follows the density."""
import pytest

from impactflow.verification import run_problem

RES = 1600


def _plateau(alpha0, u, resolution=RES):
    res = run_problem("compaction", [f"alpha0={alpha0}", f"piston_velocity={u}"], resolution=resolution)
    print(res.summary)
    return res


def test_the_reported_porous_plateau_above_P_s_now_compacts():
    # the case: alpha_0 = 2.2, 600 m/s left alpha = 1.38 at P = 1.1 GPa > P_s = 0.7 GPa
    res = _plateau(2.2, 600.0, resolution=400)
    ds = res.dataset
    assert ds.attrs["P_plateau"] > 7.0e8
    assert ds.attrs["alpha_plateau"] == pytest.approx(1.0, abs=1e-3)


def _check(e):
    # the bound; measured at most rho 0.41 %, alpha 0.41 %, P 1.95 % (module docstring)
    assert e["rho_plateau_error"] < 0.03 and e["alpha_plateau_error"] < 0.03, e
    assert e["P_plateau_error"] < 0.03, e


@pytest.mark.parametrize("alpha0, u, resolution", [(2.2, 300.0, RES), pytest.param(3.0, 800.0, 800, marks=pytest.mark.slow)])
def test_compaction_plateau_on_the_hot_hugoniot(alpha0, u, resolution):
    # 3.0 / 800 m/s at 800 particles: P 1.92 % (1.95 % at 1600), a quarter of the cost
    _check(_plateau(alpha0, u, resolution).errors)


@pytest.mark.slow
@pytest.mark.parametrize("alpha0", [1.1, 1.5, 2.2, 3.0])
@pytest.mark.parametrize("u", [300.0, 500.0, 800.0])
def test_compaction_plateau_ladder(alpha0, u):
    _check(_plateau(alpha0, u).errors)
