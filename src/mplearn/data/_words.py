"""Words written in a Hershey single-stroke font, timed like handwriting.

A word's strokes (``hershey-fonts``, default font ``scripts``) are joined into one
continuous pen path: every pen lift is bridged by a cubic Hermite curve from the end
of one stroke to the start of the next that matches both end tangents. The path is
resampled at equal arc-length steps, smoothed slightly so that its curvature is well
defined, and timed by the two-thirds power law (Lacquaniti et al. 1983; thesis
Eq. (4.9) with ``beta = -1/3``): the speed is ``alpha * kappa**(-1/3)``, with the
curvature ``kappa`` clipped to radii between 2 % and 200 % of the letter height. A
minimum-jerk ramp brings the speed from rest and back to rest at both ends.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
from HersheyFonts import HersheyFonts
from scipy.interpolate import CubicSpline
from scipy.signal import savgol_filter

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._limits import check_limit
from mplearn._typing import ArrayLike
from mplearn.trajectory import Trajectory, arc_length_path, path_length

__all__ = ["DEFAULT_WORDS", "join_strokes", "load_words", "word_trajectory"]

DEFAULT_WORDS = ("Hello", "Amarsi")

_STEP = 1.0 / 250.0            # arc-length step of the dense path, times the letter height
_WINDOW = 15                   # Savitzky-Golay window (samples): 6 % of the letter height
_RADIUS_RANGE = (0.02, 2.0)    # radii of curvature the timing sees, times the letter height
_BRIDGE_POINTS = 24            # interior points of each pen-lift bridge
_CORNER = np.cos(np.radians(110.0))  # turns sharper than 110 degrees are cusps, not curves


@functools.cache
def _font_names() -> tuple[str, ...]:
    return tuple(HersheyFonts().default_font_names)


@functools.cache
def _font(name: str) -> HersheyFonts:
    if name not in _font_names():
        raise MplearnValueError(f"unknown Hershey font {name!r}; available fonts: {', '.join(_font_names())}")
    font = HersheyFonts()
    font.load_default_font(name)
    return font


def _strokes(text: str, font: str, height_mm: float) -> list[np.ndarray]:
    """The font's strokes in millimetres, y up, base line at 0, without repeated points."""
    hershey = _font(font)
    glyphs = hershey.all_glyphs
    missing = next((char for char in text if char not in glyphs), None)
    if missing is not None:
        raise MplearnValueError(f"text contains {missing!r}, which the Hershey font {font!r} lacks")
    options = hershey.render_options
    scale = height_mm / (options.base_line - options.cap_line)
    strokes = []
    for stroke in hershey.strokes_for_text(text):
        points = np.array(stroke, dtype=float)
        points = points[np.concatenate([[True], np.any(np.diff(points, axis=0) != 0, axis=1)])]
        strokes.append(scale * np.column_stack([points[:, 0], options.base_line - points[:, 1]]))
    return strokes


def _bridge(end: np.ndarray, end_tangent: np.ndarray, start: np.ndarray,
            start_tangent: np.ndarray) -> np.ndarray:
    """Interior points of the cubic Hermite curve from ``end`` to ``start``.

    The tangents are scaled to the gap length, so the bridge leaves one stroke and
    enters the next in their own directions, without a corner.
    """
    gap = np.linalg.norm(start - end)
    m0 = gap * end_tangent / np.linalg.norm(end_tangent)
    m1 = gap * start_tangent / np.linalg.norm(start_tangent)
    u = np.linspace(0.0, 1.0, _BRIDGE_POINTS + 2)[1:-1, None]
    return ((2 * u**3 - 3 * u**2 + 1) * end + (u**3 - 2 * u**2 + u) * m0
            + (-2 * u**3 + 3 * u**2) * start + (u**3 - u**2) * m1)


def _end_tangent(stroke: np.ndarray, fallback: np.ndarray, last: bool) -> np.ndarray:
    """The direction in which ``stroke`` ends (``last``) or starts: its last (first) nonzero step.

    A stroke of one point, or of repeated points only (a dot), has no direction of its
    own and takes ``fallback``, the direction of the gap.
    """
    steps = np.diff(stroke, axis=0)
    moving = np.flatnonzero(np.any(steps != 0, axis=1))
    if not len(moving):
        return fallback
    return steps[moving[-1] if last else moving[0]]


def join_strokes(strokes: Sequence[ArrayLike],
                 times: Sequence[ArrayLike] | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """Join pen strokes into one continuous pen path, the way ``words:`` joins a word.

    Strokes are joined in their order; every pen lift (a stroke that does not start
    where the previous one ended) becomes an explicit pen-up move: the interior points
    of a cubic Hermite curve from the end of one stroke to the start of the next, with
    both end tangents matched and scaled to the gap length, so that the path has no
    corner there. A stroke that starts exactly where the previous one ended continues
    it (its first point is dropped).

    Parameters
    ----------
    strokes : sequence of array-like, each of shape (n_i, d)
        Pen-down strokes, at least one; a stroke may be a single point (a dot).
    times : sequence of array-like, each of shape (n_i,), optional
        Sample times of the strokes, strictly increasing within and across strokes.
        The points of a bridge are timed at equal steps between the lift and the next
        touch.

    Returns
    -------
    path : ndarray, shape (n_steps, d)
    t : ndarray, shape (n_steps,), or None
        The times of the path's points; None when ``times`` is not given.
    """
    arrays = [np.asarray(stroke, dtype=float) for stroke in strokes]
    if not arrays or any(stroke.ndim != 2 or len(stroke) == 0 for stroke in arrays):
        raise MplearnValueError("strokes must be a non-empty list of arrays of shape (n_i, d), n_i >= 1")
    clock = None if times is None else [np.asarray(t, dtype=float) for t in times]
    if clock is not None and (len(clock) != len(arrays)
                              or any(t.shape != (len(s),) for t, s in zip(clock, arrays))):
        raise MplearnValueError("times must hold one array of shape (n_i,) per stroke")
    pieces, stamps = [arrays[0]], [clock[0]] if clock is not None else []
    for k, (previous, following) in enumerate(zip(arrays, arrays[1:]), start=1):
        if np.array_equal(previous[-1], following[0]):
            pieces.append(following[1:])
            if clock is not None:
                stamps.append(clock[k][1:])
            continue
        gap = following[0] - previous[-1]
        pieces += [_bridge(previous[-1], _end_tangent(previous, gap, last=True),
                           following[0], _end_tangent(following, gap, last=False)), following]
        if clock is not None:
            stamps += [np.linspace(clock[k - 1][-1], clock[k][0], _BRIDGE_POINTS + 2)[1:-1], clock[k]]
    path = np.concatenate(pieces)
    return path, (np.concatenate(stamps) if clock is not None else None)


def _dense_path(pen: np.ndarray, step: float) -> np.ndarray:
    """Resample a pen path at arc-length steps of about ``step``, keeping its cusps.

    The path is cut at cusps (turns sharper than 110 degrees, where a Hershey stroke
    reverses), and each piece is resampled by :func:`arc_length_path`, so that the
    interpolating spline cannot overshoot around a reversal.
    """
    directions = np.diff(pen, axis=0)
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    cusps = 1 + np.flatnonzero(np.sum(directions[1:] * directions[:-1], axis=1) < _CORNER)
    bounds = np.concatenate([[0], cusps, [len(pen) - 1]])
    pieces = [pen[:1]]
    for first, last in zip(bounds[:-1], bounds[1:]):
        piece = pen[first:last + 1]
        pieces.append(arc_length_path(piece, int(np.ceil(path_length(piece) / step)) + 1)[1:])
    return np.concatenate(pieces)


def _ramp_integral(t, ramp: float):
    """Integral from 0 to ``t`` of the minimum-jerk ramp ``10u^3 - 15u^4 + 6u^5``, ``u = t/ramp``."""
    t = np.asarray(t, dtype=float)
    if ramp == 0.0:
        return np.maximum(t, 0.0)
    u = np.clip(t / ramp, 0.0, 1.0)
    return ramp * (2.5 * u**4 - 3 * u**5 + u**6) + np.maximum(t - ramp, 0.0)


def word_trajectory(text: str, font: str = "scripts", *, height_mm: float = 25.0,
                    dt: float = 0.005, letter_duration: float = 0.8,
                    ramp_duration: float = 0.2) -> Trajectory:
    """A word written as one continuous, handwriting-like pen movement.

    The strokes of ``text`` in a Hershey single-stroke font are joined in the font's
    order (left to right) into one pen path; each pen lift becomes a cubic Hermite
    bridge that matches the tangents at both ends. The path is resampled at
    ``height_mm / 250`` arc-length steps (:func:`mplearn.trajectory.arc_length_path`)
    and smoothed by a cubic Savitzky-Golay filter over 6 % of the letter height, which
    also gives the curvature ``kappa(s)``. The speed follows the two-thirds power law,
    Eq. (4.9) with ``beta = -1/3``,

        ds/dtau = alpha * kappa_c(s) ** (-1/3),

    where ``kappa_c`` is the curvature clipped to radii between ``0.02 * height_mm``
    and ``2 * height_mm`` (so straight pieces and sharp cusps keep a finite, nonzero
    speed; the speed range is 1 : 4.6). Real time ``t`` runs through ``tau`` with
    ``dtau/dt = g(t)``, where ``g`` rises from 0 to 1 over ``ramp_duration`` as the
    minimum-jerk profile ``10u^3 - 15u^4 + 6u^5`` and falls back symmetrically at the
    end, so speed and acceleration are zero at both ends and the power law holds
    exactly in between. ``alpha`` is chosen so that the movement lasts
    ``letter_duration`` seconds per non-space character (isochrony: larger writing is
    faster, not longer), rounded to a whole number of steps ``dt``.

    Parameters
    ----------
    text : str
        The word (or words; spaces become bridged gaps). Every character must be in
        the font.
    font : str, default "scripts"
        A built-in Hershey font, one of ``HersheyFonts().default_font_names``.
    height_mm : float, default 25.0
        Capital height in millimetres: the distance from the font's base line to its
        cap line.
    dt : float, default 0.005
        Constant time step in seconds (200 Hz).
    letter_duration : float, default 0.8
        Seconds of writing per non-space character.
    ramp_duration : float, default 0.2
        Seconds of the speed ramp from rest at the start and to rest at the end; at
        most half the duration.

    Returns
    -------
    Trajectory
        2-D positions in millimetres, shape ``(n_steps, 2)``, x to the right and y up
        with the base line at ``y = 0`` and the first glyph's left edge at ``x = 0``;
        times ``t = 0, dt, 2 dt, ...`` of shape ``(n_steps,)``.

    Raises
    ------
    ValueError
        For an empty text, a text without strokes (only spaces), a character the font
        lacks, an unknown font or parameters that are not positive and finite.
    """
    if not isinstance(text, str):
        raise MplearnTypeError(f"text must be a string, got {type(text).__name__}")
    if not text:
        raise MplearnValueError("text must be a non-empty string")
    for name, value in [("height_mm", height_mm), ("dt", dt), ("letter_duration", letter_duration)]:
        if not np.isfinite(value) or value <= 0:
            raise MplearnValueError(f"{name} must be a positive number, got {value}")
    n_steps = max(int(round(letter_duration * len("".join(text.split())) / dt)), 2)
    check_limit("STEPS", n_steps, f"the writing of {len(text)} characters at dt = {dt} s")
    strokes = _strokes(text, font, height_mm)
    if not strokes:
        raise MplearnValueError(f"text {text!r} has no strokes to write in the font {font!r}")
    duration = (n_steps - 1) * dt
    if not np.isfinite(ramp_duration) or not 0 <= ramp_duration <= duration / 2:
        raise MplearnValueError(f"ramp_duration must be in [0, {duration / 2:.4g}] s (half the "
                                f"duration), got {ramp_duration}")

    smooth, tau = _power_law_path(join_strokes(strokes)[0], height_mm)
    t = dt * np.arange(n_steps)
    ramp_area = _ramp_integral(duration, ramp_duration)
    warped = (_ramp_integral(t, ramp_duration) + ramp_area
              - _ramp_integral(duration - t, ramp_duration) - t)  # integral of g from 0 to t
    warped *= tau[-1] / (duration - ramp_duration)
    x = CubicSpline(tau, smooth, axis=0)(np.clip(warped, 0.0, tau[-1]))
    return Trajectory(t, x)


def _power_law_path(pen: np.ndarray, height_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """The smoothed pen path and its power-law time ``tau`` up to ``alpha`` (see :func:`word_trajectory`)."""
    step = _STEP * height_mm
    dense = _dense_path(pen, step)
    smooth, d1, d2 = (savgol_filter(dense, _WINDOW, 3, deriv=k, delta=step, axis=0)
                      for k in range(3))
    kappa = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
    r_min, r_max = np.multiply(_RADIUS_RANGE, height_mm)
    inverse_speed = np.clip(kappa, 1.0 / r_max, 1.0 / r_min) ** (1.0 / 3.0)  # 1 / (ds/dtau) up to alpha
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(smooth, axis=0), axis=1))])
    tau = np.concatenate([[0.0], np.cumsum(np.diff(s) * 0.5 * (inverse_speed[1:] + inverse_speed[:-1]))])
    return smooth, tau


def load_words(spec: str) -> list[Trajectory]:
    """The ``words:<text>[@font]`` data source: one handwritten word.

    Parameters
    ----------
    spec : str
        ``<text>`` or ``<text>@<font>``, e.g. ``"Hello"`` or ``"Amarsi@cursive"``;
        the text ends at the last ``@``. The font defaults to ``scripts``.

    Returns
    -------
    list of Trajectory
        ``[word_trajectory(text, font)]``, 2-D positions in millimetres.
    """
    if not isinstance(spec, str):
        raise MplearnTypeError(f"the words spec must be a string, got {type(spec).__name__}")
    text, at, font = spec.rpartition("@") if "@" in spec else (spec, "", "scripts")
    if not text:
        raise MplearnValueError(f"words spec {spec!r} names no text; expected <text>[@font]")
    if at and not font:
        raise MplearnValueError(f"words spec {spec!r} names no font after '@'; expected <text>[@font]")
    return [word_trajectory(text, font)]
