"""Nearest-sample distances to a densely sampled curve, by a hierarchy of chords.

A KD-tree bounds a node by an axis-aligned box. On a curve sampled more densely than
the queries lie from it, the boxes of many leaves around the query's foot point come
within the best distance found, and a query visits more leaves the denser the curve
(``scipy.spatial.cKDTree``: time about n^1.6 over n samples, 75 us a query at 10^6).
Here a node is a run of consecutive samples, bounded by its chord (first to last
sample) and its deviation ``delta`` (the largest distance of a sample of the run from
the chord): ``dist(q, chord) - delta`` is a lower bound of the distance from ``q`` to
every sample of the run. On a smooth curve ``delta`` shrinks with the square of the
run's length, so a query keeps only the runs around its foot point at every level.
The search starts from the leaf that held the previous query's answer, which is
next to this one's when the queries are a curve too: O(log n) per query whatever the
sampling density, O(n) memory.

The search runs compiled by numba (the ``fast`` extra); :func:`available` says whether
it is installed.
"""

from __future__ import annotations

import numpy as np

from ._errors import MplearnValueError
from ._extras import _installed

_LEAF_SIZE = 16
_BLOCK = 4_096  # queries that one thread searches in order (the previous answer starts the next)


def available() -> bool:
    """Whether numba, which compiles the search, is installed (``pip install 'mplearn[fast]'``)."""
    return _installed("numba")


def _segment_distance(points: np.ndarray, start: np.ndarray, step: np.ndarray) -> np.ndarray:
    """Distances of ``points`` (..., d) to the segments ``start + t step``, t in [0, 1] (broadcast)."""
    offset = points - start
    square = np.sum(step * step, axis=-1)
    along = np.divide(np.sum(offset * step, axis=-1), square, out=np.zeros(np.broadcast_shapes(
        offset.shape[:-1], square.shape)), where=square > 0)
    offset -= np.clip(along, 0.0, 1.0)[..., None] * step
    return np.sqrt(np.sum(offset * offset, axis=-1))


def _hierarchy(leaves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Chords and deviations of every level, the leaves' first, levels one after another.

    Level ``k + 1`` joins the runs ``2j`` and ``2j + 1`` of level ``k`` (the last alone when
    their count is odd). A sample of child ``c`` lies within ``delta_c`` of ``c``'s chord,
    and every point of that chord within ``max(dist(a_c), dist(b_c))`` of the parent's
    chord (the distance to a segment is convex), so ``delta_c`` plus that maximum bounds
    the parent's deviation.

    Returns
    -------
    start, end : ndarray, shape (n_nodes, n_dims)
    deviation : ndarray, shape (n_nodes,)
    offsets : ndarray, shape (n_levels + 1,)
        Level ``k`` holds nodes ``offsets[k]:offsets[k + 1]``; the top level one node.
    """
    start, end = leaves[:, 0], leaves[:, -1]
    deviation = _segment_distance(leaves, start[:, None], (end - start)[:, None]).max(axis=1)
    starts, ends, deviations = [start], [end], [deviation]
    while len(start) > 1:
        parent_start, parent_end = start[::2], end[::2].copy()
        parent_end[: len(end[1::2])] = end[1::2]
        owner = np.arange(len(start)) // 2
        step = (parent_end - parent_start)[owner]
        reach = np.maximum(_segment_distance(start, parent_start[owner], step),
                           _segment_distance(end, parent_start[owner], step))
        deviation = np.maximum.reduceat(deviation + reach, np.arange(0, len(start), 2))
        start, end = parent_start, parent_end
        starts.append(start), ends.append(end), deviations.append(deviation)
    offsets = np.cumsum([0] + [len(level) for level in starts])
    return np.vstack(starts), np.vstack(ends), np.concatenate(deviations), offsets


class CurveIndex:
    """Exact distances from query points to the nearest of a curve's samples.

    Equal to ``scipy.spatial.cKDTree(samples).query(queries)[0]`` up to a relative
    1e-12. Any point sets are valid (the bounds hold whatever the order); samples in
    order along a curve and queries in order along another make it fast.

    Parameters
    ----------
    samples : ndarray, shape (n_samples, n_dims)
        The curve's samples, in order along it.
    leaf_size : int, default 16
        Samples per run at the finest level.
    """

    def __init__(self, samples: np.ndarray, leaf_size: int = _LEAF_SIZE):
        samples = np.asarray(samples, dtype=float)
        if samples.ndim != 2 or len(samples) == 0:
            raise MplearnValueError(f"samples must have shape (n_samples, n_dims), got {samples.shape}")
        n_leaves = -(-len(samples) // leaf_size)
        # the last leaf padded with the last sample: a repeated sample changes no minimum
        index = np.minimum(np.arange(n_leaves * leaf_size), len(samples) - 1).reshape(n_leaves, leaf_size)
        self.leaves = samples[index]
        self.start, self.end, self.deviation, self.offsets = _hierarchy(self.leaves)

    def distances(self, queries: np.ndarray) -> np.ndarray:
        """Distance of every query to its nearest sample.

        Parameters
        ----------
        queries : ndarray, shape (n_queries, n_dims)

        Returns
        -------
        ndarray, shape (n_queries,)
        """
        queries = np.ascontiguousarray(queries, dtype=float)
        if queries.ndim != 2 or queries.shape[1] != self.leaves.shape[2]:
            raise MplearnValueError(f"queries must have shape (n_queries, {self.leaves.shape[2]}), "
                                    f"got {queries.shape}")
        from ._curve_search import search_all  # numba: compiled at first use, then cached on disk
        return search_all(queries, self.leaves, self.start, self.end, self.deviation, self.offsets, _BLOCK)
