"""Materials: data (the library's parameter sets with their sources) and their composition.

* :mod:`.material`: the validated :class:`Material` record and its units;
* :mod:`.library`: the published sets (basalt, granite, iron, ...), lookup by name;
* :mod:`.porous_presets`, :mod:`.porous`: porous variants (matrix + crush curve);
* :mod:`.verification`: analytic materials (ideal gas, Murnaghan).

This layer sits above ``impactflow.physics``: the physics kernels take packed
rows and never look up a material by name.
"""
from .library import describe, get, names, resolve
from .material import COLLINS_FIELDS, EOS_PARAM_KEYS, UNITS, Material, MaterialError
from .porous import porous, porous_matrices, preset_for
from .porous_presets import POROUS_PRESETS, preset_porosity
from .verification import ideal_gas, murnaghan

__all__ = [
    "Material", "MaterialError", "EOS_PARAM_KEYS", "UNITS", "COLLINS_FIELDS",
    "get", "names", "resolve", "describe", "ideal_gas", "murnaghan",
    "porous", "porous_matrices", "preset_for", "POROUS_PRESETS", "preset_porosity",
]
