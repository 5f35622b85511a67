"""A simulated kinesthetic demonstration of the fishing skill (Sec. 8.4.2, Fig. 8.8).

No robot and no recording of the thesis ship with us, so the teach-in is simulated:
the teacher guides the arm so that the hook swings back, casts forward and down to
the fish, hooks it with a small loop and pulls it up (:data:`FISHING_WAYPOINTS`, a
minimum-jerk path through them, Eq. 6.5, in a tilted plane in front of the robot).
The guidance is human and jerky: a 6-9 Hz tremor of a few millimetres, an
out-of-plane wobble and an uneven speed. The robot records its joint angles (the arm
follows the hook with the rod held at a constant orientation, "the fishing hook is
also static in orientation", Fig. 8.6) and the tracker records the marker at the hook
with millimetre noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mplearn.data._synthetic import minimum_jerk_via_points
from mplearn.robot._arm import Arm
from mplearn.trajectory import arc_length_path

__all__ = ["FISHING_WAYPOINTS", "KinestheticDemo", "fishing_demonstration", "path_rmse"]

#: Hook waypoints in the motion plane (m): rest, swing back and up, over the top, cast
#: forward and down, dip to the fish, hook it with a small loop, pull it up and back.
FISHING_WAYPOINTS = 0.6 * np.array([[0.0, 0.0], [-0.06, 0.08], [0.04, 0.13], [0.14, 0.03], [0.12, -0.06],
                                    [0.07, -0.04], [0.10, 0.0], [0.01, 0.06]])

#: The arm's pose at the start of the demonstration (rad).
REST_POSE = np.array([0.7, 0.35, 0.1, 1.3, 0.1])


@dataclass(frozen=True)
class KinestheticDemo:
    """One recorded teach-in: time, joint angles and the tracked marker.

    Build one from a real recording as ``KinestheticDemo(t, q, marker)``; the arrays are
    checked for shape and finiteness.

    Attributes
    ----------
    t : ndarray, shape (n_steps,)
        Seconds, strictly increasing.
    q : ndarray, shape (n_steps, n_joints)
        Joint angles recorded by the robot (rad).
    marker : ndarray, shape (n_steps, 3)
        The hook as seen by the tracker (m), with its noise.
    intended : ndarray, shape (n_steps, 3), optional
        The hook path the teacher meant, before tremor and noise (known only in
        simulation; for evaluation).
    """

    t: np.ndarray
    q: np.ndarray
    marker: np.ndarray
    intended: np.ndarray | None = None

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or len(t) < 10 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError(f"t must be at least 10 finite, strictly increasing times, got shape {t.shape}")
        arrays = {"q": (self.q, None), "marker": (self.marker, 3), "intended": (self.intended, 3)}
        for name, (value, width) in arrays.items():
            if value is None and name == "intended":
                continue
            value = np.asarray(value, dtype=float)
            if value.ndim != 2 or len(value) != len(t) or (width is not None and value.shape[1] != width):
                expected = f"({len(t)}, {width if width else 'n_joints'})"
                raise ValueError(f"{name} must have shape {expected}, got {value.shape}")
            if not np.all(np.isfinite(value)):
                raise ValueError(f"{name} contains NaN or infinite values")


def _smooth_noise(rng, t, frequencies, amplitude, n_dims) -> np.ndarray:
    """A sum of random-phase sinusoids, RMS ``amplitude`` per dimension, shape (n, n_dims)."""
    noise = np.zeros((len(t), n_dims))
    for k in range(n_dims):
        for f in rng.uniform(*frequencies, size=3):
            noise[:, k] += np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi))
    return amplitude * noise / np.sqrt(1.5)


def fishing_demonstration(random_state=None, *, arm: Arm | None = None, duration: float = 6.0,
                          rate: float = 50.0, tremor: float = 0.002, wobble: float = 0.006,
                          tracker_noise: float = 0.001) -> KinestheticDemo:
    """Simulate the kinesthetic teaching of the fishing motion (see the module notes).

    Parameters
    ----------
    random_state : int, Generator or None
        Seeds the tremor, wobble, timing and tracker noise.
    arm : Arm, optional
        The robot (default :class:`Arm`).
    duration : float, default 6
        Seconds.
    rate : float, default 50
        Samples per second of the recording.
    tremor, wobble, tracker_noise : float
        RMS sizes (m) of the teacher's 6-9 Hz tremor, the slow out-of-plane wobble and
        the tracker's white noise.

    Returns
    -------
    KinestheticDemo
    """
    for name, value in (("duration", duration), ("rate", rate)):
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be a positive number, got {value}")
    for name, value in (("tremor", tremor), ("wobble", wobble), ("tracker_noise", tracker_noise)):
        if not np.isfinite(value) or value < 0:
            raise ValueError(f"{name} must be a non-negative number, got {value}")
    rng = np.random.default_rng(random_state)
    arm = Arm() if arm is None else arm
    t = np.arange(int(round(duration * rate)) + 1) / rate
    # Passage times by distance, unevenly: a human slows down and speeds up.
    steps = np.linalg.norm(np.diff(FISHING_WAYPOINTS, axis=0), axis=1) * rng.uniform(0.8, 1.25, 7)
    times = duration * np.concatenate([[0.0], np.cumsum(steps) / steps.sum()])
    plane = minimum_jerk_via_points(FISHING_WAYPOINTS, times, t)[0]
    hand0, rod0 = arm.forward(REST_POSE)
    hook0 = hand0 + arm.rod * rod0
    side = np.array([0.0, -1.0, 0.0])
    up = np.array([0.3, 0.0, 1.0]) / np.hypot(0.3, 1.0)
    normal = np.cross(side, up)
    intended = hook0 + plane[:, :1] * side + plane[:, 1:] * up
    # The tremor and wobble fade in and out: the demonstration starts and ends at rest.
    envelope = np.sin(np.pi * t / duration)[:, None] ** 0.5
    shake = _smooth_noise(rng, t, (6.0, 9.0), tremor, 3) + _smooth_noise(rng, t, (0.2, 0.6), wobble, 1) * normal
    guided = intended + envelope * shake
    hand = guided - arm.rod * rod0
    q = arm.inverse(np.column_stack([hand, np.broadcast_to(rod0, hand.shape)]), REST_POSE)
    marker = arm.hook(q) + rng.normal(0.0, tracker_noise, size=(len(t), 3))
    return KinestheticDemo(t=t, q=q, marker=marker, intended=intended)


def path_rmse(x, reference, n_points: int = 500) -> float:
    """Point-wise RMSE of two paths at equal arc-length fractions (units of ``x``).

    Both are resampled at ``n_points`` equal arc-length steps
    (:func:`mplearn.trajectory.arc_length_path`); the RMSE runs over those pairs, the
    point-wise measure of Sec. 8.3.2 for paths.
    """
    a, b = arc_length_path(x, n_points), arc_length_path(reference, n_points)
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))
