"""Run small dense linear algebra on one thread, whatever the environment says.

The matrices of fitting (ELM read-outs, DMP forcing terms, SEDS's mixture, QP
factorisations, NiVF's constraint scans) are small: a few thousand rows, a few hundred
columns. Thread pools (BLAS, OpenMP) gain nothing on them, and on a busy machine their
spinning threads make a QR factorisation of such a matrix about a hundred times slower
(measured: 5.3 s instead of 0.04 s for fitting a DMP to ``lasa:Worm`` on two loaded
cores; k-means in SEDS's initialisation 0.4 s instead of 0.01 s; ``nivf fit`` on
``lasa:Angle`` 10.5 s instead of 1.9 s). Every public fit and roll-out therefore runs
inside :func:`single_thread`, so that a user gets the single-thread speed without
setting ``OPENBLAS_NUM_THREADS=1``; ``benchmarks/performance.py`` measures both.
Parallelism, where it pays, comes from processes over independent units (benchmark
runs, bootstrap trials) and from threads over the row blocks of large scans
(:mod:`mplearn._blocks`), each block a one-thread BLAS call.

A host program keeps its own settings: the guard records each pool's thread count on
the way in and restores exactly that count on the way out (also after an exception).
The thread that sets the limit is the one that restores it: OpenBLAS ignores changes
of its (process-wide) thread count made by other threads once one thread has set it
(measured with OpenBLAS 0.3.31), so a restore from another thread could leave the host
on one thread for good. Nested guarded calls are free; a guarded call in another
thread that starts while the limit is on runs under it and changes nothing, so while a
guarded call runs, BLAS calls of the host's other threads run on one thread too. The
pools are discovered once and again only after new modules were imported (a library
loaded later, e.g. another BLAS, joins the guard); a guarded call costs about 10
microseconds, not the 0.3 ms of a fresh ``threadpoolctl.threadpool_limits``, so that
step-by-step roll-outs can be guarded as well.
"""

from __future__ import annotations

import functools
import sys
import threading

from threadpoolctl import ThreadpoolController

__all__ = ["single_thread", "single_threaded"]

_lock = threading.Lock()
_state = {"owner": None, "limiter": None, "controller": None, "modules": -1}
_local = threading.local()


def _controller() -> ThreadpoolController:
    """The thread pools loaded now (re-scanned when ``sys.modules`` changed size)."""
    if _state["controller"] is None or len(sys.modules) != _state["modules"]:
        _state["controller"] = ThreadpoolController()
        _state["modules"] = len(sys.modules)
    return _state["controller"]


class _SingleThread:
    """Context manager behind :func:`single_thread` (re-entrant; see the module notes)."""

    def __enter__(self):
        depth = getattr(_local, "depth", 0)
        _local.depth = depth + 1
        if depth == 0:
            with _lock:
                if _state["owner"] is None:
                    _state["owner"] = threading.get_ident()
                    _state["limiter"] = _controller().limit(limits=1)
        return self

    def __exit__(self, *exc_info):
        _local.depth -= 1
        if _local.depth == 0:
            with _lock:
                if _state["owner"] == threading.get_ident():
                    _state["limiter"].restore_original_limits()
                    _state["owner"] = _state["limiter"] = None
        return False


def single_thread() -> _SingleThread:
    """Context manager: BLAS and OpenMP pools limited to one thread inside it.

    The caller's thread counts are restored on exit; nested uses are free.
    """
    return _SingleThread()


def single_threaded(function):
    """Decorator: run ``function`` inside :func:`single_thread`."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with _SingleThread():
            return function(*args, **kwargs)

    return wrapper
