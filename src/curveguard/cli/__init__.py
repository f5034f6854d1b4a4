"""The ``curveguard`` command line: parse, call the library, map errors to exit codes.

Commands by task, in the order ``--help`` shows them: ride (analyze, align, demo, live), plan, map
(profile, match), learn (train, eval, export, dataset), simulate (sim). Every failure a user can
cause is printed as one line, ``curveguard: error: …``, on stderr, with a non-zero exit status (2
for bad input, 3 for a solver that could not run); Ctrl-C exits 130 and SIGTERM 143.
"""

from __future__ import annotations

import signal
import sys
from typing import Annotated

import typer

from curveguard.cli import learn, live, plan, ride, sim
from curveguard.cli import map as map_commands
from curveguard.cli._common import err, out
from curveguard.errors import CurveguardError

app = typer.Typer(
    name="curveguard",
    help="Curve warning for motorcycles: plan the road ahead and warn when it needs hard braking now.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
ride.register(app, "Ride")
live.register(app, "Ride")
plan.register(app, "Plan")
map_commands.register(app, "Map")
learn.register(app, "Learn")
sim.register(app, "Simulate")


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        out.print(f"curveguard {version('curveguard')}", markup=False, highlight=False)
        raise typer.Exit()


@app.callback()
def _root(
    _show_version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit."),
    ] = False,
) -> None:
    """Curve warning for motorcycles: plan the road ahead and warn when it needs hard braking now."""


INTERRUPTED = {130: "interrupted (SIGINT)", 143: "stopped (SIGTERM)"}


def _terminate(_signum: int, _frame: object) -> None:
    """SIGTERM as an orderly exit (status 143): the blocks that write outputs clean up behind it."""
    raise SystemExit(143)


def main() -> None:
    """Entry point: run the app, turning every user-facing error into one line and an exit code.
    (Usage errors are reported by the command-line parser itself, with exit status 2.) Ctrl-C
    exits 130 and SIGTERM 143, each with one line; neither leaves anything under an output's name
    that was not finished."""
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _terminate)
    try:
        app()
    except CurveguardError as exc:
        err.print(f"curveguard: error: {exc}")
        sys.exit(exc.exit_code)
    except SystemExit as exc:
        if exc.code in INTERRUPTED:
            said = f"curveguard: {INTERRUPTED[exc.code]}; outputs not finished were not written"
            err.print(said)
        raise
