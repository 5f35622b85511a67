"""Inverse kinematics along a Cartesian path, within joint position and speed limits.

Each target is reached by damped least squares (Levenberg-Marquardt;
``dq = J^T (J J^T + lambda^2 I)^{-1} e``, Wampler 1986), warm-started from the
previous sample, as the iCub's Cartesian controller (Pattacini et al. 2010) is
replaced by it. Joint limits are kept by clamping: a joint at a limit that the step
would push beyond is frozen (its Jacobian column removed) and the step is solved
again. The redundancy of the chain (the iCub's 10 joints for a 3-D position or a 6-D
pose) moves the joints towards a rest posture in the null space of the task, which
keeps them away from their limits.

Joint speed limits hold by timing: where the joints would need more than their speed
limit to get from one sample to the next, that step takes longer (the path is kept,
its execution slows down); :func:`follow_path` reports how much.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

if TYPE_CHECKING:
    from mplearn.robot._model import Robot

__all__ = ["follow_path", "rotation_error"]


def rotation_error(target: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Rotation vector that turns ``rotation`` into ``target`` (axes of the base), shape (3,)."""
    import pinocchio as pin
    return pin.log3(target @ rotation.T)


def follow_path(robot: Robot, positions: ArrayLike, q0: ArrayLike, *, dt: float,
                rotations: ArrayLike | None = None, rest: ArrayLike | None = None, orientation_weight: float = 0.3,
                damping: float = 1e-3, null_gain: float = 0.1,
                tolerance: float = 1e-5, iterations: int = 100) -> dict:
    """Joint angles that put the robot's tool on every point of a path (see the notes).

    Parameters
    ----------
    robot : Robot
    positions : array-like, shape (n_steps, 3)
        Tool positions in the base frame (m).
    q0 : array-like, shape (n_joints,)
        Joint angles before the first target (clipped into the limits).
    dt : float
        Seconds between the targets, as planned.
    rotations : array-like, shape (n_steps, 3, 3), optional
        Orientations of the tip; without them only the position is a task.
    rest : array-like, shape (n_joints,), optional
        Posture that the null space moves towards; default ``q0``.
    orientation_weight : float, default 0.3
        Metres per radian of orientation error in the task error.
    damping : float, default 1e-3
        ``lambda`` of the damped pseudo-inverse.
    null_gain : float, default 0.1
        Share of the distance to ``rest`` moved per iteration in the null space.
    tolerance : float, default 1e-5
        Stop iterating once the weighted task error is below it (m).
    iterations : int, default 100
        Most iterations per target.

    Returns
    -------
    dict
        ``q`` (n_steps, n_joints): the joint angles; ``reached`` (n_steps, 3): the tool
        positions they give; ``position_error`` (n_steps,): distance to each target (m);
        ``rotation_error`` (n_steps,): angle to each target orientation (rad; zeros
        without ``rotations``); ``t`` (n_steps,): execution times within the speed
        limits (s); ``time_scaling``: executed duration over the planned one (1 when
        the limits never bind); ``limit_margin``: smallest distance of any joint to
        its limits (rad); ``range_used``: largest share of any joint's half-range
        used from its middle (at most 1); ``speed_used``: largest joint speed over its
        limit (at most 1).
    """
    targets, rotations = _checked_targets(positions, rotations, dt)
    q = np.clip(robot.check_joints(q0, "q0").astype(float), robot.lower, robot.upper)
    rest = q.copy() if rest is None else np.clip(robot.check_joints(rest, "rest"), robot.lower, robot.upper)
    n_task = 3 if rotations is None else 6
    weight = np.r_[np.ones(3), np.full(n_task - 3, orientation_weight)]
    damping_eye = damping**2 * np.eye(n_task)
    out = np.empty((len(targets), robot.n_joints))
    reached = np.empty_like(targets)
    position_error, angle_error = np.empty(len(targets)), np.zeros(len(targets))
    for n, target in enumerate(targets):
        for _ in range(iterations + 1):
            p, R, J = robot.kinematics(q)
            error = target - p
            if rotations is not None:
                error = np.r_[error, rotation_error(rotations[n], R)]
            error = weight * error
            if np.linalg.norm(error) < tolerance or _ == iterations:
                break
            J = weight[:, None] * J[:n_task]
            q = _clamped_step(robot, q, J, error, damping_eye, null_gain * (rest - q))
        out[n], reached[n] = q, p
        position_error[n] = np.linalg.norm(target - p)
        if rotations is not None:
            angle_error[n] = np.linalg.norm(error[3:]) / orientation_weight
    return {"q": out, "reached": reached, "position_error": position_error, "rotation_error": angle_error,
            **_execution(robot, out, dt)}


def _checked_targets(positions: ArrayLike, rotations: ArrayLike | None,
                     dt: float) -> tuple[np.ndarray, np.ndarray | None]:
    """The targets of :func:`follow_path` as arrays, refused unless finite and of the right shapes."""
    targets = np.asarray(positions, dtype=float)
    if targets.ndim != 2 or targets.shape[1] != 3 or len(targets) == 0 or not np.all(np.isfinite(targets)):
        raise MplearnValueError(f"positions must be finite with shape (n_steps, 3), got {targets.shape}")
    if not np.isfinite(dt) or dt <= 0:
        raise MplearnValueError(f"dt must be a positive number of seconds, got {dt}")
    if rotations is None:
        return targets, None
    rotations = np.asarray(rotations, dtype=float)
    if rotations.shape != (len(targets), 3, 3) or not np.all(np.isfinite(rotations)):
        raise MplearnValueError(f"rotations must be finite with shape ({len(targets)}, 3, 3), got {rotations.shape}")
    return targets, rotations


def _execution(robot: Robot, q: np.ndarray, dt: float) -> dict:
    """Times within the joint speed limits and the margins of the joint path ``q`` (see :func:`follow_path`)."""
    needed = np.abs(np.diff(q, axis=0)) / robot.velocity
    steps = np.maximum(dt, needed.max(axis=1)) if len(q) > 1 else np.zeros(0)
    t = np.r_[0.0, np.cumsum(steps)]
    planned = dt * (len(q) - 1)
    half = 0.5 * (robot.upper - robot.lower)
    return {"t": t, "time_scaling": float(t[-1] / planned) if planned > 0 else 1.0,
            "limit_margin": float(robot.limit_margin(q).min()),
            "range_used": float(np.max(np.abs(q - robot.middle) / half)),
            "speed_used": float((needed / steps[:, None]).max()) if len(steps) else 0.0}


def _clamped_step(robot, q, J, error, damping_eye, toward_rest):
    """One damped least-squares step with a null-space term, clamped to the joint limits."""
    free = np.ones(robot.n_joints, dtype=bool)
    for _ in range(robot.n_joints):
        Jf = J * free
        inverse = Jf.T @ np.linalg.inv(Jf @ Jf.T + damping_eye)
        dq = inverse @ error + (toward_rest - inverse @ (Jf @ toward_rest)) * free
        new = q + dq
        blocked = free & (((new < robot.lower) & (dq < 0)) | ((new > robot.upper) & (dq > 0)))
        if not blocked.any():
            break
        free &= ~blocked
    return np.clip(q + dq, robot.lower, robot.upper)
