"""Independent trials (different seeds) in parallel processes or on a Dask cluster."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

if TYPE_CHECKING:
    from mplearn.bootstrap._cycle import BootstrapResult
    from mplearn.trajectory import Trajectory

__all__ = ["run_trials"]


def _one(X, seed, iterations, params):
    from mplearn.bootstrap._cycle import bootstrap
    return bootstrap(X, iterations=iterations, random_state=seed, **params)


def run_trials(X: Trajectory | ArrayLike | Sequence[Trajectory | ArrayLike], seeds: Sequence[int],
               iterations: int = 100, *, n_jobs: int | None = None, scheduler: str | None = None,
               on_done: Callable[[BootstrapResult], object] | None = None, **params: Any) -> list:
    """Run one :func:`bootstrap` per seed; results in the order of ``seeds``.

    Parameters
    ----------
    X : Trajectory, array (n_steps, 2) or list of them
    seeds : sequence of int
    iterations : int, default 100
    n_jobs : int, optional
        Worker processes (default: the CPU count, at most the number of seeds);
        1 runs in this process.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); the trials then run there.
    on_done : callable, optional
        Called with each finished result (in completion order), e.g. to advance a
        progress bar.
    **params
        Further :class:`Bootstrapper` parameters.

    Returns
    -------
    list of BootstrapResult
        The same as a serial loop over the seeds: each trial depends on its seed only.
    """
    seeds = [int(seed) for seed in seeds]
    if not seeds:
        raise MplearnValueError("seeds must not be empty")
    from mplearn.bootstrap._cycle import Bootstrapper, as_paths
    Bootstrapper(iterations, **params)._check_params()
    as_paths(X)
    done = on_done or (lambda result: None)
    if scheduler is not None:
        try:
            from dask.distributed import Client, as_completed
        except ImportError as error:  # pragma: no cover
            raise MplearnValueError("--scheduler needs dask[distributed] installed") from error
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as error:
            raise MplearnValueError(f"cannot reach the Dask scheduler at {scheduler!r}: {error}") from None
        with client:
            futures = [client.submit(_one, X, seed, iterations, params, pure=False) for seed in seeds]
            for future in as_completed(futures):
                done(future.result())
            return [future.result() for future in futures]
    n_jobs = min(len(seeds), n_jobs or os.cpu_count() or 1)
    if n_jobs <= 1:
        results = []
        for seed in seeds:
            results.append(_one(X, seed, iterations, params))
            done(results[-1])
        return results
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures import as_completed as completed
    with ProcessPoolExecutor(n_jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        jobs = [pool.submit(_one, X, seed, iterations, params) for seed in seeds]
        for job in completed(jobs):
            done(job.result())
        return [job.result() for job in jobs]
