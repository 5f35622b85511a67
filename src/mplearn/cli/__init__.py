"""The ``mplearn`` command.

Every command accepts ``--json``: it then prints exactly one strict JSON object on stdout
and nothing else there. Bad input (an :class:`mplearn.MplearnError` from the library's
checks, a usage error, a file that cannot be read) becomes one line on stderr and exit
status 2, never a traceback; any other exception is a bug and exits 70; Ctrl-C exits 130
(see :func:`main`). Option defaults are read from the library (the estimators'
``__init__`` signatures), never copied.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import shlex
import signal
import sys
import threading
import traceback
import warnings

import typer
from typer.exceptions import TyperException

from mplearn import __version__
from mplearn._errors import MplearnError
from mplearn.cli._bench import bench_app
from mplearn.cli._bootstrap import bootstrap
from mplearn.cli._coarticulate import coarticulate
from mplearn.cli._common import RESUMABLE_COMMANDS, JsonOption, emit, show_flags_as_flags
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
_RECEIVED: list[int] = []
#: exit status of an internal error (a bug): EX_SOFTWARE of sysexits.h, distinct from bad input's 2
BUG_STATUS = 70
show_flags_as_flags()


@app.callback()
def _root(debug: bool = typer.Option(False, "--debug", help="Show the traceback of an internal error "
                                                            "(accepted anywhere on the command line).")):
    """Learn movement primitives from demonstrations."""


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


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split()) or type(error).__name__


def _input_of(argv: list[str]) -> str:
    """The command line, shortened, to name the input that exhausted a resource."""
    text = shlex.join(argv)
    return text if len(text) <= 200 else text[:197] + "..."


def _on_signal(signum, frame):
    _RECEIVED.append(signum)
    if len(_RECEIVED) == 1:  # later ones (``timeout`` signals the process and its group) wait for the cleanup
        raise KeyboardInterrupt


@contextlib.contextmanager
def _interruptible():
    """SIGINT and SIGTERM raise KeyboardInterrupt (so temporary files and workers are cleaned up)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def _interrupted(argv: list[str]) -> None:
    signum = _RECEIVED[-1] if _RECEIVED else signal.SIGINT
    resumable = any(tuple(argv[:len(path)]) == path for path in RESUMABLE_COMMANDS)
    hint = "; rerun the same command to resume" if resumable else ""
    typer.echo(f"mplearn: interrupted{hint}", err=True)
    sys.exit(128 + int(signum))


def _choose_agg() -> None:
    """The command only writes picture files: matplotlib's non-interactive Agg backend.

    Chosen for this process only (the library never changes the backend); cheap when
    matplotlib is not imported yet, since the variable is read at its import.
    """
    if "matplotlib" in sys.modules:
        import matplotlib
        matplotlib.use("Agg")
    else:
        os.environ["MPLBACKEND"] = "Agg"


#: glibc's mallopt parameters (malloc.h) and the values the command sets
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_TRIM_BYTES, _MMAP_BYTES = 256 * 2**20, 32 * 2**20


def _keep_freed_memory() -> bool:
    """The command keeps freed memory for its next arrays (glibc; elsewhere nothing changes).

    glibc's malloc gives arrays above its mmap threshold (128 KiB at first, adapting up
    to 32 MiB) fresh pages and returns a free heap top above its trim threshold to the
    kernel, so a fit that allocates arrays of a few MiB round after round pays one page
    fault per 4 KiB page per array, every round: about 17 000 faults in
    ``nivf fit --lyapunov elm`` on ``lasa:Angle`` (5 000 with these settings), and up to
    0.3 s of system time on a busy machine. The command is a program of its own, so it
    sets the thresholds (arrays up to 32 MiB from the heap, a free top kept up to
    256 MiB); the library leaves a host program's allocator alone. Returns whether the
    settings were applied.
    """
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return False
    return bool(libc.mallopt(_M_MMAP_THRESHOLD, _MMAP_BYTES)) and bool(libc.mallopt(_M_TRIM_THRESHOLD, _TRIM_BYTES))


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI; every failure ends in one line on stderr and an exit status.

    * bad input (an :class:`mplearn.MplearnError`, e.g. a check of the library, a missing
      extra; an ``OSError`` of a file; usage errors): exit 2;
    * ``MemoryError``/``RecursionError``: exit 2, naming the command line;
    * SIGINT: exit 130 (SIGTERM: 143), saying whether rerunning resumes;
    * anything else, a plain ``ValueError`` or ``TypeError`` included, is a bug: one line
      "this is a bug, please report it", exit :data:`BUG_STATUS` (70); the traceback is
      shown with ``--debug`` (anywhere on the line) or ``MPLEARN_DEBUG=1``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv or os.environ.get("MPLEARN_DEBUG", "") not in ("", "0")
    argv = [arg for arg in argv if arg != "--debug"]
    _RECEIVED.clear()
    _choose_agg()
    _keep_freed_memory()
    try:
        with _interruptible(), warnings.catch_warnings():
            # numpy's arithmetic warnings (an empty mean, a division by zero) would precede
            # the one line of a refusal; results are checked for finiteness instead
            warnings.filterwarnings("ignore", category=RuntimeWarning, module=r"numpy(\.|$)")
            status = app(args=argv, prog_name="mplearn", standalone_mode=False)
    except typer.Exit as stop:
        sys.exit(stop.exit_code)
    except (typer.Abort, KeyboardInterrupt):
        _interrupted(argv)
    except TyperException as error:  # usage errors: unknown option, missing argument, ...
        if not error.format_message():  # no arguments at all: the help was shown
            sys.exit(2)
        context = getattr(error, "ctx", None)
        hint = f" (see '{context.command_path} --help')" if context else ""
        message = " ".join(error.format_message().split())
        typer.echo(f"mplearn: error: {message}{hint}", err=True)
        sys.exit(2)
    except (MplearnError, OSError) as error:
        typer.echo(f"mplearn: error: {_one_line(error)}", err=True)
        sys.exit(2)
    except (MemoryError, RecursionError) as error:
        what = "out of memory" if isinstance(error, MemoryError) else "input nested too deeply"
        typer.echo(f"mplearn: error: {what} while running '{_input_of(argv)}'; "
                   "the input is too large for this machine", err=True)
        sys.exit(2)
    except Exception as error:
        if debug:
            traceback.print_exc()
        typer.echo(f"mplearn: internal error, this is a bug, please report it: {type(error).__name__}: "
                   f"{_one_line(error)}" + ("" if debug else " (rerun with --debug for the traceback)"),
                   err=True)
        sys.exit(BUG_STATUS)
    if status == 130 or _RECEIVED:  # typer turns KeyboardInterrupt into Exit(130), returned here
        _interrupted(argv)
    if isinstance(status, int) and status:
        sys.exit(status)


if __name__ == "__main__":
    main()
