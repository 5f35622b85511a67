"""Where the thesis's two experiments happen on the iCub: postures, the rod, the task frame.

The iCub's ``root_link`` frame points ``x`` backwards and ``y`` to the robot's right;
the experiments are described in a *task frame* in front of the robot: ``x``
forwards, ``y`` to the robot's left, ``z`` up (metres), the frame of Omega in
Sec. 3.6. :data:`TASK_ROTATION` maps one to the other (it is its own inverse).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from mplearn.robot._model import Robot

__all__ = ["ICUB_REST", "ICUB_ROD", "OBSTACLE_TARGET", "REACHABLE_OMEGA", "TASK_ROTATION",
           "THESIS_WORKSPACE", "fishing_plane", "is_icub_arm", "rest_posture"]

#: root_link axes -> task axes (x forwards, y left, z up); symmetric and its own inverse.
TASK_ROTATION = np.diag([-1.0, -1.0, 1.0])

#: Torso upright, the right upper arm forwards and out, the elbow bent, the hand in
#: front of the belly: (torso pitch, roll, yaw, shoulder pitch, roll, yaw, elbow,
#: wrist pro-supination, pitch, yaw), rad.
ICUB_REST = np.array([0.0, 0.0, 0.0, -0.6, 0.5, 0.3, 1.2, 0.0, 0.0, 0.0])

#: The fishing rod's hook in the ``r_hand`` frame (m): 0.35 m from the grip; at
#: :data:`ICUB_REST` the rod points forwards, a little up and to the right.
ICUB_ROD = np.array([-0.33, 0.082, 0.084])

#: Sec. 3.6: the demonstrations end left of the tower, at this point of the task
#: frame (m); the learned fields use positions relative to it (the target at 0).
OBSTACLE_TARGET = np.array([0.21, 0.07, 0.03])

#: Omega of Sec. 3.6 relative to the target: [-0.05, 0.1] x [-0.5, 0.25] x [-0.05, 0.2] m.
THESIS_WORKSPACE = (np.array([-0.05, -0.5, -0.05]), np.array([0.1, 0.25, 0.2]))
#: The part of it that the iCub's right hand reaches, where the executed random starts
#: are drawn: the thesis's Omega is 0.75 m wide, the hand reaches about 0.57 m across
#: at the table (``y`` cut to [-0.45, 0.12]).
REACHABLE_OMEGA = (np.array([-0.05, -0.45, -0.05]), np.array([0.1, 0.12, 0.2]))


_ICUB_ARM = ["torso_pitch", "torso_roll", "torso_yaw", "r_shoulder_pitch", "r_shoulder_roll",
             "r_shoulder_yaw", "r_elbow", "r_wrist_prosup", "r_wrist_pitch", "r_wrist_yaw"]


def is_icub_arm(robot) -> bool:
    """Whether ``robot`` is an iCub's torso and right arm (the joints of :data:`ICUB_REST`)."""
    return robot.joint_names == _ICUB_ARM and robot.base == "root_link"


def rest_posture(robot: Robot) -> np.ndarray:
    """:data:`ICUB_REST` for the iCub's torso and right arm, else the middle of the joint ranges."""
    return np.clip(ICUB_REST, robot.lower, robot.upper) if is_icub_arm(robot) else robot.middle


def fishing_plane(robot) -> np.ndarray:
    """Two unit axes of the fishing motion's plane in the base frame, shape (2, 3).

    On the iCub: forwards and a little to the right, and up (task frame). On another
    robot: the base frame's ``x`` and ``z``.
    """
    if not is_icub_arm(robot):
        return np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    forwards = np.array([1.0, -0.3, 0.0]) / np.hypot(1.0, 0.3)
    return np.vstack([TASK_ROTATION @ forwards, [0.0, 0.0, 1.0]])
