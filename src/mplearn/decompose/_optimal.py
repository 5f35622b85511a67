"""The decomposition with the least PMSE for a budget of via points (dynamic programming).

The iterative algorithm of Sec. 7.2 stops splitting a segment once the demonstration
stays within the primitives' thickness. Two libraries compared under that rule trade
accuracy against compactness differently: a library of many handwriting pieces stops
at longer, looser segments (fewer via points, larger PMSE) where a set of minimum-jerk
strokes must split further. Their PMSE values then answer different questions. This
module answers one question for any library: *how well can the library reproduce the
demonstration with at most* ``K`` *via points?* It is not in the thesis; it is the
classic optimal segmentation of a curve (Bellman, "On the approximation of curves by
line segments using dynamic programming", Commun. ACM 4(6), 1961,
doi:10.1145/366573.366611), with the library's placed primitives in place of lines.

The reproduction's PMSE, Eq. (7.2) weighted by arc length as in
:attr:`Decomposition.pmse`, is additive over segments: ``sum_j L_j PMSE_j / L``. With
segmentation points restricted to a grid of candidate points on the arc-length path,
the minimum over all segmentations with ``n`` segments is an exact dynamic program,
``F_n(j) = min_i F_{n-1}(i) + L_ij PMSE_ij``, where ``PMSE_ij`` is the least PMSE of
any primitive placed on the segment ``i -> j``; for one segment and all primitives it is
one matrix product (:func:`mplearn.decompose.placed_pmse`).

Grid and refinement (our choices): a coarse grid of equally spaced candidates first
(:data:`COARSE_CANDIDATES`, at least :data:`PER_SEGMENT` per segment) joined with given
seed points, all pairs; then,
level by level, each segmentation point may move within the spacing of the level
before at half of it (a layered dynamic program over these windows), down to single
path samples, repeated at that level until no point moves. The result is optimal on
the coarse grid and locally optimal on the path. A segment's chord must be at least
``min_chord`` (a primitive is longer than it is thick, as in :class:`Decomposer`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn.decompose._criteria import placed_pmse
from mplearn.trajectory import cumulative_arc_length

__all__ = ["optimal_segmentation", "segment_costs"]

#: Candidate points of the coarse grid (at least), and per segment of the budget.
COARSE_CANDIDATES = 150
PER_SEGMENT = 6
#: Samples per segment on the coarse grid (the refinement uses the primitives' own).
COARSE_POINTS = 50
#: Pairs of candidate points scored per matrix product (bounds the memory).
_CHUNK = 4096


def segment_costs(path: np.ndarray, s: np.ndarray, i0: np.ndarray, i1: np.ndarray, primitives: np.ndarray,
                  min_chord: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The least arc-length weighted PMSE of any primitive on the segments ``i0 -> i1``.

    Parameters
    ----------
    path : ndarray, shape (n_samples, 2)
        The demonstration at equal arc-length steps.
    s : ndarray, shape (n_samples,)
        Its cumulative arc length.
    i0, i1 : ndarray of int, shape (n_pairs,)
        Start and end samples of each segment.
    primitives : ndarray, shape (n_primitives, n_points, 2)
        Normalised primitives (from (0, 0) to (1, 0)) at equal arc-length steps; each
        segment is resampled at the same ``n_points`` equal arc-length steps.
    min_chord : float, default 0
        Segments whose chord is shorter cost ``inf`` (as do empty or reversed ones).

    Returns
    -------
    cost : ndarray, shape (n_pairs,)
        ``L_ij * PMSE_ij``: arc length times Eq. (7.2) of the best primitive (squared
        units of ``path`` times its units).
    best : ndarray of int, shape (n_pairs,)
        Index of that primitive.
    """
    i0, i1 = np.asarray(i0, dtype=int), np.asarray(i1, dtype=int)
    u = np.linspace(0.0, 1.0, primitives.shape[1])
    cost, best = np.full(len(i0), np.inf), np.zeros(len(i0), dtype=int)
    for lo in range(0, len(i0), _CHUNK):
        a, b = i0[lo:lo + _CHUNK], i1[lo:lo + _CHUNK]
        t = s[a, None] + (s[b] - s[a])[:, None] * u
        x = np.stack([np.interp(t, s, path[:, k]) for k in range(2)], axis=-1)
        values = placed_pmse(x, primitives)
        k = np.argmin(values, axis=1)
        valid = (b > a) & (np.linalg.norm(path[b] - path[a], axis=1) >= max(min_chord, 1e-300))
        cost[lo:lo + _CHUNK] = np.where(valid, values[np.arange(len(k)), k] * (s[b] - s[a]), np.inf)
        best[lo:lo + _CHUNK] = k
    return cost, best


def _grid_program(cost: np.ndarray, max_segments: int):
    """Least total cost from candidate 0 to the last, for 1..``max_segments`` segments.

    ``cost`` is (M, M) with ``inf`` where ``j <= i``. Returns the table of totals
    (max_segments + 1, M) and the back pointers.
    """
    m = len(cost)
    total = np.full((max_segments + 1, m), np.inf)
    total[0, 0] = 0.0
    back = np.zeros((max_segments + 1, m), dtype=int)
    for n in range(1, max_segments + 1):
        candidates = total[n - 1][:, None] + cost
        back[n] = np.argmin(candidates, axis=0)
        total[n] = candidates[back[n], np.arange(m)]
    return total, back


def _coarse(path, s, primitives, max_segments, min_chord, seeds):
    """The optimal segmentation on a grid of equally spaced candidate points and ``seeds``."""
    n_grid = min(len(path), max(COARSE_CANDIDATES, PER_SEGMENT * max_segments))
    uniform = np.linspace(0, len(path) - 1, n_grid).round().astype(int)
    grid = np.unique(np.concatenate([uniform, np.clip(np.asarray(seeds, dtype=int), 0, len(path) - 1)]))
    i, j = np.triu_indices(len(grid), 1)
    cost = np.full((len(grid), len(grid)), np.inf)
    coarse = primitives[:, np.linspace(0, primitives.shape[1] - 1, COARSE_POINTS).round().astype(int)]
    cost[i, j] = segment_costs(path, s, grid[i], grid[j], coarse, min_chord)[0]
    total, back = _grid_program(cost, max_segments)
    n = int(np.argmin(total[:, -1]))
    if not np.isfinite(total[n, -1]):
        return None
    points, at = [len(grid) - 1], len(grid) - 1
    for level in range(n, 0, -1):
        at = back[level, at]
        points.append(at)
    return grid[points[::-1]], float(len(path) - 1) / (n_grid - 1)


def _refine(path, s, points, primitives, step: int, min_chord):
    """One layered program: each interior point moves by ``-2 step .. 2 step`` samples."""
    last = len(path) - 1
    shifts = np.arange(-2, 3) * step
    options = [np.array([0])] + [np.clip(p + shifts, 0, last) for p in points[1:-1]] + [np.array([last])]
    pairs = [(np.repeat(a, len(b)), np.tile(b, len(a))) for a, b in zip(options[:-1], options[1:])]
    costs = segment_costs(path, s, np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs]),
                          primitives, min_chord)[0]
    best_total, back, at = np.zeros(1), [], 0
    for a, b in zip(options[:-1], options[1:]):
        cost = costs[at:at + len(a) * len(b)].reshape(len(a), len(b))
        at += len(a) * len(b)
        candidates = best_total[:, None] + cost
        back.append(np.argmin(candidates, axis=0))
        best_total = candidates[back[-1], np.arange(len(b))]
    chosen, at = [last], 0
    for k in range(len(back) - 1, 0, -1):
        at = back[k][at]
        chosen.append(int(options[k][at]))
    chosen.append(0)
    return np.array(chosen[::-1]), float(best_total[0])


def optimal_segmentation(path: np.ndarray, primitives: np.ndarray, max_via_points: int, min_chord: float = 0.0,
                         seeds: Sequence[int] = ()) -> tuple[np.ndarray, float]:
    """The segmentation with the least PMSE and at most ``max_via_points`` via points.

    Parameters
    ----------
    path : ndarray, shape (n_samples, 2)
        The demonstration at equal arc-length steps.
    primitives : ndarray, shape (n_primitives, n_points, 2)
        Normalised primitives at equal arc-length steps.
    max_via_points : int
        The budget ``K >= 0``: at most ``K + 1`` segments.
    min_chord : float, default 0
        Least chord of a segment (units of ``path``).
    seeds : sequence of int, optional
        Further candidate points (sample indices), e.g. those of another decomposition:
        the coarse program then scores every segmentation made of seeds and grid points
        within the budget (on :data:`COARSE_POINTS` samples per segment).

    Returns
    -------
    points : ndarray of int, shape (n_segments + 1,)
        Segmentation points as sample indices of ``path``, both ends included.
    pmse : float
        The reproduction's PMSE, ``sum_j L_j PMSE_j / L`` (squared units of ``path``).

    Raises
    ------
    ValueError
        If no segment of any admissible length fits the path (its chord from start
        to end, and every shorter one, is below ``min_chord``).
    """
    path = np.asarray(path, dtype=float)
    s = cumulative_arc_length(path)
    # a budget beyond the path's samples buys nothing more: at most one segment per sample step
    coarse = _coarse(path, s, primitives, min(int(max_via_points), len(path) - 2) + 1, min_chord, seeds)
    if coarse is None:
        raise MplearnValueError("no segmentation of the path has chords of at least min_chord "
                                f"({min_chord:.3g}); the demonstration is too small for the precision")
    points, spacing = coarse
    step, total = max(int(spacing) // 2, 1), np.inf
    while True:
        moved, total_new = _refine(path, s, points, primitives, step, min_chord)
        settled = np.array_equal(moved, points) or total_new >= total
        if total_new < total:
            points, total = moved, total_new
        if step == 1 and settled:
            break
        step = max(step // 2, 1)
    return points, total / s[-1]
