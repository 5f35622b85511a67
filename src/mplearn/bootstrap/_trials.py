"""Independent trials (different seeds) in parallel processes or on a Dask cluster, and their summary."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

if TYPE_CHECKING:
    from mplearn.bootstrap._cycle import BootstrapResult
    from mplearn.trajectory import Trajectory

__all__ = ["HISTORY_KEYS", "held_histories", "run_trials", "trial_history", "trial_summary"]

#: the per-iteration values of :attr:`Bootstrapper.history_` that :func:`trial_history` summarises
HISTORY_KEYS = ("n_library", "n_used", "rmse", "pmse", "n_via_points", "n_distinct")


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
    Bootstrapper(iterations, **params).validate_params()
    as_paths(X)
    done = on_done or (lambda result: None)
    if scheduler is not None:
        from mplearn.bootstrap._parallel import connect
        with connect(scheduler) as client:
            from dask.distributed import as_completed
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
    from concurrent.futures import as_completed as completed

    from mplearn._processes import worker_pool
    with worker_pool(n_jobs, spawn=True) as pool:
        jobs = [pool.submit(_one, X, seed, iterations, params) for seed in seeds]
        for job in completed(jobs):
            done(job.result())
        return [job.result() for job in jobs]


def _mean_std(values: Sequence[float]) -> tuple[float, float]:
    return float(np.mean(values)), float(np.std(values))


def held_histories(histories: Sequence[Sequence[dict[str, Any]]]) -> list[list[dict[str, Any]]]:
    """Histories of one length: a trial that stopped early holds its last entry (renumbered) to the longest."""
    longest = max(len(history) for history in histories)
    return [list(history) + [{**history[-1], "iteration": g} for g in range(len(history) + 1, longest + 1)]
            for history in histories]


def trial_history(results: Sequence[BootstrapResult], keys: Sequence[str] = HISTORY_KEYS) -> list[dict[str, Any]]:
    """The learning history over trials: per iteration, one trial's values, or their mean and ``<key>_std``.

    Parameters
    ----------
    results : sequence of BootstrapResult
        Trials (e.g. from :func:`run_trials`); one that stopped early (``patience``) holds
        its last values (:func:`held_histories`).
    keys : sequence of str, default HISTORY_KEYS
        Which values of each history entry.

    Returns
    -------
    list of dict
        ``{"iteration": g, key: value, ...}`` for ``g = 1 .. G``; with several trials each
        value is their mean and ``<key>_std`` their standard deviation.
    """
    if not results:
        raise MplearnValueError("results must hold at least one trial")
    histories = held_histories([r.history for r in results])
    history = []
    for g in range(len(histories[0])):
        entry: dict[str, Any] = {"iteration": g + 1}
        for key in keys:
            values = [h[g][key] for h in histories]
            if len(results) == 1:
                entry[key] = values[0]
            else:
                entry[key], entry[f"{key}_std"] = _mean_std(values)
        history.append(entry)
    return history


def trial_summary(results: Sequence[BootstrapResult]) -> dict[str, Any]:
    """What several trials learned: means and deviations of the final measures (JSON-able).

    Returns
    -------
    dict
        ``pmse``, ``rmse``, ``n_via_points``, ``decomposition_iterations`` and ``n_library``
        (one trial's values, or the means over trials) with ``pmse_std``,
        ``n_via_points_std`` and ``n_library_std``; ``history`` (:func:`trial_history`);
        ``trial_results``: per trial ``seed, pmse, n_via_points, n_library, seconds``.
    """
    if not results:
        raise MplearnValueError("results must hold at least one trial")
    one = len(results) == 1
    pmse, pmse_std = _mean_std([r.pmse for r in results])
    via, via_std = _mean_std([r.n_via_points for r in results])
    size, size_std = _mean_std([len(r.library) for r in results])
    return {"history": trial_history(results), "pmse": pmse, "pmse_std": pmse_std,
            "rmse": _mean_std([r.rmse for r in results])[0],
            "n_via_points": results[0].n_via_points if one else via, "n_via_points_std": via_std,
            "decomposition_iterations": _mean_std([r.iterations for r in results])[0],
            "n_library": len(results[0].library) if one else size, "n_library_std": size_std,
            "trial_results": [{"seed": r.seed, "pmse": r.pmse, "n_via_points": r.n_via_points,
                               "n_library": len(r.library), "seconds": r.seconds} for r in results]}
