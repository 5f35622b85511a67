"""Matching criteria Eq. (7.1)-(7.4), the intersection test and the reachable area.

Every function works on paths of equal length sampled at equal arc-length steps
(Sec. 7.2.2), vectorised over any leading axes: a demonstrated segment ``x`` of shape
``(..., n_points, n_dims)`` broadcasts against reproductions ``x_hat`` of shape
``(..., n_primitives, n_points, n_dims)``, so one call scores a whole library (or
several candidate segments times a whole library).
"""

from __future__ import annotations

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

__all__ = ["CRITERIA", "mpe", "pmse", "area", "parallelism", "criterion_values",
           "criterion_cost", "place", "placed_pmse", "normal_offsets", "intersects", "exits_reach"]

CRITERIA = ("mpe", "pmse", "area", "parallel")


def mpe(x: ArrayLike, x_hat: ArrayLike) -> np.ndarray:
    """Maximum point-wise error, Eq. (7.1): ``max_i ||x(i) - x_hat(i)||``.

    Parameters
    ----------
    x, x_hat : array-like, shape (..., n_points, n_dims)

    Returns
    -------
    ndarray, shape (...)
        In units of the positions.
    """
    return np.sqrt(np.max(np.sum((np.asarray(x) - np.asarray(x_hat)) ** 2, axis=-1), axis=-1))


def pmse(x: ArrayLike, x_hat: ArrayLike) -> np.ndarray:
    """Point-wise mean square error, Eq. (7.2): ``1/(M N) sum_i sum_j (x_j(i) - x_hat_j(i))^2``.

    Returns
    -------
    ndarray, shape (...)
        In squared units of the positions (``M`` is ``n_dims``, ``N`` ``n_points``).
    """
    return np.mean((np.asarray(x) - np.asarray(x_hat)) ** 2, axis=(-2, -1))


def area(x: ArrayLike, x_hat: ArrayLike) -> np.ndarray:
    """Area between the curves, Eq. (7.3): the sum of the tetragons ``x(i), x(i+1), x_hat(i+1), x_hat(i)``.

    The area ``F`` of a tetragon ``ABCD`` is half the norm of the wedge product of its
    diagonals, ``|AC x BD| / 2`` (the shoelace formula; exact for simple tetragons; in
    the one or two steps where the curves cross, a bow tie, it gives the difference of
    its two lobes). The wedge norm ``sqrt(|p|^2 |q|^2 - (p.q)^2)`` works in any dimension.

    Returns
    -------
    ndarray, shape (...)
        In squared units of the positions.
    """
    x, x_hat = np.asarray(x), np.asarray(x_hat)
    p = x_hat[..., 1:, :] - x[..., :-1, :]   # diagonal x(i) -> x_hat(i+1)
    q = x_hat[..., :-1, :] - x[..., 1:, :]   # diagonal x(i+1) -> x_hat(i)
    pp, qq, pq = np.sum(p * p, -1), np.sum(q * q, -1), np.sum(p * q, -1)
    return 0.5 * np.sum(np.sqrt(np.maximum(pp * qq - pq * pq, 0.0)), axis=-1)


def _unit_steps(x) -> np.ndarray:
    steps = np.diff(x, axis=-2)
    norms = np.linalg.norm(steps, axis=-1, keepdims=True)
    return np.divide(steps, norms, out=np.zeros_like(steps), where=norms > 0)


def parallelism(x: ArrayLike, x_hat: ArrayLike) -> np.ndarray:
    """Parallelism, Eq. (7.4): ``1/N sum_{i<N} <unit step of x, unit step of x_hat>``.

    Equal to ``(N - 1) / N`` for parallel paths (the thesis's normalisation by ``N``);
    a zero step contributes 0.

    Returns
    -------
    ndarray, shape (...)
        Dimensionless, higher is better.
    """
    x, x_hat = np.asarray(x), np.asarray(x_hat)
    n = x.shape[-2]
    return np.sum(_unit_steps(x) * _unit_steps(x_hat), axis=(-2, -1)) / n


_FUNCTIONS = {"mpe": mpe, "pmse": pmse, "area": area, "parallel": parallelism}


def _check(criterion: str):
    if criterion not in _FUNCTIONS:
        raise MplearnValueError(f"criterion must be one of {', '.join(CRITERIA)}, got {criterion!r}")
    return _FUNCTIONS[criterion]


def criterion_values(criterion: str, x: ArrayLike, x_hat: ArrayLike) -> np.ndarray:
    """The value of Eq. (7.1)-(7.4) named by ``criterion``, shape (...)."""
    return _check(criterion)(x, x_hat)


def criterion_cost(criterion: str, x: ArrayLike, x_hat: ArrayLike) -> np.ndarray:
    """A cost to minimise: the criterion itself, or minus the parallelism."""
    values = _check(criterion)(x, x_hat)
    return -values if criterion == "parallel" else values


def placed_pmse(x: ArrayLike, primitives: ArrayLike) -> np.ndarray:
    """Eq. (7.2) between each segment and every primitive placed on its chord, by one product.

    With 2-D points as complex numbers, a segment ``z`` from ``a`` to ``b`` and a
    normalised primitive ``p`` placed on it (``a + (b - a) p``, :func:`place`) differ by
    ``r - d p`` with ``r = z - a``, ``d = b - a``, and
    ``mean |r - d p|^2 = mean |r|^2 - 2 Re <r conj(d), p> / N + |d|^2 mean |p|^2``:
    a matrix product over the samples instead of placing every primitive. Equal to
    ``pmse(x[:, None], place(primitives, x[:, 0], x[:, -1]))`` (to rounding; a zero
    chord collapses every primitive onto ``a``, as in :func:`place`).

    Parameters
    ----------
    x : array-like, shape (n_segments, n_points, 2)
        Segments at equal arc-length steps.
    primitives : array-like, shape (n_primitives, n_points, 2)
        Normalised primitives at the same ``n_points``.

    Returns
    -------
    ndarray, shape (n_segments, n_primitives)
        In squared units of ``x``.
    """
    return _placed_pmse(x, _primitive_terms(primitives))


def _primitive_terms(primitives) -> tuple[np.ndarray, np.ndarray]:
    """What :func:`placed_pmse` needs of the primitives, computed once per library.

    Parameters
    ----------
    primitives : array-like, shape (n_primitives, n_points, 2)

    Returns
    -------
    conj_p : ndarray of complex, shape (n_points, n_primitives)
        The conjugated primitives as complex numbers, one column each.
    mean_square : ndarray, shape (n_primitives,)
        ``mean |p|^2`` of each primitive.
    """
    p = _complex(np.asarray(primitives, dtype=float))
    return np.conj(p).T, np.mean(np.abs(p) ** 2, axis=1)


def _complex(x: np.ndarray) -> np.ndarray:
    """2-D points ``(..., 2)`` as complex numbers ``(...)``: a view where the layout allows."""
    if x.flags.c_contiguous and x.dtype == np.float64:
        return x.view(np.complex128)[..., 0]
    return x[..., 0] + 1j * x[..., 1]


def _placed_pmse(x, terms) -> np.ndarray:
    """:func:`placed_pmse` with the primitives' :func:`_primitive_terms` given."""
    conj_p, mean_p = terms
    z = _complex(np.asarray(x, dtype=float))
    r, d = z - z[:, :1], z[:, -1:] - z[:, :1]
    n = z.shape[1]
    mean_square = (np.mean(np.abs(r) ** 2, axis=1)[:, None]
                   - 2.0 * np.real((r * np.conj(d)) @ conj_p) / n
                   + np.abs(d) ** 2 * mean_p[None])
    return np.maximum(mean_square, 0.0) / 2.0


def place(paths: ArrayLike, start: ArrayLike, end: ArrayLike) -> np.ndarray:
    """Rotate and scale normalised paths so that (0, 0) -> ``start`` and (1, 0) -> ``end``.

    Parameters
    ----------
    paths : array-like, shape (n_primitives, n_points, 2)
    start, end : array-like, shape (..., 2)

    Returns
    -------
    ndarray, shape (..., n_primitives, n_points, 2)
        ``start + u d + v d_perp`` for a point ``(u, v)``, ``d = end - start`` (the
        scaling is ``|d|``, the angle ``atan2(d_y, d_x)``, Tab. 7.1). A zero ``d``
        collapses every primitive onto ``start``.
    """
    paths = np.asarray(paths, dtype=float)
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    d = end - start
    dx, dy = d[..., 0][..., None, None], d[..., 1][..., None, None]
    u, v = paths[..., 0], paths[..., 1]
    return np.stack([u * dx - v * dy, u * dy + v * dx], axis=-1) + start[..., None, None, :]


def normal_offsets(x: ArrayLike, x_hat: ArrayLike) -> np.ndarray:
    """Signed offsets of the demonstration across the reproduction.

    ``t(i) x e(i) / ||t(i)||``: the cross product of the reproduction's unit direction
    ``t(i)`` (central differences) with the error vector ``e(i) = x(i) - x_hat(i)``,
    positive on the left of the primitive. Its magnitude is the part of the error
    across the primitive; the part along it (a shift of the arc-length pairing) does
    not count.

    Parameters
    ----------
    x, x_hat : array-like, shape (..., n_points, 2)

    Returns
    -------
    ndarray, shape (..., n_points)
    """
    x, x_hat = np.asarray(x), np.asarray(x_hat)
    e = x - x_hat
    t = _gradient(x_hat)
    norm = np.sqrt(t[..., 0] * t[..., 0] + t[..., 1] * t[..., 1])
    cross = t[..., 0] * e[..., 1] - t[..., 1] * e[..., 0]
    return np.divide(cross, norm, out=np.zeros_like(cross), where=norm > 0)


def intersects(x: ArrayLike, x_hat: ArrayLike, thickness: float) -> np.ndarray:
    """Whether a demonstration crosses a reproduction beyond its thickness (Sec. 7.2.3).

    The sign of the cross product of the primitive's direction and the error vector
    says on which side of the primitive a point lies (:func:`normal_offsets`); an
    intersection is detected when points whose offset exceeds the thickness lie on
    both sides.

    Parameters
    ----------
    x, x_hat : array-like, shape (..., n_points, 2)
    thickness : float or array-like, shape (...)

    Returns
    -------
    ndarray of bool, shape (...)
    """
    return _crosses(normal_offsets(x, x_hat), thickness)


def _crosses(offsets, thickness) -> np.ndarray:
    """:func:`intersects` from the :func:`normal_offsets` ``(..., n_points)``: beyond the
    thickness on both sides."""
    limit = np.asarray(thickness)[..., None]
    return np.any(offsets > limit, axis=-1) & np.any(offsets < -limit, axis=-1)


def _gradient(x: np.ndarray) -> np.ndarray:
    """``np.gradient(x, axis=-2)`` (central differences inside, one-sided at the ends),
    the same arithmetic without its generality."""
    if x.shape[-2] < 2:
        return np.gradient(x, axis=-2)          # which says why it cannot
    t = np.empty(x.shape, dtype=float)
    t[..., 1:-1, :] = (x[..., 2:, :] - x[..., :-2, :]) / 2.0
    t[..., 0, :] = x[..., 1, :] - x[..., 0, :]
    t[..., -1, :] = x[..., -1, :] - x[..., -2, :]
    return t


def exits_reach(x: ArrayLike, start: ArrayLike, end: ArrayLike, envelope: tuple[np.ndarray, np.ndarray, np.ndarray],
                thickness: float) -> np.ndarray:
    """Whether a demonstrated segment leaves the reachable area of a library (block 6).

    The segment is mapped into the primitive frame (``start -> (0, 0)``,
    ``end -> (1, 0)``); it leaves the reachable area when a point falls outside the
    area swept by the primitives (:meth:`PrimitiveLibrary.reach_envelope`) widened by
    the thickness. A segment that ends where it starts (a closed loop) always leaves it.

    Parameters
    ----------
    x : array-like, shape (..., n_points, 2)
    start, end : array-like, shape (..., 2)
    envelope : tuple of ndarray (u, v_low, v_high)
    thickness : float

    Returns
    -------
    ndarray of bool, shape (...)
    """
    x = np.asarray(x, dtype=float)
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    d = end - start
    length2 = np.sum(d * d, axis=-1)
    closed = length2 <= 0.0
    safe = np.where(closed, 1.0, length2)
    rel = x - start[..., None, :]
    dx, dy = d[..., None, 0], d[..., None, 1]
    u = (rel[..., 0] * dx + rel[..., 1] * dy) / safe[..., None]
    v = (dx * rel[..., 1] - dy * rel[..., 0]) / safe[..., None]
    margin = (thickness / np.sqrt(safe))[..., None]
    grid, low, high = envelope
    bounds = np.interp(u, grid, np.asarray(low) + 1j * np.asarray(high))   # both sides, one search
    outside = ((u < grid[0] - margin) | (u > grid[-1] + margin)
               | (v < bounds.real - margin) | (v > bounds.imag + margin))
    return closed | np.any(outside, axis=-1)
