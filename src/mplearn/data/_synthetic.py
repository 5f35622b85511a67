"""Synthetic movements: minimum-jerk strokes, via-point tasks and compositions of strokes.

The minimum-jerk model (Flash & Hogan 1985) plans the movement that minimises the jerk
cost of Eq. (6.5), ``1/2 int |d^3x/dt^3|^2 dt``, from rest to rest. Between two points
it is the quintic stroke of :func:`minimum_jerk`; through via points passed at given
times it is a piecewise quintic polynomial whose derivatives up to the fourth are
continuous at the via points (:func:`minimum_jerk_via_points`), the baseline of the
via-point task of Sec. 6.3. :func:`compose_strokes` joins straight strokes that stop at
sharp corners, the initial training data of that task (Fig. 6.3) and a test case for the
decomposition of Ch. 7.

Data URIs ``synthetic:<name>[?key=value&...]`` (see :func:`load_synthetic`) serve them.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

from mplearn._errors import MplearnValueError
from mplearn._limits import check_limit
from mplearn.trajectory import MAX_MAGNITUDE, Trajectory, path_length

__all__ = [
    "SYNTHETIC_NAMES", "compose_strokes", "load_synthetic", "minimum_jerk",
    "minimum_jerk_spline", "minimum_jerk_via_points",
]

SYNTHETIC_NAMES = ("stroke", "via-point", "corners")

# The via-point task of Sec. 6.3.2: A = (-1, 0) to C = (0, 0) through B, passed at half
# the duration (t = 50 of 100 steps in Fig. 6.5).
_TASK_A, _TASK_B, _TASK_C = "-1,0", "0.6510,-0.4276", "0,0"

# Per name: each key's kind and its default (None: none, or derived as documented).
_SAMPLING = {"duration": ("number", "1"), "dt": ("number", None), "n": ("integer", None)}
_KEYS = {
    "stroke": {"start": ("point", _TASK_A), "goal": ("point", _TASK_C), **_SAMPLING},
    "via-point": {"start": ("point", _TASK_A), "via": ("points", _TASK_B),
                  "goal": ("point", _TASK_C), "times": ("numbers", None), **_SAMPLING},
    "corners": {"points": ("points", f"{_TASK_A};{_TASK_B};{_TASK_C}"),
                "times": ("numbers", None), "smooth": ("integer", "0"),
                "noise": ("number", "0"), "seed": ("integer", "0"), **_SAMPLING},
}
_DEFAULT_DT = 0.01


def _profile(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The normalised stroke ``s = 10 tau^3 - 15 tau^4 + 6 tau^5`` and its tau-derivatives."""
    return (tau**3 * (10 - 15 * tau + 6 * tau**2),
            30 * tau**2 * (1 - tau) ** 2,
            60 * tau * (1 - tau) * (1 - 2 * tau))


def _finite(name: str, value, ndim: int) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim != ndim:
        raise MplearnValueError(f"{name} must have {ndim} dimension(s), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise MplearnValueError(f"{name} contains NaN or infinite values")
    return array


def _sample_times(t, first: float, last: float) -> np.ndarray:
    t = _finite("t", t, 1)
    if t.size and (t.min() < first or t.max() > last):
        raise MplearnValueError(f"t must lie within [{first}, {last}], got [{t.min()}, {t.max()}]")
    return t


def _knots(points, times) -> tuple[np.ndarray, np.ndarray]:
    points = _finite("points", points, 2)
    times = _finite("times", times, 1)
    if len(points) < 2:
        raise MplearnValueError(f"points must hold at least 2 points, got {len(points)}")
    if len(times) != len(points):
        raise MplearnValueError(f"times must give one time per point ({len(points)}), got {len(times)}")
    if not np.all(np.diff(times) > 0):
        raise MplearnValueError(f"times must be strictly increasing, got {times}")
    return points, times


def minimum_jerk(start, goal, duration: float, t):
    """Point-to-point minimum-jerk stroke from rest to rest (Flash & Hogan 1985).

    ``x(t) = x0 + (g - x0) (10 tau^3 - 15 tau^4 + 6 tau^5)`` with ``tau = t / duration``,
    the minimiser of the jerk cost Eq. (6.5) between two points.

    Parameters
    ----------
    start, goal : array-like, shape (n_dims,)
    duration : float
        Positive duration in seconds.
    t : array-like, shape (n_steps,)
        Times within ``[0, duration]``.

    Returns
    -------
    x, v, a : ndarray, shape (n_steps, n_dims)
        Positions, velocities and accelerations (analytic).
    """
    start, goal = _finite("start", start, 1), _finite("goal", goal, 1)
    if start.shape != goal.shape:
        raise MplearnValueError(f"start and goal must have the same shape, got {start.shape} and {goal.shape}")
    if not np.isfinite(duration) or duration <= 0:
        raise MplearnValueError(f"duration must be a positive number, got {duration}")
    s, ds, dds = _profile(_sample_times(t, 0.0, duration) / duration)
    delta = goal - start
    return (start + s[:, None] * delta, ds[:, None] * delta / duration,
            dds[:, None] * delta / duration**2)


def minimum_jerk_spline(points, times) -> BSpline:
    """The exact minimum-jerk trajectory through via points passed at given times.

    Minimises the jerk cost Eq. (6.5) from rest to rest (zero velocity and acceleration
    at both ends) subject to ``x(times[i]) = points[i]``. Its Euler-Lagrange equation
    ``d^6x/dt^6 = 0`` makes it quintic between the via points, and optimality makes the
    derivatives up to the fourth continuous there: it is the quintic interpolating spline
    with knots at ``times`` and clamped first and second derivatives at the ends, which
    :func:`scipy.interpolate.make_interp_spline` builds.

    Parameters
    ----------
    points : array-like, shape (n_points, n_dims)
        At least two points.
    times : array-like, shape (n_points,)
        Strictly increasing passage times in seconds.

    Returns
    -------
    scipy.interpolate.BSpline
        ``spline(t, nu)`` evaluates the ``nu``-th derivative, shape (n_steps, n_dims);
        ``nu = 3`` is the jerk.
    """
    points, times = _knots(points, times)
    rest = [(1, np.zeros(points.shape[1])), (2, np.zeros(points.shape[1]))]
    return make_interp_spline(times, points, k=5, bc_type=(rest, rest))  # type: ignore[arg-type]  # scipy-stubs


def minimum_jerk_via_points(points, times, t):
    """The minimiser of the jerk cost Eq. (6.5) through via points, sampled at ``t``.

    Evaluates :func:`minimum_jerk_spline` and its first two derivatives.

    Parameters
    ----------
    points : array-like, shape (n_points, n_dims)
    times : array-like, shape (n_points,)
    t : array-like, shape (n_steps,)
        Times within ``[times[0], times[-1]]``.

    Returns
    -------
    x, v, a : ndarray, shape (n_steps, n_dims)
    """
    spline = minimum_jerk_spline(points, times)
    t = _sample_times(t, spline.t[0], spline.t[-1])
    return spline(t), spline(t, 1), spline(t, 2)


def compose_strokes(points, times, t, *, smooth: bool = False, noise: float = 0.0,
                    random_state=None):
    """A movement through corner points: minimum-jerk strokes, or one co-articulated motion.

    Without ``smooth``, stroke ``i`` is the straight :func:`minimum_jerk` stroke from
    ``points[i]`` to ``points[i + 1]`` during ``[times[i], times[i + 1]]``: it stops at
    each corner (zero velocity and acceleration), as the initial training data of the
    via-point task (Fig. 6.3). With ``smooth`` the strokes are co-articulated into the
    minimum-jerk trajectory through the same points at the same times
    (:func:`minimum_jerk_via_points`).

    Parameters
    ----------
    points : array-like, shape (n_points, n_dims)
    times : array-like, shape (n_points,)
        Strictly increasing times at which the corners are reached.
    t : array-like, shape (n_steps,)
        Times within ``[times[0], times[-1]]``.
    smooth : bool, default False
    noise : float, default 0
        Measurement noise on the positions: independent uniform draws in
        ``[-noise * L, noise * L]`` per sample and dimension, ``L`` the length of the
        polygon through ``points`` (0.01 is +-1 % of it). ``v`` and ``a`` stay those of
        the noise-free movement.
    random_state : None, int or numpy.random.Generator
        Seeds the noise.

    Returns
    -------
    x, v, a : ndarray, shape (n_steps, n_dims)
    """
    points, times = _knots(points, times)
    if not np.isfinite(noise) or not 0 <= noise <= 1:
        raise MplearnValueError(f"noise must be a number from 0 to 1 (a fraction of the path's length), got {noise}")
    if smooth:
        x, v, a = minimum_jerk_via_points(points, times, t)
    else:
        t = _sample_times(t, times[0], times[-1])
        stroke = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        durations, deltas = np.diff(times)[stroke], np.diff(points, axis=0)[stroke]
        s, ds, dds = _profile((t - times[stroke]) / durations)
        x = points[stroke] + s[:, None] * deltas
        v = (ds / durations)[:, None] * deltas
        a = (dds / durations**2)[:, None] * deltas
    if noise > 0:
        spread = noise * path_length(points)
        x = x + np.random.default_rng(random_state).uniform(-spread, spread, x.shape)
    return x, v, a


_EXPECTED = {"number": "a number", "integer": "a non-negative integer",
             "point": "one point like 0.5,-1", "numbers": "numbers like 0.3,0.6",
             "points": "points like 0,0;1,0;1,1"}


def _value(key: str, kind: str, text: str):
    """Read ``text``: numbers separated by ``,`` and, for several points, ``;``."""
    try:
        rows = np.array([[float(item) for item in row.split(",")] for row in text.split(";")])
    except ValueError:  # not numbers, or rows of different lengths
        rows = np.empty((0, 0))
    scalar = rows.shape == (1, 1)
    valid = np.all(np.isfinite(rows)) and {
        "number": scalar, "integer": scalar and rows[0, 0] >= 0 and rows[0, 0] % 1 == 0,
        "point": len(rows) == 1, "numbers": len(rows) == 1, "points": rows.size > 0}[kind]
    if not valid:
        raise MplearnValueError(f"parameter {key!r} must be {_EXPECTED[kind]}, got {text!r}")
    if kind in ("number", "integer"):
        return float(rows[0, 0]) if kind == "number" else int(rows[0, 0])
    return rows if kind == "points" else rows[0]


def _parse(spec: str) -> tuple[str, dict]:
    """Split ``name?key=value&...`` into the name and all its parameters, defaults filled in."""
    name, _, query = spec.partition("?")
    if name not in _KEYS:
        raise MplearnValueError(f"unknown synthetic source {name!r}; known: {', '.join(SYNTHETIC_NAMES)}")
    keys = _KEYS[name]
    given = {}
    for pair in filter(None, query.split("&")):
        key, _, text = pair.partition("=")
        if key not in keys:
            raise MplearnValueError(f"unknown parameter {key!r} for synthetic:{name}; "
                                    f"known: {', '.join(keys)}")
        if key in given:
            raise MplearnValueError(f"parameter {key!r} is given twice")
        given[key] = text
    params: dict[str, object] = {}
    for key, (kind, default) in keys.items():
        value = given.get(key, default)
        params[key] = None if value is None else _value(key, kind, value)
    return name, params


def _sampling(params: dict) -> np.ndarray:
    duration, dt, n = params["duration"], params["dt"], params["n"]
    if not 0 < duration <= MAX_MAGNITUDE:
        raise MplearnValueError(f"parameter 'duration' must be positive and at most {MAX_MAGNITUDE:g} s, "
                                f"got {duration}")
    if dt is not None and n is not None:
        raise MplearnValueError("give at most one of the parameters 'dt' and 'n'")
    if n is None:
        dt = _DEFAULT_DT if dt is None else dt
        if not 0 < dt <= duration:
            raise MplearnValueError(f"parameter 'dt' must be in (0, duration={duration}], got {dt}")
        ratio = duration / dt
        if not np.isfinite(ratio):
            raise MplearnValueError(f"duration/dt = {duration:g}/{dt:g} samples is beyond any number")
        n = int(round(ratio)) + 1
    if n < 2:
        raise MplearnValueError(f"parameter 'n' must be an integer >= 2, got {n}")
    check_limit("STEPS", n, "the number of samples (from 'n' or 'duration/dt')")
    return np.linspace(0.0, duration, n)


def _passage_times(params: dict, n_points: int) -> np.ndarray:
    inner, duration = params["times"], params["duration"]
    if inner is None:
        return np.linspace(0.0, duration, n_points)
    times = np.concatenate([[0.0], inner, [duration]])
    if len(inner) != n_points - 2 or not np.all(np.diff(times) > 0):
        raise MplearnValueError(f"parameter 'times' must give the {n_points - 2} passage time(s) of the "
                                f"inner points, increasing within (0, duration={duration}), got {inner}")
    return times


def load_synthetic(spec: str) -> list[Trajectory]:
    """Generate the movement named by ``<name>[?key=value&...]``.

    Names and keys (points are comma-separated coordinates, several points are separated
    by ``;``; times in seconds, positions in arbitrary units):

    ``stroke``
        :func:`minimum_jerk` from ``start`` (default ``-1,0``) to ``goal`` (``0,0``).
    ``via-point``
        :func:`minimum_jerk_via_points` from ``start`` (``-1,0``) through ``via``
        (``0.6510,-0.4276``) to ``goal`` (``0,0``): the via-point task of Sec. 6.3.2.
    ``corners``
        :func:`compose_strokes` through ``points`` (default the task's A;B;C), with
        ``smooth`` (0 or 1, default 0), ``noise`` (default 0) and ``seed`` (default 0).

    All take ``duration`` (default 1) and ``dt`` (default 0.01; the step is the nearest
    one that ends at ``duration``) or ``n`` (number of samples). ``via-point`` and
    ``corners`` take ``times``: passage times of the inner points, by default spread
    evenly over the duration (the via point at half of it, as in Fig. 6.5).

    Returns
    -------
    list of Trajectory
        One trajectory, with the analytic velocity and acceleration recorded (for noisy
        ``corners`` they are derived from the noisy positions instead).
    """
    name, params = _parse(spec)
    t = _sampling(params)
    if name == "stroke":
        x, v, a = minimum_jerk(params["start"], params["goal"], params["duration"], t)
        return [Trajectory(t, x, v, a)]
    if name == "via-point":
        dims = {len(params["start"]), params["via"].shape[1], len(params["goal"])}
        if len(dims) != 1:
            raise MplearnValueError("parameters 'start', 'via' and 'goal' must have the same number "
                                    "of coordinates")
        points = np.vstack([params["start"], params["via"], params["goal"]])
        x, v, a = minimum_jerk_via_points(points, _passage_times(params, len(points)), t)
        return [Trajectory(t, x, v, a)]
    points = params["points"]
    if params["smooth"] not in (0, 1):
        raise MplearnValueError(f"parameter 'smooth' must be 0 or 1, got {params['smooth']}")
    x, v, a = compose_strokes(points, _passage_times(params, len(points)), t,
                              smooth=bool(params["smooth"]), noise=params["noise"],
                              random_state=params["seed"])
    if params["noise"] > 0:  # recorded derivatives of the clean motion would contradict x
        return [Trajectory(t, x)]
    return [Trajectory(t, x, v, a)]
