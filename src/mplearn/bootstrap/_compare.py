"""Learned libraries beside the static sets, on the same words under the cycle's settings (Tab. 8.2)."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn._typing import ArrayLike
from mplearn.decompose import compare_libraries, load_library

if TYPE_CHECKING:
    from mplearn.bootstrap._cycle import Bootstrapper
    from mplearn.bootstrap._state import BootstrapLibrary
    from mplearn.decompose import PrimitiveLibrary
    from mplearn.trajectory import Trajectory

__all__ = ["STATIC_LIBRARIES", "compare_with_static", "compare_words", "group_totals"]

#: The hand-made sets of Ch. 7 that a learned library is judged against.
STATIC_LIBRARIES = ("mjm7", "mjm51")
_KEYS = ("pmse", "rmse", "n_via_points")
_LEARNED = "learned"


def compare_with_static(model: Bootstrapper, libraries: Sequence[BootstrapLibrary | PrimitiveLibrary | str],
                        demos: Sequence[Trajectory | ArrayLike], equal_via_points: bool = True,
                        baselines: Mapping[str, Sequence[BootstrapLibrary | PrimitiveLibrary | str]] | None = None) -> dict:
    """Decompose ``demos`` with each learned library, the baselines and the static sets, identically.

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
    baselines : dict of str to sequence of libraries, optional
        Libraries without a cycle (:func:`one_pass_library`), one per trial each, e.g.
        ``{"one_pass": [...]}``, decomposed as the learned ones.

    Returns
    -------
    dict
        ``pmse, rmse, n_via_points`` (means over the trials, each a mean over the demos)
        with their ``_std``; ``static``: the same for ``mjm7`` and ``mjm51``;
        ``pmse_ratio_mjm51``; ``wins``: the learned PMSE is at most mjm51's with no more
        via points; ``baselines``: the same means for each baseline, and
        ``pmse_ratio_<name>`` (learned / baseline). With ``equal_via_points``, the same
        under ``"equal_via_points"``, plus its ``via_points`` (the mean budget).
    """
    sets = {_LEARNED: [load_library(library) for library in libraries],   # one snapshot each, caches kept
            **{name: [load_library(library) for library in group] for name, group in (baselines or {}).items()}}
    decomposer = model.decomposer_for(sets[_LEARNED][0])
    static_per_demo = [compare_libraries([demo], STATIC_LIBRARIES, decomposer) for demo in demos]
    row = _summary({name: [compare_libraries(demos, [library], decomposer)[0] for library in group]
                    for name, group in sets.items()},
                   [_mean_rows([rows[s] for rows in static_per_demo]) for s in range(len(STATIC_LIBRARIES))])
    if equal_via_points:
        per_demo = []
        for demo, static_rows in zip(demos, static_per_demo):     # each demo's budget: mjm51's via points
            budget = copy.copy(decomposer)
            budget.via_points = int(static_rows[STATIC_LIBRARIES.index("mjm51")]["n_via_points"])
            per_demo.append(({name: [compare_libraries([demo], [library], budget)[0] for library in group]
                              for name, group in sets.items()},
                             compare_libraries([demo], STATIC_LIBRARIES, budget), budget.via_points))
        learned = {name: [_mean_rows([demo[0][name][t] for demo in per_demo]) for t in range(len(group))]
                   for name, group in sets.items()}
        static = [_mean_rows([demo[1][s] for demo in per_demo]) for s in range(len(STATIC_LIBRARIES))]
        row["equal_via_points"] = {**_summary(learned, static),
                                   "via_points": float(np.mean([demo[2] for demo in per_demo]))}
    return row


def compare_words(model: Bootstrapper, libraries: Sequence[BootstrapLibrary | PrimitiveLibrary | str], words: dict,
                  n_jobs: int | None = None, equal_via_points: bool = True,
                  baselines: Mapping[str, Sequence[BootstrapLibrary | PrimitiveLibrary | str]] | None = None) -> dict:
    """:func:`compare_with_static` for each entry of ``words``, in parallel processes.

    Parameters
    ----------
    model, libraries, equal_via_points, baselines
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
    baselines = {name: [load_library(library) for library in group] for name, group in (baselines or {}).items()}
    tasks = [(model, libraries, demos, equal_via_points, baselines) for demos in words.values()]
    n_jobs = min(len(tasks), n_jobs or os.cpu_count() or 1)
    if n_jobs <= 1:
        rows = [compare_with_static(*task) for task in tasks]
    else:
        from mplearn._processes import worker_pool
        with worker_pool(n_jobs, spawn=True) as pool:
            rows = list(pool.map(_compare_task, tasks))
    return dict(zip(words, rows))


def _compare_task(task) -> dict:
    return compare_with_static(*task)


def _mean_rows(rows: list[dict]) -> dict:
    """One library's rows over several demonstrations, averaged (the settings of the first)."""
    return {"library": rows[0]["library"], "settings": rows[0]["settings"],
            **{key: float(np.mean([r[key] for r in rows])) for key in _KEYS}}


def _summary(sets: dict[str, list[dict]], static: list[dict]) -> dict:
    """Means and deviations over the trials' rows beside the static rows and baselines, and the verdict."""
    def stats(rows):
        out = {}
        for key in _KEYS:
            values = [entry[key] for entry in rows]
            out[key], out[f"{key}_std"] = float(np.mean(values)), float(np.std(values))
        return out

    row: dict[str, Any] = stats(sets[_LEARNED])
    row["static"] = {entry["library"]: {key: entry[key] for key in _KEYS} for entry in static}
    mjm51 = row["static"]["mjm51"]
    row["pmse_ratio_mjm51"] = row["pmse"] / max(mjm51["pmse"], 1e-300)
    row["wins"] = bool(row["pmse"] <= mjm51["pmse"] and row["n_via_points"] <= mjm51["n_via_points"])
    row["baselines"] = {name: stats(rows) for name, rows in sets.items() if name != _LEARNED}
    for name, baseline in row["baselines"].items():
        row[f"pmse_ratio_{name}"] = row["pmse"] / max(baseline["pmse"], 1e-300)
    return row


def group_totals(rows: dict[str, dict], groups: dict[str, Sequence[str]]) -> dict[str, dict]:
    """Each group of rows of :func:`compare_words` in one line: geometric means and wins.

    Parameters
    ----------
    rows : dict of str to dict
        :func:`compare_with_static` rows by label.
    groups : dict of str to sequence of str
        Labels of each group (e.g. training words, unseen words, LASA recordings);
        empty groups are left out.

    Returns
    -------
    dict of str to dict
        Per group: ``n``; under the cycle's rule the geometric mean of ``pmse_ratio_mjm51``,
        the mean via points of the learned library and of mjm51, and ``n_wins`` (PMSE and
        via points both at most mjm51's); under ``equal_via_points`` the geometric means
        of every ``pmse_ratio_*`` and ``n_wins`` (PMSE at most mjm51's).
    """
    totals: dict[str, dict[str, Any]] = {}
    for group, labels in groups.items():
        members = [rows[label] for label in labels]
        if not members:
            continue
        equal = [row["equal_via_points"] for row in members if "equal_via_points" in row]
        totals[group] = {"n": len(members), "pmse_ratio_mjm51": _geometric_mean(members, "pmse_ratio_mjm51"),
                         "n_via_points": float(np.mean([row["n_via_points"] for row in members])),
                         "n_via_points_mjm51": float(np.mean([row["static"]["mjm51"]["n_via_points"]
                                                              for row in members])),
                         "n_wins": int(sum(row["wins"] for row in members))}
        if equal:
            ratios = sorted(key for key in equal[0] if key.startswith("pmse_ratio_"))
            totals[group]["equal_via_points"] = {**{key: _geometric_mean(equal, key) for key in ratios},
                                                 "via_points": float(np.mean([e["via_points"] for e in equal])),
                                                 "n_wins": int(sum(e["wins"] for e in equal))}
    return totals


def _geometric_mean(rows: list[dict], key: str) -> float:
    return float(np.exp(np.mean(np.log(np.maximum([row[key] for row in rows], 1e-300)))))
