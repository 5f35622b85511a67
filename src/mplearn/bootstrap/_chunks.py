"""Self-generated training chunks from the *reproduced* trajectory (Sec. 8.2.1, Fig. 8.2).

A decomposition into ``J`` segments reproduces the demonstration by ``J`` placed
primitives. Each placed primitive and each pair of consecutive placed primitives is a
chunk: ``N = 2J - 1`` chunks. A chunk is normalised by the similarity transform that
maps its start to ``(0, 0)`` and its end to ``(1, 0)``
(:func:`mplearn.decompose.normalize_path`): one rotation and one uniform scale for the
whole chunk, so the length ratio of its two parts and the angle between them are kept.

A pair whose end coincides with its start (a closed loop) has no chord to normalise
by and is skipped; ``N`` is then smaller than ``2J - 1`` (reported by
:func:`generate_chunks` as ``n_skipped``).

``source="demonstration"`` is a departure from the text, offered for comparison
(Tab. 8.2): the chunks are cut from the demonstration itself at the segmentation
points instead of from the placed primitives, so a new primitive learns the
handwriting between two segmentation points rather than the current reproduction of
it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike
from mplearn.data._synthetic import minimum_jerk
from mplearn.decompose import normalize_path
from mplearn.trajectory import Trajectory, arc_length_path, cumulative_arc_length

if TYPE_CHECKING:
    from mplearn.decompose import Decomposition

__all__ = ["CHUNK_SOURCES", "generate_chunks", "chunk_trajectory", "cut_pieces", "demonstrated_pieces",
           "singles_and_pairs", "reproduced_pieces"]

#: Where the chunks are cut from (see the module notes).
CHUNK_SOURCES = ("reproduction", "demonstration")


def reproduced_pieces(decomposition: Decomposition, n_points: int = 50) -> list[np.ndarray]:
    """The placed primitive of every segment, shape (n_points, 2) each (units of the demo)."""
    library = decomposition.library
    return [_place(library[s.primitive].path, s.start, s.end, n_points) for s in decomposition.segments]


def demonstrated_pieces(decomposition: Decomposition, n_points: int = 50) -> list[np.ndarray]:
    """The demonstration between consecutive segmentation points, shape (n_points, 2) each."""
    segments = decomposition.segments
    return cut_pieces(decomposition.path, [s.start_index for s in segments] + [segments[-1].end_index], n_points)


def cut_pieces(path: np.ndarray, points, n_points: int = 50) -> list[np.ndarray]:
    """``path`` between consecutive sample indices ``points``, shape (n_points, 2) each."""
    return [arc_length_path(path[a:b + 1], n_points) for a, b in zip(points[:-1], points[1:])]


def _place(path: np.ndarray, start, end, n_points: int) -> np.ndarray:
    path = arc_length_path(path, n_points)
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    d = end - start
    return start + path @ np.array([[d[0], d[1]], [-d[1], d[0]]])


def generate_chunks(decomposition: Decomposition, n_points: int = 50, min_chord: float = 1e-9,
                    source: str = "reproduction") -> tuple[list[np.ndarray], int]:
    """Training chunks of Fig. 8.2: every used primitive and every consecutive pair.

    Parameters
    ----------
    decomposition : mplearn.decompose.Decomposition
        With ``J`` segments.
    n_points : int, default 50
        Points per placed primitive; a pair has ``2 n_points - 1``.
    min_chord : float, default 1e-9
        Chunks whose chord is shorter than this fraction of their arc length are
        skipped (closed loops cannot be normalised).
    source : {"reproduction", "demonstration"}, default "reproduction"
        Cut the chunks from the placed primitives (Sec. 8.2.1) or from the
        demonstration (see the module notes).

    Returns
    -------
    chunks : list of ndarray, shape (n_points_i, 2)
        Normalised paths, from (0, 0) to (1, 0): the ``J`` singles first, in order,
        then the ``J - 1`` pairs, in order (``N = 2J - 1`` when none is skipped).
    n_skipped : int
    """
    if source not in CHUNK_SOURCES:
        raise MplearnValueError(f"source must be one of {CHUNK_SOURCES}, got {source!r}")
    pieces = (reproduced_pieces if source == "reproduction" else demonstrated_pieces)(decomposition, n_points)
    return singles_and_pairs(pieces, min_chord)


def singles_and_pairs(pieces: list[np.ndarray], min_chord: float = 1e-9) -> tuple[list[np.ndarray], int]:
    """Every piece and every two consecutive pieces joined, normalised (:func:`generate_chunks`)."""
    candidates = list(pieces) + [np.vstack([a, b[1:]]) for a, b in zip(pieces[:-1], pieces[1:])]
    chunks, skipped = [], 0
    for path in candidates:
        length = cumulative_arc_length(path)[-1]
        if length <= 0 or np.hypot(*(path[-1] - path[0])) <= min_chord * length:
            skipped += 1
            continue
        chunks.append(normalize_path(path))
    return chunks, skipped


def chunk_trajectory(path: ArrayLike, n_steps: int = 200, duration: float = 1.0) -> Trajectory:
    """A normalised chunk path timed like a movement: ``tau`` = ``n_steps`` time steps.

    The path is followed at the minimum-jerk speed profile along its arc length (from
    rest to rest), so that the DMP of Eq. (5.1) learns a smooth movement; velocities
    and accelerations are the finite differences of the positions.

    Parameters
    ----------
    path : array-like, shape (n_points, 2)
    n_steps : int, default 200
        ``tau`` of Tab. 8.1.
    duration : float, default 1.0
        Seconds (the DMP's time scale; only the ratio to ``n_steps`` matters).

    Returns
    -------
    Trajectory
    """
    path = np.asarray(path, dtype=float)
    dense = arc_length_path(path, 4 * n_steps)
    s = cumulative_arc_length(dense)
    t = np.linspace(0.0, duration, int(n_steps))
    progress = minimum_jerk(np.zeros(1), np.ones(1) * s[-1], duration, t)[0][:, 0]
    x = np.column_stack([np.interp(progress, s, dense[:, k]) for k in range(2)])
    x[0], x[-1] = path[0], path[-1]
    return Trajectory(t, x)
