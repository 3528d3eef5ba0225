"""Shared pieces of the test modules: a tiny 2-D impact scene and a loader for the analysis scripts."""
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: a tiny 2-D impact (aluminium into basalt at 2 km/s, 60 degrees, spacing 0.1 m, four outputs to 0.1 ms): a few
#: seconds a run, strength and fracture on
TINY_2D = """
[target]
shape = "half-sphere"
radius = 1.0
material = "basalt"
[projectile]
material = "aluminium"
radius = 0.1
velocity = 2000.0
angle = 60.0
impact_point = [0.0]
[resolution]
spacing = 0.1
[run]
dimension = 2
end_time = 1.0e-4
output_every = 2.5e-5
escape_velocity = 5.0
"""


def load_analysis(name):
    """The module analysis/NAME.py (the analysis folder is scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "analysis" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
