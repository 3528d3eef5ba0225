"""Misuse (issue 18, item 8): malformed scene and campaign files thrown at the loaders.

Property: whatever the file holds (random tables, keys, values and types; a valid file truncated or
with bytes flipped; binary and non-UTF-8 bytes), `load_scene` and `load_campaign` either return a
valid object or raise SceneError / CampaignError whose message names the file, and they write
nothing (no partial output folder).  Hypothesis generates the files; a fixed seed and a bounded
number of examples keep the run to seconds.
"""
import datetime
import json
import math
import tempfile
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from impactflow.campaign import CampaignError, load_campaign
from impactflow.scene import SCHEMA, SceneError, load_scene
from impactflow.scene.load import OMITTED_WHEN_UNSET

ROOT = Path(__file__).resolve().parent.parent
SCENE_TEXT = (ROOT / "campaigns" / "quickstart_scene.toml").read_text()
CAMPAIGN_TEXT = (ROOT / "campaigns" / "smoke.toml").read_text()
SCENE = tomllib.loads(SCENE_TEXT)
CAMPAIGN = tomllib.loads(CAMPAIGN_TEXT)


def _variant(doc, **tables):
    out = json.loads(json.dumps(doc))
    for t, keys in tables.items():
        out.setdefault(t, {}).update(keys)
    return out


#: valid scenes the mutations start from: graded 3-D (the quickstart), uniform 3-D, 2-D box, porous RZ
SCENES = [SCENE,
          _variant(SCENE, resolution={"projectile_cppr": 0.0, "spacing": 0.6, "projectile_spacing": 0.1}),
          _variant(SCENE, target={"shape": "box", "size": [8.0, 4.0]}, projectile={"impact_point": [0.0]},
                   run={"dimension": 2}),
          _variant(SCENE, target={"alpha0": 1.5, "crush_curve": "quadratic"}, projectile={"impact_point": [0.0]},
                   run={"dimension": "rz"})]

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
                database=None)


# ---------------------------------------------------------------- a small TOML writer

def _key(k):
    k = str(k)
    return k if k and all(c.isalnum() or c in "-_" for c in k) and k.isascii() else _value(k)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, (int, datetime.date, datetime.time)):
        return v.isoformat() if not isinstance(v, int) else str(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")  # DEL is no TOML string char
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(doc):
    """TOML text of a dict: scalars first, then one [table] per dict value (deeper dicts as [a.b])."""
    lines, tables = [], []
    for k, v in doc.items():
        (tables if isinstance(v, dict) else lines).append((k, v))
    out = [f"{_key(k)} = {_value(v)}" for k, v in lines]

    def table(prefix, body):
        out.append(f"[{prefix}]")
        subs = []
        for k, v in body.items():
            if isinstance(v, dict) and v:
                subs.append((k, v))
            else:
                out.append(f"{_key(k)} = {_value(v)}")
        for k, v in subs:
            table(f"{prefix}.{_key(k)}", v)

    for k, v in tables:
        table(_key(k), v)
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------- strategies

chars = st.characters(codec="utf-8")  # what a TOML string can hold (no lone surrogates)
names = st.text(chars, min_size=1, max_size=12)
floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from([0.0, -0.0, -1.0, 1e-300, 5e-324, 1e300, 1.0 + 1e-15, 0.5, 1.0, 2.0, 90.0]))
scalars = st.one_of(st.booleans(), st.integers(-2**63, 2**63 - 1), floats, st.text(chars, max_size=30),
                    st.sampled_from(["", "rz", "basalt", "iron", "box", "sphere", "cubic", "preset", "steep",
                                     "\x00", "../..", "/", "collins", "slurm", "pbs"]),
                    st.dates(), st.datetimes().map(lambda d: d.replace(microsecond=0)))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(names, inner, max_size=3)), max_leaves=8)
schema_keys = st.sampled_from([(t, k) for t, keys in SCHEMA.items() for k in keys])
resolution_keys = st.sampled_from([("resolution", k) for k in SCHEMA["resolution"]] + [
    ("run", "end_time"), ("run", "output_every"), ("target", "radius"), ("target", "size"), ("projectile", "mass"),
    ("projectile", "radius"), ("projectile", "impact_point")])
tables = st.sampled_from(list(SCHEMA) + ["targets", "sweep", "scene", "run.x", ""])
#: magnitudes that pass a key's type and sign checks and stress the arithmetic behind them
extreme = st.sampled_from([5e-324, 1e-300, 1e-100, 1e-12, 1e-6, 1.0 + 1e-12, 1.0000001, 1e6, 1e12, 1e100, 1e300,
                           1.7e308, 0.0, -1e-300, -1.0, math.inf, math.nan])
typed = {
    float: st.one_of(extreme, extreme.map(lambda x: -x), st.floats()),
    int: st.one_of(st.sampled_from([0, 1, 2, 3, -1, 10**6, 2**31, 2**62, 2**63 - 1]), st.integers(-2**63, 2**63 - 1)),
    bool: st.booleans(),
    str: st.one_of(st.sampled_from(["", "rz", "basalt", "iron", "aluminium", "box", "sphere", "half-sphere", "hcp",
                                    "preset", "steep", "quadratic", "collins", "von_mises", "free", "absorbing",
                                    "wendland_c2", "alpha_P", "/", ".", "\x00"]), st.text(chars, max_size=10)),
    list: st.lists(st.one_of(extreme, st.floats(-1e3, 1e3)), max_size=4),
}


@st.composite
def key_value(draw):
    """(table, key), value: mostly a value of the key's own type (it reaches the semantic checks)."""
    t, k = draw(st.one_of(schema_keys, resolution_keys, resolution_keys))  # resolution: the arithmetic
    kind = SCHEMA[t][k].kind
    v = draw(st.one_of(typed[kind], typed[kind], typed[kind], values))
    if kind is int and (t, k) == ("run", "dimension"):
        v = draw(st.one_of(st.sampled_from([2, 3, "rz"]), st.just(v)))
    return (t, k), v


def _set(doc, path, value):
    *parents, last = path
    d = doc
    for p in parents:
        if not isinstance(d.get(p), dict):
            d[p] = {}
        d = d[p]
    d[last] = value


from impactflow.campaign.spec import ALIASES, CLUSTER_KEYS, EXECUTION_KEYS  # noqa: E402


@st.composite
def sweep_axis(draw):
    """("sweep" [, "zip"], name), a list of values of the swept key's type: a plausible axis."""
    (t, k), _ = draw(key_value())
    name = draw(st.sampled_from([k, f"{t}.{k}", *ALIASES]))
    tk = ALIASES.get(name, (t, k))
    kind = SCHEMA[tk[0]][tk[1]].kind
    vals = draw(st.lists(st.one_of(typed[kind], typed[kind], values), min_size=0, max_size=3))
    where = draw(st.sampled_from([("sweep",), ("sweep",), ("sweep", "zip")]))
    return where + (name,), vals


@st.composite
def campaign_value(draw):
    """A path and a value of the right type for a campaign's own tables (or a scene key under [scene])."""
    which = draw(st.sampled_from(["scene", "scene", "sweep", "sweep", "execution", "cluster", "output"]))
    if which == "scene":
        (t, k), v = draw(key_value())
        return ("scene", t, k), v
    if which == "sweep":
        return draw(sweep_axis())
    if which == "execution":
        k = draw(st.sampled_from(list(EXECUTION_KEYS)))
        return ("execution", k), draw(typed[EXECUTION_KEYS[k]])
    if which == "cluster":
        k = draw(st.sampled_from(list(CLUSTER_KEYS)))
        kind = CLUSTER_KEYS[k]
        v = draw(st.lists(typed[str], max_size=2) if kind is list else typed[kind])
        return ("cluster", k), v
    return ("output",), draw(st.sampled_from(["out", "a/b", "../x", "/abs", ".", "", "a\x00b", "s.toml", "c"]))


@st.composite
def mutated(draw, base, paths, typed_value=None):
    """A valid document with a few keys set to random values, removed, or added at random places."""
    doc = json.loads(json.dumps(draw(st.sampled_from(base)) if isinstance(base, list) else base))
    # mostly values of the keys' own types (they pass the type checks and reach the semantic ones),
    # sometimes anything anywhere
    kinds = draw(st.sampled_from([["typed"], ["typed"], ["typed", "typed", "set", "delete", "add", "table"]]))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(kinds))
        if kind == "set":
            _set(doc, draw(paths), draw(values))
        elif kind == "typed":
            path, v = draw(key_value() if typed_value is None else typed_value)
            _set(doc, path, v)
        elif kind == "delete":
            path = draw(paths)
            d = doc
            for p in path[:-1]:
                d = d.get(p) if isinstance(d.get(p), dict) else {}
            d.pop(path[-1], None)
        elif kind == "add":  # an unknown key in a known table, or an unknown table
            parent = draw(st.one_of(paths.map(lambda p: p[:-1] or p), tables.map(lambda t: (t,))))
            _set(doc, parent + (draw(names),), draw(values))
        else:
            doc[draw(names)] = draw(values)
    return doc


scene_paths = schema_keys
campaign_paths = st.one_of(
    schema_keys.map(lambda tk: ("scene",) + tk),
    st.sampled_from([("scene",), ("sweep",), ("sweep", "zip"), ("execution",), ("cluster",), ("output",),
                     ("sweep", "alpha0"), ("sweep", "velocity"), ("sweep", "projectile_cppr"), ("sweep", "zip", "angle"),
                     ("sweep", "resolution"), ("sweep", "target.radius"), ("execution", "workers"),
                     ("execution", "max_tries"), ("execution", "scheduler"), ("cluster", "kind"),
                     ("cluster", "cores"), ("cluster", "memory"), ("cluster", "job_script_prologue")]),
    st.tuples(st.sampled_from(["sweep", "execution", "cluster"]), names))


def _corrupt(text):
    """A valid file's bytes truncated, with bytes replaced, or with non-UTF-8 bytes inserted."""
    raw = text.encode()
    return st.one_of(
        st.integers(0, len(raw)).map(lambda k: raw[:k]),
        st.tuples(st.integers(0, len(raw) - 1), st.binary(min_size=1, max_size=4)).map(
            lambda a: raw[:a[0]] + a[1] + raw[a[0] + len(a[1]):]),
        st.tuples(st.integers(0, len(raw)), st.sampled_from([b"\xff", b"\xe9", b"\xc3", b"\x00", b"\xef\xbb\xbf",
                                                           "é".encode("latin-1"), b"\x80\x80"])).map(
            lambda a: raw[:a[0]] + a[1] + raw[a[0]:]),
    )


def file_bytes(base_text, base_doc, paths, typed_value=None):
    valid_toml = mutated(base_doc, paths, typed_value).map(lambda d: to_toml(d).encode())
    return st.one_of(
        st.binary(max_size=300),                                          # anything at all
        _corrupt(base_text),                                              # a valid file, damaged
        valid_toml, valid_toml, valid_toml,                               # valid TOML, wrong content
        st.dictionaries(names, values, max_size=4).map(lambda d: to_toml(d).encode()),
    )


# ---------------------------------------------------------------- the property

def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*"))


def _throw(loader, error, data, name):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "s.toml").write_text(SCENE_TEXT)          # a campaign may name a scene file next to it
        (d / "bin.toml").write_bytes(b"\x00\xff\xfe binary")
        path = d / name
        path.write_bytes(data)
        before = _listing(d)
        try:
            obj = loader(path)
        except error as exc:
            msg = str(exc)
            assert str(path) in msg, f"the message does not name the file: {msg!r}"
            assert msg.strip() and "\n" not in msg.strip(), msg
            obj = None
        # any other exception type fails the test with its traceback (hypothesis prints the file)
        assert _listing(d) == before, "the loader wrote into the folder"
        return obj


@settings(max_examples=1000, **SETTINGS)
@seed(18)
@given(data=file_bytes(SCENE_TEXT, SCENES, scene_paths))
def test_malformed_scene_files_give_a_scene_error_or_a_scene(data):
    scene = _throw(load_scene, SceneError, data, "scene.toml")
    if scene is not None:
        assert set(scene) == set(SCHEMA) and scene["projectile"]["velocity"] > 0
        assert all(k in scene[t] for t, keys in SCHEMA.items() for k in keys if (t, k) not in OMITTED_WHEN_UNSET)


@settings(max_examples=700, **SETTINGS)
@seed(18)
@given(data=file_bytes(CAMPAIGN_TEXT, CAMPAIGN, campaign_paths, campaign_value()))
def test_malformed_campaign_files_give_a_campaign_error_or_a_campaign(data):
    camp = _throw(load_campaign, CampaignError, data, "c.toml")
    if camp is not None:
        assert camp.jobs and len({j.id for j in camp.jobs}) == len(camp.jobs)
        assert all(set(j.scene) == set(SCHEMA) for j in camp.jobs)


@pytest.mark.parametrize("data, words", [
    (b"\x00\xff\xfe\x80binary", ["not UTF-8 text", "byte 0xff at offset 1"]),
    (SCENE_TEXT.encode().replace(b"basalt", "bas\xe4lt".encode("latin-1")), ["not UTF-8 text", "byte 0xe4", "line 6"]),
    (SCENE_TEXT.encode()[:SCENE_TEXT.index("[target]") + 4], ["not valid TOML", "at end of document"]),
])
def test_binary_and_non_utf8_files_are_refused_naming_the_file(tmp_path, data, words):
    for loader, error, name in ((load_scene, SceneError, "s.toml"), (load_campaign, CampaignError, "c.toml")):
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(error) as exc:
            loader(path)
        assert str(exc.value).startswith(f"{path}: ")
        for w in words:
            assert w in str(exc.value), (w, str(exc.value))


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "s.toml"
    path.write_bytes(b"\xef\xbb\xbf" + SCENE_TEXT.encode())
    assert load_scene(path) == load_scene(ROOT / "campaigns" / "quickstart_scene.toml")


def test_an_unreadable_file_is_refused_naming_it(tmp_path, monkeypatch):
    path = tmp_path / "s.toml"
    path.write_text(SCENE_TEXT)

    def denied(self):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", denied)  # (chmod 0 does not stop root, who runs CI here)
    with pytest.raises(SceneError, match=f"^{path}: scene file cannot be read: Permission denied$"):
        load_scene(path)
    with pytest.raises(CampaignError, match=f"^{path}: campaign file cannot be read: Permission denied$"):
        load_campaign(path)


# ---------------------------------------------------------------- what the property found, pinned

@pytest.mark.parametrize("over, words", [
    (["resolution.projectile_cppr=1e300"], ["resolution.projectile_cppr", "inf particles"]),     # was OverflowError
    (["resolution.projectile_cppr=0", "resolution.spacing=5e-324"], ["resolution.spacing", "inf target particles"]),
    (["resolution.spacing=5e-324"], ["resolution.spacing", "ignored here"]),                  # was ZeroDivisionError
    (["resolution.spacing=3.7e257"], None),                                                   # was OverflowError: ignored
    (["resolution.coarse_spacing=1e-300"], ["resolution.coarse_spacing", "below the fine spacing"]),  # hung
    (["resolution.projectile_cppr=1e9", "resolution.grading_ratio=1.0000000001"],  # listed 2e10 shells first: hung
     ["resolution.projectile_cppr = 1e+09 would need about"]),
    (["resolution.projectile_cppr=1e6", "resolution.fine_radius=1", "resolution.grading_ratio=1.0000000001",
      "resolution.max_particles=9223372036854775807"], ["resolution.projectile_cppr", "inf particles"]),  # 2e7 shells
    (["target.radius=1e300"], ["resolution.projectile_cppr", "inf particles"]),               # was accepted (nan)
    (["target.shape='box'", "target.size=[nan, 1, 1]"], ["target.size", "expected list"]),     # was accepted
    (["projectile.impact_point=[nan, 0.0]"], ["projectile.impact_point"]),                     # was accepted
    (["projectile.impact_point=[true, 0.0]"], ["projectile.impact_point"]),
    (["run.output_every=1e-300", "run.end_time=1"], ["run.output_every", "outputs", "at most 100000"]),  # hung in run
    (["resolution.projectile_cppr=0", "resolution.spacing=0.5", "resolution.projectile_spacing=1e-300"],
     ["resolution.projectile_spacing", "projectile particles"]),                              # MemoryError in build
])
def test_extreme_numbers_give_a_scene_error_naming_the_key(over, words):
    import signal

    def hung(*a):
        raise AssertionError(f"load_scene hung on {over}")

    old = signal.signal(signal.SIGALRM, hung)
    signal.alarm(20)
    try:
        if words is None:
            load_scene(ROOT / "campaigns" / "quickstart_scene.toml", over)
            return
        with pytest.raises(SceneError) as exc:
            load_scene(ROOT / "campaigns" / "quickstart_scene.toml", over)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))


@pytest.mark.parametrize("edit, words", [
    (lambda t: "sweep = false\n" + t.replace("[sweep]\nalpha0 = [1.0, 1.5]\n", ""), ["'sweep' must be a table"]),
    (lambda t: 'cluster = "0"\n' + t, ["'cluster' must be a table"]),
    (lambda t: "execution = []\n" + t.replace("[execution]\nworkers = 2\nthreads_per_job = 1\n", ""),
     ["'execution' must be a table"]),
    (lambda t: t.replace("alpha0 = [1.0, 1.5]", "alpha0 = [1.0, 1.5]\nzip = []"), ["'sweep.zip' must be a table"]),
    (lambda t: t.replace("alpha0 = [1.0, 1.5]", "alpha0 = [2000-01-01, 2000-01-02]"), ["target.alpha0 = datetime.date"]),
    (lambda t: 'output = "a\\u0000b"\n' + t, ["output = 'a\\x00b' is not a usable path"]),
    (lambda t: "output = 3\n" + t, ["output = 3: expected a relative folder path"]),
    (lambda t: t.replace("[execution]", "[cluster]\nkind = 'slurm'\ncores = 'x'\n[execution]"),
     ["cluster.cores = 'x': expected a positive integer"]),
    (lambda t: t.replace("[execution]", "[cluster]\nkind = 'slurm'\njob_script_prologue = [1]\n[execution]"),
     ["cluster.job_script_prologue = [1]: expected a list of strings"]),
    (lambda t: '"a\\nb" = 1\n' + t, ["unknown key 'a\\nb'"]),
    (lambda t: t.replace("alpha0 = [1.0, 1.5]", '"al\\npha0" = [1.0]'), ["[sweep] key 'al\\npha0' is not a scene key"]),
])
def test_malformed_campaign_tables_give_a_campaign_error(tmp_path, edit, words):
    path = tmp_path / "c.toml"
    path.write_text(edit(CAMPAIGN_TEXT))
    with pytest.raises(CampaignError) as exc:
        load_campaign(path)
    msg = str(exc.value)
    assert msg.startswith(str(path)) and "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_sweep_and_run_of_a_binary_file_exit_2_with_one_line_and_no_folder(tmp_path):
    from click.testing import CliRunner

    from impactflow.cli import main
    path = tmp_path / "c.toml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00binary")
    for args in (["sweep", str(path)], ["run", str(path), "--output", str(tmp_path / "out")], ["status", str(path)]):
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 2 and "Traceback" not in r.output, r.output
        assert r.output.strip().splitlines() == [f"impactflow: error: {path}: not UTF-8 text (a TOML file is UTF-8; is "
                                                  f"it binary, or saved in another encoding?): byte 0x89 at offset 0, line 1"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]
