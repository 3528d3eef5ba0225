"""The resource guard (issue 18, item 7): each job's particle count and memory are estimated from its
scene before compute; above the limit (resolution.max_memory_gb, or half of the machine's memory shared
by the jobs running at once) `impactflow run` and every job of a sweep are refused with the estimate
and exit code 2, before anything is written."""
import copy
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from impactflow.campaign import execute, job_id, load_campaign
from impactflow.cli import main
from impactflow.scene import SceneError, load_scene
from impactflow.scene import load as scene_load
from tests.test_campaign import SCENE, write

ROOT = Path(__file__).resolve().parent.parent
QS = ROOT / "campaigns" / "quickstart_scene.toml"


def _machine(monkeypatch, gb):
    monkeypatch.setattr(scene_load, "machine_memory", lambda: (gb * 1e9, "physical memory"))


@pytest.mark.parametrize("over", [
    ["resolution.projectile_cppr=4"],                                                  # 3-D graded
    ["resolution.projectile_cppr=0", "resolution.spacing=0.5", "resolution.projectile_spacing=0.1"],  # 3-D uniform
    ["run.dimension=2", "projectile.impact_point=[0.0]", "resolution.projectile_cppr=6"],          # 2-D graded
    ["run.dimension=2", "projectile.impact_point=[0.0]", "resolution.projectile_cppr=0", "resolution.spacing=0.05"],
])
def test_particle_estimate_is_close_to_the_built_scene(over):
    from impactflow.scene.setup import PROJECTILE, TARGET, build
    scene = load_scene(QS, over)
    n_t, n_p = scene_load.particle_estimate(scene)
    p = build(scene).particles
    built_t, built_p = int(np.sum(p.mat == TARGET)), int(np.sum(p.mat == PROJECTILE))
    print(over, f"target {n_t:.0f} estimated / {built_t} built, projectile {n_p:.0f} / {built_p}")
    assert n_t == pytest.approx(built_t, rel=0.15)
    assert n_p == pytest.approx(built_p, rel=0.35, abs=8)


def test_bytes_per_particle_cover_the_engines_arrays():
    # the tally (before its temporaries factor) covers every per-particle array a stepped Simulation holds
    from impactflow.engine.simulation import Simulation
    from impactflow.scene.setup import build
    for over in (["target.alpha0=1.5", "resolution.projectile_cppr=0", "resolution.spacing=0.4",
                  "resolution.projectile_spacing=0.1"],
                 ["run.dimension=2", "projectile.impact_point=[0.0]", "target.alpha0=1.5"]):
        scene = load_scene(QS, over)
        st = build(scene)
        sim = Simulation(st.particles, st.materials, st.physics, damping=st.damping, h_cap=st.h_cap)
        sim.step()
        n = sim.p.n
        arrays = {id(a): a for obj in (sim, sim.p, sim.half, sim.neighbours) for a in vars(obj).values()
                  if isinstance(a, np.ndarray) and a.size >= n}
        arrays.update({id(a): a for a in sim.rates.values() if isinstance(a, np.ndarray)})
        held = sum(a.nbytes for a in arrays.values()) / n
        tally = scene_load.bytes_per_particle(scene, n) / scene_load.TEMPORARIES_FACTOR
        print(over, f"{n} particles: arrays {held:.0f} B per particle, tally {tally:.0f} B")
        assert 0.8 * tally <= held <= tally


def test_run_is_refused_over_its_memory_limit_before_compute(tmp_path, monkeypatch):
    out = tmp_path / "run"
    r = CliRunner().invoke(main, ["run", str(QS), "--output", str(out), "--set", "resolution.max_memory_gb=0.1"])
    assert r.exit_code == 2 and "Traceback" not in r.output
    msg = r.output.strip()
    assert len(msg.splitlines()) == 1 and msg.startswith(f"impactflow: error: {QS}: would need about 0.")
    assert "particles x" in msg and "more than 0.1 GB (resolution.max_memory_gb = 0.1)" in msg
    assert not out.exists()
    # the default limit: half of the machine's memory
    _machine(monkeypatch, 0.5)
    r = CliRunner().invoke(main, ["run", str(QS), "--output", str(out)])
    assert r.exit_code == 2 and "more than 0.25 GB (half of this machine's 0.5 GB physical memory)" in r.output
    assert not out.exists()
    with pytest.raises(SceneError, match="would need about"):
        scene_load.check_memory(load_scene(QS), "qs")


def test_an_astronomical_spacing_is_refused_before_compute(tmp_path):
    # the quickstart scene resolves its projectile (projectile_cppr = 2): a spacing there is ignored, and
    # one that could never run is refused instead of running the job at the graded resolution
    out = tmp_path / "qs"
    for extra in ([], ["--set", "resolution.projectile_cppr=0"]):
        r = CliRunner().invoke(main, ["run", str(QS), "--output", str(out), "--set", "resolution.spacing=1e-4", *extra])
        assert r.exit_code == 2 and "Traceback" not in r.output, r.output
        assert "resolution.spacing = 0.0001 m would need about 4.52e+14 target particles" in r.output
        assert ("ignored here: resolution.projectile_cppr = 2 sets the spacing" in r.output) == (not extra)
        assert not out.exists()
    # a feasible spacing beside projectile_cppr is accepted as before (the graded set-up wins)
    assert load_scene(QS, ["resolution.spacing=0.5"])["resolution"]["projectile_cppr"] == 2.0
    # raising max_particles leaves the memory guard: 4.5e14 particles are not refused as a count any more
    with pytest.raises(SceneError, match=r"would need about .* GB \(4.52e\+14 particles"):
        scene_load.check_memory(load_scene(QS, ["resolution.projectile_cppr=0", "resolution.spacing=1e-4",
                                                "resolution.max_particles=1000000000000000",
                                                "run.symmetry=none"]), "qs")  # mirror_y: half of them


def test_sweep_refuses_every_job_over_the_limit_before_any_starts(tmp_path, monkeypatch):
    path = write(tmp_path, "[sweep]\n[sweep.zip]\nalpha0 = [1.0, 1.5, 2.0]\nmax_memory_gb = [10.0, 0.01, 0.02]\n")
    out = tmp_path / "camp"
    started = []
    monkeypatch.setattr(execute, "_warm_up", lambda camp, echo: started.append("warm-up"))
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out)])
    assert r.exit_code == 2, r.output
    msg = r.output.strip()
    assert "2 of 3 job(s) to run would need more memory than allowed; nothing was started" in msg
    assert "alpha0=1.5, max_memory_gb=0.01) would need about 0.3" in msg and "(resolution.max_memory_gb = 0.01)" in msg
    assert not out.exists() and not started  # no folder, no lock file, no warm-up
    # dry run: the same estimate, and the warning
    r = CliRunner().invoke(main, ["sweep", str(path), "--output", str(out), "--dry-run"])
    assert r.exit_code == 0 and "# memory: the largest job" in r.output
    assert "2 job(s) over it: the sweep would refuse to start" in r.output
    assert not out.exists()


def test_a_local_sweeps_default_limit_is_shared_by_its_workers(tmp_path, monkeypatch):
    _machine(monkeypatch, 2.0)
    camp = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0, 1.5, 2.0]\n[execution]\nworkers = 2\n"))
    (_, est, limit, source), *_ = execute.job_memory(camp)
    assert limit == pytest.approx(0.5e9) and source == "half of this machine's 2 GB physical memory, shared by 2 jobs running at once"
    assert execute.job_memory(camp, workers=1)[0][2] == pytest.approx(1e9)
    # one job to run: no sharing
    assert execute.job_memory(camp, workers=4, jobs=camp.jobs[:1])[0][2] == pytest.approx(1e9)
    # an existing scheduler: its workers' machines are unknown, this machine's half, undivided
    assert execute.job_memory(camp, scheduler="tcp://127.0.0.1:1")[0][2] == pytest.approx(1e9)
    # a [cluster] table: the batch job's memory divided among its processes
    c2 = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0]\n[cluster]\nkind = 'slurm'\nmemory = '3GB'\n"
                             "processes = 3\ncores = 3\n", name="c2.toml"))
    (_, _, limit, source), = execute.job_memory(c2)
    assert limit == pytest.approx(0.5e9) and "[cluster] memory = '3GB' batch job, shared by 3 jobs" in source
    # 0.3 GB of process baseline alone is more than a quarter of a 1 GB machine: refused, nothing written
    _machine(monkeypatch, 1.0)
    with pytest.raises(Exception, match="3 of 3 job.*more than 0.25 GB .*shared by 2 jobs running at once"):
        execute.sweep(camp, echo=lambda *a: None)
    assert not camp.output.exists()


def test_max_memory_gb_changes_no_job_id_nor_campaign_identity(tmp_path):
    # job ids and the campaign identity of these campaigns as the code gave them before the key existed
    camp = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0, 1.5]\n"))
    # (legacy_id, legacy_identity: before run.end_time left them on 2026-12-24; a sweep relabels such a store)
    assert [j.legacy_id for j in camp.jobs] == ["3eccace0f37f", "531c7e1ceb57"]
    assert camp.legacy_identity == "4cbd47f11eb74a2d"
    assert [j.id for j in camp.jobs] == ["8e144887d699", "ac4abcd61c89"] and camp.identity == "b69657c76c42429a"
    # the 3-D quickstart: since run.symmetry (issue 31) it resolves to the half domain mirrored in y = 0 (run.symmetry
    # = 'mirror_y', a new physics and lattice, so new ids; until then its ids were 4fe8d36b128d, 26ce6d6bdc5e, 55e5dcbc9d3c,
    # 23319f6aa630, 58205b256d2a, f58612b718c2, identity 05ac0dba5d649be9)
    qs = load_campaign(ROOT / "campaigns" / "quickstart_3d.toml")
    assert [j.legacy_id for j in qs.jobs] == ["beccadea27c1", "55a830947905", "0f6e0c2d4c28", "95a16c0e7243",
                                              "56289786816b", "542397d4c56c"] and qs.legacy_identity == "8298834b1063e310"
    assert [j.id for j in qs.jobs] == ["040400505c7f", "98f93f32b1d7", "14791a93d121", "d56b5ffdae7c",
                                       "e7882655a69d", "2579e801db88"] and qs.identity == "1dcb69d9c453d7fe"
    assert "max_memory_gb" not in camp.jobs[0].scene["resolution"]  # unset: not in the resolved scene
    # set in the campaign file: the same jobs, the same folder
    raised = load_campaign(write(tmp_path, "[sweep]\nalpha0 = [1.0, 1.5]\n",
                                 scene=SCENE.replace("spacing = 0.1", "spacing = 0.1\nmax_memory_gb = 64.0"), name="r.toml"))
    assert [j.id for j in raised.jobs] == [j.id for j in camp.jobs] and raised.identity == camp.identity
    assert raised.jobs[0].scene["resolution"]["max_memory_gb"] == 64.0
    scene = copy.deepcopy(camp.jobs[0].scene)
    scene["resolution"]["max_memory_gb"] = 1.0
    assert job_id(scene) == camp.jobs[0].id
    with pytest.raises(SceneError, match="resolution.max_memory_gb = -1.0 must be > 0"):
        load_scene(QS, ["resolution.max_memory_gb=-1"])
    assert math.isfinite(scene_load.machine_memory()[0])
