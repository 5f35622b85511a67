"""Learned libraries beside the static sets, on the same words under the cycle's settings (Tab. 8.2)."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn._typing import ArrayLike
from mplearn.decompose import compare_libraries, load_library

if TYPE_CHECKING:
    from mplearn.bootstrap._cycle import Bootstrapper
    from mplearn.bootstrap._state import BootstrapLibrary
    from mplearn.decompose import PrimitiveLibrary
    from mplearn.trajectory import Trajectory

__all__ = ["STATIC_LIBRARIES", "compare_with_static", "compare_words"]

#: The hand-made sets of Ch. 7 that a learned library is judged against.
STATIC_LIBRARIES = ("mjm7", "mjm51")
_KEYS = ("pmse", "rmse", "n_via_points")


def compare_with_static(model: Bootstrapper, libraries: Sequence[BootstrapLibrary | PrimitiveLibrary | str],
                        demos: Sequence[Trajectory | ArrayLike], equal_via_points: bool = True) -> dict:
    """Decompose ``demos`` with each learned library and with the static sets, identically.

    Two comparisons, each under settings shared by all libraries:

    * the cycle's stop rule (:meth:`Bootstrapper.decomposer_for`: p, intersection or error
      stop rule), as in Tab. 8.2: each library finds its own number of via points;
    * with ``equal_via_points``, *at equal compactness*: each demonstration gets the
      budget of via points that mjm51 needs under the cycle's rule, and every library
      the least-PMSE decomposition within that budget (``Decomposer(via_points=K)``).
      A library of many pieces that stops at longer, looser segments under the first
      rule is judged here on accuracy alone (not in the thesis; see
      :mod:`mplearn.decompose._optimal`).

    Parameters
    ----------
    model : Bootstrapper
        Its decomposition settings (:meth:`Bootstrapper.decomposer_for`) are used for all.
    libraries : sequence of BootstrapLibrary
        One per trial.
    demos : sequence of Trajectory or array-like, shape (n_steps, 2)
    equal_via_points : bool, default True
        Also run the comparison at equal via points.

    Returns
    -------
    dict
        ``pmse, rmse, n_via_points`` (means over the trials, each a mean over the demos)
        with their ``_std``; ``static``: the same for ``mjm7`` and ``mjm51``;
        ``pmse_ratio_mjm51``; ``wins``: the learned PMSE is at most mjm51's with no more
        via points. With ``equal_via_points``, the same under ``"equal_via_points"``,
        plus its ``via_points`` (the mean budget).
    """
    libraries = [load_library(library) for library in libraries]    # one snapshot each, caches kept
    decomposer = model.decomposer_for(libraries[0])
    static_per_demo = [compare_libraries([demo], STATIC_LIBRARIES, decomposer) for demo in demos]
    row = _summary([compare_libraries(demos, [library], decomposer)[0] for library in libraries],
                   [_mean_rows([rows[s] for rows in static_per_demo]) for s in range(len(STATIC_LIBRARIES))])
    if equal_via_points:
        per_demo = []
        for demo, static_rows in zip(demos, static_per_demo):     # each demo's budget: mjm51's via points
            budget = copy.copy(decomposer)
            budget.via_points = int(static_rows[STATIC_LIBRARIES.index("mjm51")]["n_via_points"])
            per_demo.append(([compare_libraries([demo], [library], budget)[0] for library in libraries],
                             compare_libraries([demo], STATIC_LIBRARIES, budget), budget.via_points))
        learned = [_mean_rows([demo[0][t] for demo in per_demo]) for t in range(len(libraries))]
        static = [_mean_rows([demo[1][s] for demo in per_demo]) for s in range(len(STATIC_LIBRARIES))]
        row["equal_via_points"] = {**_summary(learned, static),
                                   "via_points": float(np.mean([demo[2] for demo in per_demo]))}
    return row


def compare_words(model: Bootstrapper, libraries: Sequence[BootstrapLibrary | PrimitiveLibrary | str], words: dict,
                  n_jobs: int | None = None,
                  equal_via_points: bool = True) -> dict:
    """:func:`compare_with_static` for each entry of ``words``, in parallel processes.

    Parameters
    ----------
    model, libraries, equal_via_points
        As for :func:`compare_with_static`.
    words : dict of str to sequence of Trajectory
        The demonstrations of each word (or other label).
    n_jobs : int, optional
        Worker processes (default: the CPU count, at most the number of words); 1 runs
        in this process.

    Returns
    -------
    dict of str to dict
        The row of each word, in the order of ``words``.
    """
    import os
    libraries = [load_library(library) for library in libraries]
    tasks = [(model, libraries, demos, equal_via_points) for demos in words.values()]
    n_jobs = min(len(tasks), n_jobs or os.cpu_count() or 1)
    if n_jobs <= 1:
        rows = [compare_with_static(*task) for task in tasks]
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(n_jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            rows = list(pool.map(_compare_task, tasks))
    return dict(zip(words, rows))


def _compare_task(task) -> dict:
    return compare_with_static(*task)


def _mean_rows(rows: list[dict]) -> dict:
    """One library's rows over several demonstrations, averaged (the settings of the first)."""
    return {"library": rows[0]["library"], "settings": rows[0]["settings"],
            **{key: float(np.mean([r[key] for r in rows])) for key in _KEYS}}


def _summary(learned: list[dict], static: list[dict]) -> dict:
    """Means and deviations over the trials' rows beside the static rows, and the verdict."""
    row: dict[str, Any] = {}
    for key in _KEYS:
        values = [entry[key] for entry in learned]
        row[key], row[f"{key}_std"] = float(np.mean(values)), float(np.std(values))
    row["static"] = {entry["library"]: {key: entry[key] for key in _KEYS} for entry in static}
    mjm51 = row["static"]["mjm51"]
    row["pmse_ratio_mjm51"] = row["pmse"] / max(mjm51["pmse"], 1e-300)
    row["wins"] = bool(row["pmse"] <= mjm51["pmse"] and row["n_via_points"] <= mjm51["n_via_points"])
    return row
