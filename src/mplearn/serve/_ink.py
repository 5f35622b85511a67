"""Recorded ink as mplearn trajectories, and collections as files of :mod:`mplearn.io`.

The pad sends each pen-down stroke in CSS pixels (y down) with times in milliseconds
(the browser's high-resolution event clock) and pressure in ``[0, 1]``. A recording
becomes one :class:`~mplearn.trajectory.Trajectory` in millimetres with y up (a CSS
pixel is 1/96 inch, 0.2646 mm) and seconds from the first touch: the strokes are
joined into one pen path by :func:`mplearn.data.join_strokes`, exactly as the
``words:`` source joins a font's strokes, so every pen lift becomes an explicit
pen-up move (a Hermite bridge timed across the lift).
"""

from __future__ import annotations

import numpy as np

from mplearn.trajectory import Trajectory

__all__ = ["MM_PER_PX", "ink_arrays", "join_ink", "recording_trajectory", "to_pixels", "word_strokes"]

MM_PER_PX = 25.4 / 96.0


def ink_arrays(strokes: list[dict]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Each recorded stroke's positions in millimetres (y up), shape (n_i, 2), and its
    times in seconds from the recording's first sample, shape (n_i,)."""
    positions = [np.column_stack([s["x"], s["y"]]) * [MM_PER_PX, -MM_PER_PX] for s in strokes]
    t0 = strokes[0]["t"][0]
    return positions, [(np.asarray(s["t"], dtype=float) - t0) / 1000.0 for s in strokes]


def recording_trajectory(strokes: list[dict]) -> Trajectory:
    """One recording's strokes as a joined pen path.

    Parameters
    ----------
    strokes : list of dict
        Each ``{"t": [ms], "x": [px], "y": [px], ...}`` (validated by the API).

    Returns
    -------
    Trajectory
        Positions in millimetres, shape (n_steps, 2), x right and y up; times in
        seconds from the first sample.
    """
    return join_ink(*ink_arrays(strokes))


def join_ink(positions: list[np.ndarray], times: list[np.ndarray]) -> Trajectory:
    """Strokes of :func:`ink_arrays` joined into one pen path (:func:`mplearn.data.join_strokes`)."""
    from mplearn.data import join_strokes
    x, t = join_strokes(positions, times)
    return Trajectory(t, x)


def to_pixels(x) -> list:
    """Millimetre positions (n, 2), y up, back to the pad's pixels, rounded to 0.01 px."""
    return np.round(np.asarray(x, dtype=float) / [MM_PER_PX, -MM_PER_PX], 2).tolist()


def word_strokes(text: str = "Hello", *, rate_hz: float = 120.0, n_lifts: int = 2,
                 origin=(60.0, 300.0), px_per_mm: float = 8.0) -> list[dict]:
    """Strokes as the pad would record ``words:<text>`` written at ``rate_hz``.

    The word ( timed like handwriting, the ``words:`` source) is
    sampled at ``rate_hz`` and cut into ``n_lifts + 1`` strokes by lifting the pen over
    about a fifth of a letter at evenly spaced places, so that the recording has pen-up
    gaps to bridge. For tests, benchmarks and demonstrations of the pad.

    Returns
    -------
    list of dict
        ``{"t": [ms], "x": [px], "y": [px], "p": [...], "pointer": "pen"}`` per stroke.
    """
    from mplearn.data import load
    word = load(f"words:{text}")[0]
    t = np.arange(0.0, word.duration, 1.0 / rate_hz)
    x = np.column_stack([np.interp(t, word.t, word.x[:, d]) for d in range(2)])
    px = np.column_stack([origin[0] + px_per_mm * x[:, 0], origin[1] - px_per_mm * x[:, 1]])
    n, gap = len(t), max(2, len(t) // (5 * max(len(text), 1)))
    cuts = [int(n * (k + 1) / (n_lifts + 1)) for k in range(n_lifts)]
    bounds = [0] + [c for cut in cuts for c in (cut, cut + gap)] + [n]
    pressure = 0.4 + 0.3 * np.sin(np.linspace(0.0, 3 * np.pi, n)) ** 2
    return [{"t": np.round(1000.0 * t[a:b], 3).tolist(), "x": np.round(px[a:b, 0], 2).tolist(),
             "y": np.round(px[a:b, 1], 2).tolist(), "p": np.round(pressure[a:b], 3).tolist(),
             "pointer": "pen"} for a, b in zip(bounds[::2], bounds[1::2])]
