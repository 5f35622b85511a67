"""Shared pieces of the CLI: output, options, progress bar."""

from __future__ import annotations

import json
import sys

import typer

__all__ = ["JsonOption", "QuietOption", "emit", "progress", "seed_option"]

JsonOption = typer.Option(False, "--json", help="Print one JSON object on stdout.")
QuietOption = typer.Option(False, "--quiet", "-q", help="No progress bar.")


def seed_option(help: str):
    """``--seed``: a non-negative integer (numpy's and scikit-learn's seeds must be)."""
    return typer.Option(0, "--seed", min=0, help=help)


def emit(document: dict, as_json: bool, lines: list[str]) -> None:
    """Print ``document`` as JSON, or the human-readable ``lines``."""
    if as_json:
        sys.stdout.write(json.dumps(document) + "\n")
    else:
        for line in lines:
            typer.echo(line)


def progress(quiet: bool):
    """A rich progress bar on a terminal (stderr); silent with ``--quiet`` or off a TTY."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
    console = Console(stderr=True)
    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), console=console,
                    disable=quiet or not console.is_terminal)
