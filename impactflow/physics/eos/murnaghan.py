"""Murnaghan EOS (Murnaghan 1944): P = (K0/n)((rho/rho0)^n - 1) [Pa], e ignored.

Packed row [rho0 kg/m^3, K0 Pa, n].  cs^2 = K0/rho0 eta^(n-1) > 0 for rho > 0,
so no sound-speed floor is needed (cs_min = 0).
"""
from numba import njit

from .layout import EOS_MURNAGHAN

KIND = EOS_MURNAGHAN
NAME = "murnaghan"
SOURCE = "Murnaghan 1944, Proc. Natl. Acad. Sci. 30, 244"
#: a parameter set for the registry tests (water-like: K0 2.2 GPa, n 7, rho0 1000 kg/m^3)
EXAMPLE = {"rho0": 1000.0, "K0": 2.2e9, "n": 7.0}


@njit(cache=True)
def murnaghan_derivatives(p, rho, e):
    """Murnaghan P = (K0/n)((rho/rho0)^n - 1) [Pa], e ignored; (P, dP/drho, 0)."""
    rho0 = p[0]
    K0 = p[1]
    n = p[2]
    eta = rho / rho0
    etan1 = eta ** (n - 1.0)
    return (K0 / n) * (etan1 * eta - 1.0), K0 * etan1 / rho0, 0.0



derivatives = murnaghan_derivatives


@njit(cache=True)
def linear_about(c2, rho, rho_ref):
    """The late stage's soft linear EOS about a reference density (engine.late_stage):
    P = c^2 (rho - rho_ref) [Pa], cs = c [m/s] (c2 = c^2 m^2/s^2; rho and rho_ref kg/m^3).  rho_ref is
    per particle, so that P is continuous at the switch; the sound speed is c for every density."""
    return c2 * (rho - rho_ref), c2 ** 0.5
