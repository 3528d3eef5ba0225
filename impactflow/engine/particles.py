"""Particle state as plain arrays (float64 / int64), SI units.

Only the fields that a scene's physics needs are allocated (docs/physics.md
sections 1 and 9): ``S`` with strength, ``D13`` and the flaw arrays with
fracture, ``alpha`` with porosity. A field that is not needed is ``None``.
"""
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

# fields integrated in time, in the order the integrator visits them
EVOLVED = ("x", "v", "rho", "e", "h", "S", "D13", "alpha", "visc_alpha")


@dataclass
class Particles:
    """Positions x (N,d) m, velocities v (N,d) m/s, masses m kg, bulk density
    rho kg/m^3, specific internal energy e J/kg, smoothing length h m,
    material index mat, and the optional solid/porous fields: deviatoric
    stress S (N,d,d) Pa, cube root of damage D13, distention alpha, per-
    particle flaw thresholds (CSR: flaw_start, flaw_eps; particle i has
    flaw_start[i+1] - flaw_start[i] flaws, n_active of them active), ``driven``,
    the particles whose velocity is prescribed (pistons, rigid walls), and ``visc_alpha``,
    the artificial viscosity's alpha of the switch (engine.viscosity; None when off)."""

    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    rho: np.ndarray
    e: np.ndarray
    h: np.ndarray
    mat: np.ndarray
    S: Optional[np.ndarray] = None
    D13: Optional[np.ndarray] = None
    alpha: Optional[np.ndarray] = None
    n_active: Optional[np.ndarray] = None
    flaw_start: Optional[np.ndarray] = None
    flaw_eps: Optional[np.ndarray] = None
    driven: Optional[np.ndarray] = None
    visc_alpha: Optional[np.ndarray] = None
    extra: dict = field(default_factory=dict)

    @classmethod
    def create(cls, x, v, m, rho, e, h, mat=None):
        x = np.ascontiguousarray(np.atleast_2d(np.asarray(x, np.float64)))
        if x.shape[0] == 1 and x.shape[1] > 3:
            x = x.T.copy()
        n = x.shape[0]
        v = np.ascontiguousarray(np.asarray(v, np.float64).reshape(n, -1))

        def col(a):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(a, np.float64), (n,)).copy())

        mat = np.zeros(n, np.int64) if mat is None else np.ascontiguousarray(
            np.broadcast_to(np.asarray(mat, np.int64), (n,)).copy())
        return cls(x=x, v=v, m=col(m), rho=col(rho), e=col(e), h=col(h), mat=mat)

    @property
    def n(self):
        return self.x.shape[0]

    @property
    def dim(self):
        return self.x.shape[1]

    def copy(self):
        kw = {}
        for name, val in self.__dict__.items():
            kw[name] = val.copy() if isinstance(val, np.ndarray) else (dict(val) if isinstance(val, dict) else val)
        return Particles(**kw)

    def evolved(self):
        """Names of the allocated, time-integrated fields."""
        return [f for f in EVOLVED if getattr(self, f) is not None]

    def nbytes(self):
        return sum(v.nbytes for v in self.__dict__.values() if isinstance(v, np.ndarray))
