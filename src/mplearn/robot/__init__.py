"""The robotic application of Sec. 8.4: a tool skill learned from kinesthetic teaching.

The iCub of the thesis is replaced by a simulated five-joint arm holding a fishing rod
(:class:`Arm`), and the teach-in by a simulated, jerky human guidance of it
(:func:`fishing_demonstration`). :class:`FishingSkill` runs the architecture of
Fig. 8.7: a PCA plane of the marker path, a primitive library bootstrapped from it
(Ch. 8), a learned task expansion to the end-effector pose and inverse kinematics.

>>> from mplearn.robot import FishingSkill, fishing_demonstration
>>> skill = FishingSkill(random_state=0).fit(fishing_demonstration(0))  # doctest: +SKIP
>>> skill.evaluate()["hook_rmse"]                                        # doctest: +SKIP
"""

from mplearn.robot._arm import Arm
from mplearn.robot._plot import plot_skill
from mplearn.robot._skill import FishingSkill
from mplearn.robot._teach import FISHING_WAYPOINTS, KinestheticDemo, fishing_demonstration, path_rmse

__all__ = ["Arm", "FISHING_WAYPOINTS", "FishingSkill", "KinestheticDemo", "fishing_demonstration", "path_rmse",
           "plot_skill"]
