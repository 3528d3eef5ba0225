"""A solid expanded below STRENGTH_DENSITY_LIMIT x rho0 (matrix density) has come apart: no deviatoric
stress and no stress rate (engine.solid.came_apart), the density at which it also loses its tension.
Hand values for the two kernels that carry S: the projection and the rates."""
import numpy as np

from impactflow.engine.solid import STRENGTH_DENSITY_LIMIT, solid_project, solid_rates
from impactflow.engine.stepping import TENSION_DENSITY_LIMIT
from impactflow.physics.strength import STRENGTH_VON_MISES

RHO0 = 2650.0
LIMIT = np.array([STRENGTH_DENSITY_LIMIT * RHO0])  # 2120 kg/m^3


def _stress(n):
    S = np.zeros((n, 3, 3))
    S[:, 0, 0], S[:, 1, 1] = 1.0e5, -1.0e5  # sqrt(3 J2) = 1.73e5 Pa, inside Y0 = 1e6 Pa
    return S


def test_the_limit_is_the_tension_cut():
    assert STRENGTH_DENSITY_LIMIT == TENSION_DENSITY_LIMIT == 0.8


def test_projection_removes_the_stress_of_particles_that_came_apart():
    # bulk densities 10, 2000, 2600 kg/m^3; porous alpha = 1.1: matrix 11, 2200, 2860 kg/m^3
    rho = np.array([10.0, 2000.0, 2600.0])
    mat = np.zeros(3, np.int64)
    args = (mat, np.array([1.0e6]), np.array([np.inf]), np.array([STRENGTH_VON_MISES], np.int64), np.zeros((1, 5)),
            np.zeros(3), np.zeros(3))
    S = _stress(3)
    solid_project(*args, S, None, None, None, None, None, rho, LIMIT)
    assert np.all(S[0] == 0.0) and np.all(S[1] == 0.0)  # 10 and 2000 < 2120: come apart
    assert S[2, 0, 0] == 1.0e5 and S[2, 1, 1] == -1.0e5  # kept (inside the yield surface)
    S = _stress(3)
    solid_project(*args, S, None, None, None, np.full(3, 1.1), np.array([1.1]), rho, LIMIT)
    assert np.all(S[0] == 0.0)
    assert S[1, 0, 0] == 1.0e5 and S[2, 0, 0] == 1.0e5  # the matrix density 2200 > 2120: still a solid


def test_rates_give_no_stress_rate_where_the_solid_came_apart():
    n = 2
    mat = np.zeros(n, np.int64)
    gradv = np.zeros((n, 3, 3))
    gradv[:, 0, 1] = 10.0  # simple shear, 10 1/s: Hooke gives dS_xy = mu x 10 = 1e11 Pa/s
    dS = np.full((n, 3, 3), np.nan)
    dt_min, dt_crit = np.full(n, np.inf), np.zeros(n, np.int64)
    solid_rates(mat, np.array([1.0e10]), np.array([2.0e10]), np.array([1.0e6]), np.array([np.inf]),
                np.array([STRENGTH_VON_MISES], np.int64), np.zeros((1, 5)), np.zeros(n), np.array([10.0, 2600.0]),
                np.full(n, 0.5), np.zeros(n), np.zeros((n, 3, 3)), gradv, dS, None, None, None, None, None, None,
                None, None, None, 0.3, dt_min, dt_crit, LIMIT)
    assert np.all(dS[0] == 0.0) and dt_min[0] == np.inf
    assert dS[1, 0, 1] == 1.0e11 and dS[1, 1, 0] == 1.0e11
