"""The ``mplearn`` console script: Ctrl-C from its first instant ends in one line and 130.

A signal handler is installed before anything heavy is imported (numpy, scipy, typer take
about a second), so SIGINT or SIGTERM during start-up or during the interpreter's shutdown
prints ``mplearn: interrupted`` and exits ``128 + signal``, never a traceback. While a
command runs, :func:`mplearn.cli.main` installs its own handler, which lets ``finally``
blocks clean up (temporary files, worker processes), and puts this one back afterwards.
"""

import os
import signal
import sys


def _quiet_exit(signum, frame):
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os.write(2, b"mplearn: interrupted\n")
    os._exit(128 + signum)


def main() -> None:
    """Run :func:`mplearn.cli.main` with start-up and shutdown covered by :func:`_quiet_exit`."""
    for number in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(number) is not signal.SIG_IGN:   # a background job of a script keeps ignoring it
            signal.signal(number, _quiet_exit)
    from mplearn.cli import main as run
    run()
