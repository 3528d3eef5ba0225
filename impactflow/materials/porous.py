"""Porous variants of library materials: a matrix plus a crush curve at alpha_0."""
from __future__ import annotations

import dataclasses
import math

from ..physics import porosity as po
from .library import get, resolve
from .material import MaterialError
from .porous_presets import preset_porosity


def porous_matrices():
    """Comma-separated names of the library matrices that have a porous preset."""
    return ", ".join(sorted(_PRESET_OF_MATRIX))


def preset_for(matrix_name):
    """Name of the porous preset of a library matrix material (None if it has none)."""
    return _PRESET_OF_MATRIX.get(get(matrix_name).name)


def porous(matrix, alpha_0, crush=None, evolution="alpha_rho", c_e=None, name=None, preset=None):
    """A porous variant of ``matrix`` (a Material or library name) at distention alpha_0.

    crush: an impactflow.physics.porosity.CrushCurve; None takes the porous preset
    ``preset`` (default: the preset of this matrix; POROUS_PRESETS in
    impactflow.physics.porosity: porous_aluminium, pumice/porous_basalt, porous_ice)
    with its crush curve rescaled to alpha_0 by its rule, its c_e and its
    source.  alpha_0 = 1 returns the matrix itself (the non-porous model,
    docs/physics.md section 6).  Raises MaterialError naming the key.
    """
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
        poro = preset_porosity(preset)
        if c_e is not None:
            poro = dataclasses.replace(poro, c_e=float(c_e))
        poro = dataclasses.replace(poro, evolution=evolution).with_alpha_0(a0)
    else:
        poro = po.Porosity(crush=dataclasses.replace(crush, alpha_0=a0), evolution=evolution,
                           c_e=float(c_e or 0.0), source="user crush curve")
    return dataclasses.replace(base, porosity=poro, name=name or f"{base.name}(alpha_0={a0:g})")


_PRESET_OF_MATRIX = {"aluminium": "porous_aluminium", "basalt": "porous_basalt", "basalt_rubble": "porous_basalt",
                     "ice": "porous_ice"}
