"""Equations of state: the registry, the packed parameter rows, and a Python-side API.

Units are SI throughout: rho in kg/m^3, specific internal energy e in J/kg,
pressure P in Pa, sound speed cs in m/s.

Kernels (all ``@numba.njit(cache=True)``, scalar in / scalar out, callable
from the SPH pair loops and per-particle loops)::

    pressure_derivatives(kind, p, rho, e) -> (P, dP_drho, dP_de)
    pressure_soundspeed(kind, p, rho, e)  -> (P, cs)
    clamp_tension(P)                      -> max(P, 0) (NaN passes through)

``kind`` is one of the integer ids below and ``p`` is one packed parameter row
(a float64 1-D array of length ``N_EOS_PARAMS``), built by :func:`pack`.

One file per model (``ideal_gas.py``, ``tillotson.py``, ``murnaghan.py``), the
kind switch in ``dispatch.py``, the row layout in ``layout.py``.

Packed layout (unused slots are 0.0)::

    index   EOS_IDEAL_GAS (0)   EOS_TILLOTSON (1)   EOS_MURNAGHAN (2)
    0       gamma               rho0   [kg/m^3]     rho0  [kg/m^3]
    1       -                   A      [Pa]         K0    [Pa]
    2       -                   B      [Pa]         n     [-]
    3       -                   a      [-]          -
    4       -                   b      [-]          -
    5       -                   alpha  [-]          -
    6       -                   beta   [-]          -
    7       -                   E0     [J/kg]       -
    8       -                   E_iv   [J/kg]       -
    9       -                   E_cv   [J/kg]       -
    10      (reserved)          (reserved)          (reserved)
    11      cs_min [m/s]        cs_min [m/s]        cs_min [m/s]

``cs_min`` is the sound-speed floor (see below); it sits at the same index,
``IDX_CS_MIN``, for every kind.

Sound speed and its floor
-------------------------
cs^2 = (dP/drho)_e + (P/rho^2) (dP/de)_rho, the isentropic derivative, from
the same analytic derivatives as the pressure, so P and cs are consistent.
Where cs^2 < cs_min^2 (expanded states in tension, where the Tillotson
cold-expanded branch gives cs^2 <= 0), cs = cs_min.  Defaults set by
:func:`pack`:

* Tillotson: cs_min = ``CS_FLOOR_FRACTION`` * sqrt(A/rho0) with
  ``CS_FLOOR_FRACTION = 0.5``, the floor of Benz's ParaSPH (cmin =
  sqrt(A/(4 rho0)), as carried over into SPHLATCH); miluphcuda floors at the
  full sqrt(A/rho0).  In cold tension cs^2 from the formula drops through
  zero near eta ~ 0.7 for the library rocks, but a solid there still carries
  elastic waves near the bulk sound speed, so a floor of a sizeable fraction
  of it keeps the Courant step (which uses cs) on the safe side; a tiny
  floor would let strength/fracture updates of expanded particles run with
  steps ~1/fraction too long.  ``pack(material, cs_floor_fraction=...)``
  changes it.
* Murnaghan and ideal gas: cs_min = 0.  Their cs^2 (K0/rho0 eta^(n-1) and
  gamma (gamma-1) e) is positive for rho > 0 and e > 0, so no floor is
"""
from __future__ import annotations

import math

import numpy as np

from ..registry import EOS_MODELS
from . import ideal_gas, murnaghan, tillotson
from .dispatch import (  # noqa: F401  (the engine's entry points)
    _derivatives_loop,
    _evaluate_loop,
    clamp_tension,
    pressure_derivatives,
    pressure_soundspeed,
)
from .layout import (  # noqa: F401
    CS_FLOOR_FRACTION,
    EOS_IDEAL_GAS,
    EOS_MURNAGHAN,
    EOS_TILLOTSON,
    IDX_CS_MIN,
    LAYOUT,
    N_EOS_PARAMS,
)
from .murnaghan import linear_about  # noqa: F401  (the late stage's soft EOS, engine.late_stage)

#: the jitted (P, dP/drho, dP/de) kernel of each registered EOS, by name
_MODEL_MODULES = (ideal_gas, tillotson, murnaghan)
EOS_KERNELS = {m.NAME: m.derivatives for m in _MODEL_MODULES}
#: each model's example parameter set (rho0 and its packed parameters, SI), for the registry tests
EOS_EXAMPLES = {m.NAME: dict(m.EXAMPLE) for m in _MODEL_MODULES}
# the catalogue's kinds and parameters are those of the model files and the packed layout
assert set(EOS_KERNELS) == set(EOS_MODELS)
for _m in _MODEL_MODULES:
    assert EOS_MODELS[_m.NAME].kind == _m.KIND
    assert tuple(k for k in LAYOUT[_m.KIND] if k != "rho0") == EOS_MODELS[_m.NAME].requires
EOS_KINDS = {name: model.kind for name, model in EOS_MODELS.items()}
_KIND_NAMES = {v: k for k, v in EOS_KINDS.items()}


# ---------------------------------------------------------------------------
# Python-side API
# ---------------------------------------------------------------------------


def _as_material(material):
    """The physics layer does not know the material library: names are resolved
    by ``impactflow.materials.get`` (which sits above this layer)."""
    if isinstance(material, str):
        raise TypeError(f"pass a Material, not the name {material!r}: impactflow.materials.get({material!r})")
    for attr in ("eos", "eos_params", "rho0"):
        if not hasattr(material, attr):
            raise TypeError(f"expected a Material (with .eos, .eos_params, .rho0), got {type(material).__name__}")
    return material


def pack(material, cs_floor_fraction=CS_FLOOR_FRACTION):
    """(kind, params): the integer EOS id and packed float64 row of a material.

    ``material`` is a :class:`~impactflow.materials.Material` (anything with
    ``eos``, ``eos_params``, ``rho0``).  The layout is in the module docstring; ``params[IDX_CS_MIN]`` is
    the sound-speed floor: ``cs_floor_fraction`` * sqrt(A/rho0) for
    Tillotson, 0 for Murnaghan and the ideal gas.
    """
    mat = _as_material(material)
    kind = EOS_KINDS[mat.eos]
    params = np.zeros(N_EOS_PARAMS, dtype=np.float64)
    values = dict(mat.eos_params)
    values["rho0"] = mat.rho0
    for i, key in enumerate(LAYOUT[kind]):
        params[i] = float(values[key])
    if not (cs_floor_fraction >= 0.0 and math.isfinite(cs_floor_fraction)):
        raise ValueError(f"cs_floor_fraction must be finite and >= 0 (got {cs_floor_fraction!r})")
    if kind == EOS_TILLOTSON:
        params[IDX_CS_MIN] = cs_floor_fraction * math.sqrt(values["A"] / mat.rho0)
    return kind, params


def unpack(kind, params):
    """Inverse of :func:`pack`: {name: value} of a packed row, with 'cs_min'."""
    kind = int(kind)
    if kind not in LAYOUT:
        raise ValueError(f"unknown EOS kind {kind}; known: {sorted(_KIND_NAMES)}")
    params = np.asarray(params, dtype=np.float64)
    if params.shape != (N_EOS_PARAMS,):
        raise ValueError(f"packed row must have shape ({N_EOS_PARAMS},), got {params.shape}")
    out = {key: float(params[i]) for i, key in enumerate(LAYOUT[kind])}
    out["cs_min"] = float(params[IDX_CS_MIN])
    return out


def _broadcast(rho, e):
    rho_b, e_b = np.broadcast_arrays(np.asarray(rho, dtype=np.float64), np.asarray(e, dtype=np.float64))
    shape = rho_b.shape
    return shape, np.ascontiguousarray(rho_b).ravel(), np.ascontiguousarray(e_b).ravel()


def _shape_out(shape, *arrays):
    if shape == ():
        return tuple(float(a[0]) for a in arrays)
    return tuple(a.reshape(shape) for a in arrays)


def evaluate(material, rho, e):
    """(P [Pa], cs [m/s]) of a material at density(ies) rho and energy(ies) e.

    rho and e broadcast against each other (numpy rules); scalars in give
    floats out.  A jitted loop over :func:`pressure_soundspeed`, so the
    numbers are exactly those of the engine's kernel.
    """
    kind, p = pack(material)
    shape, rho_f, e_f = _broadcast(rho, e)
    P = np.empty_like(rho_f)
    cs = np.empty_like(rho_f)
    _evaluate_loop(kind, p, rho_f, e_f, P, cs)
    return _shape_out(shape, P, cs)


def evaluate_derivatives(material, rho, e):
    """(P, dP/drho|_e, dP/de|_rho), vectorised like :func:`evaluate`."""
    kind, p = pack(material)
    shape, rho_f, e_f = _broadcast(rho, e)
    P = np.empty_like(rho_f)
    d1 = np.empty_like(rho_f)
    d2 = np.empty_like(rho_f)
    _derivatives_loop(kind, p, rho_f, e_f, P, d1, d2)
    return _shape_out(shape, P, d1, d2)


def reference_bulk_modulus(material):
    """Reference bulk modulus [Pa]: A for Tillotson, K0 for Murnaghan.

    Returns None for the ideal gas, whose bulk modulus gamma P depends on the
    state and has no reference value.
    """
    return _as_material(material).bulk_modulus
