"""Campaigns: `impactflow sweep campaign.toml` (design/campaign-files.md).

A campaign file names a base scene (``scene = "file.toml"`` relative to the
campaign file, or an inline ``[scene]`` table), a ``[sweep]`` product grid
and an optional ``[sweep.zip]`` group of axes that vary together, an
``[execution]`` table and an optional ``[cluster]`` table (dask-jobqueue).
Sweep keys name a scene key by its last part (``alpha0``, ``velocity``,
``angle``; ``resolution`` means resolution.target_particles, ``projectile_cppr``
resolution.projectile_cppr) or by its
dotted path (``projectile.velocity``).

Everything is validated before any compute: every job's scene is resolved
with `impactflow.scene.load_scene`, so a bad value is reported with the
campaign file, the dotted key and the allowed values.

Job store (``DIR/jobs/<id>/``): ``job.toml`` (the resolved scene),
``status.json`` (state: running, ok, failed, cancelled; reason; tries),
``log.txt``, ``summary.nc``, ``restart.npz``.  A job's id is a hash of its
resolved physics parameters (cosmetic keys excluded).  A job is done when
its ``summary.nc`` exists, opens and says ``complete = 1``.  Running the
sweep again runs only what is missing (continuing a killed job from its
last output), and failed jobs with ``--rerun-failed``.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .scene import SCHEMA, SceneError, _suggest, load_scene, read_toml

#: scene keys that do not change a job's physics (excluded from its id)
COSMETIC_KEYS = {("run", "snapshot_every"), ("run", "snapshot_stride"), ("run", "max_wall_s"),
                 ("resolution", "max_particles"), ("resolution", "single_particle_projectile")}
#: sweep-key aliases and the dimension names campaign.nc uses for them
ALIASES = {"resolution": ("resolution", "target_particles"), "projectile_cppr": ("resolution", "projectile_cppr"),
           "alpha0": ("target", "alpha0"),
           "velocity": ("projectile", "velocity"), "angle": ("projectile", "angle")}
DIM_UNITS = {"alpha0": "1", "velocity": "m s-1", "angle": "degree", "resolution": "1", "projectile_cppr": "1"}
EXECUTION_KEYS = {"workers": int, "threads_per_job": int, "scheduler": str, "max_tries": int}
CLUSTER_KEYS = {"kind": str, "queue": str, "cores": int, "processes": int, "memory": str, "walltime": str,
                "account": str, "job_extra_directives": list, "job_script_prologue": list}
CLUSTER_KINDS = ("slurm", "pbs")
STATES = ("ok", "failed", "cancelled", "pending", "running")


class CampaignError(ValueError):
    """Bad campaign input: names the file, the key and the allowed values."""


@dataclass
class Job:
    id: str
    params: dict            # dimension name -> value
    scene: dict             # resolved scene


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
    jobs: list = field(default_factory=list)

    @property
    def identity(self):
        """What makes two campaign folders the same campaign: the base scene and the axis names."""
        base = copy.deepcopy(self.base_scene)
        for _, (t, k), _ in self.axes + self.zip_axes:
            base[t][k] = None
        return hashlib.sha1(json.dumps([base, [a[0] for a in self.axes], [a[0] for a in self.zip_axes]],
                                       sort_keys=True).encode()).hexdigest()[:16]

    def job_dir(self, job):
        return self.output / "jobs" / job.id


def job_id(scene):
    """Hash of the resolved physics parameters (cosmetic keys left out)."""
    phys = {t: {k: v for k, v in keys.items() if (t, k) not in COSMETIC_KEYS} for t, keys in scene.items()}
    return hashlib.sha1(json.dumps(phys, sort_keys=True).encode()).hexdigest()[:12]


def _resolve_key(where, name):
    if name in ALIASES:
        return ALIASES[name], name
    if "." in name:
        t, k = name.split(".", 1)
        if t not in SCHEMA or k not in SCHEMA[t]:
            allowed = [f"{tt}.{kk}" for tt, ks in SCHEMA.items() for kk in ks]
            raise CampaignError(f"{where}: [sweep] key '{name}' is not a scene key{_suggest(name, allowed)}")
        dim = name.replace(".", "_")
        for alias, tk in ALIASES.items():
            if tk == (t, k):
                dim = alias
        return (t, k), dim
    hits = [(t, name) for t, ks in SCHEMA.items() if name in ks]
    if len(hits) == 1:
        return hits[0], name
    if len(hits) > 1:
        raise CampaignError(f"{where}: [sweep] key '{name}' is ambiguous; use the dotted path: "
                            + ", ".join(f"{t}.{k}" for t, k in hits))
    allowed = list(ALIASES) + sorted({k for ks in SCHEMA.values() for k in ks})
    raise CampaignError(f"{where}: [sweep] key '{name}' is not a scene key{_suggest(name, allowed)}")


def _axis(where, name, values, table="sweep"):
    tk, dim = _resolve_key(where, name)
    if not isinstance(values, list):
        raise CampaignError(f"{where}: [{table}] {name} must be a list of values (got {values!r})")
    if len(values) == 0:
        raise CampaignError(f"{where}: [{table}] {name} has no values")
    canon = [json.dumps(v, sort_keys=True) for v in values]
    dup = sorted({c for c in canon if canon.count(c) > 1})
    if dup:
        raise CampaignError(f"{where}: [{table}] {name} has duplicate values: {', '.join(dup)}")
    return dim, tk, list(values)


def load_campaign(path, output=None):
    """Parse and validate a campaign file, expanding and resolving every job (no compute)."""
    path = Path(path)
    where = str(path)
    data = read_toml(path, where, CampaignError, "campaign file")
    allowed_top = ("scene", "sweep", "execution", "cluster", "output")
    for key in data:
        if key not in allowed_top:
            raise CampaignError(f"{where}: unknown key '{key}'{_suggest(key, allowed_top)}; "
                                f"allowed: {', '.join(allowed_top)}")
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
    if ("resolution", "target_particles") in keys and (base["resolution"]["projectile_cppr"] > 0
                                                       or base["resolution"]["spacing"] > 0):
        raise CampaignError(f"{where}: sweep.resolution sets resolution.target_particles, which this scene "
                            f"ignores (it sets resolution.projectile_cppr or resolution.spacing); sweep "
                            f"projectile_cppr instead")
    res_axes = [n for n, k in zip(names, keys) if k in (("resolution", "target_particles"),
                                                       ("resolution", "projectile_cppr"))]
    if len(res_axes) > 1:
        raise CampaignError(f"{where}: sweep at most one resolution axis (got {', '.join(res_axes)})")
    execution = dict(workers=2, threads_per_job=1, scheduler="", max_tries=2)
    for k, v in data.get("execution", {}).items():
        if k not in EXECUTION_KEYS:
            raise CampaignError(f"{where}: unknown key 'execution.{k}'{_suggest(k, EXECUTION_KEYS)}; "
                                f"allowed: {', '.join(EXECUTION_KEYS)}")
        if not isinstance(v, EXECUTION_KEYS[k]) or (EXECUTION_KEYS[k] is int and (isinstance(v, bool) or v < 1)):
            raise CampaignError(f"{where}: execution.{k} = {v!r}: expected a "
                                f"{'positive integer' if EXECUTION_KEYS[k] is int else 'string'}")
        execution[k] = v
    cluster = dict(data.get("cluster", {}))
    for k, v in cluster.items():
        if k not in CLUSTER_KEYS:
            raise CampaignError(f"{where}: unknown key 'cluster.{k}'{_suggest(k, CLUSTER_KEYS)}; "
                                f"allowed: {', '.join(CLUSTER_KEYS)}")
    if cluster and cluster.get("kind") not in CLUSTER_KINDS:
        raise CampaignError(f"{where}: cluster.kind = {cluster.get('kind')!r}: allowed: {', '.join(CLUSTER_KINDS)}")
    if output is not None:
        out = Path(output)
    elif "output" in data:
        rel = Path(str(data["output"]))
        out = (path.parent / rel).resolve()
        if rel.is_absolute() or not str(out).startswith(str(path.parent.resolve())):
            raise CampaignError(f"{where}: output = {data['output']!r} escapes the campaign's folder "
                                f"{path.parent.resolve()}; give a relative path below it, or --output")
    else:
        out = path.parent / path.stem
    camp = Campaign(path=path, name=path.stem, output=out, base_scene=base, axes=axes, zip_axes=zip_axes,
                    execution=execution, cluster=cluster)
    camp.jobs = expand(camp, where)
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
            raise CampaignError(f"{where}: jobs {seen[jid]} and {label} have the same physics")
        seen[jid] = label
        jobs.append(Job(jid, params, scene))
    return jobs


# ---------------------------------------------------------------- job store

def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return json.dumps(str(v))


def scene_toml(scene):
    """The resolved scene as TOML (keys with no value, i.e. derived defaults, are left out)."""
    lines = []
    for t, keys in scene.items():
        lines.append(f"[{t}]")
        for k, v in keys.items():
            if v is not None:
                lines.append(f"{k} = {_toml_value(v)}")
        lines.append("")
    return "\n".join(lines)


def _atomic_write(path, text):
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def _status_record(job_dir):
    """The job folder's status.json as a dict ({} when missing or unreadable)."""
    try:
        return json.loads((Path(job_dir) / "status.json").read_text())
    except (OSError, json.JSONDecodeError):
        return {}


def read_status(job_dir):
    """(state, reason) of a job folder: ok only when summary.nc opens and is complete."""
    job_dir = Path(job_dir)
    st = _status_record(job_dir)
    summary = job_dir / "summary.nc"
    if summary.is_file():
        try:
            import xarray as xr
            with xr.open_dataset(summary) as ds:
                if int(ds.attrs.get("complete", 0)) == 1:
                    return "ok", ""
        except Exception as exc:  # noqa: BLE001 - a corrupt file is simply not done
            st.setdefault("reason", f"summary.nc unreadable: {exc}")
    state = st.get("state", "pending")
    if state == "ok":
        state = "failed"  # marked ok but the result does not validate
        st["reason"] = "summary.nc missing or incomplete"
    return state, st.get("reason", "")


def write_status(job_dir, state, reason="", **extra):
    job_dir = Path(job_dir)
    old = _status_record(job_dir)
    old.update(state=state, reason=reason, time=time.time(), **extra)
    _atomic_write(job_dir / "status.json", json.dumps(old, indent=1))


def run_job(job):
    """Run one job (a plain dict: id, dir, scene); returns the job folder as a string.

    Importable and picklable, so dask (or anything) can call it.  Continues
    from the job's restart file when a previous attempt was interrupted.
    """
    import numba
    from .engine.simulation import SimulationError
    from .run import run_scene
    # numba re-reads NUMBA_NUM_THREADS whenever it compiles and refuses a value that
    # differs from its running thread pool; pin the variable to the pool's size, and use
    # the job's thread count (two workers with two threads each on two cores ran 10-60x slower)
    os.environ["NUMBA_NUM_THREADS"] = str(numba.config.NUMBA_NUM_THREADS)
    threads = int(job.get("threads") or numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    d = Path(job["dir"])
    try:
        tries = int(_status_record(d).get("tries", 0)) + 1
    except (TypeError, ValueError):
        tries = 1
    write_status(d, "running", tries=tries, host=os.uname().nodename, pid=os.getpid())
    try:
        run_scene(job["scene"], d, restart=(d / "restart.npz").is_file())
    except SimulationError as exc:
        write_status(d, "failed", f"simulation stopped: {exc}")
        raise
    except Exception as exc:
        write_status(d, "failed", f"{type(exc).__name__}: {exc}")
        raise
    write_status(d, "ok")
    return str(d)


def prepare_store(camp):
    """Create the campaign folder and job folders; refuse a folder of another campaign."""
    out = camp.output
    ident_file = out / "campaign.json"
    if ident_file.is_file():
        old = json.loads(ident_file.read_text())
        if old.get("identity") != camp.identity:
            raise CampaignError(f"{out} holds the jobs of another campaign ({old.get('campaign')}); "
                                f"choose another --output")
    elif out.exists() and (out / "jobs").exists():
        raise CampaignError(f"{out} holds job folders but no campaign.json; choose another --output")
    (out / "jobs").mkdir(parents=True, exist_ok=True)
    _atomic_write(ident_file, json.dumps(dict(identity=camp.identity, campaign=str(camp.path.resolve())), indent=1))
    for job in camp.jobs:
        d = camp.job_dir(job)
        d.mkdir(exist_ok=True)
        if not (d / "job.toml").is_file():
            _atomic_write(d / "job.toml", f"# job {job.id}: {json.dumps(job.params)}\n" + scene_toml(job.scene))


def job_table(camp):
    """Rows (id, params, state, reason) of every job."""
    rows = []
    for job in camp.jobs:
        state, reason = read_status(camp.job_dir(job)) if camp.job_dir(job).exists() else ("pending", "")
        rows.append((job.id, job.params, state, reason))
    return rows


#: particle updates per second of one job thread, and the steps per Courant estimate, calibrated on
#: campaigns/beta_convergence.toml (2026-12-15: 3-D solid/porous with fracture, 2 300-13 800 particles,
#: 1.1e5-3.2e4 updates/s, 1.3-2.8x the Courant steps as the damage criterion binds); within ~3x
UPDATES_PER_S = 5.0e4
STEPS_PER_COURANT = 2.5


def cost_estimate(camp, updates_per_s=UPDATES_PER_S):
    """Rough cost per job (core-s) from particle count x estimated steps / measured update rate."""
    from .scene_setup import build
    est = []
    for job in camp.jobs:
        st = build(job.scene)
        p = st.particles
        c = 5000.0
        v = float(np.linalg.norm(st.impact_velocity))
        dt = job.scene["physics"]["courant"] * float(p.h.min()) / (c + 1.2 * 2.0 * v)
        steps = STEPS_PER_COURANT * job.scene["run"]["end_time"] / dt
        est.append(p.n * steps / updates_per_s)
    return est


# ---------------------------------------------------------------- execution

def _variant_key(scene):
    """What selects a scene's compiled kernels: dimension, physics switches, kernel."""
    from .scene_setup import scene_materials, select_physics
    flags, _ = select_physics(scene, *scene_materials(scene))
    ph = scene["physics"]
    return (scene["run"]["dimension"], flags["strength"], flags["fracture"], flags["porosity"],
            ph["artificial_stress"] > 0, ph["gradient_correction"], ph["kernel"])


def _warm_up_scenes(scenes):
    """Compile (or load) the kernels of each distinct physics once, writing numba's disk cache."""
    from .engine.simulation import Simulation
    from .scene_setup import build
    seen = set()
    for scene in scenes:
        key = _variant_key(scene)  # particles are built only for a new variant
        if key in seen:
            continue
        seen.add(key)
        st = build(scene)
        sim = Simulation(st.particles, st.materials, st.physics)
        sim.step()
        sim.totals()
    return len(seen)


def _warm_marker():
    """The file that lists the kernel variants already compiled into this numba cache."""
    cache = os.environ.get("NUMBA_CACHE_DIR")
    return Path(cache) / "impactflow-warm.json" if cache else None


def _cache_stamp():
    """What numba's cache entries are valid for: the package sources (content, and the
    modification time and size numba checks per file) and numba's version."""
    from importlib.metadata import version
    from . import _source_digest
    h = hashlib.sha1(_source_digest().encode())
    try:
        h.update(version("numba").encode())
    except Exception:
        pass
    root = Path(__file__).parent
    for path in sorted(root.rglob("*.py")):
        st = path.stat()
        h.update(f"{path.relative_to(root)}:{st.st_mtime_ns}:{st.st_size}".encode())
    return h.hexdigest()[:16]


def _warmed_variants():
    marker = _warm_marker()
    try:
        data = json.loads(marker.read_text())
    except (AttributeError, OSError, ValueError):
        return set()
    if data.get("stamp") != _cache_stamp():
        return set()
    return {tuple(k) for k in data.get("variants", [])}


def _warm_up(camp, echo):
    """Compile the kernels once, before jobs fan out, in a separate process.

    Not in the runner itself: once numba's parallel thread pool has run in
    the runner, its threads keep the cores busy while the runner waits on
    dask, and the workers ran 10-60x slower (measured: a 16-job campaign
    took 277 s instead of 17 s). Skipped when every variant of the campaign
    is listed in the cache's marker (an earlier warm-up compiled it, and
    neither the sources, their file stamps nor numba have changed since):
    the process start and kernel load cost seconds a short campaign feels.
    """
    import multiprocessing
    scenes = [job.scene for job in camp.jobs]
    keys = {_variant_key(sc) for sc in scenes}
    done = _warmed_variants()
    if keys <= done:
        echo(f"# kernels of {len(keys)} physics combination(s) already in the numba cache")
        return
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(1) as pool:
        n = pool.apply(_warm_up_scenes, (scenes,))
    echo(f"# kernels compiled or loaded for {n} physics combination(s) in {time.perf_counter() - t0:.1f} s "
         f"(separate process)")
    marker = _warm_marker()
    if marker is not None:
        try:
            _atomic_write(marker, json.dumps({"stamp": _cache_stamp(),
                                              "variants": sorted(map(list, keys | done), key=str)}))
        except OSError:
            pass


def make_client(camp, workers=None, threads_per_job=None, scheduler=None):
    """A dask Client: an existing scheduler, a dask-jobqueue cluster, or a LocalCluster."""
    from distributed import Client, LocalCluster
    ex = camp.execution
    workers = workers or ex["workers"]
    tpj = threads_per_job or ex["threads_per_job"]
    scheduler = scheduler or ex["scheduler"]
    if scheduler:
        return Client(scheduler, timeout="30s"), None
    if camp.cluster:
        cluster = make_jobqueue_cluster(camp.cluster, tpj)
        cluster.scale(jobs=max(1, workers // max(1, camp.cluster.get("processes", 1))))
        return Client(cluster), cluster
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           env={"NUMBA_NUM_THREADS": str(tpj)}, silence_logs=40)
    return Client(cluster), cluster


def make_jobqueue_cluster(cfg, threads_per_job=1):
    """A dask-jobqueue SLURMCluster or PBSCluster from a [cluster] table (not started)."""
    import dask_jobqueue
    kinds = {"slurm": dask_jobqueue.SLURMCluster, "pbs": dask_jobqueue.PBSCluster}
    kw = {k: v for k, v in cfg.items() if k != "kind"}
    kw.setdefault("cores", 1)
    kw.setdefault("processes", kw["cores"])
    kw.setdefault("memory", "4GB")
    prologue = list(kw.pop("job_script_prologue", []))
    prologue.append(f"export NUMBA_NUM_THREADS={threads_per_job}")
    return kinds[cfg["kind"]](job_script_prologue=prologue, **kw)


def sweep(camp, echo=print, rerun_failed=False, workers=None, threads_per_job=None, scheduler=None,
          job_fn=None):
    """Run every job that is not done; reduce into campaign.nc; returns the reduced Dataset."""
    import dask
    from distributed import as_completed
    prepare_store(camp)
    todo = []
    for job in camp.jobs:
        state, reason = read_status(camp.job_dir(job))
        if state == "ok" or (state == "failed" and not rerun_failed):
            continue
        todo.append(job)
    n_done = len(camp.jobs) - len(todo)
    echo(f"# campaign {camp.name}: {len(camp.jobs)} jobs, {n_done} done or failed, {len(todo)} to run "
         f"-> {camp.output}")
    if todo:
        _warm_up(camp, echo)
        job_fn = job_fn or run_job
        with dask.config.set({"distributed.scheduler.allowed-failures": camp.execution["max_tries"] - 1}):
            client, cluster = make_client(camp, workers, threads_per_job, scheduler)
            futures = {}
            try:
                for job in todo:
                    spec = dict(id=job.id, dir=str(camp.job_dir(job).resolve()), scene=job.scene,
                                threads=threads_per_job or camp.execution["threads_per_job"])
                    futures[client.submit(job_fn, spec, key=f"job-{job.id}", pure=False)] = job
                k = 0
                for fut in as_completed(futures):
                    job = futures[fut]
                    k += 1
                    err = fut.exception()
                    if err is None:
                        state = "ok"
                    else:
                        state, reason = read_status(camp.job_dir(job))
                        if state != "failed":
                            write_status(camp.job_dir(job), "failed",
                                         f"{type(err).__name__}: {err} (worker lost {camp.execution['max_tries']} times)"
                                         if "KilledWorker" in type(err).__name__ else f"{type(err).__name__}: {err}")
                        state = "failed"
                    echo(f"[{k}/{len(todo)}] job {job.id} {state}  "
                         + ", ".join(f"{a}={b}" for a, b in job.params.items()))
            except KeyboardInterrupt:
                for job in todo:
                    if read_status(camp.job_dir(job))[0] in ("running", "pending"):
                        write_status(camp.job_dir(job), "cancelled", "interrupted (Ctrl-C)")
                echo("# interrupted: running jobs marked cancelled; run the same command to continue")
                raise
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
    from .reduce import reduce_campaign
    ds = reduce_campaign(camp)
    return ds
