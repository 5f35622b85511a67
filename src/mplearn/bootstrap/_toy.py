"""The toy trajectory of Sec. 8.3.1 (Fig. 8.3): three concatenated parabolas."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mplearn.trajectory import Trajectory

__all__ = ["three_parabolas"]

#: (chord length, chord angle in degrees, height / chord) of each parabola (our choice;
#: the thesis shows the shape but gives no numbers).
PARABOLAS = ((1.0, 20.0, 0.4), (0.6, -60.0, 0.5), (1.4, 10.0, -0.3))


def three_parabolas(n_steps: int = 300, duration: float = 3.0,
                    parabolas: Sequence[tuple[float, float, float]]=PARABOLAS) -> Trajectory:
    """Three parabolic arches of different scale and orientation, joined end to end.

    Each arch is ``v = 4 h u (1 - u)`` over its chord ``u in [0, 1]``, scaled by the
    chord length and rotated by the chord angle; the arches share their junctions
    (corners). Timed at constant speed along the path.

    Returns
    -------
    Trajectory
        ``n_steps`` samples over ``duration`` seconds (arbitrary units, chord 1 = 1 unit).
    """
    pieces: list[np.ndarray] = []
    start = np.zeros(2)
    m = max(3, int(n_steps) // len(parabolas) + 1)
    u = np.linspace(0.0, 1.0, m)
    for length, angle, height in parabolas:
        c, s = np.cos(np.radians(angle)), np.sin(np.radians(angle))
        local = np.column_stack([u, 4.0 * height * u * (1.0 - u)]) * length
        placed = start + local @ np.array([[c, s], [-s, c]])
        pieces.append(placed if not pieces else placed[1:])
        start = placed[-1]
    x = np.concatenate(pieces)
    return Trajectory(np.linspace(0.0, duration, len(x)), x)
