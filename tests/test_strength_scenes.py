"""Scene keys of the target's yield model (target.strength_model and the Collins parameters)."""
import pytest
from click.testing import CliRunner

from impactflow.campaign import job_id
from impactflow.cli import main
from impactflow.scene import SceneError, load_scene
from impactflow.scene.setup import scene_materials
from tests.test_scenes import tiny


@pytest.mark.parametrize("over, words", [
    ({"target__strength_model": "collins", "target__friction": -0.1}, ["target.friction", ">= 0"]),
    ({"target__strength_model": "collins", "target__strength_limit": 1.0e7}, ["target.strength_limit",
                                                                              "intact_cohesion"]),
    ({"target__strength_model": "collins", "target__cohesion": 5.0e9}, ["target.cohesion", "strength_limit"]),
    ({"target__cohesion": 1.0e5}, ["target.cohesion", "strength_model = 'collins'"]),
    ({"target__strength_model": "tresca"}, ["target.strength_model", "von_mises, collins"]),
    ({"target__strength": False, "target__strength_model": "collins"}, ["target.strength_model", "strength = false"]),
    ({"target__material": "water", "target__strength_model": "collins"}, ["target.strength_model",
                                                                          "target.intact_cohesion"]),
])
def test_bad_strength_keys_are_refused_naming_the_key(over, words):
    with pytest.raises(SceneError) as exc:
        load_scene(tiny(**over), where="tiny.toml")
    msg = str(exc.value)
    assert msg.startswith("tiny.toml")
    for w in words:
        assert w in msg, msg


def test_cli_bad_friction_exits_2_before_compute(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('[target]\nmaterial = "basalt"\nradius = 1.0\nstrength_model = "collins"\nfriction = -1.0\n'
                     '[projectile]\nradius = 0.1\n')
    r = CliRunner().invoke(main, ["run", str(scene), "--output", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    assert "target.friction" in r.output and not (tmp_path / "out").exists()


def test_collins_overrides_reach_the_material():
    s = load_scene(tiny(target__strength_model="collins", target__cohesion=1.0e5, target__friction=0.8))
    target, _ = scene_materials(s)
    assert target.strength_model == "collins" and target.has_strength
    assert (target.cohesion, target.friction) == (1.0e5, 0.8)
    assert (target.intact_cohesion, target.intact_friction) == (2.0e7, 1.4)  # basalt's intact branch
    # a granular material stays granular: the damaged values set the intact ones too
    s = load_scene(tiny(target__material="basalt_rubble", target__cohesion=1.0e5))
    target, _ = scene_materials(s)
    assert target.cohesion == target.intact_cohesion == 1.0e5
    # porous variants keep the model
    s = load_scene(tiny(target__strength_model="collins", target__alpha0=1.5))
    target, _ = scene_materials(s)
    assert target.strength_model == "collins" and target.has_porosity


def test_unset_strength_keys_leave_job_ids_unchanged():
    """Keys added after stores existed are hashed only when set: the quickstart's job ids are those
    its store had (now quickstart_3d.toml) before target.strength_model and the Collins keys existed (commit c69d072)."""
    from pathlib import Path

    from impactflow.campaign import load_campaign
    camp = load_campaign(Path(__file__).resolve().parents[1] / "campaigns" / "quickstart_3d.toml")
    ids = {j.legacy_id for j in camp.jobs}  # the ids before run.end_time left them (2026-12-24)
    # since run.symmetry (issue 31) the 3-D quickstart resolves to the half domain mirrored in y = 0: new physics, new
    # ids (before: 54b50a267d85, df5b0283f79e, 20013b9eabe9, d05f6a969518, 05a121bd401c, 6792c1145d08)
    assert ids == {"beccadea27c1", "55a830947905", "0f6e0c2d4c28", "95a16c0e7243", "56289786816b", "542397d4c56c"}
    base = load_scene(tiny())
    assert job_id(base) != job_id(load_scene(tiny(target__strength_model="collins")))
