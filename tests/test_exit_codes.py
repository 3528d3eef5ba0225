"""Honest exit codes of `impactflow sweep`: 1 when jobs failed, 0 when all are done."""
from click.testing import CliRunner

from impactflow.cli import main
from tests.test_campaign import SCENE, write


def test_sweep_exits_1_when_a_job_failed_and_0_when_all_are_done(tmp_path):
    # run.max_steps = 1 stops the job at its second step: a failed job, not bad input
    bad = write(tmp_path, "[sweep]\nalpha0 = [1.0]\n[execution]\nworkers = 1\n",
                scene=SCENE + "max_steps = 1\n")
    r = CliRunner().invoke(main, ["sweep", str(bad), "--output", str(tmp_path / "bad")])
    assert r.exit_code == 1, r.output
    assert "failed=1" in r.output
    good = write(tmp_path, "[sweep]\nalpha0 = [1.0]\n[execution]\nworkers = 1\n", name="g.toml")
    r = CliRunner().invoke(main, ["sweep", str(good), "--output", str(tmp_path / "good")])
    assert r.exit_code == 0, r.output
    assert "failed=0" in r.output
