"""Shared pieces of the CLI: strict JSON output, checked options, progress bar, interrupts.

Helpers for every command:

* :func:`emit` prints one **strict** JSON object (non-finite floats become ``null``,
  numpy scalars and arrays plain numbers and lists, paths strings), or text lines.
* :func:`bounded_int_option` is an integer option with a minimum and a named resource
  limit (:mod:`mplearn._limits`); a value above it is refused before any work, with a
  message that names the limit and how to lift it.
* :func:`output_option` is a path option checked at once (suffix, folder exists or can be
  created, writable), so a bad ``--out`` never costs the work before it.
* :data:`RESUMABLE_COMMANDS` lists the commands that resume when rerun; an interrupted
  one says so (known from the command line, so even an interrupt during start-up).
* :func:`default_of` reads a default from the library (an ``__init__`` signature), so an
  option never repeats a literal that the library may change.
"""

from __future__ import annotations

import inspect
import json
import math
import sys
from pathlib import Path
from typing import Any

import typer

from mplearn._errors import MplearnTypeError

__all__ = ["default_of", "show_flags_as_flags", "JsonOption", "PlainProgress", "heartbeat", "QuietOption", "emit",
           "progress", "seed_option", "to_json", "bounded_int_option", "output_option", "PICTURE_SUFFIXES",
           "RESUMABLE_COMMANDS"]

JsonOption = typer.Option(False, "--json", help="Print one JSON object on stdout.")
QuietOption = typer.Option(False, "--quiet", "-q", help="No progress bar.")
PICTURE_SUFFIXES = (".png", ".pdf", ".svg")
#: command paths (the words after ``mplearn``) that resume an interrupted run when rerun
RESUMABLE_COMMANDS = {("bench", "run")}


def default_of(function: Any, name: str) -> Any:
    """The default of parameter ``name`` of ``function`` (a class: its ``__init__``).

    Raises ``LookupError`` when the parameter does not exist or has no default, so that
    a renamed parameter fails at import of the command, not silently.
    """
    parameter = inspect.signature(function).parameters.get(name)
    if parameter is None or parameter.default is inspect.Parameter.empty:
        raise LookupError(f"{getattr(function, '__qualname__', function)} has no parameter {name!r} with a default")
    return parameter.default


def show_flags_as_flags() -> None:
    """Drop the ``<bool>`` type that typer's rich help prints after a flag (``--json <bool>``).

    A flag takes no value, so the help must not show one; typer's plain help already
    omits it, its rich panels do not (typer 0.29). Idempotent.
    """
    from typer.core import TyperOption
    original = TyperOption.display_type_rich
    if getattr(original, "_mplearn_flags", False):
        return

    def display_type_rich(self, ctx):
        return None if self.is_flag or self.count else original(self, ctx)
    display_type_rich._mplearn_flags = True  # type: ignore[attr-defined]
    TyperOption.display_type_rich = display_type_rich  # type: ignore[method-assign]


def seed_option(help: str):
    """``--seed``: an integer in ``[0, 2**32)`` (scikit-learn's and numpy's legacy seeds must be)."""
    return typer.Option(0, "--seed", min=0, max=2**32 - 1, help=help)


def bounded_int_option(default, *flags: str, help: str, minimum: int | None = 1, limit: str):
    """An integer option in ``[minimum, limit]``; ``limit`` names an entry of ``mplearn._limits.LIMITS``.

    ``None`` (an unset optional option) passes; ``minimum=None`` leaves the lower bound to
    the library's own check. The limit is read when the command runs,
    so ``MPLEARN_LIMIT_<limit>`` lifts it.
    """
    def check(value):
        from mplearn._limits import limit as current
        from mplearn._limits import limit_message
        if value is None:
            return value
        if minimum is not None and value < minimum:
            raise typer.BadParameter(f"must be at least {minimum}, got {value}")
        if value > current(limit):
            raise typer.BadParameter(limit_message(limit, None, value))
        return value
    return typer.Option(default, *flags, help=help, callback=check)


def output_option(default, *flags: str, help: str, suffixes=None, folder: bool = False):
    """A path option checked before the work (see :func:`mplearn._atomic.check_writable`)."""
    def check(value):
        from mplearn._atomic import check_writable
        if value is None:
            return value
        try:
            return check_writable(value, suffixes, name=flags[0], allow_folder=folder)
        except ValueError as error:
            raise typer.BadParameter(str(error)) from None
    return typer.Option(default, *flags, help=help, callback=check)


def to_json(value):
    """``value`` with non-finite floats as ``None`` and numpy/path values as plain JSON types."""
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set)):
        return [to_json(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return to_json(value.tolist())
    raise MplearnTypeError(f"cannot write {type(value).__name__} as JSON")


def emit(document: dict, as_json: bool, lines: list[str]) -> None:
    """Print ``document`` as one strict JSON object, or the human-readable ``lines``."""
    if as_json:
        sys.stdout.write(json.dumps(to_json(document), allow_nan=False) + "\n")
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
    """Progress for logs: every ``interval`` s a line ``description: done/total, elapsed`` per open task.

    A line is also written when a task completes, so a log always shows the end; a task
    without a total reads ``description: still working, elapsed``. Lines go to stderr
    from a background thread, so they keep coming while one long step runs; nothing
    with ``quiet``.
    """

    def __init__(self, interval: float = 10.0, quiet: bool = False):
        import threading
        self.interval, self.quiet = float(interval), quiet
        self._tasks: list[list] = []        # [description, total, done]
        self._lock, self._stop = threading.Lock(), threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)

    def __enter__(self) -> PlainProgress:
        import time
        self._started = time.monotonic()
        if not self.quiet:
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()

    def _beat(self) -> None:
        while not self._stop.wait(self.interval):
            with self._lock:
                for entry in self._tasks:
                    if entry[1] is None or entry[2] < entry[1]:
                        self._write(entry)

    def _write(self, entry: list) -> None:
        import time
        elapsed = time.monotonic() - self._started
        state = "still working" if entry[1] is None else f"{entry[2]}/{entry[1]}"
        sys.stderr.write(f"{entry[0]}: {state}, {elapsed:.0f} s\n")
        sys.stderr.flush()

    def add_task(self, description: str, total: int | None = None) -> int:
        with self._lock:
            self._tasks.append([description, total, 0])
            return len(self._tasks) - 1

    def advance(self, task: int, step: int = 1) -> None:
        with self._lock:
            entry = self._tasks[task]
            entry[2] += step
            if entry[2] == entry[1] and not self.quiet:
                self._write(entry)


def heartbeat(label: str, quiet: bool = False, interval: float = 10.0) -> PlainProgress:
    """Around a long step without a progress bar: ``label: still working, N s`` every ``interval`` s.

    On stderr (``--json`` keeps stdout clean), so that no command runs a minute without
    saying so; silent with ``quiet``. Use as a context manager.
    """
    bar = PlainProgress(interval, quiet)
    bar.add_task(label)
    return bar
