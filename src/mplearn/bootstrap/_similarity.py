"""Path similarity of Eq. (8.1) and the assignment of chunks to primitives (Sec. 8.2.2)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._estimator import is_real
from mplearn._typing import ArrayLike
from mplearn.metrics import _r_squared_of_sums, _total_sum_of_squares, r_squared
from mplearn.trajectory import arc_length_path

__all__ = ["path_r2", "r2_scores", "assign_chunks"]


def _check_paths(name, paths) -> np.ndarray:
    paths = np.asarray(paths, dtype=float)
    if paths.ndim != 3 or paths.shape[-1] != 2:
        raise MplearnValueError(f"{name} must have shape (n_paths, n_points, 2), got {paths.shape}")
    return paths


def r2_scores(library_paths: ArrayLike, chunk: ArrayLike) -> np.ndarray:
    """R^2 of Eq. (8.1) of one chunk path against many primitive paths, all at once.

    ``R^2 = 1 - sum_i |x_MP(i) - x_chunk(i)|^2 / sum_i |x_MP(i) - mean(x_MP)|^2``
    (the thesis prints the denominator without its square; the coefficient of
    determination squares it; :func:`mplearn.metrics.r_squared`). Both paths must
    already be resampled at the same ``T_norm`` equidistant points. A perfect match
    gives 1; the value is unbounded below.

    Parameters
    ----------
    library_paths : array-like, shape (n_primitives, T_norm, 2)
        The representatives ``x_MP``.
    chunk : array-like, shape (T_norm, 2)

    Returns
    -------
    ndarray, shape (n_primitives,)
    """
    library_paths = _check_paths("library_paths", library_paths)
    chunk = np.asarray(chunk, dtype=float)
    if chunk.shape != library_paths.shape[1:]:
        raise MplearnValueError(f"chunk must have shape {library_paths.shape[1:]}, got {chunk.shape}")
    return np.atleast_1d(r_squared(library_paths, chunk))


def path_r2(path_mp: ArrayLike, path_chunk: ArrayLike, n_points: int = 100) -> float:
    """R^2 of Eq. (8.1) between two paths after cubic-spline resampling at ``n_points``.

    Parameters
    ----------
    path_mp, path_chunk : array-like, shape (n_i, 2)
        Normalised paths (any number of points).
    n_points : int, default 100
        ``T_norm``: equidistant (arc-length) points of the comparison.
    """
    a = arc_length_path(path_mp, n_points)
    b = arc_length_path(path_chunk, n_points)
    return float(r_squared(a, b))


def assign_chunks(chunks: Sequence[ArrayLike], library_paths: ArrayLike, theta: float = 0.98,
                  n_points: int = 100) -> tuple[list[int], list[float]]:
    """Organise chunks into training sets (Sec. 8.2.2, cases A and B).

    Each chunk is compared with every representative (the library's primitives and the
    candidates created so far in this call); it joins the most similar one if its R^2
    reaches ``theta`` (case B), otherwise its path becomes the representative of a new
    candidate (case A), against which the following chunks are compared too.

    Parameters
    ----------
    chunks : sequence of array-like, shape (n_i, 2)
        Normalised chunk paths.
    library_paths : array-like, shape (n_primitives, T_norm, 2)
        The library's paths resampled at ``n_points``.
    theta : float in (0, 1), default 0.98
        The similarity threshold of Tab. 8.1.
    n_points : int, default 100

    Returns
    -------
    labels : list of int
        For chunk ``i``: the library row ``< n_primitives`` it refines, or
        ``n_primitives + c`` for new candidate ``c``.
    scores : list of float
        The best R^2 of each chunk (before it became a candidate).
    """
    if not is_real(theta) or not 0.0 < theta < 1.0:
        raise MplearnValueError(f"theta must lie in (0, 1), got {theta!r}")
    reps = list(_check_paths("library_paths", library_paths))
    if reps and reps[0].shape[0] != n_points:
        raise MplearnValueError(f"library_paths must have {n_points} points per path, got {reps[0].shape[0]}")
    # the representatives in one buffer, each with the denominator of its R^2 computed once
    # (the numbers of r2_scores on the stacked representatives, bit for bit)
    paths = np.empty((len(reps) + len(chunks), n_points, 2))
    totals = np.empty(len(paths))
    n_reps = 0

    def add(path):
        nonlocal n_reps
        paths[n_reps] = path
        totals[n_reps] = _total_sum_of_squares(path)
        n_reps += 1

    for path in reps:
        add(path)
    labels, scores = [], []
    for chunk in chunks:
        x = arc_length_path(chunk, n_points)
        if n_reps:
            r2 = _r_squared_of_sums(np.sum((paths[:n_reps] - x) ** 2, axis=(-2, -1)), totals[:n_reps])
        else:
            r2 = np.array([-np.inf])
        best = int(np.argmax(r2))
        scores.append(float(r2[best]))
        if n_reps and r2[best] >= theta:
            labels.append(best)
        else:
            labels.append(n_reps)
            add(x)
    return labels, scores
