"""Campaign files: parse, validate every job's scene before compute, expand the grid.

The file format is in the docstring of :mod:`impactflow.campaign`."""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

from ..scene import SCHEMA, SceneError, _suggest, load_scene, read_toml
from ..scene.schema import _shown
from .refine import read_refined
from .report_inputs import REPORT_KEYS as _REPORT_KEYS
from .report_inputs import ReportInputError, check_report

log = logging.getLogger(__name__)

#: scene keys that do not change a job's physics (excluded from its id)
COSMETIC_KEYS = {("run", "snapshot_every"), ("run", "snapshot_stride"), ("run", "max_wall_s"), ("run", "max_steps"),
                 ("resolution", "max_particles"), ("resolution", "single_particle_projectile"),
                 ("resolution", "max_memory_gb")}
#: keys that say how long a job runs, not what it runs: left out of its id, so that raising
#: run.end_time (or the wall cap, a cosmetic key) continues the same job from its restart file
RUN_LENGTH_KEYS = {("run", "end_time")}
#: cosmetic keys that are not part of a campaign's identity either: raising a resource limit in the
#: campaign file keeps its folder (max_memory_gb is also left out of a resolved scene when unset)
IDENTITY_EXCLUDED = {("resolution", "max_memory_gb")}
#: left out of the identity since 2026-12-24 (a longer run or a new cap is the same campaign); a folder
#: stored before is recognised by the identity it had (Campaign.legacy_identity) and relabelled
IDENTITY_RUN_LENGTH = {("run", "end_time"), ("run", "max_wall_s")}
#: keys whose default changed after campaigns were stored: unset, the identity hashes the value the old
#: default had, so that a folder made before is still this campaign's (run.snapshot_every: 0 until the
#: default snapshots; unset changed every campaign's identity, and a resumed sweep was refused)
IDENTITY_OLD_DEFAULTS = {("run", "snapshot_every"): 0}
#: keys added after campaigns were first stored: hashed only when set, so that a scene that does
#: not use them keeps its job id (and a store made before them is still found)
HASHED_WHEN_SET = {("target", k) for k in ("strength_model", "intact_cohesion", "intact_friction",
                                           "strength_limit", "cohesion", "friction")} | {("run", "gravity"),
                                                                                         ("run", "allow_unvalidated_rz"),
                                                                                         ("physics", "conductivity"),
                                                                                         ("projectile", "alpha0"),
                                                                                         ("run", "beta_tolerance")} | {
    ("physics", k) for k in ("av_switch", "av_alpha_min", "av_switch_solids", "balsara", "soft_eos_start",
                             "soft_eos_sound_speed", "courant_viscosity")}

#: keys added after campaign identities were first stored: left out of the identity while unset, so
#: that a campaign folder made before them is still this campaign's (the keys above joined the
#: identity as None when they were added, and stay in it)
IDENTITY_WHEN_SET = {("physics", k) for k in ("conductivity", "av_switch", "av_alpha_min", "av_switch_solids",
                                               "balsara", "soft_eos_start", "soft_eos_sound_speed",
                                               "courant_viscosity")} | {
    ("projectile", "alpha0"), ("run", "beta_tolerance"), ("run", "max_steps")}


#: sweep-key aliases and the dimension names campaign.nc uses for them
ALIASES = {"resolution": ("resolution", "target_particles"), "projectile_cppr": ("resolution", "projectile_cppr"),
           "alpha0": ("target", "alpha0"), "porosity_model": ("target", "porosity_model"),
           "velocity": ("projectile", "velocity"), "angle": ("projectile", "angle")}

DIM_UNITS = {"alpha0": "1", "velocity": "m s-1", "angle": "degree", "resolution": "1", "projectile_cppr": "1"}

EXECUTION_KEYS = {"workers": int, "threads_per_job": int, "scheduler": str, "max_tries": int}

CLUSTER_KEYS = {"kind": str, "queue": str, "cores": int, "processes": int, "memory": str, "walltime": str,
                "account": str, "job_extra_directives": list, "job_script_prologue": list}

CLUSTER_KINDS = ("slurm", "pbs")

STATES = ("ok", "capped", "failed", "cancelled", "pending", "running")


#: keys of the optional [report] table (checked in :mod:`.report_inputs`)
REPORT_KEYS = _REPORT_KEYS


class CampaignError(ValueError):
    """Bad campaign input: names the file, the key and the allowed values."""


@dataclass
class Job:
    id: str
    params: dict            # dimension name -> value
    scene: dict             # resolved scene
    legacy_id: str = ""     # its id before run.end_time left the hash (legacy_job_id)


@dataclass
class Campaign:
    path: Path
    name: str
    output: Path
    base_scene: dict
    axes: list               # [(dim name, (table, key), values)] for product axes
    zip_axes: list           # [(dim name, (table, key), values)] varying together
    execution: dict
    cluster: dict
    report: dict = field(default_factory=dict)  # [report]: what the report adds (not part of the identity)
    refined: dict = field(default_factory=dict)  # axis -> values `sweep --refine` added (refined.json)
    jobs: list = field(default_factory=list)

    @property
    def identity(self):
        """What makes two campaign folders the same campaign: the base scene (less how long its jobs
        run: run.end_time, run.max_wall_s) and the axis names."""
        return self._identity(IDENTITY_EXCLUDED | IDENTITY_RUN_LENGTH)

    @property
    def legacy_identity(self):
        """The identity as it was computed before run.end_time and run.max_wall_s left it."""
        return self._identity(IDENTITY_EXCLUDED)

    def _identity(self, excluded):
        base = copy.deepcopy(self.base_scene)
        for (t, k), old in IDENTITY_OLD_DEFAULTS.items():
            if t in base and k in base[t] and base[t][k] is None:
                base[t][k] = old
        for _, (t, k), _ in self.axes + self.zip_axes:
            base[t][k] = None
        for t, k in excluded:
            base.get(t, {}).pop(k, None)
        for t, k in IDENTITY_WHEN_SET:
            if base.get(t, {}).get(k, 0) is None:
                base[t].pop(k)
        return hashlib.sha1(json.dumps([base, [a[0] for a in self.axes], [a[0] for a in self.zip_axes]],
                                       sort_keys=True).encode()).hexdigest()[:16]

    def job_dir(self, job):
        """The job's folder, jobs/<id>; a folder stored under its legacy id (before run.end_time left
        the id) while no jobs/<id> exists yet (a sweep's prepare_store renames it)."""
        d = self.output / "jobs" / job.id
        if job.legacy_id and job.legacy_id != job.id and not d.exists():
            old = self.output / "jobs" / job.legacy_id
            if old.is_dir():
                return old
        return d


def job_id(scene):
    """Hash of the resolved physics parameters (cosmetic keys and run.end_time left out)."""
    return _job_hash(scene, COSMETIC_KEYS | RUN_LENGTH_KEYS)


def legacy_job_id(scene):
    """The id a job had before run.end_time left it (its folder in a store made before 2026-12-24)."""
    return _job_hash(scene, COSMETIC_KEYS)


def _job_hash(scene, excluded):
    phys = {t: {k: v for k, v in keys.items()
                if (t, k) not in excluded and not ((t, k) in HASHED_WHEN_SET and v is None)}
            for t, keys in scene.items()}
    return hashlib.sha1(json.dumps(phys, sort_keys=True).encode()).hexdigest()[:12]


def _resolve_key(where, name):
    if name in ALIASES:
        return ALIASES[name], name
    if "." in name:
        t, k = name.split(".", 1)
        if t not in SCHEMA or k not in SCHEMA[t]:
            allowed = [f"{tt}.{kk}" for tt, ks in SCHEMA.items() for kk in ks]
            raise CampaignError(f"{where}: [sweep] key '{_shown(name)}' is not a scene key{_suggest(name, allowed)}")
        dim = name.replace(".", "_")
        for alias, tk in ALIASES.items():
            if tk == (t, k):
                dim = alias
        return (t, k), dim
    hits = [(t, name) for t, ks in SCHEMA.items() if name in ks]
    if len(hits) == 1:
        return hits[0], name
    if len(hits) > 1:
        raise CampaignError(f"{where}: [sweep] key '{_shown(name)}' is ambiguous; use the dotted path: "
                            + ", ".join(f"{t}.{k}" for t, k in hits))
    allowed = list(ALIASES) + sorted({k for ks in SCHEMA.values() for k in ks})
    raise CampaignError(f"{where}: [sweep] key '{_shown(name)}' is not a scene key{_suggest(name, allowed)}")


def _axis(where, name, values, table="sweep"):
    tk, dim = _resolve_key(where, name)
    if not isinstance(values, list):
        raise CampaignError(f"{where}: [{table}] {name} must be a list of values (got {values!r})")
    if len(values) == 0:
        raise CampaignError(f"{where}: [{table}] {name} has no values")
    canon = [json.dumps(v, sort_keys=True, default=str) for v in values]  # dates and times too
    dup = sorted({c for c in canon if canon.count(c) > 1})
    if dup:
        raise CampaignError(f"{where}: [{table}] {name} has duplicate values: {', '.join(dup)}")
    return dim, tk, list(values)


def load_campaign(path, output=None):
    """Parse and validate a campaign file, expanding and resolving every job (no compute)."""
    path = Path(path)
    where = str(path)
    data = read_toml(path, where, CampaignError, "campaign file")
    allowed_top = ("scene", "sweep", "execution", "cluster", "output", "report")
    for key in data:
        if key not in allowed_top:
            raise CampaignError(f"{where}: unknown key '{_shown(key)}'{_suggest(key, allowed_top)}; "
                                f"allowed: {', '.join(allowed_top)}")
    for key in ("sweep", "execution", "cluster", "report"):
        if key in data and not isinstance(data[key], dict):
            raise CampaignError(f"{where}: '{key}' must be a table [{key}] (got {data[key]!r})")
    zip_table = data.get("sweep", {}).get("zip", {})
    if not isinstance(zip_table, dict):
        raise CampaignError(f"{where}: 'sweep.zip' must be a table [sweep.zip] (got {zip_table!r})")
    if "scene" not in data:
        raise CampaignError(f"{where}: 'scene' is missing (a scene file path or an inline [scene] table)")
    scene_src = data["scene"]
    if isinstance(scene_src, str):
        scene_path = path.parent / scene_src
        if not scene_path.is_file():
            raise CampaignError(f"{where}: scene = {scene_src!r}: file {scene_path} not found")
        source, scene_where = scene_path, str(scene_path)
    elif isinstance(scene_src, dict):
        source, scene_where = scene_src, f"{where} [scene]"
    else:
        raise CampaignError(f"{where}: scene must be a file path or a [scene] table")
    try:
        # relative file names in the scene resolve against its own file, or the campaign's folder
        base = load_scene(source, where=scene_where, base_dir=path.parent)
    except SceneError as exc:
        raise CampaignError(str(exc)) from None
    sweep = dict(data.get("sweep", {}))
    zipped = sweep.pop("zip", {})
    axes = [_axis(where, k, v) for k, v in sweep.items()]
    zip_axes = [_axis(where, k, v, "sweep.zip") for k, v in zipped.items()]
    if zip_axes and len({len(a[2]) for a in zip_axes}) != 1:
        raise CampaignError(f"{where}: [sweep.zip] axes must have equal lengths (got "
                            + ", ".join(f"{a[0]}: {len(a[2])}" for a in zip_axes) + ")")
    names = [a[0] for a in axes + zip_axes]
    if len(set(names)) != len(names):
        raise CampaignError(f"{where}: a key is swept twice: {names}")
    keys = [a[1] for a in axes + zip_axes]
    res_axes = [n for n, k in zip(names, keys) if k in (("resolution", "target_particles"),
                                                       ("resolution", "projectile_cppr"))]
    if len(res_axes) > 1:
        raise CampaignError(f"{where}: sweep at most one resolution axis (got {', '.join(res_axes)})")
    execution = dict(workers=2, threads_per_job=1, scheduler="", max_tries=2)
    for k, v in data.get("execution", {}).items():
        if k not in EXECUTION_KEYS:
            raise CampaignError(f"{where}: unknown key 'execution.{_shown(k)}'{_suggest(k, EXECUTION_KEYS)}; "
                                f"allowed: {', '.join(EXECUTION_KEYS)}")
        if not isinstance(v, EXECUTION_KEYS[k]) or (EXECUTION_KEYS[k] is int and (isinstance(v, bool) or v < 1)):
            raise CampaignError(f"{where}: execution.{k} = {v!r}: expected a "
                                f"{'positive integer' if EXECUTION_KEYS[k] is int else 'string'}")
        execution[k] = v
    cluster = dict(data.get("cluster", {}))
    for k, v in cluster.items():
        if k not in CLUSTER_KEYS:
            raise CampaignError(f"{where}: unknown key 'cluster.{_shown(k)}'{_suggest(k, CLUSTER_KEYS)}; "
                                f"allowed: {', '.join(CLUSTER_KEYS)}")
        kind = CLUSTER_KEYS[k]
        if (not isinstance(v, kind) or (kind is int and (isinstance(v, bool) or v < 1))
                or (kind is list and not all(isinstance(x, str) for x in v))):
            expected = {int: "a positive integer", str: "a string", list: "a list of strings"}[kind]
            raise CampaignError(f"{where}: cluster.{k} = {v!r}: expected {expected}")
    if cluster and cluster.get("kind") not in CLUSTER_KINDS:
        raise CampaignError(f"{where}: cluster.kind = {cluster.get('kind')!r}: allowed: {', '.join(CLUSTER_KINDS)}")
    if output is not None:
        out = Path(output)
    elif "output" in data:
        if not isinstance(data["output"], str) or not data["output"].strip():
            raise CampaignError(f"{where}: output = {data['output']!r}: expected a relative folder path (a string)")
        rel = Path(data["output"])
        try:
            out = (path.parent / rel).resolve()
        except (OSError, ValueError) as exc:  # a NUL byte, a symlink loop
            raise CampaignError(f"{where}: output = {data['output']!r} is not a usable path: {exc}") from None
        # real containment of the resolved paths, not a string prefix: a sibling folder such
        # as camp2 next to camp (or ../camp2 from camp/c.toml) is outside camp
        if rel.is_absolute() or not out.is_relative_to(path.parent.resolve()):
            raise CampaignError(f"{where}: output = {data['output']!r} escapes the campaign's folder "
                                f"{path.parent.resolve()}; give a relative path below it, or --output")
    else:
        out = path.parent / path.stem
    axis_names = [a[0] for a in axes + zip_axes]
    try:
        report = check_report(dict(data.get("report", {})), path.parent, axis_names)
    except ReportInputError as exc:
        raise CampaignError(f"{where}: {exc}") from None
    try:
        refined = read_refined(out, where)
    except ValueError as exc:  # a damaged refined.json: a clear message, exit 2, nothing run
        raise CampaignError(str(exc)) from None
    for name, (t, k), values in axes:
        added = [v for v in refined.get(name, []) if v not in values]
        if added:  # points `impactflow sweep --refine` added along this axis: ordinary jobs of the same store
            values[:] = sorted(values + added)
    camp = Campaign(path=path, name=path.stem, output=out, base_scene=base, axes=axes, zip_axes=zip_axes,
                    execution=execution, cluster=cluster, report=report,
                    refined={k: v for k, v in refined.items() if k in axis_names})
    camp.jobs = expand(camp, where)
    log.debug("campaign %s: %d jobs (axes %s%s), output %s", camp.name, len(camp.jobs),
              ", ".join(f"{a[0]}[{len(a[2])}]" for a in axes) or "none",
              "; zipped " + ", ".join(a[0] for a in zip_axes) if zip_axes else "", out)
    return camp


def expand(camp, where):
    """All jobs: the product of the axes, times the zip group (one axis)."""
    prod_vals = [a[2] for a in camp.axes]
    zip_len = len(camp.zip_axes[0][2]) if camp.zip_axes else 1
    jobs, seen = [], {}
    for combo in itertools.product(*prod_vals, range(zip_len)):
        *vals, zi = combo
        over, params = {}, {}
        for (dim, (t, k), _), v in zip(camp.axes, vals):
            over.setdefault(t, {})[k] = v
            params[dim] = v
        for dim, (t, k), values in camp.zip_axes:
            over.setdefault(t, {})[k] = values[zi]
            params[dim] = values[zi]
        base = {t: {k: v for k, v in keys.items() if v is not None} for t, keys in camp.base_scene.items()}
        for t, keys in over.items():
            base.setdefault(t, {}).update(keys)
        label = ", ".join(f"{k}={v}" for k, v in params.items())
        try:
            scene = load_scene(base, where=f"{where} (job {label})")
        except SceneError as exc:
            raise CampaignError(str(exc)) from None
        jid = job_id(scene)
        if jid in seen:
            if legacy_job_id(scene) != legacy_job_id(jobs[[j.id for j in jobs].index(jid)].scene):
                raise CampaignError(f"{where}: jobs {seen[jid]} and {label} differ only in run.end_time, which is not "
                                    f"part of a job's id: a job runs to its end time, and campaign.nc's beta_t gives "
                                    f"beta at every earlier output; sweep run.end_time only together with a key that "
                                    f"changes the physics (e.g. in [sweep.zip] with projectile_cppr)")
            raise CampaignError(f"{where}: jobs {seen[jid]} and {label} have the same physics")
        seen[jid] = label
        jobs.append(Job(jid, params, scene, legacy_job_id(scene)))
    return jobs
