"""Shared pieces of the CLI: output, options, progress bar."""

from __future__ import annotations

import json
import sys

import typer

__all__ = ["JsonOption", "PlainProgress", "QuietOption", "emit", "progress", "seed_option"]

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


def progress(quiet: bool, interval: float = 10.0):
    """Progress on stderr: a rich bar on a terminal, a plain line every ``interval`` s off one.

    Nothing at all with ``quiet``. Both kinds offer ``add_task(description, total)``
    and ``advance(task)`` and are context managers.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
    console = Console(stderr=True)
    if not quiet and not console.is_terminal:
        return PlainProgress(interval)
    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), console=console, disable=quiet)


class PlainProgress:
    """Progress for logs: one line ``description: done/total, elapsed`` at most every ``interval`` s.

    A line is also written when a task completes, so a log always shows the end.
    """

    def __init__(self, interval: float = 10.0):
        self.interval = float(interval)
        self._tasks: list[list] = []        # [description, total, done]

    def __enter__(self) -> "PlainProgress":
        import time
        self._started = self._last = time.monotonic()
        return self

    def __exit__(self, *exc) -> None:
        return None

    def add_task(self, description: str, total: int | None = None) -> int:
        self._tasks.append([description, total, 0])
        return len(self._tasks) - 1

    def advance(self, task: int, step: int = 1) -> None:
        import time
        entry = self._tasks[task]
        entry[2] += step
        now = time.monotonic()
        if now - self._last >= self.interval or entry[2] == entry[1]:
            self._last = now
            total = "" if entry[1] is None else f"/{entry[1]}"
            sys.stderr.write(f"{entry[0]}: {entry[2]}{total}, {now - self._started:.0f} s\n")
            sys.stderr.flush()
