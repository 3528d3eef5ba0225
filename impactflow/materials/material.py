"""The Material record: a frozen, validated SI parameter set with a source per number.

Invalid materials cannot be built.  The library holds published Tillotson sets with strength and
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

from ..physics.registry import EOS_MODELS, STRENGTH_MODELS


class MaterialError(ValueError):
    """An invalid material parameter or an unknown material/key name."""


#: required eos_params keys per EOS (rho0 is a top-level field for every EOS)
EOS_PARAM_KEYS = {name: model.requires for name, model in EOS_MODELS.items()}

UNITS = {
    "rho0": "kg/m^3", "A": "Pa", "B": "Pa", "a": "-", "b": "-", "alpha": "-", "beta": "-",
    "E0": "J/kg", "E_iv": "J/kg", "E_cv": "J/kg", "gamma": "-", "K0": "Pa", "n": "-",
    "shear_modulus": "Pa", "yield_stress": "Pa", "melt_energy": "J/kg",
    "weibull_k": "m^-3", "weibull_m": "-",
    "intact_cohesion": "Pa", "intact_friction": "-", "strength_limit": "Pa", "cohesion": "Pa", "friction": "-",
}

#: the parameters of the Collins et al. (2004) pressure-dependent strength (impactflow.physics.strength.collins)
COLLINS_FIELDS = ("intact_cohesion", "intact_friction", "strength_limit", "cohesion", "friction")
_OPTIONAL_FIELDS = ("shear_modulus", "yield_stress", "melt_energy", "weibull_k", "weibull_m") + COLLINS_FIELDS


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
    # Collins et al. 2004 strength (used when strength_model = "collins"): Y_0, mu_i, Y_M, Y_d0, mu_d
    intact_cohesion: Optional[float] = None   # Pa, Y_0: intact strength at zero pressure
    intact_friction: Optional[float] = None   # -, mu_i: intact friction coefficient
    strength_limit: Optional[float] = None    # Pa, Y_M: limiting strength at high pressure
    cohesion: Optional[float] = None          # Pa, Y_d0: damaged cohesion
    friction: Optional[float] = None          # -, mu_d: damaged friction coefficient
    strength_model: str = "von_mises"         # a name of impactflow.physics.registry.STRENGTH_MODELS
    sources: Mapping[str, str] = field(default_factory=dict)
    porosity: Optional[object] = None  # impactflow.physics.porosity.Porosity, None = non-porous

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
                     tuple(getattr(self, f) for f in _OPTIONAL_FIELDS), self.strength_model, self.porosity))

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
        self._validate_collins(G)
        if (self.weibull_k is None) != (self.weibull_m is None):
            missing = "weibull_m" if self.weibull_m is None else "weibull_k"
            raise self._err(f"weibull_k and weibull_m must be given together ({missing} is missing)")
        if self.weibull_k is not None:
            self._number("weibull_k", self.weibull_k)
            self._number("weibull_m", self.weibull_m)
        if self.porosity is not None:
            from ..physics.porosity import Porosity, PorosityError
            if not isinstance(self.porosity, Porosity):
                raise self._err(f"porosity must be an impactflow.physics.porosity.Porosity "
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

    def _validate_collins(self, G):
        """The Collins parameters: each >= 0 when given; all of them, a positive shear modulus,
        Y_M > Y_0 and Y_d0 <= Y_M when strength_model = 'collins'."""
        if self.strength_model not in STRENGTH_MODELS or self.strength_model == "none":
            allowed = [k for k in STRENGTH_MODELS if k != "none"]
            raise self._err(f"strength_model must be one of {', '.join(allowed)} (got {self.strength_model!r})"
                            f"{_suggest(str(self.strength_model), allowed)}")
        vals = {}
        for key in COLLINS_FIELDS:
            v = getattr(self, key)
            if v is not None:
                vals[key] = self._number(key, v, allow_zero=True)
        if self.strength_model != "collins":
            return
        missing = [k for k in COLLINS_FIELDS if k not in vals]
        if missing:
            raise self._err(f"strength_model 'collins' needs {', '.join(missing)} (Pa or -)")
        if not (G is not None and G > 0.0):
            raise self._err(f"strength_model 'collins' needs a positive shear_modulus (got {G!r})")
        if vals["strength_limit"] <= vals["intact_cohesion"]:
            raise self._err(f"strength_limit (Y_M = {vals['strength_limit']!r} Pa) must exceed intact_cohesion "
                            f"(Y_0 = {vals['intact_cohesion']!r} Pa)")
        if vals["cohesion"] > vals["strength_limit"]:
            raise self._err(f"cohesion (Y_d0 = {vals['cohesion']!r} Pa) must not exceed strength_limit "
                            f"(Y_M = {vals['strength_limit']!r} Pa)")

    @staticmethod
    def _field_names():
        return tuple(f.name for f in dataclasses.fields(Material))

    # -- derived ------------------------------------------------------------

    @property
    def has_strength(self):
        """True when shear_modulus and yield_stress are both given and > 0 (von Mises), or with
        strength_model 'collins' when shear_modulus and strength_limit are > 0."""
        if self.strength_model == "collins":
            return (self.shear_modulus is not None and self.shear_modulus > 0.0
                    and self.strength_limit is not None and self.strength_limit > 0.0)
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

    def strengthless(self, **kw):
        """A copy without strength or fracture (shear modulus, yield, melt softening, flaws and the Collins
        parameters removed: a fluid of the same EOS), named '<name> (strengthless)'; kw: further overrides
        (`with_overrides`)."""
        kw = dict(shear_modulus=None, yield_stress=None, melt_energy=None, weibull_k=None, weibull_m=None,
                  strength_model="von_mises", **{k: None for k in COLLINS_FIELDS}, **kw)
        return self.with_overrides(name=kw.pop("name", f"{self.name} (strengthless)"), **kw)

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
