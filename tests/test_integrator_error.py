"""analysis/integrator_error.py: its particle sum of m dt^2/2 a_n.(a_n - a_{n-1}) is the step's own energy error,
checked against the energy change a run reports over the same window (a tiny 2-D impact, strength and fracture
on), and it leaves the run it reads untouched."""
import hashlib
import re

from impactflow.run import run_scene
from impactflow.scene import load_scene

from .helpers import TINY_2D, load_analysis

#: the helper's tiny 2-D impact, vertical, two outputs to 50 microseconds (the script then continues it to 150)
OVERRIDES = ["projectile.angle=90.0", "run.end_time=5.0e-5"]


def test_predicted_error_is_the_runs_energy_change(tmp_path, capsys):
    scene_file = tmp_path / "tiny.toml"
    scene_file.write_text(TINY_2D)
    run = tmp_path / "run"
    run_scene(load_scene(scene_file, OVERRIDES), run)
    before = hashlib.sha256((run / "restart.npz").read_bytes()).hexdigest()
    load_analysis("integrator_error").main([str(run), "--until", "1.5e-4", "--work", str(tmp_path / "work" / "run"), "--top", "3"])
    out = capsys.readouterr().out
    print(out)
    change, predicted = map(float, re.search(r"energy change of the run (\S+) J; the integrator's sum of err_i (\S+) J",
                                            out).groups())
    assert abs(change) > 0.0
    # step by step the two agree to round-off (measured: 2.642e4 J both over the first 115 steps)
    assert abs(predicted - change) <= 1e-3 * abs(change), (predicted, change)
    assert hashlib.sha256((run / "restart.npz").read_bytes()).hexdigest() == before
