"""analysis/integrator_error.py: its particle sum of m dt^2/2 a_n.(a_n - a_{n-1}) is the step's own energy error,
checked against the energy change a run reports over the same window (a tiny 2-D impact, strength and fracture
on), and it leaves the run it reads untouched."""
import hashlib
import importlib.util
import re
from pathlib import Path

from impactflow.run import run_scene
from impactflow.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
TINY = """
[target]
shape = "half-sphere"
radius = 1.0
material = "basalt"
[projectile]
material = "aluminium"
radius = 0.1
velocity = 2000.0
angle = 90.0
impact_point = [0.0]
[resolution]
spacing = 0.1
[run]
dimension = 2
end_time = 5.0e-5
output_every = 2.5e-5
escape_velocity = 5.0
"""


def _module():
    spec = importlib.util.spec_from_file_location("integrator_error", ROOT / "analysis" / "integrator_error.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_predicted_error_is_the_runs_energy_change(tmp_path, capsys):
    scene_file = tmp_path / "tiny.toml"
    scene_file.write_text(TINY)
    run = tmp_path / "run"
    run_scene(load_scene(scene_file), run)
    before = hashlib.sha256((run / "restart.npz").read_bytes()).hexdigest()
    _module().main([str(run), "--until", "1.5e-4", "--work", str(tmp_path / "work" / "run"), "--top", "3"])
    out = capsys.readouterr().out
    print(out)
    change, predicted = map(float, re.search(r"energy change of the run (\S+) J; the integrator's sum of err_i (\S+) J",
                                            out).groups())
    assert abs(change) > 0.0
    # step by step the two agree to round-off (measured: 2.642e4 J both over the first 115 steps)
    assert abs(predicted - change) <= 1e-3 * abs(change), (predicted, change)
    assert hashlib.sha256((run / "restart.npz").read_bytes()).hexdigest() == before
