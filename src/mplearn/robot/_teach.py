"""Kinesthetic demonstrations: simulated on a robot, or loaded from a real recording.

A teach-in records the robot's joint angles and a tracked 3-D marker at the same
instants (:class:`KinestheticDemo`). No recording of the thesis is public, so both
teach-ins are simulated on the robot (by default the iCub): the teacher's intended
hand (or hook) path is a minimum-jerk path through via points (Eq. 6.5); the human
guidance adds a 6-9 Hz tremor and an uneven speed; the robot's joints follow it
(inverse kinematics with the chain's limits, :func:`~mplearn.robot.follow_path`),
the encoders record the joint angles and the tracker sees the marker, with white
noise, at the tool point that the joint angles give (forward kinematics).

* :func:`obstacle_demonstrations` — Sec. 3.6: three demonstrations of 542-644
  samples at 100 Hz (the iCub's encoder rate), from the right of a tower, over its
  top, to its left.
* :func:`fishing_demonstration` — Sec. 8.4: the hook swings back, casts forward and
  down to the fish, hooks it with a small loop and pulls it up, the rod at a constant
  orientation ("the fishing hook is also static in orientation", Fig. 8.6), recorded
  at 30 Hz (the iCub's cameras track the marker).

A real recording loads with :func:`load_recording` (CSV): a column ``t`` (s), the
chain's joint angles in columns named after its joints (rad), and/or the marker in
columns ``x, y, z`` (m, in the base frame); an optional integer column ``demo``
groups rows into demonstrations. Joint angles alone give the marker by forward
kinematics; a marker alone gives the joint angles by inverse kinematics.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._typing import ArrayLike, PathLike, Seed
from mplearn.data._synthetic import minimum_jerk_via_points
from mplearn.robot._icub import ICUB_ROD, OBSTACLE_TARGET, TASK_ROTATION, fishing_plane, is_icub_arm, rest_posture
from mplearn.robot._ik import follow_path
from mplearn.robot._model import Robot

__all__ = ["FISHING_WAYPOINTS", "KinestheticDemo", "OBSTACLE_VIA_POINTS", "fishing_demonstration",
           "load_recording", "obstacle_demonstrations", "save_recording"]

#: Hook waypoints in the motion plane (m): rest, swing back and up, over the top, cast
#: forward and down, dip to the fish, hook it with a small loop, pull it up and back.
FISHING_WAYPOINTS = 0.6 * np.array([[0.0, 0.0], [-0.06, 0.08], [0.04, 0.13], [0.14, 0.03], [0.12, -0.06],
                                    [0.07, -0.04], [0.10, 0.0], [0.01, 0.06]])

#: Sec. 3.6 in the task frame relative to the target (m): start right of the tower, out
#: around it, over its top, down to its left side, the target.
OBSTACLE_VIA_POINTS = np.array([[0.03, -0.30, 0.0], [0.08, -0.42, 0.10], [0.05, -0.24, 0.19],
                                [0.0, -0.08, 0.10], [0.0, 0.0, 0.0]])

_MAX_ANGLE = 2 * np.pi + 1e-6       # joint angles beyond it are degrees, not radians
_MAX_POSITION = 5.0                 # marker coordinates beyond it (m) are millimetres
_LIMIT_SLACK = 0.05                 # rad a recorded angle may lie beyond a URDF limit


@dataclass(frozen=True)
class KinestheticDemo:
    """One recorded teach-in: time, joint angles and the tracked marker.

    Build one from a real recording as ``KinestheticDemo(t, q, marker)`` (or with
    :func:`load_recording`); the arrays are checked for shape and finiteness.

    Attributes
    ----------
    t : ndarray, shape (n_steps,)
        Seconds, strictly increasing.
    q : ndarray, shape (n_steps, n_joints)
        Joint angles recorded by the robot (rad).
    marker : ndarray, shape (n_steps, 3)
        The tool point as seen by the tracker (m, base frame), with its noise.
    intended : ndarray, shape (n_steps, 3), optional
        The path the teacher meant, before tremor and noise (known only in simulation;
        for evaluation).
    """

    t: np.ndarray
    q: np.ndarray
    marker: np.ndarray
    intended: np.ndarray | None = None

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or len(t) < 10 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise MplearnValueError(f"t must be at least 10 finite, strictly increasing times, got shape {t.shape}")
        arrays = {"q": (self.q, None), "marker": (self.marker, 3), "intended": (self.intended, 3)}
        for name, (value, width) in arrays.items():
            if value is None and name == "intended":
                continue
            value = np.asarray(value, dtype=float)
            if value.ndim != 2 or len(value) != len(t) or (width is not None and value.shape[1] != width):
                expected = f"({len(t)}, {width if width else 'n_joints'})"
                raise MplearnValueError(f"{name} must have shape {expected}, got {value.shape}")
            if not np.all(np.isfinite(value)):
                raise MplearnValueError(f"{name} contains NaN or infinite values")

    @property
    def rate(self) -> float:
        """Samples per second (median)."""
        return float(1.0 / np.median(np.diff(self.t)))


def _smooth_noise(rng, t, frequencies, amplitude, n_dims) -> np.ndarray:
    """A sum of random-phase sinusoids, RMS ``amplitude`` per dimension, shape (n, n_dims)."""
    noise = np.zeros((len(t), n_dims))
    for k in range(n_dims):
        for f in rng.uniform(*frequencies, size=3):
            noise[:, k] += np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi))
    return amplitude * noise / np.sqrt(1.5)


def _check_sizes(**values):
    for name, value in values.items():
        if not np.isfinite(value) or value < 0:
            raise MplearnValueError(f"{name} must be a non-negative number, got {value}")


def _record(robot, rng, t, intended, shake, rotation, rest, tracker_noise) -> KinestheticDemo:
    """The robot follows the guided path; encoders and tracker record it."""
    guided = intended + shake
    rotations = None if rotation is None else np.broadcast_to(rotation, (len(t), 3, 3))
    q = follow_path(robot, guided, rest, dt=float(np.median(np.diff(t))), rotations=rotations)["q"]
    marker = robot.forward(q) + rng.normal(0.0, tracker_noise, size=(len(t), 3))
    return KinestheticDemo(t=t, q=q, marker=marker, intended=intended)


def fishing_demonstration(random_state: Seed = None, *, robot: Robot | None = None, duration: float = 6.0,
                          rate: float = 30.0,
                          tremor: float = 0.002, wobble: float = 0.006,
                          tracker_noise: float = 0.001) -> KinestheticDemo:
    """Simulate the kinesthetic teaching of the fishing motion (Sec. 8.4.2; module notes).

    Parameters
    ----------
    random_state : int, Generator or None
        Seeds the tremor, wobble, timing and tracker noise.
    robot : Robot, optional
        The robot with the rod as its tool; default the iCub's torso and right arm
        holding the rod (:data:`~mplearn.robot.ICUB_ROD`).
    duration : float, default 6
        Seconds.
    rate : float, default 30
        Samples per second (the cameras' frame rate).
    tremor, wobble, tracker_noise : float
        RMS sizes (m) of the teacher's 6-9 Hz tremor, the slow out-of-plane wobble and
        the tracker's white noise.

    Returns
    -------
    KinestheticDemo
        ``marker`` and ``intended`` are hook positions in the base frame.
    """
    for name, value in (("duration", duration), ("rate", rate)):
        if not np.isfinite(value) or value <= 0:
            raise MplearnValueError(f"{name} must be a positive number, got {value}")
    _check_sizes(tremor=tremor, wobble=wobble, tracker_noise=tracker_noise)
    rng = np.random.default_rng(random_state)
    robot = _default_robot(robot, rod=True)
    rest = rest_posture(robot)
    t = np.arange(int(round(duration * rate)) + 1) / rate
    # Passage times by distance, unevenly: a human slows down and speeds up.
    steps = np.linalg.norm(np.diff(FISHING_WAYPOINTS, axis=0), axis=1) * rng.uniform(0.8, 1.25, 7)
    times = duration * np.concatenate([[0.0], np.cumsum(steps) / steps.sum()])
    plane = minimum_jerk_via_points(FISHING_WAYPOINTS, times, t)[0]
    axes = fishing_plane(robot)
    hook0, rotation0 = robot.pose(rest)
    intended = hook0 + plane @ axes
    # The tremor and wobble fade in and out: the demonstration starts and ends at rest.
    envelope = np.sin(np.pi * t / duration)[:, None] ** 0.5
    normal = np.cross(axes[0], axes[1])
    shake = _smooth_noise(rng, t, (6.0, 9.0), tremor, 3) + _smooth_noise(rng, t, (0.2, 0.6), wobble, 1) * normal
    return _record(robot, rng, t, intended, envelope * shake, rotation0, rest, tracker_noise)


#: The fastest simulated teach-in: 1 kHz, a motion tracker's rate (each sample is one IK step).
MAX_RATE = 1000.0


def obstacle_demonstrations(random_state: Seed = 0, *, robot: Robot | None = None, rate: float = 100.0,
                            tremor: float = 0.0005,
                            tracker_noise: float = 0.001) -> list[KinestheticDemo]:
    """Simulate the three teach-ins around the tower of Sec. 3.6 (Fig. 3.11; module notes).

    Parameters
    ----------
    random_state : int, Generator or None
        Seeds the via points' spread (8 mm), the passage times, tremor and noise.
    robot : Robot, optional
        Default the iCub's torso and right arm, the hand as end effector.
    rate : float, default 100
        Samples per second; the demonstrations last 5.42, 5.90 and 6.44 s (542-644
        samples at 100 Hz, as the thesis's).
    tremor, tracker_noise : float
        RMS sizes (m) of the 6-9 Hz tremor and of the tracker's white noise.

    Returns
    -------
    list of KinestheticDemo
        Hand positions in the base frame; the target (the last via point) is
        :data:`~mplearn.robot.OBSTACLE_TARGET` in the task frame.
    """
    if not np.isfinite(rate) or not 0 < rate <= MAX_RATE:
        raise MplearnValueError(f"rate must be a positive number of at most {MAX_RATE:g} samples per second "
                                f"(a motion tracker's rate), got {rate}")
    _check_sizes(tremor=tremor, tracker_noise=tracker_noise)
    rng = np.random.default_rng(random_state)
    robot = _default_robot(robot, rod=False)
    rest = rest_posture(robot)
    demos = []
    for duration in (5.42, 5.90, 6.44):
        t = np.arange(int(round(duration * rate))) / rate
        points = OBSTACLE_VIA_POINTS + np.r_[rng.normal(0, 0.008, (4, 3)), np.zeros((1, 3))]
        times = np.r_[0.0, np.linspace(0.25, 0.75, 3) + rng.normal(0, 0.02, 3), 1.0] * t[-1]
        relative = minimum_jerk_via_points(points, times, t)[0]
        intended = (OBSTACLE_TARGET + relative) @ TASK_ROTATION if is_icub_arm(robot) else \
            robot.forward(rest) + relative - relative[0]
        # Start at the robot's posture for the first sample: reach it before recording.
        q0 = follow_path(robot, np.linspace(robot.forward(rest), intended[0], 50), rest, dt=0.02)["q"][-1]
        envelope = np.sin(np.pi * t / t[-1])[:, None]
        demos.append(_record(robot, rng, t, intended, envelope * _smooth_noise(rng, t, (6.0, 9.0), tremor, 3),
                             None, q0, tracker_noise))
    return demos


def _default_robot(robot, *, rod: bool):
    """``robot``, checked, or the iCub's torso and right arm (holding the rod if ``rod``)."""
    if robot is None:
        return Robot(tool=ICUB_ROD if rod else None)
    if not isinstance(robot, Robot):
        raise MplearnTypeError(f"robot must be a Robot, got {type(robot).__name__}")
    return robot


def save_recording(path: PathLike, demos: Sequence[KinestheticDemo], robot: Robot) -> Path:
    """Write demonstrations as the CSV that :func:`load_recording` reads (see the notes).

    Parameters
    ----------
    path : str or Path
    demos : KinestheticDemo or list of KinestheticDemo
    robot : Robot
        Names the joint columns.
    """
    from mplearn._atomic import atomic_write
    demos = [demos] if isinstance(demos, KinestheticDemo) else list(demos)
    path = Path(path)
    with atomic_write(path) as stream:
        writer = csv.writer(stream)
        writer.writerow(["demo", "t", *robot.joint_names, "x", "y", "z"])
        for index, demo in enumerate(demos):
            robot.check_joints(demo.q, "demo.q")
            for row in zip(demo.t, demo.q, demo.marker):
                writer.writerow([index, f"{row[0]:.6f}", *(f"{v:.8f}" for v in row[1]), *(f"{v:.6f}" for v in row[2])])
    return path


def _recorded_columns(header, joints, marker, name: str) -> tuple[bool, bool]:
    """Check a recording's header; returns whether it has the joint and the marker columns."""
    known = {"t", "demo", *joints, *marker}
    unknown = [column for column in header if column not in known]
    if "t" not in header or unknown:
        problem = f"unknown columns {unknown}" if unknown else "no column 't'"
        raise MplearnValueError(f"{name}: {problem}; expected 't' (s), optionally 'demo', and the joint "
                                f"angles {joints} (rad) and/or the marker 'x', 'y', 'z' (m)")
    has_joints, has_marker = any(j in header for j in joints), any(m in header for m in marker)
    for present, names, what in ((has_joints, joints, "joint"), (has_marker, marker, "marker")):
        missing = [column for column in names if column not in header]
        if present and missing:
            raise MplearnValueError(f"{name}: {what} columns {missing} are missing")
    if not (has_joints or has_marker):
        raise MplearnValueError(f"{name}: needs the joint columns {joints} or the marker columns x, y, z")
    return has_joints, has_marker


def load_recording(path: PathLike, robot: Robot, *, rest: ArrayLike | None = None) -> list[KinestheticDemo]:
    """Read a kinesthetic recording from CSV (see the module notes for the columns).

    Parameters
    ----------
    path : str or Path
    robot : Robot
        The robot that was guided: its joint names and limits check the columns, its
        kinematics fill in what the file lacks.
    rest : array-like, shape (n_joints,), optional
        Start of the inverse kinematics for a marker-only recording; default the
        robot's rest posture.

    Returns
    -------
    list of KinestheticDemo
        One per value of ``demo`` (one in all without that column).

    Raises
    ------
    ValueError
        For a missing ``t``, unknown or incomplete columns, joint angles that look
        like degrees or lie outside the limits, markers that look like millimetres,
        or values that are not numbers.
    """
    path = Path(path)
    if not path.is_file():
        raise MplearnValueError(f"path: no such recording {str(path)!r}")
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    if not rows:
        raise MplearnValueError(f"{path.name}: the recording is empty")
    header = [name.strip() for name in rows[0]]
    joints, marker = list(robot.joint_names), ["x", "y", "z"]
    has_joints, has_marker = _recorded_columns(header, joints, marker, path.name)
    try:
        values = np.array([[float(v) for v in row] for row in rows[1:] if row], dtype=float)
    except ValueError as error:
        raise MplearnValueError(f"{path.name}: a value is not a number ({error})") from None
    if values.ndim != 2 or values.shape[1] != len(header):
        raise MplearnValueError(f"{path.name}: every row needs {len(header)} values")
    column = {name: values[:, i] for i, name in enumerate(header)}
    if has_joints:
        q_all = np.column_stack([column[j] for j in joints])
        for j, name in enumerate(joints):
            if np.nanmax(np.abs(q_all[:, j])) > _MAX_ANGLE:
                raise MplearnValueError(f"{path.name}: column {name!r} reaches {np.nanmax(np.abs(q_all[:, j])):.1f}; "
                                        "joint angles must be radians, not degrees")
            outside = (q_all[:, j] < robot.lower[j] - _LIMIT_SLACK) | (q_all[:, j] > robot.upper[j] + _LIMIT_SLACK)
            if outside.any():
                raise MplearnValueError(f"{path.name}: column {name!r} leaves the joint limits "
                                        f"[{robot.lower[j]:.3f}, {robot.upper[j]:.3f}] rad of {robot.name}")
    if has_marker:
        m_all = np.column_stack([column[m] for m in marker])
        if np.nanmax(np.abs(m_all)) > _MAX_POSITION:
            raise MplearnValueError(f"{path.name}: the marker reaches {np.nanmax(np.abs(m_all)):.1f}; "
                                    "marker positions must be metres, not millimetres")
    groups = column["demo"] if "demo" in column else np.zeros(len(values))
    rest = rest_posture(robot) if rest is None else rest
    demos = []
    for group in np.unique(groups):
        take = groups == group
        t = column["t"][take]
        if has_joints:
            q = np.clip(q_all[take], robot.lower, robot.upper)
            tool = m_all[take] if has_marker else robot.forward(q)
        else:
            tool = m_all[take]
            q = follow_path(robot, tool, rest, dt=float(np.median(np.diff(t))) if len(t) > 1 else 1.0)["q"]
        demos.append(KinestheticDemo(t=t, q=q, marker=tool))
    return demos
