"""The simulation of Fig. 4.1: a trained module in a feedback loop under perturbations.

All draws of one (model, shape, scenario) run as one batch: at each step ``k``
(time ``t = k dt``) the module gets the current positions and targets, returns velocity
commands, and the positions advance by Eq. (4.1), ``x <- x + dt v``. Perturbations
(see :mod:`mplearn.benchmark._scenarios`) act on the state between steps:

- ``generalization``: the start is ``x0 + offset``;
- ``push``: ``offset`` (mm) is added once, in the step during which ``t_p`` falls;
- ``cont-push``: ``dt * offset`` (offset in mm/s) is added at every step with
  ``t_p <= t < t_p + tau_d``;
- ``target``: the target moves with velocity ``offset`` during that interval.

A draw stops when the module reports it done or when ``max_duration`` is reached. A
draw fails when its command is not finite, or when the module raises (the batch is
then re-run draw by draw, so that only the draws that raise fail).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

if TYPE_CHECKING:
    from mplearn.benchmark._participants import Module

__all__ = ["Rollouts", "simulate"]


@dataclass
class Rollouts:
    """The batch of simulated motions of one (model, shape, scenario).

    Attributes
    ----------
    dt : float
        Step (s).
    x, v, target : ndarray, shape (n_steps_max + 1, n_draws, n_dims)
        Positions (mm), velocity commands (mm/s; ``v[k]`` moved ``x[k]`` to ``x[k+1]``,
        the last one of a draw is the command at which it stopped) and targets.
        Samples after a draw's end repeat its last value.
    n_steps : ndarray, shape (n_draws,)
        Steps executed: the draw's positions are ``x[:n_steps + 1]``, its duration
        ``n_steps * dt``.
    finished : ndarray of bool, shape (n_draws,)
        Whether the module itself reported the motion done (else it ran out of time).
    failed : ndarray of bool, shape (n_draws,)
    errors : list of str
        The failure message of each draw ("" when it did not fail).
    step_ms : ndarray, shape (n_draws,)
        Processing time per call and draw (ms): the wall time of each ``step`` call
        divided by the number of draws it served, averaged over the draw's steps.
    onset, length : ndarray, shape (n_draws,)
        The perturbation interval (s), to be excluded from the jerk measure.
    """

    dt: float
    x: np.ndarray
    v: np.ndarray
    target: np.ndarray
    n_steps: np.ndarray
    finished: np.ndarray
    failed: np.ndarray
    errors: list
    step_ms: np.ndarray
    onset: np.ndarray
    length: np.ndarray

    def positions(self, i: int) -> np.ndarray:
        """Positions of draw ``i``, shape (n_steps_i + 1, n_dims)."""
        return self.x[: self.n_steps[i] + 1, i]

    @property
    def n_draws(self) -> int:
        return self.x.shape[1]


def _validate(scenario, starts, goals, offset, onset,
              length) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    from mplearn.benchmark._scenarios import SCENARIOS
    if scenario not in SCENARIOS:
        raise MplearnValueError(f"unknown scenario {scenario!r}; known: {', '.join(SCENARIOS)}")
    starts, goals, offset = (np.array(a, dtype=float) for a in (starts, goals, offset))
    if any(a.ndim != 2 for a in (starts, goals, offset)) or len({starts.shape, goals.shape, offset.shape}) != 1:
        raise MplearnValueError("starts, goals and offset must all have shape (n_draws, n_dims)")
    onset, length = (np.broadcast_to(np.asarray(a, dtype=float), (len(starts),)) for a in (onset, length))
    return starts, goals, offset, onset, length


def _run(module, starts, goals, offset, onset, length, scenario, dt, max_steps):
    n, d = starts.shape
    x = starts + offset if scenario == "generalization" else starts.copy()
    X = np.empty((max_steps + 1, n, d))
    V = np.zeros((max_steps + 1, n, d))
    G = np.empty((max_steps + 1, n, d))
    active = np.ones(n, dtype=bool)
    finished = np.zeros(n, dtype=bool)
    failed = np.zeros(n, dtype=bool)
    n_steps = np.full(n, max_steps)
    spent = np.zeros(n)
    calls = np.zeros(n)
    target = goals.copy()
    state = module.start(x.copy(), target.copy(), dt)
    X[0] = x
    last_v = np.zeros((n, d))
    for k in range(max_steps):
        t = k * dt
        if scenario == "target":
            target = goals + offset * np.clip(t - onset, 0.0, length)[:, None]
        G[k] = target
        began = time.perf_counter()
        v, done = module.step(state, x.copy(), target.copy(), t, dt)
        elapsed = time.perf_counter() - began
        v = np.asarray(v, dtype=float).reshape(n, d)
        done = np.broadcast_to(np.asarray(done, dtype=bool), (n,))
        spent[active] += elapsed / active.sum()
        calls[active] += 1
        bad = active & ~np.all(np.isfinite(v), axis=1)
        failed |= bad
        stopping = active & (done | bad)
        n_steps[stopping] = k
        finished |= stopping & ~bad
        last_v[active & ~bad] = v[active & ~bad]
        active &= ~stopping
        V[k] = last_v
        if not active.any():
            X[k + 1:] = x
            G[k + 1:] = target
            V[k + 1:] = last_v
            break
        step = np.where(active[:, None], dt * np.where(np.isfinite(v), v, 0.0), 0.0)
        if scenario == "push":
            step += np.where((active & (onset >= t) & (onset < t + dt))[:, None], offset, 0.0)
        elif scenario == "cont-push":
            step += np.where((active & (t >= onset) & (t < onset + length))[:, None], dt * offset, 0.0)
        x = x + step
        X[k + 1] = x
    else:
        G[max_steps] = target
        V[max_steps] = last_v
    return X, V, G, n_steps, finished, failed, spent / np.maximum(calls, 1) * 1e3


def simulate(module: Module, starts: ArrayLike, goals: ArrayLike, *, scenario: str, offset: ArrayLike, onset: ArrayLike,
             length: ArrayLike, dt: float,
             max_duration: float) -> Rollouts:
    """Run a batch of draws of one scenario through a trained module.

    Parameters
    ----------
    module : Module
        See :mod:`mplearn.benchmark._participants`.
    starts, goals : array-like, shape (n_draws, n_dims)
        Initial conditions from the demonstrations (mm).
    scenario : {"generalization", "push", "cont-push", "target"}
    offset : array-like, shape (n_draws, n_dims)
        Displacement (mm) or perturbation velocity (mm/s).
    onset, length : array-like, shape (n_draws,)
        ``t_p`` and ``tau_d`` (s).
    dt : float
        Step of Eq. (4.1) (s), from the data set.
    max_duration : float
        Maximum execution time (s).

    Returns
    -------
    Rollouts
    """
    if not np.isfinite(dt) or dt <= 0:
        raise MplearnValueError(f"dt must be a positive number, got {dt}")
    if not np.isfinite(max_duration) or max_duration < dt:
        raise MplearnValueError(f"max_duration must be at least dt, got {max_duration}")
    starts, goals, offset, onset, length = _validate(scenario, starts, goals, offset, onset, length)
    max_steps = int(np.ceil(max_duration / dt))
    n, d = starts.shape
    try:
        X, V, G, n_steps, finished, failed, step_ms = _run(
            module, starts, goals, offset, onset, length, scenario, dt, max_steps)
        errors = ["non-finite velocity command" if f else "" for f in failed]
    except Exception:  # isolate the draws that raise
        X = np.zeros((max_steps + 1, n, d))
        V, G = np.zeros_like(X), np.zeros_like(X)
        n_steps, step_ms = np.zeros(n, dtype=int), np.full(n, np.nan)
        finished, failed, errors = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), [""] * n
        for i in range(n):
            pick = slice(i, i + 1)
            try:
                out = _run(module, starts[pick], goals[pick], offset[pick], onset[pick], length[pick],
                           scenario, dt, max_steps)
            except Exception as error:
                failed[i] = True
                errors[i] = f"{type(error).__name__}: {' '.join(str(error).split())}"[:300]
                X[:, i] = starts[i]
                continue
            X[:, i], V[:, i], G[:, i] = out[0][:, 0], out[1][:, 0], out[2][:, 0]
            n_steps[i], finished[i], failed[i], step_ms[i] = out[3][0], out[4][0], out[5][0], out[6][0]
            errors[i] = "non-finite velocity command" if failed[i] else ""
    return Rollouts(dt, X, V, G, n_steps, finished, failed, errors, step_ms, onset.copy(), length.copy())
