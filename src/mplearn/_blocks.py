"""Row blocks of a large evaluation, computed on the machine's cores.

Scans of a hidden layer over thousands of points (NiVF's 5000 constraint candidates
per round, its refinement and check grids, an L_ELM candidate's gradient there) are
done block by block: :data:`BLOCK_ROWS` rows at a time, each block finished while its
(block, R) arrays stay in the cache. The blocks are independent and numpy's
element-wise loops and matrix products release the GIL, so :func:`for_each_block`
hands them to a small pool of threads, one per core the process may use (at most
:data:`MAX_THREADS`). Each block is computed by the same operations on the same rows
wherever it runs, so the results are bit for bit those of the serial loop.

BLAS stays on one thread per call (:mod:`mplearn._threads`); these threads split the
rows instead, which pays on small matrices where a threaded BLAS loses. A worker
process of a process pool (bootstrap trials, benchmark runs, server jobs, Dask
workers) runs beside as many others as there are cores, so there the scans stay on
the calling thread unless :func:`set_scan_threads` says otherwise; a thread of the pool runs
nested scans serially.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from mplearn._errors import MplearnValueError

__all__ = ["BLOCK_ROWS", "MAX_THREADS", "ROW_GROUP", "block_rows", "for_each_block", "set_scan_threads"]

#: Most rows per block: (1024, 100) float64 states are 0.8 MB, so a block stays in the
#: cache between its steps and its memory is reused.
BLOCK_ROWS = 1024

#: Rows per block are a multiple of this: BLAS kernels compute rows in groups of 4 to 16,
#: so a row's numbers are those of any other such split (checked on 2-D to 7-D layers of
#: 100 and 300 neurons: bit for bit equal to blocks of 1024).
ROW_GROUP = 16

#: Most threads a scan uses, however many cores there are: beyond, a 2-D NiVF's scans
#: (8 to 40 blocks) have too few blocks to share.
MAX_THREADS = 8

_state: dict = {"threads": None, "pool": None}
_local = threading.local()
_lock = threading.Lock()


def _available_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def set_scan_threads(n: int | None) -> None:
    """Set the threads of mplearn's large scans from now on (process-wide; call it between
    scans, not while another thread runs one).

    Parameters
    ----------
    n : int or None
        ``n >= 1`` threads (1: every scan on the calling thread), or None for the
        default: one per core the process may use, at most :data:`MAX_THREADS`, and
        one in a worker process of a process pool.

    Raises
    ------
    ValueError
        If ``n`` is neither None nor a positive integer.
    """
    if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1):
        raise MplearnValueError(f"scan threads must be a positive integer or None, got {n!r}")
    with _lock:
        _state["threads"] = None if n is None else int(n)
        _drop_pool()


def _threads() -> int:
    chosen = _state["threads"]
    if chosen is not None:
        return chosen
    if multiprocessing.parent_process() is not None:
        return 1
    return min(_available_cores(), MAX_THREADS)


def _drop_pool() -> None:
    pool, _state["pool"] = _state["pool"], None
    if pool is not None:
        pool.shutdown(wait=False)


def _pool(threads: int) -> ThreadPoolExecutor:
    with _lock:
        if _state["pool"] is None:
            _state["pool"] = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="mplearn-scan",
                                                initializer=_mark_worker)
        return _state["pool"]


def _mark_worker() -> None:
    _local.worker = True


def _after_fork_in_child() -> None:
    """A forked child has the parent's pool object but none of its threads, and maybe a
    lock that a parent's thread held: it starts afresh."""
    global _lock
    _lock = threading.Lock()
    _state["pool"] = None


os.register_at_fork(after_in_child=_after_fork_in_child)


def block_rows(n_rows: int) -> int:
    """Rows per block of a scan of ``n_rows`` rows: at most :data:`BLOCK_ROWS`, a multiple
    of :data:`ROW_GROUP`, and at least 2, 4 or 8 blocks from 1024, 2048 or 4096 rows on,
    of nearly equal size, so that they spread evenly over 2, 4 or 8 threads (5000 NiVF
    candidates: 8 blocks of 640 rows, where blocks of 1024 would leave one of two threads
    a block more). A function of ``n_rows`` alone: one thread and many split alike.
    """
    n_rows = int(n_rows)
    splits = 8 if n_rows >= 4096 else 4 if n_rows >= 2048 else 2 if n_rows >= 1024 else 1
    n_blocks = max(_ceil_div(n_rows, BLOCK_ROWS), splits)
    return max(ROW_GROUP, _ceil_div(_ceil_div(n_rows, n_blocks), ROW_GROUP) * ROW_GROUP)


def _ceil_div(a: int, b: int) -> int:
    return -(-a // b)


def for_each_block(n_rows: int, work: Callable[[slice], None]) -> None:
    """Call ``work(rows)`` for the slices ``rows`` of consecutive :func:`block_rows` rows of
    ``n_rows``.

    ``work`` writes its results into arrays of its own rows only. With more than one
    block and more than one thread the blocks run in the pool, the calling thread
    waiting; an exception of any block is raised here, after every block ended. An
    interrupt of the wait (Ctrl-C) cancels the blocks that have not started.
    """
    block = block_rows(n_rows)
    slices = [slice(start, start + block) for start in range(0, int(n_rows), block)]
    threads = _threads()
    if len(slices) < 2 or threads < 2 or getattr(_local, "worker", False):
        for rows in slices:
            work(rows)
        return
    futures = [_pool(threads).submit(work, rows) for rows in slices]
    try:
        errors = [future.exception() for future in futures]
    except BaseException:  # Ctrl-C while waiting: the blocks not yet started are dropped
        for future in futures:
            future.cancel()
        raise
    for error in errors:
        if error is not None:
            raise error
