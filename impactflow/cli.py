"""The `impactflow` command line: verify, materials, bench (and, as they land, run, sweep, status, report).

Bad input (an unknown problem, material or --set key, a non-positive
resolution) prints one line naming the value and the allowed ones and exits
with code 2, without a traceback.  So does the resource guard: `run`, and
`sweep` for every job it would run (before any starts, before anything is
written), refuse a scene whose estimated memory (its particle count times
the bytes per particle of its physics, plus the process:
impactflow.scene.load.memory_estimate) exceeds resolution.max_memory_gb, by
default half of this machine's physical memory (or cgroup limit), shared by
the jobs a local sweep runs at once; `sweep --dry-run` prints the estimate.

`impactflow sweep` exit codes: 0 every job done or capped (stopped at its
wall-clock cap: a checkpoint, `sweep --continue` resumes it); 1 some jobs failed (after
reducing what finished; reasons in `impactflow status`); 2 bad input, or the
campaign folder is in use by another sweep (nothing run); 130 interrupted
(Ctrl-C: every unfinished job is marked cancelled, one line is printed, and
the same command continues them).  `impactflow run` exit codes: 0 done; 2 bad
input; 3 the simulation stopped (a SimulationError: NaN, a collapsing time step);
4 stopped at its wall-clock cap (run.max_wall_s; `--restart` continues it).

Logging: the commands' informational lines (``# ...``, ``[k/n] job ... ok``, a run's
output lines) are records of the ``impactflow`` logger at INFO, printed plainly on
stdout; warnings and errors go to stderr as ``impactflow: warning: ...``.  Every
command takes ``-q`` (warnings and the command's result only) and ``-v`` (debug
records and dask's errors; ``-vv`` also dask's info logs), before or after the
command name (``impactflow -v sweep c.toml`` or ``impactflow sweep c.toml -v``).
On a terminal, `sweep` draws a progress bar over the jobs (ETA, ok and failed
counts); off a terminal it prints the ``[k/n]`` lines only.
"""
import itertools
import logging
import sys

import click

log = logging.getLogger("impactflow.cli")


class _EchoHandler(logging.Handler):
    """Log records through click.echo (resolved at each record, so that click's test runner and
    rich's live display capture them): INFO and below plainly on stdout, WARNING and above on
    stderr with the level named."""

    def emit(self, record):
        try:
            msg = self.format(record)
            if record.levelno >= logging.WARNING:
                click.echo(f"impactflow: {record.levelname.lower()}: {msg}", err=True)
            else:
                click.echo(msg)
        except Exception:  # noqa: BLE001 - logging's own contract: never raise from emit
            self.handleError(record)


def configure_logging(verbose=0, quiet=False):
    """The ``impactflow`` logger's level and handler for a command: INFO by default, WARNING with
    quiet, DEBUG with verbose (and dask's own logs through ``impactflow.dask``: its errors, with
    verbose >= 2 its info records)."""
    root = logging.getLogger("impactflow")
    for h in [h for h in root.handlers if isinstance(h, _EchoHandler)]:
        root.removeHandler(h)
    root.addHandler(_EchoHandler())
    root.setLevel(logging.WARNING if quiet else logging.DEBUG if verbose else logging.INFO)
    # dask's own logs (campaign.execute.DASK_LOG): none by default, its errors with -v, all with -vv
    logging.getLogger("impactflow.dask").setLevel(logging.INFO if verbose >= 2 else logging.ERROR if verbose
                                                  else logging.CRITICAL)


def _verbosity_callback(ctx, param, value):
    meta = ctx.find_root().meta.setdefault("impactflow.verbosity", {})
    meta[f"{param.name}@{id(ctx)}"] = value
    verbose = sum(v for k, v in meta.items() if k.startswith("verbose@"))
    quiet = any(v for k, v in meta.items() if k.startswith("quiet@"))
    if verbose and quiet:
        raise click.UsageError("-q and -v exclude each other", ctx=ctx)
    configure_logging(verbose, quiet)
    return value


def verbosity_options(f):
    """-v/--verbose (repeatable) and -q/--quiet, on the group and on every command."""
    f = click.option("-q", "--quiet", is_flag=True, expose_value=False, is_eager=True, callback=_verbosity_callback,
                     help="Only warnings, errors and the command's result.")(f)
    f = click.option("-v", "--verbose", count=True, expose_value=False, is_eager=True, callback=_verbosity_callback,
                     help="Debug messages and dask's errors too (-vv: also dask's info logs).")(f)
    return f


def _quiet():
    return not logging.getLogger("impactflow").isEnabledFor(logging.INFO)


def _info(line, *args, **kw):
    """An informational line (a progress callback's ``echo``): the logger at INFO."""
    log.info("%s", line)


class UsageFailure(click.ClickException):
    """A one-line user error, exit code 2."""

    exit_code = 2

    def show(self, file=None):
        click.echo(f"impactflow: error: {self.format_message()}", err=True)


def _user_errors():
    from .campaign import CampaignError
    from .materials import MaterialError
    from .run import RunError
    from .scene import SceneError
    from .verification.registry import VerificationError
    return (MaterialError, VerificationError, SceneError, RunError, CampaignError)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="impactflow")
@verbosity_options
def main():
    """impactflow: SPH impacts into porous brittle solids, and campaigns of them."""


@main.command()
@verbosity_options
@click.argument("name", required=False)
@click.option("--list", "list_", is_flag=True, help="List the verification problems and their parameters.")
@click.option("--resolution", type=int, default=None, help="Problem resolution (particle count or particles per axis).")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="Override a problem parameter (repeatable).")
@click.option("--output", type=click.Path(dir_okay=False), default=None, help="Write the final particles to this netCDF file.")
@click.option("--convergence", is_flag=True, help="Run a resolution ladder (>= 4 levels): table, fitted order, figures.")
@click.option("--levels", default=None, metavar="N1,N2,...", help="Resolutions of the ladder (default per problem).")
@click.option("--courant-ladder", default=None, metavar="C1,C2,...",
              help="At fixed resolution: error against the Courant number.")
@click.option("--output-dir", type=click.Path(file_okay=False), default=None,
              help="Folder of the ladder's figures, table and convergence.nc (default: convergence-NAME).")
def verify(name, list_, resolution, overrides, output, convergence, levels, courant_ladder, output_dir):
    """Run the verification problem NAME against its analytic solution."""
    from . import verification
    if name and (convergence or courant_ladder):
        from .verification.convergence import run_ladder, write_ladder
        try:
            lv = [int(x) for x in levels.split(",")] if levels else None
            cl = [float(x) for x in courant_ladder.split(",")] if courant_ladder else None
            ds = run_ladder(name, lv, overrides, courant=cl, echo=_info)
        except ValueError as exc:
            raise UsageFailure(str(exc)) from None
        files, table = write_ladder(ds, output_dir or f"convergence-{name}")
        click.echo(table)
        for f in files:
            click.echo(str(f))
        return
    if list_ or not name:
        for pname, prob in sorted(verification.PROBLEMS.items()):
            click.echo(f"{pname:14s} {prob.description}")
            click.echo("               parameters: " + ", ".join(f"{k}={v}" for k, v in prob.defaults.items()))
        return
    try:
        problem = verification.get_problem(name)
        params = verification.resolve_params(problem, overrides, resolution)
        result = problem.run(params)
    except _user_errors() as exc:
        raise UsageFailure(str(exc)) from None
    if output:
        from .io.particles import write_netcdf
        write_netcdf(result.dataset, output)
    click.echo(result.summary)


@main.command()
@verbosity_options
@click.argument("name", required=False)
def materials(name):
    """List the material library (or describe one material) with SI parameters and sources."""
    from . import materials as mats
    try:
        names = [name] if name else mats.names()
        for n in names:
            click.echo(mats.describe(mats.get(n)))
            click.echo("")
    except mats.MaterialError as exc:
        raise UsageFailure(str(exc)) from None


@main.command()
@verbosity_options
@click.option("--physics", type=click.Choice(["hydro", "solid", "porous"]), default=None,
              help="One case: this physics (default hydro when another option selects a case).")
@click.option("--particles", type=int, default=None, help="One case: particle count N (default 100000).")
@click.option("--neighbours", type=int, default=None, help="Mean neighbour count K (default 60; 2-D: 20).")
@click.option("--geometry", type=click.Choice(["3d", "plane", "rz"]), default=None,
              help="One case in this geometry: 3d (default), plane (2-D plane strain) or rz (2-D axisymmetric).")
@click.option("--steps", type=int, default=None, help="Timed steps of one case (default 10).")
@click.option("--campaign", "campaign_workers", type=int, default=None, metavar="WORKERS",
              help="Instead: a 16-job campaign end to end on 1 and on WORKERS dask workers "
                   "(parallel efficiency, first-step times); prints one 'campaign ...' line.")
@click.option("--scene", "scene_file", default=None, metavar="FILE",
              help="Instead: time --steps steps (default 200) of this impact scene (TOML) after a warm-up: "
                   "ms/step, its split, the dt limiter, pairs/s against the 1-thread pair-loop ceiling.")
@click.option("--set", "overrides", multiple=True, metavar="TABLE.KEY=VALUE",
              help="With --scene: override a scene key (repeatable), as `impactflow run --set`.")
def bench(physics, particles, neighbours, steps, geometry, campaign_workers, scene_file, overrides):
    """Benchmark the engine (3-D, or --geometry plane | rz); with no option, the 3-D suite (hydro, solid, porous x N = 1e4, 1e5, 1e6,
    1 and 2 threads, the machine's pair-loop ceiling). Prints one 'bench ...' line per case."""
    from .bench import run_bench, run_campaign_bench, run_scene_bench, run_suite
    if scene_file is not None:
        others = [o for o, v in (("--physics", physics), ("--particles", particles), ("--neighbours", neighbours),
                                 ("--geometry", geometry), ("--campaign", campaign_workers)) if v is not None]
        if others:
            raise UsageFailure(f"--scene times a scene's own particles: it takes --steps and --set only "
                               f"(got {', '.join(others)})")
        from pathlib import Path
        if not Path(scene_file).is_file():
            raise UsageFailure(f"--scene: scene file {scene_file} not found")
        steps = 200 if steps is None else steps
        if steps <= 0:
            raise UsageFailure(f"--steps must be a positive number of timed steps (got {steps})")
        try:
            line = run_scene_bench(scene_file, overrides, steps, echo=_info)
        except _user_errors() as exc:
            raise UsageFailure(str(exc)) from None
        click.echo(line)
        return
    if overrides:
        raise UsageFailure("--set overrides the keys of a --scene; give --scene FILE")
    if campaign_workers is not None:
        if campaign_workers < 2:
            raise UsageFailure(f"--campaign takes the number of workers to compare with 1, at least 2 "
                               f"(got {campaign_workers})")
        click.echo(run_campaign_bench(workers=campaign_workers, echo=_info))
        return
    if physics is None and particles is None and steps is None and geometry is None:
        run_suite(neighbours or 60, echo=click.echo)  # its lines are the results
        return
    physics, particles, geometry = physics or "hydro", particles or 100_000, geometry or "3d"
    neighbours, steps = neighbours or (60 if geometry == "3d" else 20), steps or 10
    if particles <= 0 or neighbours <= 0 or steps <= 0:
        raise UsageFailure(f"--particles, --neighbours and --steps must be positive (got {particles}, {neighbours}, {steps})")
    try:
        line = run_bench(physics, particles, neighbours, steps, echo=_info, geometry=geometry)
    except ValueError as exc:
        raise UsageFailure(str(exc)) from None
    click.echo(line)


@main.command("run")
@verbosity_options
@click.argument("scene_file", type=click.Path(dir_okay=False))
@click.option("--output", "output", type=click.Path(file_okay=False), required=True,
              help="Output folder (summary.nc, log.txt, restart.npz, snapshots/).")
@click.option("--set", "overrides", multiple=True, metavar="TABLE.KEY=VALUE",
              help="Override a scene key, e.g. --set target.alpha0=1.5 (repeatable).")
@click.option("--restart", is_flag=True, help="Continue the run in --output from its last output.")
@click.option("--keys", is_flag=True, help="List every scene key with unit, default and allowed values, and exit.")
def run_cmd(scene_file, output, overrides, restart, keys):
    """Run the impact scene SCENE_FILE (TOML) and write its diagnostics to --output."""
    from .scene import describe_schema, load_scene
    if keys:
        click.echo(describe_schema())
        return
    from .engine.simulation import SimulationError
    from .run import RunCapped, run_scene
    from .scene.load import check_memory, memory_estimate
    try:
        scene = load_scene(scene_file, overrides)
        # the resource guard: the estimated memory against the limit (resolution.max_memory_gb, or half
        # of this machine's memory), before any particle is built
        check_memory(scene, scene_file)
    except _user_errors() as exc:
        raise UsageFailure(str(exc)) from None
    est = memory_estimate(scene)
    log.debug("estimated %.3g particles, %.3g GB", est["particles"], est["bytes"] / 1e9)

    def echo(line, live=False):
        if _quiet():
            return
        if live and sys.stderr.isatty():
            click.echo("\r" + line + "   ", nl=False, err=True)
        elif live:
            click.echo(line, err=True)
        else:
            log.info("%s", line)

    try:
        ds = run_scene(scene, output, restart=restart, echo=echo)
    except _user_errors() as exc:
        raise UsageFailure(str(exc)) from None
    except RunCapped as exc:  # a checkpoint: exit 4, and the command that continues it
        again = " ".join(["impactflow run", str(scene_file), "--output", str(output), "--restart",
                          *(f"--set {o}" for o in overrides)])
        click.echo(f"run {scene_file} capped t_reached={exc.t_reached:.4g} s beta={exc.beta:.4f} "
                   f"beta_change_last_fifth={exc.beta_change_last_fifth:.3g}; continue with: {again} "
                   f"(--set run.max_wall_s=S for a new cap)")
        sys.exit(4)
    except SimulationError as exc:
        click.echo(f"impactflow: run stopped: {exc}", err=True)
        sys.exit(3)
    b = ds["beta"].values
    click.echo(f"run {scene_file} t_end={float(ds.time[-1]):.4g} s steps={ds.attrs['steps']} "
               f"beta={b[-1]:.4f} ejecta_mass={float(ds['ejecta_mass'][-1]):.4g} kg "
               f"crater_depth={float(ds['crater_depth'][-1]):.3g} m energy_error={float(ds['energy_error'][-1]):.2e} "
               f"wall_s={ds.attrs['wall_time_s']:.1f}")


def _load_campaign(campaign_file, output):
    from .campaign import load_campaign
    try:
        return load_campaign(campaign_file, output=output)
    except _user_errors() as exc:
        raise UsageFailure(str(exc)) from None


@main.command("sweep")
@verbosity_options
@click.argument("campaign_file", type=click.Path(dir_okay=False))
@click.option("--output", type=click.Path(file_okay=False), default=None,
              help="Campaign folder (default: next to the campaign file, named after it).")
@click.option("--dry-run", is_flag=True, help="Print the job table and a cost estimate; run nothing.")
@click.option("--rerun-failed", is_flag=True, help="Also run the jobs that failed before.")
@click.option("--continue", "continue_capped", is_flag=True,
              help="Also resume the jobs that stopped at their wall-clock cap (status capped), each from its restart "
                   "file with a new cap (run.max_wall_s, or --max-wall-s).")
@click.option("--max-wall-s", type=click.FloatRange(min=0.0), default=None, metavar="S",
              help="The wall-clock cap of every job this sweep runs, in s (0: none; default: run.max_wall_s of the "
                   "campaign file). A cosmetic key: the job ids stay the same.")
@click.option("--workers", type=int, default=None, help="Worker processes (default: execution.workers).")
@click.option("--threads-per-job", type=int, default=None, help="numba threads per job (NUMBA_NUM_THREADS).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Use an existing dask scheduler (default: $DASK_SCHEDULER_ADDRESS, then execution.scheduler).")
@click.option("--refine", "refine_var", default=None, metavar="VARIABLE",
              help="After the sweep, add points along a numeric axis where linear interpolation of this campaign.nc "
                   "variable (e.g. beta) between neighbours is uncertain by more than --tolerance, or its error bars "
                   "do not resolve the change, and run them; repeat until nothing is added or --max-new is reached.")
@click.option("--tolerance", type=float, default=0.05, show_default=True,
              help="With --refine: the relative tolerance of the interpolation.")
@click.option("--max-new", type=click.IntRange(min=1), default=4, show_default=True,
              help="With --refine: at most this many new axis values in all.")
@click.option("--refine-axis", default=None, metavar="AXIS",
              help="With --refine: the axis to refine (default: the campaign's only numeric, non-resolution axis).")
def sweep_cmd(campaign_file, output, dry_run, rerun_failed, continue_capped, max_wall_s, workers, threads_per_job,
              scheduler, refine_var, tolerance, max_new, refine_axis):
    """Run every job of CAMPAIGN_FILE that is not done, on dask; reduce into campaign.nc.

    A job that reaches its wall-clock cap is capped, not failed: its results up to the time it
    reached are in campaign.nc, and --continue resumes it.  Raising run.end_time in the campaign
    file continues every job from its restart file (the same job ids)."""
    try:
        from .campaign import cost_estimate, job_table, sweep
        camp = _load_campaign(campaign_file, output)
    except KeyboardInterrupt:  # Ctrl-C while the campaign is read: nothing was started
        click.echo("# interrupted (Ctrl-C) before any job started")
        sys.exit(130)
    if dry_run:
        from .campaign.execute import job_memory
        est = cost_estimate(camp)
        for (jid, params, state, _), c in zip(job_table(camp), est):
            click.echo(f"{jid}  {state:9s} ~{c:8.1f} core-s  " + "  ".join(f"{k}={v}" for k, v in params.items()))
        w = workers or camp.execution["workers"]
        click.echo(f"# {len(camp.jobs)} jobs, estimated {sum(est):.0f} core-s, about {sum(est) / w:.0f} s on {w} workers")
        rows = job_memory(camp, workers, scheduler)
        job, mem, limit, source = max(rows, key=lambda r: r[1]["bytes"] / r[2])
        over = sum(r[1]["bytes"] > r[2] for r in rows)
        click.echo(f"# memory: the largest job ({job.id}) ~{mem['bytes'] / 1e9:.3g} GB for {mem['particles']:.3g} "
                   f"particles, limit {limit / 1e9:.3g} GB ({source})"
                   + (f"; {over} job(s) over it: the sweep would refuse to start" if over else ""))
        return
    from .campaign.execute import SweepInterrupted
    if continue_capped:
        from .campaign.store import job_records
        counts = {}
        for _, rec in job_records(camp):
            counts[rec["state"]] = counts.get(rec["state"], 0) + 1
        if not counts.get("capped"):
            click.echo(f"# --continue: no job of {campaign_file} stopped at its wall-clock cap (capped); nothing to "
                       f"continue (" + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())) + ")")
            return
    axis = None
    if refine_var is not None:  # bad --refine input stops here, before any compute
        from .campaign.reduce import FINAL_VARIABLES
        from .campaign.refine import RefineError
        from .campaign.refine import refine_axis as refine_axis_of
        if not tolerance > 0:
            raise UsageFailure(f"--tolerance {tolerance!r}: expected a relative tolerance > 0 (e.g. 0.05)")
        allowed = [k for k in FINAL_VARIABLES if k not in ("end_time", "impact_spacing", "beta_ejecta_direction_flag")] + [
            "beta_scaling"]
        if refine_var not in allowed:
            raise UsageFailure(f"--refine {refine_var!r}: not a campaign.nc variable on the grid; allowed: "
                               + ", ".join(allowed))
        try:
            axis = refine_axis_of(camp, refine_axis)
        except RefineError as exc:
            raise UsageFailure(str(exc)) from None
    # a bar over the jobs on a terminal; off it (scripts, pipes, batch logs) the [k/n] lines alone
    bar = sys.stdout.isatty() and not _quiet()

    def run(camp):
        try:
            return sweep(camp, echo=_info, rerun_failed=rerun_failed, workers=workers,
                         threads_per_job=threads_per_job, scheduler=scheduler, bar=bar,
                         continue_capped=continue_capped, max_wall_s=max_wall_s)
        except _user_errors() as exc:
            raise UsageFailure(str(exc)) from None
        except SweepInterrupted:  # the sweep has marked its jobs cancelled and said so in one line
            sys.exit(130)
        except KeyboardInterrupt:  # before or after the jobs (store, reduction): nothing was running
            click.echo("# interrupted (Ctrl-C); run the same command to continue")
            sys.exit(130)

    ds = run(camp)
    if axis is not None:
        ds = _refine_loop(campaign_file, output, camp, ds, run, axis, refine_var, tolerance, max_new)
        camp = _load_campaign(campaign_file, output)
    click.echo(f"sweep {campaign_file} jobs={ds.attrs['jobs']} ok={ds.attrs['jobs_ok']} "
               f"failed={ds.attrs['jobs_failed']} capped={ds.attrs['jobs_capped']} -> {camp.output / 'campaign.nc'}")
    if ds.attrs["jobs_capped"]:
        click.echo(f"# {ds.attrs['jobs_capped']} job(s) stopped at their wall-clock cap, their results as far as they "
                   f"got are in campaign.nc; continue them with: impactflow sweep {campaign_file} --continue "
                   f"[--max-wall-s S]")
    if ds.attrs["jobs_failed"]:
        # exit codes: 0 every job done, 1 some jobs failed (reasons in `impactflow status`),
        # 2 bad input or the folder in use by another sweep (nothing run), 130 interrupted
        sys.exit(1)


def _refine_loop(campaign_file, output, camp, ds, run, axis, var, tolerance, max_new):
    """Rounds of `sweep --refine`: propose points (campaign.refine), record them in refined.json, run them."""
    from .campaign.refine import propose, record, refined_points
    added = sum(1 for p in refined_points(camp.output) if p["axis"] == axis)
    new = 0
    for round_no in itertools.count(1 + max((p["round"] for p in refined_points(camp.output)), default=0)):
        if ds.attrs["jobs_failed"]:
            click.echo(f"# --refine: stopped, {ds.attrs['jobs_failed']} job(s) failed (impactflow status "
                       f"{campaign_file})")
            break
        if new >= max_new:
            click.echo(f"# --refine: --max-new {max_new} reached")
            break
        points = propose(ds, axis, var, tolerance, max_new - new)
        if not points:
            click.echo(f"# --refine: every interval of {axis} is within the tolerance {tolerance:g} of {var}: "
                       f"nothing to add")
            break
        record(camp.output, axis, var, tolerance, points, round_no)
        for p in points:
            click.echo(f"# --refine round {round_no}: {axis} = {p['value']:g} (between {p['between'][0]:g} and "
                       f"{p['between'][1]:g}): " + "; ".join(p["reasons"]))
        new += len(points)
        camp = _load_campaign(campaign_file, output)
        ds = run(camp)
    click.echo(f"# --refine: {new} value(s) of {axis} added this time, {added + new} in all "
               f"({camp.output / 'refined.json'})")
    return ds


@main.command("status")
@verbosity_options
@click.argument("campaign_file", type=click.Path(dir_okay=False))
@click.option("--output", type=click.Path(file_okay=False), default=None, help="Campaign folder.")
def status_cmd(campaign_file, output):
    """List the jobs of CAMPAIGN_FILE: done, capped, failed (with the reason), pending, running; for each with
    results the time it reached, beta there and beta's change over the last fifth of its run."""
    from .campaign import lock_holder
    from .campaign.lock import describe_holder
    camp = _load_campaign(campaign_file, output)
    holder = lock_holder(camp.output)
    if holder:
        click.echo(f"# a sweep is running on {camp.output}: {describe_holder(holder)}")
    from .campaign.store import _status_record, job_progress, job_records
    end_times = {job.id: job.scene["run"]["end_time"] for job in camp.jobs}
    counts = {}
    for job, rec in job_records(camp):
        jid, params, state, reason = job.id, job.params, rec["state"], rec["reason"]
        counts[state] = counts.get(state, 0) + 1
        jdir = camp.job_dir(job)
        extra = ""
        if rec["t_reached"] is not None and state != "running":
            # where its results stand: the last output of its summary.nc
            change = rec["beta_change_last_fifth"]
            extra += (f"  t = {rec['t_reached']:.4g} s beta = {rec['beta']:.4f} last fifth "
                      + (f"{100 * change:.2g} %" if change is not None and change == change else "n/a")
                      + ("  settled" if rec["end_reason"] == "beta_settled" else ""))
        if state in ("running", "cancelled"):
            # how far it got: the last progress line of its log (run.py writes one every 2 s)
            prog = job_progress(jdir, end_times.get(jid))
            if prog:
                eta = f", ETA {prog['eta_s']:.0f} s" if prog["eta_s"] is not None and state == "running" else ""
                extra = f"  {prog['percent']:5.1f} % done{eta} (t = {prog['t']:.4g} s, log {prog['age_s']:.0f} s ago)"
            if state == "running" and not holder:
                extra += "  [no sweep holds the folder: stopped; sweep again to continue]"
        if reason and state not in ("ok", "capped"):
            extra += f"  ({reason})"
        if state == "capped":
            extra += "  [wall-clock cap: sweep --continue resumes it]"
        if state == "failed" and _status_record(jdir).get("traceback"):
            extra += f"  [traceback: {jdir / 'log.txt'}]"
        click.echo(f"{jid}  {state:9s} " + "  ".join(f"{k}={v}" for k, v in params.items()) + extra)
    click.echo("# " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))


@main.command("report")
@verbosity_options
@click.argument("source", type=click.Path(dir_okay=False, exists=True))
@click.option("--output", type=click.Path(file_okay=False), default=None, help="Report folder (default: CAMPAIGN/report).")
def report_cmd(source, output):
    """Figures and a Markdown report from a campaign file or its campaign.nc."""
    from .campaign.report import make_report
    try:
        files = make_report(source, output)
    except _user_errors() as exc:
        raise UsageFailure(str(exc)) from None
    for f in files:
        click.echo(str(f))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
