"""The material library: validated SI parameter sets, one citation per number.

A :class:`Material` is a frozen, validated record (invalid ones cannot be
built).  The library holds published Tillotson sets with strength and
fracture parameters; :func:`ideal_gas` and :func:`murnaghan` build
verification materials.

Units (SI): rho0 kg/m^3; A, B, K0, shear_modulus, yield_stress Pa;
E0, E_iv, E_cv, melt_energy J/kg; weibull_k m^-3; a, b, alpha, beta, gamma,
n, weibull_m dimensionless.

Unit conversions from the cgs tables (the source of most errors in
transcriptions of these numbers):
    1 erg/g = 1e-4 J/kg,   1 dyn/cm^2 = 1 erg/cm^3 = 0.1 Pa,
    1 g/cm^3 = 1000 kg/m^3,   k [m^-3] = 1e6 k [cm^-3].

Sources (abbreviated in ``sources``):
    B&A99   Benz, W. & Asphaug, E. 1999, Icarus 142, 5-20 ("Catastrophic
            disruptions revisited"), material table (cgs).
    M89     Melosh, H.J. 1989, Impact Cratering: A Geologic Process, OUP,
            Table AII.3 (Tillotson parameters; metals after Tillotson 1962,
            General Atomic report GA-3216).
    ParaSPH Benz's SPH material table (cgs) as distributed with SPHLATCH
            (A. Reufer, param/tillotson.txt: columns xmu, umelt, yie, pweib=m,
            cweib=k).
    miluph  miluphcuda material_data/*.cfg (Schaefer et al.; SI).
    ASM     ASM Handbook Vol. 2 (1990), Al 6061-T6 properties.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from typing import Mapping, Optional

__all__ = [
    "Material", "MaterialError", "EOS_PARAM_KEYS", "UNITS",
    "get", "names", "resolve", "describe", "ideal_gas", "murnaghan",
]


class MaterialError(ValueError):
    """An invalid material parameter or an unknown material/key name."""


#: required eos_params keys per EOS (rho0 is a top-level field for every EOS)
EOS_PARAM_KEYS = {
    "tillotson": ("A", "B", "a", "b", "alpha", "beta", "E0", "E_iv", "E_cv"),
    "ideal_gas": ("gamma",),
    "murnaghan": ("K0", "n"),
}

UNITS = {
    "rho0": "kg/m^3", "A": "Pa", "B": "Pa", "a": "-", "b": "-", "alpha": "-", "beta": "-",
    "E0": "J/kg", "E_iv": "J/kg", "E_cv": "J/kg", "gamma": "-", "K0": "Pa", "n": "-",
    "shear_modulus": "Pa", "yield_stress": "Pa", "melt_energy": "J/kg",
    "weibull_k": "m^-3", "weibull_m": "-",
}

_OPTIONAL_FIELDS = ("shear_modulus", "yield_stress", "melt_energy", "weibull_k", "weibull_m")


class _FrozenDict(dict):
    """A read-only dict (picklable and deep-copyable, unlike MappingProxyType)."""

    def _readonly(self, *args, **kwargs):
        raise TypeError("Material parameters are read-only; use Material.with_overrides()")

    __setitem__ = __delitem__ = __ior__ = _readonly
    clear = pop = popitem = setdefault = update = _readonly

    def __reduce__(self):
        return (_FrozenDict, (dict(self),))


def _suggest(word, choices):
    close = difflib.get_close_matches(str(word), list(choices), n=1)
    if not close:
        close = difflib.get_close_matches(str(word).lower(), [c.lower() for c in choices], n=1)
        close = [c for c in choices if c.lower() in close]
    return f"; did you mean '{close[0]}'?" if close else ""


@dataclass(frozen=True)
class Material:
    """One material: EOS choice and parameters, strength, fracture, citations.

    Optional fields are None when absent.  Validated on construction (see
    :meth:`validate`); ``eos_params`` and ``sources`` are stored read-only.
    """

    name: str
    eos: str
    rho0: float
    eos_params: Mapping[str, float]
    shear_modulus: Optional[float] = None
    yield_stress: Optional[float] = None
    melt_energy: Optional[float] = None
    weibull_k: Optional[float] = None
    weibull_m: Optional[float] = None
    sources: Mapping[str, str] = field(default_factory=dict)
    porosity: Optional[object] = None  # impactflow.porosity.Porosity, None = non-porous

    def __post_init__(self):
        if not isinstance(self.eos_params, Mapping):
            raise self._err(f"eos_params must be a mapping (got {type(self.eos_params).__name__})")
        if not isinstance(self.sources, Mapping):
            raise self._err(f"sources must be a mapping (got {type(self.sources).__name__})")
        object.__setattr__(self, "eos_params", _FrozenDict(dict(self.eos_params)))
        object.__setattr__(self, "sources", _FrozenDict(dict(self.sources)))
        self.validate()
        # normalise numbers to float once they are known to be numbers
        object.__setattr__(self, "rho0", float(self.rho0))
        object.__setattr__(self, "eos_params",
                           _FrozenDict({k: float(v) for k, v in self.eos_params.items()}))
        for f in _OPTIONAL_FIELDS:
            v = getattr(self, f)
            if v is not None:
                object.__setattr__(self, f, float(v))

    def __hash__(self):
        return hash((self.name, self.eos, self.rho0, tuple(sorted(self.eos_params.items())),
                     tuple(getattr(self, f) for f in _OPTIONAL_FIELDS), self.porosity))

    # -- validation ---------------------------------------------------------

    def _err(self, msg):
        return MaterialError(f"material {self.name!r}: {msg}")

    def _number(self, key, value, *, allow_zero=False):
        if isinstance(value, (bool, str, bytes)) or value is None:
            raise self._err(f"{key} must be a number (got {value!r})")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise self._err(f"{key} must be a number (got {value!r})") from None
        if not math.isfinite(v):
            raise self._err(f"{key} must be finite (got {v!r})")
        if allow_zero and v < 0.0:
            raise self._err(f"{key} must be >= 0 (got {v!r})")
        if not allow_zero and v <= 0.0:
            raise self._err(f"{key} must be > 0 (got {v!r})")
        return v

    def validate(self):
        """Check every parameter; raise :class:`MaterialError` naming the key.

        Rejects: an unknown eos; missing, unknown, non-finite or non-positive
        EOS parameters (gamma must exceed 1; E_cv must exceed E_iv);
        rho0 <= 0; negative shear modulus or yield stress; a positive yield
        stress without a positive shear modulus; melt_energy <= 0;
        weibull_k or weibull_m <= 0, or only one of them given.
        Returns self.
        """
        if not isinstance(self.name, str) or not self.name.strip():
            raise MaterialError(f"material name must be a non-empty string (got {self.name!r})")
        if self.eos not in EOS_PARAM_KEYS:
            raise self._err(f"eos must be one of {', '.join(EOS_PARAM_KEYS)} "
                            f"(got {self.eos!r}){_suggest(self.eos, EOS_PARAM_KEYS)}")
        self._number("rho0", self.rho0)
        required = EOS_PARAM_KEYS[self.eos]
        for key in self.eos_params:
            if key not in required:
                raise self._err(f"unknown {self.eos} parameter {key!r}{_suggest(key, required)} "
                                f"(expected {', '.join(required)})")
        for key in required:
            if key not in self.eos_params:
                raise self._err(f"{self.eos} parameter {key} is missing "
                                f"(expected {', '.join(required)})")
            self._number(key, self.eos_params[key])
        if self.eos == "ideal_gas" and float(self.eos_params["gamma"]) <= 1.0:
            raise self._err(f"gamma must be > 1 (got {float(self.eos_params['gamma'])!r})")
        if self.eos == "tillotson":
            e_iv, e_cv = float(self.eos_params["E_iv"]), float(self.eos_params["E_cv"])
            if e_cv <= e_iv:
                raise self._err(f"E_cv must be > E_iv (got E_cv={e_cv!r}, E_iv={e_iv!r})")
        G = None if self.shear_modulus is None else self._number(
            "shear_modulus", self.shear_modulus, allow_zero=True)
        Y = None if self.yield_stress is None else self._number(
            "yield_stress", self.yield_stress, allow_zero=True)
        if Y is not None and Y > 0.0 and not (G is not None and G > 0.0):
            raise self._err(f"yield_stress given ({Y!r}) without a positive shear_modulus "
                            f"(got {G!r})")
        if self.melt_energy is not None:
            self._number("melt_energy", self.melt_energy)
        if (self.weibull_k is None) != (self.weibull_m is None):
            missing = "weibull_m" if self.weibull_m is None else "weibull_k"
            raise self._err(f"weibull_k and weibull_m must be given together ({missing} is missing)")
        if self.weibull_k is not None:
            self._number("weibull_k", self.weibull_k)
            self._number("weibull_m", self.weibull_m)
        if self.porosity is not None:
            from .porosity import Porosity, PorosityError
            if not isinstance(self.porosity, Porosity):
                raise self._err(f"porosity must be an impactflow.porosity.Porosity "
                                f"(got {type(self.porosity).__name__})")
            try:
                self.porosity.validate(self.name)
            except PorosityError as exc:
                raise MaterialError(str(exc)) from None
        allowed_src = set(self._field_names()) | set(required)
        for key, text in self.sources.items():
            if key not in allowed_src:
                raise self._err(f"sources key {key!r} is not a parameter{_suggest(key, allowed_src)}")
            if not isinstance(text, str):
                raise self._err(f"sources[{key!r}] must be a string (got {text!r})")
        return self

    @staticmethod
    def _field_names():
        return tuple(f.name for f in dataclasses.fields(Material))

    # -- derived ------------------------------------------------------------

    @property
    def has_strength(self):
        """True when shear_modulus and yield_stress are both given and > 0."""
        return (self.shear_modulus is not None and self.shear_modulus > 0.0
                and self.yield_stress is not None and self.yield_stress > 0.0)

    @property
    def has_fracture(self):
        """True when both Weibull parameters k and m are given."""
        return self.weibull_k is not None and self.weibull_m is not None

    @property
    def alpha_0(self):
        """Initial distention alpha_0 = rho_s0/rho_0 (1 for a non-porous material)."""
        return 1.0 if self.porosity is None else self.porosity.alpha_0

    @property
    def has_porosity(self):
        """True when the material is porous (alpha_0 > 1): the P-alpha model runs."""
        return self.alpha_0 > 1.0

    @property
    def bulk_density(self):
        """Initial bulk density rho_s0/alpha_0 [kg/m^3]."""
        return self.rho0 / self.alpha_0

    @property
    def bulk_modulus(self):
        """Reference bulk modulus [Pa]: A (Tillotson), K0 (Murnaghan), None (ideal gas)."""
        if self.eos == "tillotson":
            return self.eos_params["A"]
        if self.eos == "murnaghan":
            return self.eos_params["K0"]
        return None

    def with_overrides(self, **kw):
        """A validated copy with some values replaced.

        Keys are top-level fields (``rho0``, ``shear_modulus``, ``eos``,
        ``eos_params`` ...) or keys of this material's ``eos_params`` (``A``,
        ``E_iv`` ...).  Unknown keys raise :class:`MaterialError` with a
        did-you-mean.  Overridden values get the source "override".
        """
        top = set(self._field_names())
        target = kw.get("eos", self.eos)
        eos_keys = set(EOS_PARAM_KEYS.get(target, ()))
        allowed = top | eos_keys
        for key in kw:
            if key not in allowed:
                raise self._err(f"unknown override key {key!r}{_suggest(key, allowed)} "
                                f"(allowed: {', '.join(sorted(allowed))})")
        changes = {k: v for k, v in kw.items() if k in top and k not in ("eos_params", "sources")}
        if "eos_params" in kw:
            params = dict(kw["eos_params"])
        elif target != self.eos:
            params = {}  # a new EOS takes its parameters from the overrides
        else:
            params = dict(self.eos_params)
        params.update({k: v for k, v in kw.items() if k in eos_keys})
        sources = {k: v for k, v in dict(kw.get("sources", self.sources)).items()
                   if k in top or k in eos_keys}
        overridden = [k for k in kw if k not in ("sources", "name", "eos_params")]
        if "eos_params" in kw:
            overridden += list(params)
        for key in overridden:
            sources[key] = "override"
        return dataclasses.replace(self, eos_params=params, sources=sources, **changes)


# ---------------------------------------------------------------------------
# library
# ---------------------------------------------------------------------------

_CGS = "converted from cgs"


def _tillotson(name, rho0, params, eos_source, rho0_source=None, **extra):
    """A Tillotson library Material; every EOS number gets ``eos_source``."""
    sources = {k: eos_source for k in EOS_PARAM_KEYS["tillotson"]}
    sources["rho0"] = rho0_source or eos_source
    sources["eos"] = eos_source
    strength = {}
    for key in _OPTIONAL_FIELDS:
        if key in extra:
            value, src = extra.pop(key)
            strength[key] = value
            sources[key] = src
    if extra:
        raise TypeError(f"unexpected {sorted(extra)}")
    return Material(name=name, eos="tillotson", rho0=rho0, eos_params=params, sources=sources, **strength)


_BA99 = "B&A99 material table (basalt), " + _CGS
_BA99_ICE = "B&A99 material table (ice), " + _CGS
_M89 = "M89 Table AII.3"

_LIBRARY = {}


def _register(m):
    _LIBRARY[m.name] = m
    return m


# Basalt: Tillotson set of B&A99 (rho0 2.7 g/cm^3, A = B = 2.67e11 erg/cm^3,
# E0 4.87e12 erg/g, E_iv 4.72e10 erg/g, E_cv 1.82e11 erg/g); identical in
# ParaSPH, SWIFT and miluphcuda (SI).
_register(_tillotson(
    "basalt", 2700.0,
    dict(A=2.67e10,    # Pa      (2.67e11 erg/cm^3)
         B=2.67e10,    # Pa      (2.67e11 erg/cm^3)
         a=0.5, b=1.5, alpha=5.0, beta=5.0,
         E0=4.87e8,    # J/kg    (4.87e12 erg/g)
         E_iv=4.72e6,  # J/kg    (4.72e10 erg/g)
         E_cv=1.82e7), # J/kg    (1.82e11 erg/g)
    _BA99,
    shear_modulus=(2.27e10, "B&A99 basalt: 2.27e11 dyn/cm^2 (also ParaSPH, miluph BasaltNakamura.cfg 22.7e9 Pa)"),
    yield_stress=(3.5e9, "B&A99 basalt von Mises Y0: 3.5e10 dyn/cm^2 (also ParaSPH, miluph 3.5e9 Pa)"),
    melt_energy=(3.4e6, "ParaSPH basalt umelt: 3.4e10 erg/g"),
    weibull_k=(4.0e35, "B&A99 basalt: k = 4e29 cm^-3 = 4e35 m^-3 (ParaSPH cweib 4.0e29 cm^-3)"),
    weibull_m=(9.0, "B&A99 basalt: m = 9 (ParaSPH pweib 9.0)"),
))

# Water ice: Tillotson set of B&A99 (rho0 0.917 g/cm^3, A = B = 9.47e10
# erg/cm^3, E0 1e11 erg/g, E_iv 7.73e9 erg/g, E_cv 3.04e10 erg/g).
_register(_tillotson(
    "ice", 917.0,
    dict(A=9.47e9,     # Pa      (9.47e10 erg/cm^3)
         B=9.47e9,     # Pa      (9.47e10 erg/cm^3)
         a=0.3, b=0.1, alpha=10.0, beta=5.0,
         E0=1.0e7,     # J/kg    (1.0e11 erg/g)
         E_iv=7.73e5,  # J/kg    (7.73e9 erg/g)
         E_cv=3.04e6), # J/kg    (3.04e10 erg/g)
    _BA99_ICE,
    shear_modulus=(2.8e9, "ParaSPH pure ice: 2.8e10 dyn/cm^2 (miluph Ice.cfg 2.8e9 Pa)"),
    yield_stress=(1.0e9, "ParaSPH pure ice: 1.0e10 dyn/cm^2 (miluph Ice.cfg 1.0e9 Pa)"),
    melt_energy=(7.0e5, "ParaSPH pure ice umelt: 7.0e9 erg/g"),
    # miluph Ice.cfg gives m = 9.6, k = 1e38 m^-3 for B&A99 ice; ParaSPH's
    # pure-ice row has m = 9.57, k = 1.28e32 cm^-3 (= 1.28e38 m^-3), Spheral
    # m = 9.59, k = 1.42e32 cm^-3: all agree once k is in m^-3.
    weibull_k=(1.0e38, "B&A99 ice as transcribed in SI by miluph Ice.cfg: 1e38 m^-3 (= 1e32 cm^-3); "
                       "ParaSPH pure ice 1.28e32 cm^-3"),
    weibull_m=(9.6, "B&A99 ice as transcribed by miluph Ice.cfg: 9.6; ParaSPH pure ice 9.57"),
))

# Aluminium: M89 Table AII.3 (after Tillotson 1962): rho0 2.7 g/cm^3,
# A 75.2 GPa, B 65 GPa, E0 5.0 MJ/kg, E_iv 3.0 MJ/kg, E_cv 13.9 MJ/kg.
# (ParaSPH lists b = 1.6, E_iv 2.7 MJ/kg, E_cv 14.1 MJ/kg for the same metal.)
# Strength of Al 6061-T6; ductile, so no Weibull fracture parameters.
_register(_tillotson(
    "aluminium", 2700.0,
    dict(A=7.52e10,    # Pa      (0.752 Mbar)
         B=6.5e10,     # Pa      (0.65 Mbar)
         a=0.5, b=1.63, alpha=5.0, beta=5.0,
         E0=5.0e6,     # J/kg    (5.0e10 erg/g)
         E_iv=3.0e6,   # J/kg    (3.0e10 erg/g)
         E_cv=1.39e7), # J/kg    (1.39e11 erg/g)
    _M89 + " (aluminium, after Tillotson 1962)",
    shear_modulus=(2.6e10, "ASM: Al 6061-T6 shear modulus 26 GPa"),
    yield_stress=(2.76e8, "ASM: Al 6061-T6 tensile yield strength 276 MPa"),
    melt_energy=(1.01e6, "ParaSPH aluminum umelt: 1.01e10 erg/g"),
))

# Iron: M89 Table AII.3 ("iron", after Tillotson 1962): rho0 7.8 g/cm^3,
# A 128 GPa, B 105 GPa, E0 9.5 MJ/kg, E_iv 2.4 MJ/kg, E_cv 8.67 MJ/kg; same in
# SWIFT and miluph Iron.cfg.  No Weibull parameters: ParaSPH only copies
# basalt's there as a placeholder.
_register(_tillotson(
    "iron", 7800.0,
    dict(A=1.28e11,    # Pa      (1.28e12 erg/cm^3)
         B=1.05e11,    # Pa      (1.05e12 erg/cm^3)
         a=0.5, b=1.5, alpha=5.0, beta=5.0,
         E0=9.5e6,     # J/kg    (9.5e10 erg/g)
         E_iv=2.4e6,   # J/kg    (2.4e10 erg/g)
         E_cv=8.67e6), # J/kg    (8.67e10 erg/g)
    _M89 + " (iron, after Tillotson 1962)",
    shear_modulus=(7.6e10, "ParaSPH iron: 7.6e11 dyn/cm^2"),
    yield_stress=(6.8e8, "ParaSPH iron: 6.8e9 dyn/cm^2"),
    melt_energy=(9.2e5, "ParaSPH iron umelt: 9.2e9 erg/g"),
))

# Granite: M89 Table AII.3 (rho0 2.68 g/cm^3, A = B = 18 GPa, E0 16 MJ/kg,
# E_iv 3.5 MJ/kg, E_cv 18 MJ/kg); same in SWIFT, ParaSPH and miluph
# Granite.cfg (which traces it to Allen 1967 via Marinova et al. 2011).
_register(_tillotson(
    "granite", 2680.0,
    dict(A=1.8e10,     # Pa      (1.8e11 erg/cm^3)
         B=1.8e10,     # Pa      (1.8e11 erg/cm^3)
         a=0.5, b=1.3, alpha=5.0, beta=5.0,
         E0=1.6e7,     # J/kg    (1.6e11 erg/g)
         E_iv=3.5e6,   # J/kg    (3.5e10 erg/g)
         E_cv=1.8e7),  # J/kg    (1.8e11 erg/g)
    _M89 + " (granite)",
    shear_modulus=(2.5e10, "ParaSPH granite: 2.5e11 dyn/cm^2"),
    yield_stress=(3.5e9, "ParaSPH granite: 3.5e10 dyn/cm^2"),
    melt_energy=(3.0e6, "ParaSPH granite umelt: 3.0e10 erg/g"),
    weibull_k=(1.0e33, "ParaSPH granite cweib 1.0e27 cm^-3 = 1e33 m^-3 (same in Spheral)"),
    weibull_m=(6.2, "ParaSPH granite pweib 6.2 (same in Spheral)"),
))

# Water: M89 Table AII.3 (rho0 0.998 g/cm^3, A 2.18 GPa, B 13.25 GPa,
# E0 7.0 MJ/kg, E_iv 0.419 MJ/kg, E_cv 2.69 MJ/kg); strengthless.
_register(_tillotson(
    "water", 998.0,
    dict(A=2.18e9,     # Pa      (2.18e10 erg/cm^3)
         B=1.325e10,   # Pa      (1.325e11 erg/cm^3)
         a=0.7, b=0.15, alpha=10.0, beta=5.0,
         E0=7.0e6,     # J/kg    (7.0e10 erg/g)
         E_iv=4.19e5,  # J/kg    (4.19e9 erg/g)
         E_cv=2.69e6), # J/kg    (2.69e10 erg/g)
    _M89 + " (water)",
))

_ALIASES = {"aluminum": "aluminium", "al": "aluminium", "water_ice": "ice", "water ice": "ice",
            "h2o_ice": "ice", "fe": "iron"}


def names():
    """Sorted names of the library materials."""
    _ensure_porous_presets()
    return sorted(_LIBRARY)


def get(name):
    """The library material called ``name`` (case-insensitive).

    Raises :class:`MaterialError` naming the value and listing allowed names.
    """
    if not isinstance(name, str):
        raise MaterialError(f"material name must be a string (got {name!r}); "
                            f"allowed names: {', '.join(names())}")
    key = name.strip().lower()
    key = _ALIASES.get(key, key)
    if key not in _LIBRARY:
        _ensure_porous_presets()
    if key in _LIBRARY:
        return _LIBRARY[key]
    raise MaterialError(f"unknown material {name!r}{_suggest(key, names())}; "
                        f"allowed names: {', '.join(names())}")


def resolve(material):
    """A Material unchanged, or the library material of that name."""
    if isinstance(material, Material):
        return material
    return get(material)


# ---------------------------------------------------------------------------
# verification materials
# ---------------------------------------------------------------------------


def ideal_gas(gamma, rho0=1.0, name=None):
    """An ideal-gas Material (P = (gamma-1) rho e) for verification problems."""
    name = name or f"ideal_gas(gamma={gamma:g})"
    return Material(name=name, eos="ideal_gas", rho0=rho0, eos_params={"gamma": gamma},
                    sources={"gamma": "verification material", "rho0": "verification material"})


def murnaghan(K0, n, rho0, name=None, **strength):
    """A Murnaghan Material, P = (K0/n)((rho/rho0)^n - 1), for elastic tests.

    ``strength`` may give shear_modulus, yield_stress, melt_energy.
    """
    name = name or f"murnaghan(K0={K0:g}, n={n:g})"
    return Material(name=name, eos="murnaghan", rho0=rho0, eos_params={"K0": K0, "n": n},
                    sources={k: "verification material" for k in ("K0", "n", "rho0")}, **strength)


# ---------------------------------------------------------------------------
# description
# ---------------------------------------------------------------------------


def preset_for(matrix_name):
    """Name of the porous preset of a library matrix material (None if it has none)."""
    return _PRESET_OF_MATRIX.get(get(matrix_name).name)


def porous(matrix, alpha_0, crush=None, evolution="alpha_rho", c_e=None, name=None, preset=None):
    """A porous variant of ``matrix`` (a Material or library name) at distention alpha_0.

    crush: an impactflow.porosity.CrushCurve; None takes the porous preset
    ``preset`` (default: the preset of this matrix; POROUS_PRESETS in
    impactflow.porosity: porous_aluminium, pumice/porous_basalt, porous_ice)
    with its crush curve rescaled to alpha_0 by its rule, its c_e and its
    source.  alpha_0 = 1 returns the matrix itself (the non-porous model,
    physics.md section 6).  Raises MaterialError naming the key.
    """
    from . import porosity as po
    base = resolve(matrix)
    if base.porosity is not None:
        base = dataclasses.replace(base, porosity=None)
    try:
        a0 = float(alpha_0)
    except (TypeError, ValueError):
        raise MaterialError(f"material {base.name!r}: alpha_0 must be a number (got {alpha_0!r})") from None
    if not (math.isfinite(a0) and a0 >= 1.0):
        raise MaterialError(f"material {base.name!r}: alpha_0 must be >= 1 (got {alpha_0!r})")
    if a0 == 1.0:
        return base
    if crush is None:
        preset = preset or _PRESET_OF_MATRIX.get(base.name)
        if preset is None:
            raise MaterialError(f"material {base.name!r}: no crush curve given and no porous preset for "
                                f"this matrix (presets exist for: {', '.join(sorted(_PRESET_OF_MATRIX))})")
        poro = po.preset_porosity(preset)
        if c_e is not None:
            poro = dataclasses.replace(poro, c_e=float(c_e))
        poro = dataclasses.replace(poro, evolution=evolution).with_alpha_0(a0)
    else:
        poro = po.Porosity(crush=dataclasses.replace(crush, alpha_0=a0), evolution=evolution,
                           c_e=float(c_e or 0.0), source="user crush curve")
    return dataclasses.replace(base, porosity=poro, name=name or f"{base.name}(alpha_0={a0:g})")


_PRESET_OF_MATRIX = {"aluminium": "porous_aluminium", "basalt": "porous_basalt", "ice": "porous_ice"}


def _ensure_porous_presets():
    """Register the porous presets (lazily: impactflow.porosity imports impactflow.eos,
    which imports this module)."""
    if "porous_aluminium" in _LIBRARY:
        return
    from . import porosity as po
    for pname, pre in po.POROUS_PRESETS.items():
        _register(dataclasses.replace(_LIBRARY[pre["matrix"]], name=pname, porosity=po.preset_porosity(pname)))


def describe(material):
    """A human-readable table of every parameter with unit and source."""
    m = resolve(material)
    rows = [("rho0", m.rho0)]
    rows += [(k, m.eos_params[k]) for k in EOS_PARAM_KEYS[m.eos]]
    rows += [(k, getattr(m, k)) for k in _OPTIONAL_FIELDS]
    lines = [f"material {m.name!r}  eos: {m.eos}"
             + (f"  ({m.sources['eos']})" if "eos" in m.sources else ""),
             f"  strength: {'yes' if m.has_strength else 'no'}   "
             f"fracture: {'yes' if m.has_fracture else 'no'}   "
             f"porosity: {'alpha_0 = %g, %s crush curve, %s' % (m.alpha_0, m.porosity.crush.kind, m.porosity.evolution) if m.has_porosity else 'no'}",
             f"  {'parameter':<14} {'value':>12}  {'unit':<7} source"]
    for key, value in rows:
        shown = "-" if value is None else f"{value:.6g}"
        src = m.sources.get(key, "") if value is not None else "(absent)"
        lines.append(f"  {key:<14} {shown:>12}  {UNITS[key]:<7} {src}")
    return "\n".join(lines)
