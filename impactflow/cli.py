"""The `impactflow` command line: verify, materials, bench (and, as they land, run, sweep, status, report).

Bad input (an unknown problem, material or --set key, a non-positive
resolution) prints one line naming the value and the allowed ones and exits
with code 2, without a traceback.
"""
import sys

import click


class UsageFailure(click.ClickException):
    """A one-line user error, exit code 2."""

    exit_code = 2

    def show(self, file=None):
        click.echo(f"impactflow: error: {self.format_message()}", err=True)


def _user_errors():
    from .materials import MaterialError
    from .verification.registry import VerificationError
    return (MaterialError, VerificationError)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="impactflow")
def main():
    """impactflow: SPH impacts into porous brittle solids, and campaigns of them."""


@main.command()
@click.argument("name", required=False)
@click.option("--list", "list_", is_flag=True, help="List the verification problems and their parameters.")
@click.option("--resolution", type=int, default=None, help="Problem resolution (particle count or particles per axis).")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="Override a problem parameter (repeatable).")
@click.option("--output", type=click.Path(dir_okay=False), default=None, help="Write the final particles to this netCDF file.")
def verify(name, list_, resolution, overrides, output):
    """Run the verification problem NAME against its analytic solution."""
    from . import verification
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
@click.option("--physics", type=click.Choice(["hydro", "solid", "porous"]), default="hydro", show_default=True)
@click.option("--particles", type=int, default=100_000, show_default=True, help="Particle count N.")
@click.option("--neighbours", type=int, default=60, show_default=True, help="Mean neighbour count K.")
@click.option("--steps", type=int, default=10, show_default=True, help="Timed steps.")
def bench(physics, particles, neighbours, steps):
    """Benchmark a 3-D problem; prints one 'bench ...' line last."""
    from .bench import run_bench
    if particles <= 0 or neighbours <= 0 or steps <= 0:
        raise UsageFailure(f"--particles, --neighbours and --steps must be positive (got {particles}, {neighbours}, {steps})")
    try:
        line = run_bench(physics, particles, neighbours, steps, echo=click.echo)
    except ValueError as exc:
        raise UsageFailure(str(exc)) from None
    click.echo(line)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
