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

import tempfile
from pathlib import Path

import numpy as np

from mplearn.trajectory import Trajectory

__all__ = ["MM_PER_PX", "collection_file", "recording_trajectory", "to_pixels"]

MM_PER_PX = 25.4 / 96.0
FILE_TYPES = {"csv": "text/csv", "npz": "application/octet-stream"}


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
    from mplearn.data import join_strokes
    positions = [np.column_stack([s["x"], s["y"]]) * [MM_PER_PX, -MM_PER_PX] for s in strokes]
    t0 = strokes[0]["t"][0]
    times = [(np.asarray(s["t"], dtype=float) - t0) / 1000.0 for s in strokes]
    x, t = join_strokes(positions, times)
    return Trajectory(t, x)


def to_pixels(x) -> list:
    """Millimetre positions (n, 2), y up, back to the pad's pixels, rounded to 0.01 px."""
    return np.round(np.asarray(x, dtype=float) / [MM_PER_PX, -MM_PER_PX], 2).tolist()


def collection_file(trajectories: list[Trajectory], kind: str) -> bytes:
    """A collection as the bytes of a ``.csv`` or ``.npz`` file that ``file:`` URIs read."""
    from mplearn.io import save_trajectories
    if kind not in FILE_TYPES:
        raise ValueError(f"file type must be one of {', '.join(FILE_TYPES)}, got {kind!r}")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"collection.{kind}"
        save_trajectories(trajectories, path)
        return path.read_bytes()
