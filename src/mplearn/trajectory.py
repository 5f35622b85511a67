"""Trajectories: timed positions, their derivatives, resampling and geometry.

A :class:`Trajectory` holds times ``t`` of shape ``(n_steps,)`` and positions ``x`` of
shape ``(n_steps, n_dims)``, time-major as everywhere in mplearn. Instances are
immutable: every transformation returns a new trajectory.

Derivatives, unless recorded ones are given, are computed with second-order accurate
finite differences on the (possibly non-uniform) time grid: central differences inside
and one-sided second-order differences at both ends (``numpy.gradient`` with
``edge_order=2``; Fornberg 1988). Acceleration is the same scheme applied to the
velocity.

Files are :mod:`mplearn.io`'s business (``save_trajectories``, ``load_trajectories``,
``load_trajectory``): this module imports no other part of mplearn than its errors and type aliases.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.interpolate import CubicSpline

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._spline import path_spline
from mplearn._typing import ArrayLike

__all__ = ["Trajectory", "arc_length_path", "as_trajectories", "cumulative_arc_length", "path_length"]


#: Positions, times and derivatives lie within ±MAX_MAGNITUDE: far beyond any recording in
#: millimetres, metres, pixels or seconds, and far within what the fits' sums of squares
#: and covariances keep finite (corners at 1e140 overflowed SEDS and ran NiVF unbounded).
#: Tiny values are not refused here (a resampled path through the origin holds 1e-16s);
#: the fits that divide by an extent check it (NiVF: ``MIN_EXTENT``).
MAX_MAGNITUDE = 1e12


def _as_finite(name: str, value, ndim: int) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise MplearnTypeError(f"{name} must be a numeric array, got {type(value).__name__}") from error
    if array.ndim != ndim:
        raise MplearnValueError(f"{name} must have {ndim} dimension(s), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise MplearnValueError(f"{name} contains NaN or infinite values")
    magnitude = float(np.max(np.abs(array))) if array.size else 0.0
    if magnitude > MAX_MAGNITUDE:
        raise MplearnValueError(f"{name} reaches {magnitude:.3g}, beyond ±{MAX_MAGNITUDE:g}: rescale the data "
                                "(e.g. to millimetres or metres, times to seconds)")
    array.setflags(write=False)
    return array


def derivative(values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Time derivative by second-order finite differences on a non-uniform grid.

    Parameters
    ----------
    values : ndarray, shape (n_steps, n_dims)
    t : ndarray, shape (n_steps,)
        Strictly increasing times.

    Returns
    -------
    ndarray, shape (n_steps, n_dims)
        Central differences inside, one-sided second-order differences at the ends;
        first-order differences when there are only two samples.
    """
    return np.gradient(values, t, axis=0, edge_order=2 if len(t) > 2 else 1)


def cumulative_arc_length(x: ArrayLike) -> np.ndarray:
    """Cumulative polygonal arc length of a path.

    Parameters
    ----------
    x : array-like, shape (n_steps, n_dims)

    Returns
    -------
    ndarray, shape (n_steps,)
        ``s[0] = 0`` and ``s[i] = sum_{k<i} ||x[k+1] - x[k]||``.
    """
    x = np.asarray(x, dtype=float)
    return np.concatenate([[0.0], np.cumsum(_step_lengths(x))])


def _step_lengths(x: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(np.diff(x, axis=0), axis=1)`` bit for bit, 4x faster (4000 2-D points).

    The squares are summed coordinate by coordinate, the order of numpy's own sum over
    fewer than 8 terms; numpy's reduction over such a short axis is what costs.
    """
    steps = np.diff(x, axis=0)
    if steps.ndim != 2 or not 0 < steps.shape[1] < 8:
        return np.linalg.norm(steps, axis=1)
    total = steps[:, 0] * steps[:, 0]
    for k in range(1, steps.shape[1]):
        total += steps[:, k] * steps[:, k]
    return np.sqrt(total)


def path_length(x: ArrayLike) -> float:
    """Length of the polygon through the points ``x`` of shape ``(n_steps, n_dims)``."""
    return float(cumulative_arc_length(x)[-1])


def arc_length_path(x: ArrayLike, n_points: int, oversampling: int = 20) -> np.ndarray:
    """Resample a path at equal Euclidean arc-length steps with a cubic spline.

    This is the *path* of Sec. 4.5: the shape of a trajectory without its timing, a
    constant-speed parametrisation. Repeated points (zero-length steps, as at the rest
    phases of recordings) are dropped before the spline is fitted. The spline is first
    parametrised by chord length, then its true arc length is measured on a grid
    ``oversampling`` times finer than the output and inverted, so that the output
    points are equidistant along the spline itself.

    Parameters
    ----------
    x : array-like, shape (n_steps, n_dims)
        Points of the path, at least two distinct ones.
    n_points : int
        Number of output points, at least 2; the first and last equal ``x[0]`` and
        ``x[-1]``.
    oversampling : int, default 20
        Refinement of the arc-length measurement.

    Returns
    -------
    ndarray, shape (n_points, n_dims)
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 2:
        raise MplearnValueError(f"x must have shape (n_steps, n_dims), got {x.shape}")
    if int(n_points) != n_points or n_points < 2:
        raise MplearnValueError(f"n_points must be an integer >= 2, got {n_points}")
    n_points = int(n_points)
    # keep the points where the cumulative chord length grows by more than 1e-12 of the
    # whole: this drops repeated points, and steps so small beside the path that a spline
    # knot there is singular (a step of 1e-158 in a path of length 3 gave NaN)
    cumulative = cumulative_arc_length(x)
    keep = np.concatenate([[True], np.diff(cumulative) > 1e-12 * cumulative[-1]])
    points, chord = x[keep], cumulative[keep]
    if len(points) < 2:
        raise MplearnValueError("the path has length zero: all its points coincide")
    if len(points) == 2:
        fractions = np.linspace(0.0, 1.0, n_points)[:, None]
        return points[0] + fractions * (points[1] - points[0])
    spline = (path_spline(chord, points) if len(points) > 3
              else CubicSpline(chord, points, axis=0, bc_type="not-a-knot"))
    fine_u = np.linspace(0.0, chord[-1], max(n_points, len(points)) * oversampling)
    fine_s = cumulative_arc_length(spline(fine_u))
    targets = np.linspace(0.0, fine_s[-1], n_points)
    u = np.interp(targets, fine_s, fine_u)
    path = spline(u)
    path[0], path[-1] = points[0], points[-1]
    return path


class Trajectory:
    """A timed movement: positions with times and (recorded or derived) derivatives.

    Parameters
    ----------
    t : array-like, shape (n_steps,)
        Strictly increasing, finite times in seconds; ``n_steps >= 2``.
    x : array-like, shape (n_steps, n_dims) or (n_steps,)
        Finite positions (LASA: millimetres). A 1-D array is one dimension.
    v, a : array-like, shape (n_steps, n_dims), optional
        Recorded velocity and acceleration. When absent they are derived from ``x``
        by second-order finite differences (see :func:`derivative`).

    Raises
    ------
    ValueError
        For NaN/inf, fewer than two samples, non-increasing times or mismatched shapes.
    """

    __slots__ = ("_t", "_x", "_v", "_a")

    def __init__(self, t: ArrayLike, x: ArrayLike, v: ArrayLike | None = None, a: ArrayLike | None = None) -> None:
        t = _as_finite("t", t, 1)
        if np.ndim(x) == 1:
            x = np.asarray(x)[:, None]
        x = _as_finite("x", x, 2)
        if len(t) < 2:
            raise MplearnValueError(f"a trajectory needs at least 2 samples, got {len(t)}")
        if len(x) != len(t):
            raise MplearnValueError(f"t has {len(t)} samples but x has {len(x)}")
        if x.shape[1] < 1:
            raise MplearnValueError("x must have at least one dimension")
        if not np.all(np.diff(t) > 0):
            raise MplearnValueError("t must be strictly increasing")
        self._t, self._x = t, x
        self._v = None if v is None else self._check_derivative("v", v)
        self._a = None if a is None else self._check_derivative("a", a)

    def _check_derivative(self, name, value) -> np.ndarray:
        value = _as_finite(name, value, 2)
        if value.shape != self._x.shape:
            raise MplearnValueError(f"{name} must have the shape of x {self._x.shape}, got {value.shape}")
        return value

    @classmethod
    def from_positions(cls, x: ArrayLike, dt: float = 1.0, t0: float = 0.0) -> Trajectory:
        """Trajectory sampled at a constant step ``dt`` (seconds) from ``t0``."""
        if not np.isfinite(dt) or dt <= 0:
            raise MplearnValueError(f"dt must be a positive number, got {dt}")
        x = np.asarray(x, dtype=float)
        return cls(t0 + dt * np.arange(len(x)), x)

    # ------------------------------------------------------------------ data
    @property
    def t(self) -> np.ndarray:
        """Times, shape (n_steps,)."""
        return self._t

    @property
    def x(self) -> np.ndarray:
        """Positions, shape (n_steps, n_dims)."""
        return self._x

    @property
    def v(self) -> np.ndarray:
        """Velocity, shape (n_steps, n_dims): recorded, or derived by finite differences."""
        return self._v if self._v is not None else derivative(self._x, self._t)

    @property
    def a(self) -> np.ndarray:
        """Acceleration, shape (n_steps, n_dims): recorded, or the derivative of ``v``."""
        return self._a if self._a is not None else derivative(self.v, self._t)

    @property
    def has_recorded_derivatives(self) -> bool:
        """Whether velocity and acceleration were given rather than derived."""
        return self._v is not None

    @property
    def recorded_v(self) -> np.ndarray | None:
        """The recorded velocity or ``None``."""
        return self._v

    @property
    def recorded_a(self) -> np.ndarray | None:
        """The recorded acceleration or ``None``."""
        return self._a

    @property
    def n_steps(self) -> int:
        return len(self._t)

    @property
    def n_dims(self) -> int:
        return self._x.shape[1]

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` in seconds."""
        return float(self._t[-1] - self._t[0])

    @property
    def start(self) -> np.ndarray:
        """First position, shape (n_dims,)."""
        return self._x[0]

    @property
    def goal(self) -> np.ndarray:
        """Last position, shape (n_dims,)."""
        return self._x[-1]

    def path_length(self) -> float:
        """Length of the polygon through the positions (units of ``x``)."""
        return path_length(self._x)

    def __len__(self) -> int:
        return self.n_steps

    def __repr__(self) -> str:
        return (f"Trajectory(n_steps={self.n_steps}, n_dims={self.n_dims}, "
                f"duration={self.duration:.4g}, path_length={self.path_length():.4g})")

    def __eq__(self, other) -> bool:
        if not isinstance(other, Trajectory):
            return NotImplemented
        same = lambda p, q: (p is None and q is None) or (
            p is not None and q is not None and np.array_equal(p, q))
        return (np.array_equal(self._t, other._t) and np.array_equal(self._x, other._x)
                and same(self._v, other._v) and same(self._a, other._a))

    __hash__ = None  # type: ignore[assignment]  # compared by value, so not hashable

    # ------------------------------------------------------------ resampling
    def resample(self, n_steps: int | None = None, dt: float | None = None) -> Trajectory:
        """Resample in time with a cubic spline through the positions.

        Give exactly one of ``n_steps`` (equally spaced over the same interval) or
        ``dt`` (a step in seconds from ``t[0]``; the last sample may fall short of
        ``t[-1]`` by less than ``dt``). Recorded derivatives are interpolated by cubic
        splines as well; derived ones are derived again on the new grid.
        """
        if (n_steps is None) == (dt is None):
            raise MplearnValueError("give exactly one of n_steps or dt")
        if n_steps is not None:
            if int(n_steps) != n_steps or n_steps < 2:
                raise MplearnValueError(f"n_steps must be an integer >= 2, got {n_steps}")
            t_new = np.linspace(self._t[0], self._t[-1], int(n_steps))
        else:
            assert dt is not None  # exactly one of the two is given
            if not np.isfinite(dt) or dt <= 0 or dt > self.duration:
                raise MplearnValueError(f"dt must be in (0, duration={self.duration}], got {dt}")
            t_new = self._t[0] + dt * np.arange(int(np.floor(self.duration / dt + 1e-9)) + 1)
        interpolate = lambda values: CubicSpline(self._t, values, axis=0)(t_new)
        return Trajectory(
            t_new, interpolate(self._x),
            None if self._v is None else interpolate(self._v),
            None if self._a is None else interpolate(self._a),
        )

    def resample_arc_length(self, n_steps: int | None = None) -> Trajectory:
        """Constant-speed trajectory along the same path (see :func:`arc_length_path`).

        The result keeps ``t[0]`` and the duration, with ``n_steps`` (default: the
        current number) equally spaced samples at equal arc-length steps.
        """
        n_steps = self.n_steps if n_steps is None else n_steps
        path = arc_length_path(self._x, n_steps)
        return Trajectory(np.linspace(self._t[0], self._t[-1], len(path)), path)

    # -------------------------------------------------------------- geometry
    def _affine(self, matrix: np.ndarray, offset: np.ndarray) -> Trajectory:
        apply = lambda values: None if values is None else values @ matrix.T
        return Trajectory(self._t, self._x @ matrix.T + offset, apply(self._v), apply(self._a))

    def translate(self, offset: ArrayLike) -> Trajectory:
        """Shift every position by ``offset`` of shape (n_dims,)."""
        offset = _as_finite("offset", np.broadcast_to(offset, (self.n_dims,)), 1)
        return self._affine(np.eye(self.n_dims), offset)

    def rotate(self, rotation: ArrayLike | float) -> Trajectory:
        """Rotate about the origin.

        Parameters
        ----------
        rotation : float or array-like, shape (n_dims, n_dims)
            An angle in radians (counter-clockwise, 2-D only) or an orthogonal matrix
            with determinant +1.
        """
        if np.ndim(rotation) == 0:
            if self.n_dims != 2:
                raise MplearnValueError("an angle rotates 2-D trajectories only; give a matrix")
            c, s = np.cos(rotation), np.sin(rotation)
            rotation = np.array([[c, -s], [s, c]])
        rotation = _as_finite("rotation", rotation, 2)
        if rotation.shape != (self.n_dims, self.n_dims):
            raise MplearnValueError(f"rotation must have shape {(self.n_dims,) * 2}, got {rotation.shape}")
        if (not np.allclose(rotation @ rotation.T, np.eye(self.n_dims), atol=1e-9)
                or np.linalg.det(rotation) < 0):
            raise MplearnValueError("rotation must be an orthogonal matrix with determinant +1")
        return self._affine(rotation, np.zeros(self.n_dims))

    def scale(self, factor: ArrayLike | float) -> Trajectory:
        """Scale about the origin by a positive scalar or per-dimension factors (n_dims,)."""
        factor = _as_finite("factor", np.broadcast_to(factor, (self.n_dims,)), 1)
        if np.any(factor <= 0):
            raise MplearnValueError(f"scale factors must be positive, got {factor}")
        return self._affine(np.diag(factor), np.zeros(self.n_dims))

    def normalize(self, scale: bool = False) -> Trajectory:
        """Translate so that the goal is at the origin.

        With ``scale=True`` positions are also divided by the distance from start to
        goal, so that the start lies on the unit sphere (the normalised space of the
        DMP forcing terms, Eq. 5.3). A trajectory that ends where it starts cannot be
        scaled that way.
        """
        moved = self.translate(-self.goal)
        if not scale:
            return moved
        distance = float(np.linalg.norm(self.start - self.goal))
        if distance == 0.0:
            raise MplearnValueError("cannot scale: the trajectory ends where it starts")
        return moved.scale(1.0 / distance)

    def time_shifted(self, t0: float = 0.0) -> Trajectory:
        """The same movement starting at time ``t0``."""
        return Trajectory(self._t - self._t[0] + t0, self._x, self._v, self._a)


def as_trajectories(demos: Trajectory | Sequence[Trajectory], name: str = "demos") -> list[Trajectory]:
    """One trajectory or a sequence of them as a list, checked to be non-empty and of one dimension.

    Raises
    ------
    TypeError
        For anything that is not a Trajectory or a sequence of them.
    ValueError
        For an empty sequence or mixed dimensions.
    """
    if isinstance(demos, Trajectory):
        demos = [demos]
    try:
        demos = list(demos)
    except TypeError:
        raise MplearnTypeError(f"{name} must be a Trajectory or a sequence of them, "
                               f"got {type(demos).__name__}") from None
    if not demos:
        raise MplearnValueError(f"{name} is empty: give at least one Trajectory")
    for index, demo in enumerate(demos):
        if not isinstance(demo, Trajectory):
            raise MplearnTypeError(f"{name}[{index}] must be a Trajectory, got {type(demo).__name__}")
    dims = {demo.n_dims for demo in demos}
    if len(dims) != 1:
        raise MplearnValueError(f"{name} must all have the same number of dimensions, got {sorted(dims)}")
    return demos
