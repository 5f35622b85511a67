"""A simulated right arm holding a tool: forward kinematics and damped least-squares IK.

The arm stands in for the iCub's right arm of Sec. 8.4 (Fig. 8.6-8.7), which is not
available here: five revolute joints (shoulder pitch, roll and yaw, elbow, wrist
pitch) with iCub-like link lengths, the shoulder at the origin, ``x`` forward, ``y``
to the robot's left, ``z`` up (metres, radians). A fishing rod of fixed length is held
rigidly in the hand; the hook hangs at its tip, where the marker is tracked.

Forward kinematics is a product of elementary rotations and link offsets, vectorised
over any batch of joint vectors. Inverse kinematics is the damped least-squares
(Levenberg-Marquardt) iteration ``dq = J^T (J J^T + lambda^2 I)^{-1} e`` on the task
``(hand position, rod direction)`` (Wampler 1986), with the joints clipped to their
limits, as the iCub's Cartesian controller (Pattacini et al. 2010) is replaced by it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Arm"]


def _rotation(axis: str, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices about a principal axis, shape angle.shape + (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(angle), np.zeros_like(angle)
    rows = {"x": ((one, zero, zero), (zero, c, -s), (zero, s, c)),
            "y": ((c, zero, s), (zero, one, zero), (-s, zero, c)),
            "z": ((c, -s, zero), (s, c, zero), (zero, zero, one))}[axis]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


@dataclass(frozen=True)
class Arm:
    """Five-joint arm with a rigid tool (immutable model; see the module notes).

    Parameters
    ----------
    upper_arm, forearm, hand : float
        Link lengths in metres (iCub: about 0.15, 0.14, 0.06).
    rod : float
        Length of the tool from the hand to the hook (m).
    tool_direction : array-like, shape (3,)
        The rod's direction in the hand frame.
    lower, upper : array-like, shape (5,)
        Joint limits (rad).
    """

    upper_arm: float = 0.152
    forearm: float = 0.137
    hand: float = 0.06
    rod: float = 0.35
    tool_direction: tuple = (0.284, -0.239, -0.929)
    lower: tuple = (-0.5, -0.2, -0.8, 0.1, -1.2)
    upper: tuple = (2.5, 1.6, 1.4, 2.2, 1.2)
    # (axis, sign) of each joint: positive shoulder pitch lifts the arm forward, positive
    # roll abducts it (to -y, a right arm), positive elbow and wrist pitch flex forward.
    axes: tuple = field(default=(("y", -1.0), ("x", -1.0), ("z", 1.0), ("y", -1.0), ("y", -1.0)),
                        init=False)

    @property
    def n_joints(self) -> int:
        return len(self.axes)

    def _check(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (self.n_joints,):
            raise ValueError(f"joint angles must have shape (..., {self.n_joints}), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError("joint angles contain NaN or infinite values")
        return q

    def forward(self, q):
        """Hand position and rod direction for joint angles ``q``.

        Parameters
        ----------
        q : array-like, shape (..., 5)

        Returns
        -------
        hand : ndarray, shape (..., 3)
            Position of the hand (the tool's grip), m.
        direction : ndarray, shape (..., 3)
            Unit vector along the rod.
        """
        q = self._check(q)
        down = np.array([0.0, 0.0, -1.0])             # every link hangs down in the zero pose
        R = np.broadcast_to(np.eye(3), q.shape[:-1] + (3, 3))
        position = np.zeros(q.shape[:-1] + (3,))
        links = (0.0, 0.0, self.upper_arm, self.forearm, self.hand)   # offset after joint i
        for i, ((axis, sign), length) in enumerate(zip(self.axes, links)):
            R = R @ _rotation(axis, sign * q[..., i])
            if length:
                position = position + length * (R @ down)
        tool = np.asarray(self.tool_direction, dtype=float)
        direction = R @ (tool / np.linalg.norm(tool))
        return position, direction

    def hook(self, q) -> np.ndarray:
        """Position of the hook (the rod's tip), shape (..., 3)."""
        hand, direction = self.forward(q)
        return hand + self.rod * direction

    def task(self, q) -> np.ndarray:
        """The IK task vector ``(hand position, rod direction)``, shape (..., 6)."""
        return np.concatenate(self.forward(q), axis=-1)

    def jacobian(self, q, step: float = 1e-6) -> np.ndarray:
        """Jacobian of :meth:`task` by central differences, shape (..., 6, 5)."""
        q = self._check(q)
        delta = step * np.eye(self.n_joints)
        plus = self.task(q[..., None, :] + delta)                 # (..., 5, 6)
        minus = self.task(q[..., None, :] - delta)
        return np.swapaxes((plus - minus) / (2 * step), -1, -2)

    def clip(self, q) -> np.ndarray:
        return np.clip(q, self.lower, self.upper)

    def inverse(self, targets, q0, *, weights=(1.0, 1.0, 1.0, 0.2, 0.2, 0.2), damping: float = 0.02,
                iterations: int = 30, tolerance: float = 1e-5):
        """Follow a sequence of task targets by damped least squares, warm-started.

        Parameters
        ----------
        targets : array-like, shape (n_steps, 6)
            Hand positions (m) and rod directions (unit vectors; normalised here).
        q0 : array-like, shape (5,)
            Joint angles before the first target.
        weights : array-like, shape (6,)
            Task weights: the hand position counts more than the rod direction.
        damping : float
            ``lambda`` of the damped pseudo-inverse.
        iterations : int
            Most iterations per target.
        tolerance : float
            Stop when the weighted task error is below it.

        Returns
        -------
        q : ndarray, shape (n_steps, 5)
        """
        targets = np.asarray(targets, dtype=float)
        if targets.ndim != 2 or targets.shape[1] != 6 or not np.all(np.isfinite(targets)):
            raise ValueError(f"targets must be finite with shape (n_steps, 6), got {targets.shape}")
        targets = targets.copy()
        norm = np.linalg.norm(targets[:, 3:], axis=1, keepdims=True)
        if np.any(norm == 0):
            raise ValueError("a target rod direction is the zero vector")
        targets[:, 3:] /= norm
        w = np.asarray(weights, dtype=float)
        q = self.clip(self._check(q0).copy())
        out = np.empty((len(targets), self.n_joints))
        eye = damping**2 * np.eye(6)
        for n, target in enumerate(targets):
            for _ in range(iterations):
                error = w * (target - self.task(q))
                if np.linalg.norm(error) < tolerance:
                    break
                J = w[:, None] * self.jacobian(q)
                q = self.clip(q + J.T @ np.linalg.solve(J @ J.T + eye, error))
            out[n] = q
        return out
