"""Worker processes that die with their parent, and a pool that is cancelled, not awaited.

Every command that starts processes (``bench run``, ``bootstrap --jobs``, the comparisons
of ``bootstrap`` and ``demo``, the pad's decomposition workers) starts them here, so that:

* a worker dies with its parent even when the parent is killed with SIGKILL: Linux's
  ``PR_SET_PDEATHSIG`` and, everywhere, a watchdog thread that sees the parent's process
  id change (the worker has then been re-parented);
* a worker leaves SIGINT to its parent (the terminal sends Ctrl-C to the whole group);
* on an interrupt or any other exception, :func:`worker_pool` kills the workers at once
  instead of waiting for the tasks they run (``bootstrap --trials 2 --jobs 2`` then exits
  130 within a second of Ctrl-C, not after its trials).

multiprocessing's resource tracker of a spawn context ends by itself once no process
holds its pipe, i.e. once the parent and its workers are gone.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor

__all__ = ["DEFERRED_SIGNALS", "die_with", "kill_workers", "new_pool", "worker_pool"]

#: Signals a parent may hold while it forks workers (they arrive right after); a worker unblocks them.
DEFERRED_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def die_with(parent: int, initializer: Callable[..., object] | None = None, initargs: tuple = ()) -> None:
    """In a pool worker: leave SIGINT to ``parent``, exit as soon as it is gone, then run ``initializer``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the CLI's handler, inherited by fork
    signal.pthread_sigmask(signal.SIG_UNBLOCK, DEFERRED_SIGNALS)  # held by the parent while forking
    if sys.platform.startswith("linux"):
        import ctypes
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)
    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()
    if initializer is not None:
        initializer(*initargs)


def new_pool(n_jobs: int, *, spawn: bool = False, initializer: Callable[..., object] | None = None,
             initargs: tuple = ()) -> ProcessPoolExecutor:
    """A ``ProcessPoolExecutor`` of ``n_jobs`` workers that die with this process (:func:`die_with`).

    ``spawn`` starts them fresh (needed where this process runs threads, e.g. a server,
    or where the tasks import much that a fork would copy); ``initializer(*initargs)``
    runs in each worker after the protection is set up.
    """
    context = multiprocessing.get_context("spawn") if spawn else None
    return ProcessPoolExecutor(n_jobs, mp_context=context, initializer=die_with,
                               initargs=(os.getpid(), initializer, initargs))


def kill_workers(pool: ProcessPoolExecutor) -> None:
    """Kill ``pool``'s workers now and drop its queued tasks (what an interrupt needs)."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(OSError):
            process.kill()
    pool.shutdown(wait=False, cancel_futures=True)


@contextlib.contextmanager
def worker_pool(n_jobs: int, **options) -> Iterator[ProcessPoolExecutor]:
    """:func:`new_pool` as a context: on leaving normally the pool is shut down and waited for;
    on any exception (``KeyboardInterrupt`` included) its workers are killed at once."""
    pool = new_pool(n_jobs, **options)
    try:
        yield pool
    except BaseException:
        kill_workers(pool)
        raise
    pool.shutdown(wait=True)
