"""Accuracy and stability measures of learned vector fields (Sec. 3.5, Eq. 3.17, 3.21, 3.22).

A *vector field* here is any callable ``field(x) -> v`` mapping positions of shape
``(n, d)`` to velocities of shape ``(n, d)``: an NiVF, a SEDS model's ``predict``, or
a plain function. LASA units: millimetres and mm/s.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, Seed, VectorField
from mplearn.metrics import rmse, trajectory_error
from mplearn.stable._verify import convergence_share
from mplearn.stable._workspace import Box
from mplearn.trajectory import Trajectory, as_trajectories

#: demonstrations as the measures take them
Demos = Trajectory | Sequence[Trajectory]

__all__ = ["evaluate_field", "integrate_field", "lyapunov_violation", "reproduce", "simulation_settings",
           "stability_ratio", "trajectory_error", "velocity_error", "training_rmse"]


def _stack(demos) -> tuple[np.ndarray, np.ndarray]:
    demos = as_trajectories(demos)
    return np.vstack([demo.x for demo in demos]), np.vstack([demo.v for demo in demos])


def integrate_field(field: VectorField, starts: ArrayLike, dt: float, n_steps: int, tolerance: float = 0.0,
                    min_steps: int = 0) -> np.ndarray:
    """Euler integration ``x(t+1) = x(t) + dt v(x(t))`` (Eq. 3.3) of a batch of starts.

    Parameters
    ----------
    field : callable, (n, d) -> (n, d)
    starts : array-like, shape (n_starts, n_dims)
    dt : float
        Step in seconds.
    n_steps : int
        Maximum number of steps.
    tolerance : float, default 0
        Stop rule of Alg. 4.3: a run stops (and stays) once its speed falls below
        ``tolerance`` after ``min_steps`` steps; 0 integrates all steps.

    Returns
    -------
    ndarray, shape (n_steps + 1, n_starts, n_dims)
        Positions; stopped runs repeat their last position.
    """
    x = np.array(starts, dtype=float, ndmin=2)
    if not np.isfinite(dt) or dt <= 0:
        raise MplearnValueError(f"dt must be a positive number, got {dt}")
    path = np.empty((int(n_steps) + 1, *x.shape))
    path[0] = x
    moving = np.arange(len(x))  # the runs still moving; all of them until one stops
    squared_tolerance = float(tolerance) ** 2
    for step in range(1, int(n_steps) + 1):
        if len(moving) == len(x):  # no gather and scatter while every run moves
            v = field(x)
            x = x + dt * v
        elif len(moving):
            v = field(x[moving])
            x[moving] = x[moving] + dt * v
        if tolerance > 0 and step >= min_steps and len(moving):
            slow = np.einsum("ij,ij->i", v, v) < squared_tolerance  # speed below the tolerance
            if slow.any():
                moving = moving[~slow]
        path[step] = x
    return path


def velocity_error(field: VectorField, demos: Demos, r: float = 0.6, q: float = 0.4, epsilon: float = 1e-6) -> float:
    """Velocity error E_velo of Khansari-Zadeh & Billard 2011 (Eq. 3.21).

    ``mean_k sqrt( r (1 - v^T v^ / (|v| |v^| + eps))^2 + q |v - v^|^2 / (|v|^2 + eps) )``
    over all training samples: direction and relative magnitude, dimensionless. The
    thesis prints the magnitude term's denominator as ``||v|| + eps``; the SEDS paper
    it cites divides by ``||v|| ||v|| + eps``, which makes the measure dimensionless,
    and is used here.
    """
    X, V = _stack(demos)
    estimate = np.asarray(field(X), dtype=float)
    speed, estimate_speed = np.linalg.norm(V, axis=1), np.linalg.norm(estimate, axis=1)
    cosine = np.sum(V * estimate, axis=1) / (speed * estimate_speed + epsilon)
    magnitude = np.sum((V - estimate) ** 2, axis=1) / (speed**2 + epsilon)
    return float(np.mean(np.sqrt(r * (1.0 - cosine) ** 2 + q * magnitude)))


def training_rmse(field: VectorField, demos: Demos) -> float:
    """E_tr of Sec. 3.5: ``sqrt(mean_k ||v(k) - v^(x(k))||^2)`` (units of v)."""
    X, V = _stack(demos)
    return rmse(V, field(X))


def stability_ratio(field: VectorField, low: ArrayLike, high: ArrayLike, dt: float, n_steps: int,
                    n_starts: int = 100, radius: float = 1.0, target: ArrayLike | None = None,
                    random_state: Seed = None) -> tuple[float, np.ndarray]:
    """Share S / N_s of random starts in the box Omega that end near the target (Sec. 3.5).

    ``n_starts`` starts are drawn uniformly in ``[low, high]``, integrated for
    ``n_steps`` Euler steps (Eq. 3.3), and counted as converged when the end point lies
    within ``radius`` (LASA: 1 mm) of ``target`` (default: the origin).

    Returns
    -------
    ratio : float
        In [0, 1].
    distances : ndarray, shape (n_starts,)
        Distance of each end point to the target (``dist`` of Tab. 3.1 for the
        converged ones).
    """
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    if low.shape != high.shape or np.any(low >= high):
        raise MplearnValueError(f"the box needs low < high in every dimension, got {low} and {high}")
    target = np.zeros_like(low) if target is None else np.asarray(target, dtype=float)
    starts = np.random.default_rng(random_state).uniform(low, high, size=(int(n_starts), len(low)))
    ends = integrate_field(field, starts, dt, n_steps)[-1]
    distances = np.linalg.norm(ends - target, axis=1)
    distances = np.where(np.isfinite(distances), distances, np.inf)
    return float(np.mean(distances < radius)), distances


def lyapunov_violation(gradient: VectorField, demos: Demos) -> float:
    """Violation M(L) of the training data by a Lyapunov candidate (Eq. 3.17).

    The share of training samples whose velocity makes an angle above 90 degrees with
    ``-grad L``, i.e. ``grad L(x)^T v > 0`` (Eq. 3.16). Samples with ``grad L^T v = 0``
    exactly (the resting end points of LASA) do not count.

    Parameters
    ----------
    gradient : callable, (n, d) -> (n, d)
        ``grad L``.
    demos : sequence of Trajectory
    """
    X, V = _stack(demos)
    return float(np.mean(np.sum(gradient(X) * V, axis=1) > 0.0))


def simulation_settings(demos: Demos) -> tuple[float, int]:
    """Step and horizon for stability runs: ``dt = T_mean / 250``, ``20 T_mean`` long.

    ``T_mean`` is the mean demo duration (LASA: 2-5 s, so ``dt`` of 10-20 ms and a
    horizon of 40-100 s, 5000 steps). Returns ``(dt, n_steps)``.
    """
    duration = float(np.mean([demo.duration for demo in demos]))
    if not duration > 0:
        raise MplearnValueError("demos must have a positive duration")
    return duration / 250.0, 5000


def reproduce(field: VectorField, demos: Sequence[Trajectory], *, tolerance: float = 1.0, min_steps: int = 40,
              max_factor: float = 5.0) -> list[np.ndarray]:
    """Reproductions from every demo's start (Euler, Eq. 3.3, with Alg. 4.3's stop rule).

    All starts run together with the median sampling step of the demos, for at most
    ``max_factor`` times the longest demo's number of steps; a run stops once its speed
    is below ``tolerance`` after ``min_steps`` steps.

    Returns
    -------
    list of ndarray, shape (n_i, d)
        One path per demo, trailing repeated points removed.
    """
    demos = list(demos)
    dt = float(np.median(np.concatenate([np.diff(demo.t) for demo in demos])))
    n_steps = int(np.ceil(max_factor * max(demo.n_steps for demo in demos)))
    with np.errstate(over="ignore", invalid="ignore"):
        path = integrate_field(field, np.vstack([demo.x[0] for demo in demos]), dt, n_steps,
                               tolerance=tolerance, min_steps=min_steps)
    paths = []
    for index in range(len(demos)):
        run = path[:, index]
        moved = np.flatnonzero(np.any(run[1:] != run[:-1], axis=1))
        end = moved[-1] + 2 if len(moved) else 1
        paths.append(run[:end])
    return paths


def finite_reproductions(field: VectorField, demos: Sequence[Trajectory], *,
                         tolerance: float = 1.0) -> list[np.ndarray] | None:
    """:func:`reproduce`, or None when a reproduction blew up (a non-finite point).

    What a fit's own checks compare with the demos (NiVF's draws and outlier check,
    SEDS's restarts): a run that diverges has no E_traj, and ranks last.
    """
    with np.errstate(all="ignore"):
        paths = reproduce(field, demos, tolerance=tolerance)
    return paths if all(np.all(np.isfinite(path)) for path in paths) else None


def evaluate_field(field: VectorField, demos: Demos, low: ArrayLike, high: ArrayLike, *,
                   control: VectorField | None = None, gradient: VectorField | None = None,
                   target: ArrayLike | None = None, n_starts: int = 100, radius: float = 1.0,
                   tolerance: float = 0.0, dt: float | None = None, n_steps: int | None = None,
                   random_state: Seed = 0) -> dict:
    """The measures of Sec. 3.5 / 3.5.3 for any field ``(n, d) -> (n, d)`` (NiVF, SEDS).

    Parameters
    ----------
    field : callable
        Velocity at absolute positions (used for E_velo, E_tr).
    demos : sequence of Trajectory
    low, high : array-like, shape (d,)
        Omega (absolute coordinates), where the ``n_starts`` starts are drawn.
    control : callable, optional
        The field used for motion generation (reproductions and stability); default
        ``field``; for NiVF its Alg. 4.3 control.
    gradient : callable, optional
        ``grad L`` of the model's Lyapunov candidate, at absolute positions; gives ``M``.
    target : array-like, shape (d,), optional
        Default: the mean demo end point.
    n_starts : int, default 100
        Random starts of the stability runs; 0 skips them (``stability_ratio`` None),
        e.g. for an NiVF whose fit already ran them (``verification_``).
    radius : float, default 1
        Convergence radius of the stability runs (LASA: 1 mm).
    tolerance : float, default 0
        Stop rule of the reproductions (Alg. 4.3; LASA: 1 mm/s; data in metres: 0.001).
        0, the default, runs every reproduction for the whole horizon, as Sec. 3.5 runs
        its stability runs for ``N_max`` steps: a field that is slow far from the target
        (demos that start at rest or move against the candidate there) then still
        reaches the target, and E_traj charges the path it takes, instead of crediting
        a run that stops after 40 steps near its start with the few demo points it
        touched (LASA DoubleBendedLine, L_ELM, 10 seeds: std/mean of E_traj 0.70 with
        the stop rule, 0.23 without; docs/results/nivf_speed.md).
    dt, n_steps : optional
        Stability runs; default :func:`simulation_settings`.

    Returns
    -------
    dict
        ``e_traj`` (Eq. 3.22, reproduction -> demonstration), ``e_traj_reverse``
        (demonstration -> reproduction), ``e_velo`` (Eq. 3.21), ``e_tr`` (RMSE), ``stability_ratio``
        (S/N_s), ``dist`` (mean end distance of the converged starts), ``end_distance``
        (mean distance of the reproductions' ends to the target), ``violation``
        (Eq. 3.17, None without ``gradient``), ``distances`` (ndarray (n_starts,), end
        distances of the random starts), ``paths`` (the reproductions, list of (n_i, d)
        arrays, see :func:`reproduce`).
    """
    demos = list(demos)
    control = field if control is None else control
    target = np.mean([demo.goal for demo in demos], axis=0) if target is None else np.asarray(target, float)
    default_dt, default_steps = simulation_settings(demos)
    dt = default_dt if dt is None else dt
    n_steps = default_steps if n_steps is None else n_steps
    paths = reproduce(control, demos, tolerance=tolerance)
    finite = all(np.all(np.isfinite(p)) for p in paths)
    e_traj = trajectory_error(paths, demos) if finite else float("inf")
    e_reverse = trajectory_error(paths, demos, reverse=True) if finite else float("inf")
    share, distances = None, np.empty(0)
    if n_starts:
        share, distances = convergence_share(control, Box(low, high), target, dt=dt, n_steps=n_steps,
                                             n_starts=n_starts, radius=radius, random_state=random_state)
    converged = distances[distances < radius]
    ends = [float(np.linalg.norm(p[-1] - target)) for p in paths]
    return {"e_traj": float(e_traj), "e_traj_reverse": float(e_reverse), "e_velo": velocity_error(field, demos),
            "e_tr": training_rmse(field, demos), "stability_ratio": share,
            "dist": float(converged.mean()) if len(converged) else float("nan"),
            "end_distance": float(np.mean(ends)),
            "violation": None if gradient is None else lyapunov_violation(gradient, demos),
            "distances": distances, "paths": paths}
