"""Every error measure of mplearn, defined once.

============================  ====================================================================
:func:`r_squared`             coefficient of determination (Eq. 4.5, 4.7, 6.6, 8.1)
:func:`rmse`                  point-wise RMSE of equal-length sequences (Eq. 4.3, 4.4, Sec. 5.4.2)
:func:`path_rmse`             RMSE of two paths resampled at equal arc-length steps
:func:`decomposition_error`   RMSE (or PMSE, Eq. 7.2) of decompositions
:func:`trajectory_error`      E_traj of Eq. (3.22), reproduction -> demonstration or the reverse
============================  ====================================================================

Shapes: a sequence is ``(n_samples,)`` (scalar values) or ``(n_samples, n_dims)``
(vectors); :func:`r_squared` and :func:`rmse` also take stacks ``(..., n_samples,
n_dims)`` that broadcast against each other and return one value per stacked pair.

One rule for degenerate input:

- Bad input raises ``ValueError`` naming the argument: shapes that do not match or
  broadcast, an empty sequence, an empty list of decompositions or reproductions.
- Non-finite values are not bad input: they propagate (a reproduction that diverged
  has an infinite or NaN error, it does not raise).
- R^2 against a reference that does not vary (zero total sum of squares) is 1 when
  the estimate equals it exactly and 0 otherwise (scikit-learn's ``force_finite``
  convention), so that finite input always gives a finite R^2 (JSON has no NaN).

The name is ``r_squared``, not ``r2_score``, so that it never shadows
:func:`sklearn.metrics.r2_score` (whose argument order, ``(y_true, y_pred)``, it shares).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, FloatArray
from mplearn.trajectory import arc_length_path

if TYPE_CHECKING:
    from mplearn.decompose import Decomposition
    from mplearn.trajectory import Trajectory

__all__ = ["r_squared", "rmse", "path_rmse", "decomposition_error", "trajectory_error"]


def _pair(reference, estimate) -> tuple[np.ndarray, np.ndarray]:
    """Both as float arrays of at least 2 dimensions ``(..., n_samples, n_dims)``."""
    arrays = []
    for name, value in (("reference", reference), ("estimate", estimate)):
        value = np.asarray(value, dtype=float)
        if value.ndim == 0 or value.shape[-1 if value.ndim == 1 else -2] == 0:
            raise MplearnValueError(f"{name} must hold at least one sample, got shape {value.shape}")
        arrays.append(value[:, None] if value.ndim == 1 else value)
    a, b = arrays
    try:
        np.broadcast_shapes(a.shape, b.shape)
    except ValueError:
        raise MplearnValueError(f"reference {np.shape(reference)} and estimate {np.shape(estimate)} "
                                "do not match in shape") from None
    return a, b


def _value(result):
    return float(result) if np.ndim(result) == 0 else result


def r_squared(reference: ArrayLike, estimate: ArrayLike) -> float | FloatArray:
    """``R^2 = 1 - sum |r - e|^2 / sum |r - mean(r)|^2`` over samples and dimensions.

    The mean is taken over the reference's samples (per dimension); 1 is a perfect
    match, the value is unbounded below. A constant reference gives 1 for an exact
    match and 0 otherwise (see the module notes).

    Parameters
    ----------
    reference : array-like, shape (n_samples,), (n_samples, n_dims) or (..., n_samples, n_dims)
        What is reproduced: the demonstration (Eq. 4.5, 4.7), the minimum-jerk
        trajectory (Fig. 6.6), the primitive's path (Eq. 8.1, whose denominator the
        thesis prints without its square).
    estimate : array-like, broadcastable to ``reference``

    Returns
    -------
    float, or ndarray of the broadcast leading shape
    """
    a, b = _pair(reference, estimate)
    residual = np.sum((a - b) ** 2, axis=(-2, -1))
    return _value(_r_squared_of_sums(residual, np.broadcast_to(_total_sum_of_squares(a), residual.shape)))


def _total_sum_of_squares(reference: np.ndarray) -> np.ndarray:
    """``sum |r - mean(r)|^2`` over the last two axes of ``reference`` (..., n_samples, n_dims):
    the denominator of :func:`r_squared`, for a caller that compares many estimates with one reference."""
    return np.sum((reference - reference.mean(axis=-2, keepdims=True)) ** 2, axis=(-2, -1))


def _r_squared_of_sums(residual: np.ndarray, total: np.ndarray) -> np.ndarray:
    """``1 - residual / total``; where ``total`` is 0, 1 for a zero residual, else 0 (:func:`r_squared`)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(total > 0, 1.0 - residual / np.where(total > 0, total, 1.0),
                        np.where(residual == 0, 1.0, 0.0))


def rmse(reference: ArrayLike, estimate: ArrayLike) -> float | FloatArray:
    """``sqrt(1/M sum_i ||r(i) - e(i)||^2)``: point-wise RMSE of equal-length sequences.

    Eq. (4.3) for positions, (4.4) for velocities, Sec. 5.4.2 for reproductions;
    in the units of the input.

    Parameters
    ----------
    reference : array-like, shape (n_samples,), (n_samples, n_dims) or (..., n_samples, n_dims)
    estimate : array-like, broadcastable to ``reference``

    Returns
    -------
    float, or ndarray of the broadcast leading shape
    """
    a, b = _pair(reference, estimate)
    return _value(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=-1), axis=-1)))


def path_rmse(path: ArrayLike, reference: ArrayLike, n_points: int) -> float:
    """RMSE of two paths compared at ``n_points`` equal arc-length fractions.

    Both are resampled (:func:`mplearn.trajectory.arc_length_path`), then
    :func:`rmse` runs over the pairs: a measure of shape that ignores timing
    (Sec. 8.3.2). For paths already sampled at the same instants use :func:`rmse`.

    Parameters
    ----------
    path, reference : array-like, shape (n_i, n_dims)
    n_points : int
        Points of the comparison (explicit: the value changes with it).
    """
    return float(rmse(arc_length_path(reference, n_points), arc_length_path(path, n_points)))


def decomposition_error(decompositions: Decomposition | Sequence[Decomposition], squared: bool = False) -> float:
    """Reproduction error of decompositions: mean RMSE, or mean PMSE (Eq. 7.2).

    The RMSE of one decomposition is ``sqrt(PMSE)`` of its reproduction against the
    demonstration (units of the demonstration); over several, their mean.

    Parameters
    ----------
    decompositions : Decomposition or sequence of Decomposition
        Anything with a ``pmse`` attribute.
    squared : bool, default False
        Return the mean PMSE (squared units) instead of the mean RMSE.
    """
    many = cast("Sequence[Decomposition]", [decompositions] if hasattr(decompositions, "pmse") else decompositions)
    values = np.array([d.pmse for d in many], dtype=float)
    if values.size == 0:
        raise MplearnValueError("decompositions must hold at least one decomposition")
    return float(np.mean(values if squared else np.sqrt(values)))


_REFERENCES = ("own", "all")
_SPLINE_LIMIT = 20_000  # longer reproductions are resampled linearly (dense enough already)


def _reproduction_points(reproduction, n_points: int, resample: bool) -> np.ndarray:
    reproduction = np.asarray(reproduction, dtype=float)
    if reproduction.ndim != 2 or len(reproduction) == 0:
        raise MplearnValueError(f"each reproduction must have shape (n_steps, n_dims), got {reproduction.shape}")
    if not resample:
        return reproduction
    if np.ptp(reproduction, axis=0).max() == 0.0:
        return np.repeat(reproduction[:1], n_points, axis=0)
    if len(reproduction) <= _SPLINE_LIMIT:
        return arc_length_path(reproduction, n_points)
    # long paths: linear interpolation along the chord length, O(n) time and memory
    chord = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(reproduction, axis=0), axis=1))]
    at = np.linspace(0.0, chord[-1], int(n_points))
    return np.column_stack([np.interp(at, chord, column) for column in reproduction.T])


_CURVE_INDEX_FROM = 20_000  # samples: from here the curve index beats the KD-tree


def _nearest_index(samples: np.ndarray):
    """``queries -> distances to the nearest of samples``: a KD-tree, or the curve index for long curves."""
    from mplearn import _curve_index
    if len(samples) >= _CURVE_INDEX_FROM and _curve_index.available():
        return _curve_index.CurveIndex(samples).distances
    from scipy.spatial import cKDTree
    tree = cKDTree(samples)
    return lambda queries: tree.query(queries)[0]


def trajectory_error(reproductions: Sequence[ArrayLike], demos: Sequence[Trajectory], *, reverse: bool = False,
                     reference: str = "own",
                     resample: bool = True) -> float:
    """Trajectory error E_traj (Eq. 3.22), reproduction -> demonstration or the reverse.

    ``1 / (T N_ds) sum_i sum_k min_l ||x^_i(k) - x_i(l)||``: each reproduction (started
    at the start of demo ``i``) is resampled equidistantly along its path with as many
    points as demo ``i``; each of its points is charged its distance to the nearest
    point of the demo; the sum is divided by the number of points ``N_ds`` and by the
    mean path length ``T`` of the demos, so the measure is dimensionless. Nearest points
    are found with a KD-tree (``scipy.spatial.cKDTree``) on curves of up to 20 000
    samples and by :class:`mplearn._curve_index.CurveIndex` on longer ones, where a
    KD-tree's time grows as about n^1.6 (the ``fast`` extra; without it the KD-tree
    again); reproductions of more than 20 000 points are resampled by linear rather
    than spline interpolation. O(n log n) time and O(n) memory: demos of 10^6 samples
    take about a second.

    Parameters
    ----------
    reproductions : sequence of array-like, each shape (n_steps_i, n_dims)
    demos : sequence of Trajectory, same length
    reverse : bool, default False
        False: Eq. (3.22), reproduction -> demonstration (a reproduction that stops
        early or skips a part of the shape is not charged for the part it skips).
        True: demonstration -> reproduction, each demo point charged its distance to
        the nearest point of the (resampled) reproduction, which does charge skipped
        parts; same normalisation.
    reference : {"own", "all"}, default "own"
        Nearest point within demo ``i`` (Eq. 3.22 as printed) or within all demos
        (a reading of the thesis's code we tested, docs/results/tab3_2_measure_readings.md).
    resample : bool, default True
        False: the raw reproduction points are used (their count replaces ``N^i`` in
        the forward sum; ``N_ds`` is then the number of reproduction points).
    """
    demos = list(demos)
    if len(reproductions) != len(demos):
        raise MplearnValueError(f"got {len(reproductions)} reproductions for {len(demos)} demos")
    if not demos:
        raise MplearnValueError("demos must hold at least one demonstration")
    if reference not in _REFERENCES:
        raise MplearnValueError(f"reference must be one of {_REFERENCES}, got {reference!r}")
    shared = _nearest_index(np.vstack([demo.x for demo in demos])) if reference == "all" else None
    total, count = 0.0, 0
    for reproduction, demo in zip(reproductions, demos):
        points = _reproduction_points(reproduction, demo.n_steps, resample)
        if points.shape[1] != demo.n_dims:
            raise MplearnValueError(f"a reproduction has {points.shape[1]} dimensions, its demo {demo.n_dims}")
        if reverse:
            queries, nearest = demo.x, _nearest_index(points)
        else:
            queries, nearest = points, shared if shared is not None else _nearest_index(demo.x)
        total += float(np.sum(nearest(queries)))
        count += len(queries)
    mean_length = np.mean([demo.path_length() for demo in demos])
    return float(total / (mean_length * count))
