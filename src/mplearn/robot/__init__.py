"""The robot applications of the thesis on a robot from its URDF (default: the iCub).

:class:`Robot` loads a kinematic chain of any URDF with pinocchio (default the
iCub's torso and right arm from ``icub-models``, 10 joints), with forward
kinematics, Jacobians and joint limits; :func:`follow_path` is the inverse
kinematics along a Cartesian path within the joint position and speed limits.
Kinesthetic teach-ins are simulated on the robot or loaded from a recording
(:class:`KinestheticDemo`, :func:`load_recording`). Two applications run on them:

* Sec. 3.6 — :class:`ReachingSkill`: a stable vector field (NiVF) learned from three
  demonstrations around an obstacle (:func:`obstacle_demonstrations`), every
  reproduction executed by the robot.
* Sec. 8.4 — :class:`FishingSkill`: the architecture of Fig. 8.7 (PCA plane,
  bootstrapped primitive sequence, task expansion, inverse kinematics) learned from
  one jerky fishing demonstration (:func:`fishing_demonstration`).

Needs the ``robot`` extra (``pip install 'mplearn[robot]'``: pinocchio, icub-models).

>>> from mplearn.robot import FishingSkill, fishing_demonstration
>>> skill = FishingSkill(random_state=0).fit(fishing_demonstration(0))  # doctest: +SKIP
>>> skill.evaluate()["hook_rmse_mm"]                                     # doctest: +SKIP
"""

from mplearn.robot._icub import (
                                 ICUB_REST,
                                 ICUB_ROD,
                                 OBSTACLE_TARGET,
                                 REACHABLE_OMEGA,
                                 TASK_ROTATION,
                                 THESIS_WORKSPACE,
                                 rest_posture,
)
from mplearn.robot._ik import follow_path
from mplearn.robot._model import DEFAULT_VELOCITY_LIMIT, ICUB, ICUB_CHAIN, Robot, robot_names
from mplearn.robot._plot import plot_postures, plot_reaching, plot_skill
from mplearn.robot._reach import ReachingSkill
from mplearn.robot._skill import FISHING_BOOTSTRAP, FISHING_DECOMPOSITION, FishingSkill
from mplearn.robot._teach import (
                                 FISHING_WAYPOINTS,
                                 OBSTACLE_VIA_POINTS,
                                 KinestheticDemo,
                                 fishing_demonstration,
                                 load_recording,
                                 obstacle_demonstrations,
                                 save_recording,
)

__all__ = ["DEFAULT_VELOCITY_LIMIT", "FISHING_BOOTSTRAP", "FISHING_DECOMPOSITION", "FISHING_WAYPOINTS", "FishingSkill", "ICUB", "ICUB_CHAIN",
           "ICUB_REST", "ICUB_ROD", "KinestheticDemo", "OBSTACLE_TARGET", "OBSTACLE_VIA_POINTS",
           "REACHABLE_OMEGA", "ReachingSkill", "Robot", "TASK_ROTATION", "THESIS_WORKSPACE",
           "fishing_demonstration", "follow_path", "load_recording", "obstacle_demonstrations",
           "plot_postures", "plot_reaching", "plot_skill", "rest_posture", "robot_names", "save_recording"]
