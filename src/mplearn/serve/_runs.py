"""Bounded background work: a queue of runs in worker processes, a pool for decompositions.

:class:`Runner` takes run ids from a bounded queue (the store refuses more than
``max_active`` queued or running runs) and runs each in a fresh worker process
(:func:`mplearn.serve._work.run_job`), at most ``slots`` at a time and each for at
most ``max_seconds``. :class:`Decompositions` answers decomposition requests from a
pool of worker processes: identical requests in flight share one computation,
finished ones are cached in the store (a recording never changes; the last
``max_recent`` results also in memory), and a new one is admitted only while the queue
ahead of it can be answered within ``within`` seconds; beyond that the client is told
to retry (503 with ``Retry-After``) instead of queueing without bound.
"""

from __future__ import annotations

import asyncio
import math
import multiprocessing
import os
import queue
import threading
import time
from collections import OrderedDict
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from mplearn._processes import new_pool
from mplearn.serve._work import DECOMPOSE_NICE, decompose_recording, init_worker, niceness, run_job

__all__ = ["Busy", "Decompositions", "Runner"]

_CONTEXT = multiprocessing.get_context("spawn")   # never fork a threaded server


class Busy(Exception):
    """The server has as much work as it takes; the client should retry in ``retry_after`` s (503)."""

    def __init__(self, message: str, retry_after: float = 1.0):
        super().__init__(message)
        self.retry_after = max(1, math.ceil(retry_after))   # whole seconds, as Retry-After says


class Runner:
    """Runs queued runs in worker processes, ``slots`` at a time."""

    def __init__(self, store, slots: int = 1, max_seconds: float = 900.0):
        self.store, self.max_seconds = store, max_seconds
        self.queue: queue.Queue = queue.Queue()
        self.processes: dict[int, multiprocessing.Process] = {}
        self.stopping = threading.Event()
        self.threads = [threading.Thread(target=self._loop, name=f"mplearn-run-{i}", daemon=True)
                        for i in range(slots)]
        for thread in self.threads:
            thread.start()

    def submit(self, run_id: int) -> None:
        self.queue.put(run_id)

    def _loop(self) -> None:
        while not self.stopping.is_set():
            try:
                run_id = self.queue.get(timeout=0.5)
            except queue.Empty:
                continue
            process = _CONTEXT.Process(target=run_job, args=(str(self.store.path), run_id, self.store.owner, os.getpid()),
                                       name=f"mplearn-run-{run_id}", daemon=True)
            process.start()
            self.processes[run_id] = process
            process.join(self.max_seconds)
            if process.is_alive():
                process.terminate()
                process.join()
                self.store.finish_run(run_id, "failed", error=f"the run took longer than "
                                                              f"{self.max_seconds:g} s and was stopped")
            elif process.exitcode != 0 and not self.stopping.is_set():
                self.store.finish_run(run_id, "failed",
                                      error=f"the worker process ended with status {process.exitcode}")
            del self.processes[run_id]

    def stop(self, run_id: int) -> None:
        """Stop the worker of run ``run_id`` if it is working (a cancelled run)."""
        process = self.processes.get(run_id)
        if process is not None:
            process.terminate()

    def close(self) -> None:
        """Stop the workers; their runs stay ``running`` and the next server marks them interrupted."""
        self.stopping.set()
        for process in list(self.processes.values()):
            process.terminate()
        for thread in self.threads:
            thread.join(timeout=5.0)


class Decompositions:
    """Decompositions in a pool of worker processes, shared while in flight, cached when
    done, and admitted only while they can be answered in time.

    Parameters
    ----------
    store : Store
        The server's store: workers read recordings from it, results are written there.
    writes : concurrent.futures.Executor
        Where the store is written (results are, after they are answered).
    workers : int, default 2
        Worker processes, each :data:`~mplearn.serve._work.DECOMPOSE_NICE` below the server's priority.
    within : float or None, default 2
        Admission control: a new decomposition whose predicted answer time (the ones
        ahead of it in the queue, then its own, :meth:`predicted`) exceeds ``within``
        seconds is refused with :class:`Busy` and a retry delay, so that the queue never
        grows beyond what the workers answer in time. One is always admitted while a
        worker is free. None admits up to ``max_pending``.
    max_pending : int, default 64
        Decompositions in flight at most, whatever ``within`` says.
    timeout : float, default 30
        Wall-time bound of one decomposition.
    max_recent : int, default 256
        Results also kept in memory (the store keeps all of them).
    """

    def __init__(self, store, writes, workers: int = 2, within: float | None = 2.0, max_pending: int = 64,
                 timeout: float = 30.0, max_recent: int = 256):
        self.store, self.writes, self.workers, self.within = store, writes, workers, within
        self.max_pending, self.timeout, self.max_recent = max_pending, timeout, max_recent
        self.pool = self._pool()
        self.flights: dict[str, asyncio.Future] = {}
        self.recent: OrderedDict[str, str] = OrderedDict()   # the last results, besides the store
        self.seconds: float | None = None     # running mean of one decomposition's time, as answered

    def _pool(self) -> ProcessPoolExecutor:
        return new_pool(self.workers, spawn=True, initializer=init_worker, initargs=(DECOMPOSE_NICE,))

    def warm(self) -> None:
        """Start the worker processes now, so that the first request does not wait for them."""
        for _ in range(self.workers):
            self.pool.submit(niceness)

    def _load(self, ahead: int) -> float:
        # answer times of one decomposition that ``ahead`` in flight make one take
        return max(0, ahead - self.workers + 1) / self.workers + 1

    def predicted(self, ahead: int | None = None) -> float:
        """Seconds until a decomposition admitted now is answered: ``s`` when a worker is
        free, and ``s / workers`` more for each one that waits ahead of it (``ahead``,
        default: those in flight, less the workers but one), the rate at which the busy
        workers take the next. ``s``, the time of one, is learned from the answers
        themselves (each one's time over its ``ahead`` factor: transport and the
        machine's other load included)."""
        ahead = len(self.flights) if ahead is None else ahead
        return self._load(ahead) * (self.seconds or 0.0)

    def _admit(self) -> None:
        ahead = len(self.flights)
        if ahead >= self.max_pending:
            raise Busy(f"{ahead} decompositions are waiting, the most this server takes",
                       self.predicted())
        if self.within is not None and ahead >= self.workers and self.predicted() > self.within:
            raise Busy(f"{ahead} decompositions are ahead (about {self.predicted():.1f} s of work, "
                       f"more than the {self.within:g} s this server answers within)",
                       self.predicted() - self.within)

    async def decompose(self, key: str, recording_id: int, library: str, settings: dict,
                        data: bytes | None) -> tuple[str, bool]:
        """The decomposition of a recording as JSON text, and whether it was stored already.

        Raises
        ------
        Busy
            When the queue holds more than the workers answer in time (see ``within``).
        """
        cached = self.recent.get(key)
        if cached is None:
            cached = await asyncio.to_thread(self.store.cached, key)
        if cached is not None:
            self._remember(key, cached)
            return cached, True
        if key in self.flights:
            return await asyncio.shield(self.flights[key]), False
        self._admit()
        flight = asyncio.get_running_loop().create_future()
        self.flights[key] = flight
        try:
            result = await self._compute(len(self.flights) - 1, recording_id, library, settings, data)
        except asyncio.CancelledError:
            flight.cancel()
            raise
        except Exception as error:
            flight.set_exception(error)
            flight.exception()      # retrieved: no "never retrieved" warning without waiters
            raise
        else:
            self._remember(key, result)
            self.writes.submit(self.store.cache, key, recording_id, result)   # answered first
            flight.set_result(result)
            return result, False
        finally:
            del self.flights[key]

    def _remember(self, key: str, text: str) -> None:
        self.recent[key] = text
        self.recent.move_to_end(key)
        if len(self.recent) > self.max_recent:
            self.recent.popitem(last=False)

    async def _compute(self, ahead: int, recording_id: int, library: str, settings: dict,
                       data: bytes | None) -> str:
        started = time.perf_counter()
        try:
            future = self.pool.submit(decompose_recording, str(self.store.path), recording_id,
                                      library, settings, data)
            text = await asyncio.wait_for(asyncio.wrap_future(future), self.timeout)
        except BrokenProcessPool:
            self.pool = self._pool()
            raise Busy("a decomposition worker stopped; try again", 1.0) from None
        except TimeoutError:
            raise Busy(f"the decomposition took longer than {self.timeout:g} s", 1.0) from None
        seconds = (time.perf_counter() - started) / self._load(ahead)
        self.seconds = seconds if self.seconds is None else 0.8 * self.seconds + 0.2 * seconds
        return text

    def close(self) -> None:
        self.pool.shutdown(wait=False, cancel_futures=True)
