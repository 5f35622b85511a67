"""Run-time control of a learned field: Alg. 4.3 (Sec. 4.7.1).

Line 1 shifts the position by the (possibly moving) goal, lines 2-4 project a
position outside the workspace Omega onto its border ``dOmega`` -- where the
workspace constraints of Eq. (3.12) make every velocity point inwards, so stability
extends to the whole space -- line 5 evaluates the field, lines 6-7 stop the motion
once the speed falls below a tolerance (1 mm/s) after 40 steps.

The model stays immutable: a rollout's state (position, step, stopped) lives in a
:class:`Rollout` or in local arrays of :func:`rollout`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, VectorField
from mplearn.stable._measures import integrate_field
from mplearn.stable._workspace import Box

if TYPE_CHECKING:
    from mplearn.stable._nivf import NiVF

__all__ = ["Rollout", "controlled_velocity", "rollout"]


def controlled_velocity(field: VectorField, box: Box, x: ArrayLike, goal: ArrayLike) -> np.ndarray:
    """Alg. 4.3, lines 1-5: ``v = f(project_Omega(x - g))``.

    Parameters
    ----------
    field : callable, (n, d) -> (n, d)
        The learned field in coordinates relative to its target.
    box : Box
        Omega, relative to the target.
    x : array-like, shape (n, d)
        Current positions.
    goal : array-like, shape (d,) or (n, d)
        Current goal ``g(t)``.

    Returns
    -------
    ndarray, shape (n, d)
    """
    relative = np.asarray(x, dtype=float) - np.asarray(goal, dtype=float)
    return field(box.project(relative))


@single_threaded
def rollout(model: NiVF, starts: ArrayLike, dt: float, n_steps: int, *, goal: ArrayLike | None = None,
            tolerance: float = 1.0, min_steps: int = 40) -> np.ndarray:
    """Integrate a batch of starts under Alg. 4.3 (Euler, Eq. 3.3).

    Parameters
    ----------
    model : NiVF
        A fitted field (anything with ``control(x, goal)``).
    starts : array-like, shape (n_starts, d)
    dt : float
        Step in seconds.
    n_steps : int
    goal : array-like, shape (d,), optional
        Default: the model's target.
    tolerance : float, default 1
        Stop rule of Alg. 4.3 (units of v, LASA mm/s); 0 disables it.
    min_steps : int, default 40

    Returns
    -------
    ndarray, shape (n_steps + 1, n_starts, d)
        Stopped runs repeat their last position.
    """
    return integrate_field(lambda x: model.control(x, goal), starts, dt, n_steps,
                     tolerance=tolerance, min_steps=min_steps)


class Rollout:
    """Step-by-step motion generation with Alg. 4.3 for one or several starts.

    Parameters
    ----------
    model : NiVF
    start : array-like, shape (d,) or (n, d)
    tolerance : float, default 1
    min_steps : int, default 40

    Attributes
    ----------
    x : ndarray, shape (n, d)
        Current positions.
    step_count : int
    stopped : ndarray of bool, shape (n,)
    """

    def __init__(self, model: NiVF, start: ArrayLike, *, tolerance: float = 1.0, min_steps: int = 40):
        self.model = model
        self.x = np.array(start, dtype=float, ndmin=2)
        if self.x.shape[1] != model.n_dims_:
            raise MplearnValueError(f"start must have {model.n_dims_} coordinates, got shape {self.x.shape}")
        self.tolerance, self.min_steps = float(tolerance), int(min_steps)
        self.step_count = 0
        self.stopped = np.zeros(len(self.x), dtype=bool)

    @single_threaded
    def step(self, dt: float, goal: ArrayLike | None = None) -> np.ndarray:
        """Advance by ``dt`` toward ``goal`` (default the model's target); returns the velocities."""
        v = self.model.control(self.x, goal)
        self.step_count += 1
        if self.tolerance > 0 and self.step_count > self.min_steps:
            self.stopped |= np.linalg.norm(v, axis=1) < self.tolerance
        v[self.stopped] = 0.0
        self.x = self.x + dt * v
        return v
