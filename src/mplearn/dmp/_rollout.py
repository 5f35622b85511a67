"""The mutable rollout state of a DMP: a batch of executions stepped or run open loop."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike
from mplearn.dmp._checks import _positive, _vector
from mplearn.dmp._forcing import _per_start
from mplearn.dmp._spatial import similarity_transform
from mplearn.dmp._transformation import coupling, discretise, integrate
from mplearn.trajectory import Trajectory

if TYPE_CHECKING:
    from mplearn.dmp import DMP

__all__ = ["DMPRollout"]


class DMPRollout:
    """The mutable state of a batch of executions of one :class:`DMP`.

    Attributes
    ----------
    u, v : ndarray, shape (n_starts, n_dims)
        Current positions and velocities.
    t : float
        Time since the start (seconds).
    start, goal : ndarray, shape (n_starts, n_dims)
    duration, dt : float
    """

    def __init__(self, model: DMP, start: ArrayLike | None, goal: ArrayLike | None, duration: float | None,
                 dt: float | None, start_velocity: ArrayLike | None):
        d = model.n_dims_
        start = _vector("start", model.start_ if start is None else start, d)
        goal = _vector("goal", model.goal_ if goal is None else goal, d)
        if len(start) != len(goal) and 1 not in (len(start), len(goal)):
            raise MplearnValueError(f"start has {len(start)} rows and goal {len(goal)}; give one goal or one per start")
        n = max(len(start), len(goal))
        self.model = model
        self.start = np.broadcast_to(start, (n, d)).copy()
        self.goal = np.broadcast_to(goal, (n, d)).copy()
        self.duration = model.duration_ if duration is None else _positive("duration", duration)
        self.dt = model.dt_ if dt is None else _positive("dt", dt)
        velocity = np.zeros((n, d)) if start_velocity is None else _vector("start_velocity", start_velocity, d)
        self.u, self.v, self.t = self.start.copy(), np.broadcast_to(velocity, (n, d)).copy(), 0.0
        if model.system == "park" and model.spatial_transform == "similarity":
            self._transform: np.ndarray | None = similarity_transform(model.reference_start_, self.start - self.goal)
        else:
            self._transform = None
        self._steps: dict[float, np.ndarray] = {}

    def inputs(self, times: ArrayLike) -> np.ndarray:
        """``q(t) = (K g + c(t)) / tau^2`` at ``times`` (m,), shape (m, n_starts, n_dims)."""
        model = self.model
        K, tau = model.stiffness_, self.duration
        s = model._phase(np.asarray(times, dtype=float), tau)
        n, d = self.start.shape
        if model.condition_on_start:  # one forcing term per start, (m, n, d)
            model._check_fitted()
            W = model._start_coef(self.start - self.goal)  # (n, R, d)
            if self._transform is not None:
                W = W @ np.swapaxes(self._transform, 1, 2)  # T_n W_n^T h = (W_n T_n^T)^T h
            f = _per_start(model._states(s), W)
        else:
            f = model.forcing_term(s)  # (m, d), normalised space
            if self._transform is not None:
                f = (f @ self._transform.reshape(n * d, d).T).reshape(len(s), n, d)
            else:
                f = np.broadcast_to(f[:, None, :], (len(s), n, d))
        c = coupling(model.system, f, s, self.start, self.goal, K)
        return (K * self.goal[None] + c) / tau**2

    def step(self, u: ArrayLike | None = None, v: ArrayLike | None = None, dt: float | None = None) -> tuple[np.ndarray,
             np.ndarray]:
        """Advance by one step (closed loop: ``u``/``v`` (n_starts, n_dims) replace the state first).

        Returns
        -------
        u, v : ndarray, shape (n_starts, n_dims)
            Copies of the new position and velocity.
        """
        d = self.model.n_dims_
        if u is not None:
            self.u = np.broadcast_to(_vector("u", u, d), self.u.shape).copy()
        if v is not None:
            self.v = np.broadcast_to(_vector("v", v, d), self.v.shape).copy()
        dt = self.dt if dt is None else _positive("dt", dt)
        if dt not in self._steps:
            self._steps[dt] = discretise(self.model.stiffness_, self.model.damping_, self.duration, dt)
        E = self._steps[dt]
        q0, q1 = self.inputs([self.t, self.t + dt])
        slope = (q1 - q0) / dt
        self.u, self.v = (E[0, 0] * self.u + E[0, 1] * self.v + E[0, 2] * q0 + E[0, 3] * slope,
                          E[1, 0] * self.u + E[1, 1] * self.v + E[1, 2] * q0 + E[1, 3] * slope)
        self.t += dt
        return self.u.copy(), self.v.copy()

    @single_threaded
    def open_loop(self, run_time: float | None = None, n_steps: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Roll out from the current state for ``run_time`` seconds (default: to the duration).

        Returns
        -------
        t : ndarray, shape (n_steps,)
            Times since the start of the movement.
        U : ndarray, shape (n_starts, n_steps, n_dims)
        """
        if n_steps is None:
            remaining = (self.duration - self.t) if run_time is None else _positive("run_time", run_time)
            n_steps = int(round(remaining / self.dt)) + 1
        if n_steps < 2:
            raise MplearnValueError("nothing to roll out: run_time is shorter than one step")
        times = self.t + self.dt * np.arange(n_steps)
        U, V = integrate(self.u, self.v, self.inputs(times), self.dt, self.model.stiffness_,
                         self.model.damping_, self.duration)
        self.u, self.v, self.t = U[-1].copy(), V[-1].copy(), float(times[-1])
        return times, np.swapaxes(U, 0, 1)

    def trajectories(self, times: ArrayLike, U: ArrayLike) -> list[Trajectory]:
        """Wrap the output of :meth:`open_loop` as one :class:`Trajectory` per start."""
        return [Trajectory(times, x) for x in np.asarray(U)]
