"""The compiled search of :class:`mplearn._curve_index.CurveIndex` (numba, the ``fast`` extra).

Depth-first branch and bound over the hierarchy of chords, one query after another;
each query starts from the leaf that held the previous one's answer. Compiled at first
use and cached on disk beside this file.
"""

from __future__ import annotations

import numba
import numpy as np

_SLACK = 1e-12  # relative: a run whose bound is within this of the best distance is skipped


@numba.njit(cache=True, inline="always")
def lower_bound(q, start, end, deviation, node):
    """``dist(q, chord) - delta`` of one node."""
    square = along = 0.0
    for k in range(q.shape[0]):
        step = end[node, k] - start[node, k]
        square += step * step
        along += (q[k] - start[node, k]) * step
    t = 0.0 if square == 0.0 else min(max(along / square, 0.0), 1.0)
    gap = 0.0
    for k in range(q.shape[0]):
        offset = q[k] - start[node, k] - t * (end[node, k] - start[node, k])
        gap += offset * offset
    return np.sqrt(gap) - deviation[node]

@numba.njit(cache=True, inline="always")
def leaf_distance(q, leaves, leaf):
    """Squared distance from ``q`` to the nearest sample of one leaf."""
    nearest = np.inf
    for i in range(leaves.shape[1]):
        gap = 0.0
        for k in range(q.shape[0]):
            offset = q[k] - leaves[leaf, i, k]
            gap += offset * offset
        nearest = min(nearest, gap)
    return nearest

@numba.njit(cache=True)
def search(queries, leaves, start, end, deviation, offsets, out, first, last):
    """Depth-first branch and bound for ``queries[first:last]``, each from the previous answer's leaf."""
    n_leaves, top = leaves.shape[0], offsets.shape[0] - 2
    stack_node = np.empty(2 * top + 2, dtype=np.int64)
    stack_depth = np.empty(2 * top + 2, dtype=np.int64)
    stack_bound = np.empty(2 * top + 2)
    hint = 0
    for j in range(first, last):
        q = queries[j]
        best, best_leaf = np.inf, hint
        for leaf in range(max(hint - 1, 0), min(hint + 2, n_leaves)):
            distance = np.sqrt(leaf_distance(q, leaves, leaf))
            if distance < best:
                best, best_leaf = distance, leaf
        stack_node[0], stack_depth[0], stack_bound[0], size = 0, top, -np.inf, 1
        while size:
            size -= 1
            node, depth = stack_node[size], stack_depth[size]
            if stack_bound[size] * (1.0 + _SLACK) >= best:
                continue
            if depth == 0:
                distance = np.sqrt(leaf_distance(q, leaves, node))
                if distance < best:
                    best, best_leaf = distance, node
                continue
            width = offsets[depth] - offsets[depth - 1]
            near, far, far_bound = 2 * node, 2 * node + 1, np.inf
            near_bound = lower_bound(q, start, end, deviation, offsets[depth - 1] + near)
            if far < width:
                far_bound = lower_bound(q, start, end, deviation, offsets[depth - 1] + far)
            if far_bound < near_bound:
                near, far, near_bound, far_bound = far, near, far_bound, near_bound
            if far_bound * (1.0 + _SLACK) < best:  # pushed first: searched after the nearer child
                stack_node[size], stack_depth[size], stack_bound[size] = far, depth - 1, far_bound
                size += 1
            if near_bound * (1.0 + _SLACK) < best:
                stack_node[size], stack_depth[size], stack_bound[size] = near, depth - 1, near_bound
                size += 1
        out[j], hint = best, best_leaf

@numba.njit(cache=True)
def search_all(queries, leaves, start, end, deviation, offsets, block):
    out = np.empty(queries.shape[0])
    n_blocks = (queries.shape[0] + block - 1) // block
    for b in range(n_blocks):
        search(queries, leaves, start, end, deviation, offsets, out, b * block,
               min((b + 1) * block, queries.shape[0]))
    return out
