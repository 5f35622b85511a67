"""Several libraries decomposing the same demonstrations under identical settings.

A PMSE or a via-point count means something only with the settings that produced it
(precision, stop rule, reach, criterion): the comparisons of Tab. 8.2 and of the
bootstrapping reports hold them fixed and vary the library alone.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike
from mplearn.decompose._algorithm import Decomposer
from mplearn.decompose._library import LibrarySpec, load_library
from mplearn.metrics import decomposition_error

if TYPE_CHECKING:
    from mplearn.trajectory import Trajectory

__all__ = ["compare_libraries", "library_name"]


def library_name(spec: LibrarySpec) -> str:
    """A short name for a library spec: a built-in's name, a file's name, or the library's."""
    if isinstance(spec, str):
        return spec
    name = getattr(spec, "name", None)
    return str(name) if name is not None else load_library(spec).name


def compare_libraries(demos: Sequence[Trajectory | ArrayLike], libraries: Sequence[LibrarySpec],
                      decomposer: Decomposer | None = None) -> list[dict]:
    """Decompose every demonstration with each library under one set of settings.

    Parameters
    ----------
    demos : sequence of Trajectory or array-like, shape (n_steps, 2)
    libraries : sequence of library specs
        Names (``"mjm51"``), files, :class:`PrimitiveLibrary` or learned libraries.
    decomposer : Decomposer, optional
        The settings (its ``library`` is ignored). Its precision, when ``None``, is
        taken from the *first* library and then held for all of them, so that every
        library is judged at the same thickness.

    Returns
    -------
    list of dict
        One row per library, in order: ``library, pmse, rmse, n_via_points,
        iterations`` (means over the demonstrations; PMSE in squared units of the
        demonstrations, RMSE ``sqrt(PMSE)`` averaged) and the ``settings``.
    """
    decomposer = Decomposer() if decomposer is None else decomposer
    libraries = list(libraries)
    if not libraries:
        raise MplearnValueError("libraries must name at least one library")
    fixed = copy.copy(decomposer)
    if fixed.precision is None:
        fixed.precision = load_library(libraries[0]).precision
    rows = []
    for spec in libraries:
        fixed.library = spec
        results = [fixed.fit(demo).result_ for demo in demos]
        rows.append({"library": library_name(spec),
                     "pmse": decomposition_error(results, squared=True),
                     "rmse": decomposition_error(results),
                     "n_via_points": float(np.mean([r.n_via_points for r in results])),
                     "iterations": float(np.mean([r.iterations for r in results])),
                     "settings": results[0].settings})
    return rows
