"""The ``mplearn`` command.

Every command accepts ``--json``: it then prints exactly one JSON object on stdout and
nothing else there. Bad input (a ``ValueError``/``TypeError`` from the library, a
usage error) becomes one line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import sys
from typing import Optional

import typer
from typer.exceptions import TyperException

from mplearn import __version__
from mplearn.cli._bench import bench_app
from mplearn.cli._bootstrap import bootstrap
from mplearn.cli._coarticulate import coarticulate
from mplearn.cli._common import JsonOption, emit
from mplearn.cli._data import data_app
from mplearn.cli._decompose import decompose
from mplearn.cli._demo import demo
from mplearn.cli._dmp import dmp_app
from mplearn.cli._library import library_app
from mplearn.cli._nivf import nivf_app
from mplearn.cli._robot import robot_app
from mplearn.cli._seds import seds_app
from mplearn.cli._serve import serve

app = typer.Typer(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False,
                  rich_markup_mode="markdown",
                  help="Learn movement primitives from demonstrations.")
app.add_typer(data_app, name="data")
app.add_typer(dmp_app, name="dmp")
app.add_typer(nivf_app, name="nivf")
app.add_typer(seds_app, name="seds")
app.add_typer(bench_app, name="bench")
app.add_typer(robot_app, name="robot")
app.add_typer(library_app, name="library")
app.command("demo")(demo)
app.command("decompose")(decompose)
app.command("coarticulate")(coarticulate)
app.command("bootstrap")(bootstrap)
app.command("serve")(serve)


@app.command("version")
def version(as_json: bool = JsonOption):
    """Print the mplearn version."""
    emit({"version": __version__}, as_json, [__version__])


def main(argv: Optional[list[str]] = None) -> None:
    """Entry point: run the CLI, turning bad input into one line on stderr and exit 2."""
    try:
        app(args=argv, prog_name="mplearn", standalone_mode=False)
    except typer.Exit as stop:
        sys.exit(stop.exit_code)
    except typer.Abort:
        typer.echo("mplearn: aborted", err=True)
        sys.exit(130)
    except TyperException as error:  # usage errors: unknown option, missing argument, ...
        if not error.format_message():  # no arguments at all: the help was shown
            sys.exit(2)
        hint = f" (see '{error.ctx.command_path} --help')" if getattr(error, "ctx", None) else ""
        typer.echo(f"mplearn: error: {error.format_message()}{hint}", err=True)
        sys.exit(2)
    except (ValueError, TypeError, OSError) as error:
        message = " ".join(str(error).split()) or type(error).__name__
        typer.echo(f"mplearn: error: {message}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
