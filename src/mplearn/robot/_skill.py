"""The motion skill architecture of Sec. 8.4 (Fig. 8.7): from a teach-in to robot commands.

Three representational levels, each learned from the one demonstration:

* **Movement primitive sequence** — the marker path is projected onto its plane of
  largest variance by a PCA (scikit-learn), and a primitive library is bootstrapped
  from that 2-D path, starting from the straight primitive (Ch. 8; Tab. 8.1 with the
  error margin ``epsilon = 0.075`` of Sec. 8.4). The skill is the decomposition: the
  sequence of placed primitives.
* **Task expansion** — the 2-D target is lifted back to 3-D by the PCA, then mapped to
  the end effector's pose (the hand's position and orientation) by a feed-forward
  network learned from the recorded joint angles and marker positions (an ELM; the
  thesis's network of Reinhart et al. 2012 learns the same map).
* **Inverse kinematics** — :func:`~mplearn.robot.follow_path` on the robot (default
  the iCub's torso and right arm), in place of the iCub's Cartesian controller.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn import metrics
from mplearn._errors import MplearnTypeError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, Seed
from mplearn.bootstrap import BootstrapLibrary, Bootstrapper, margin_decomposer
from mplearn.elm import ELMRegressor
from mplearn.robot._ik import follow_path
from mplearn.robot._teach import KinestheticDemo, _default_robot
from mplearn.trajectory import arc_length_path, cumulative_arc_length

if TYPE_CHECKING:
    from mplearn.decompose import Decomposition
    from mplearn.robot._model import Robot

__all__ = ["FISHING_BOOTSTRAP", "FISHING_DECOMPOSITION", "FishingSkill"]

#: The bootstrapping parameters of Sec. 8.4: Tab. 8.1, "only the error margin epsilon is
#: slightly increased to cope with the noise in the data" (0.075, the skill's ``error_margin``,
#: decomposed by :func:`~mplearn.bootstrap.margin_decomposer` with ``FISHING_DECOMPOSITION``);
#: given explicitly so that the skill does not change with the library's defaults: the grow
#: cycle of Fig. 8.1 with the final polish (``CYCLES["payoff"]``), as ``fig8_8_robot_fishing`` measured it.
FISHING_BOOTSTRAP: dict[str, Any] = {"theta": 0.98, "life": 1, "n_hidden": 15, "regularization": 1e-10,
                     "input_scaling": 1.0, "bias_scaling": 1.0, "stiffness": 20.0, "n_steps": 200,
                     "n_points": 100, "fit_target": "forcing", "chunks": "reproduction",
                     "strategy": "grow", "polish_rounds": 3, "patience": None}
FISHING_DECOMPOSITION: dict[str, Any] = {"reach": 2, "criterion": "pmse", "n_points": 100}

_MM = 1000.0


_PATH_POINTS = 500  # arc-length points of the path comparisons (Sec. 8.3.2)


def path_rmse(x, reference) -> float:
    """:func:`mplearn.metrics.path_rmse` at ``_PATH_POINTS`` points (units of ``x``)."""
    return metrics.path_rmse(x, reference, n_points=_PATH_POINTS)


class FishingSkill(BaseEstimator):
    """Learn a tool skill from one kinesthetic demonstration (Sec. 8.4, Fig. 8.7-8.9).

    Parameters
    ----------
    iterations : int, default 4
        Bootstrapping cycles (Sec. 8.4.2: the compact decomposition after 4).
    error_margin : float, default 0.075
        ``epsilon`` of Tab. 8.1 for Sec. 8.4, raised from 0.025 "to cope with the noise
        in the data".
    n_hidden : int, default 60
        Hidden neurons of the task-expansion ELM.
    robot : Robot, optional
        The robot holding the tool, whose tool point is the hook; default the iCub's
        torso and right arm with the rod (:data:`~mplearn.robot.ICUB_ROD`).
    random_state : int, Generator or None
        Seeds the bootstrapping and the task-expansion ELM.

    Attributes
    ----------
    pca_ : sklearn.decomposition.PCA
        The plane of the movement (2 components of the marker positions).
    expansion_ : ELMRegressor
        Marker position (3,) -> hand position (3,) and orientation (3,: rotation
        vector from the demonstration's mean orientation).
    bootstrapper_ : Bootstrapper
        With ``library_``, ``history_`` and ``result_``.
    initial_ : Decomposition
        The decomposition with only the straight primitive (Fig. 8.8(a)).
    decomposition_ : Decomposition
        The decomposition with the bootstrapped library (Fig. 8.8(b)).
    """

    def __init__(self, iterations: int = 4, *, error_margin: float = 0.075, n_hidden: int = 60,
                 robot: Robot | None = None, random_state: Seed = None):
        self.iterations = iterations
        self.error_margin = error_margin
        self.n_hidden = n_hidden
        self.robot = robot
        self.random_state = random_state

    @single_threaded
    def fit(self, demo: KinestheticDemo) -> FishingSkill:
        """Learn the PCA plane, the task expansion and the primitive library from ``demo``."""
        import pinocchio as pin
        from sklearn.decomposition import PCA

        if not isinstance(demo, KinestheticDemo):
            raise MplearnTypeError(f"demo must be a KinestheticDemo, got {type(demo).__name__}")
        decomposer = margin_decomposer(self.error_margin, **FISHING_DECOMPOSITION)   # checks error_margin
        self.robot_ = _default_robot(self.robot, rod=True)
        self.robot_.check_joints(demo.q, "demo.q")
        rng = np.random.default_rng(self.random_state)
        self.demo_ = demo
        self.pca_ = PCA(n_components=2).fit(demo.marker)
        self.plane_path_ = self.pca_.transform(demo.marker)
        hook, rotation = self.robot_.pose(demo.q)
        hand = hook - rotation @ self.robot_.tool
        self.mean_rotation_ = _mean_rotation(rotation)
        turn = np.array([pin.log3(self.mean_rotation_.T @ R) for R in rotation])
        self.expansion_ = ELMRegressor(self.n_hidden, epsilon=1e-8, random_state=int(rng.integers(2**31 - 1)))
        self.expansion_.fit(demo.marker, np.hstack([hand, turn]))
        self.bootstrapper_ = Bootstrapper(self.iterations, decomposer=decomposer,
                                          random_state=int(rng.integers(2**31 - 1)), **FISHING_BOOTSTRAP)
        self.initial_ = self.bootstrapper_.decompose(self.plane_path_, BootstrapLibrary())[0]
        self.bootstrapper_.fit(self.plane_path_)
        self.decomposition_ = self.bootstrapper_.result_.decompositions[0]
        return self

    def _timed(self, path: np.ndarray) -> np.ndarray:
        """Sample a path at the demonstration's times: the demo's arc-length fraction at
        each sample picks the point at the same fraction of ``path``, shape (n_steps, d)."""
        fraction = cumulative_arc_length(self.plane_path_)
        fraction = fraction / fraction[-1]
        fine = arc_length_path(path, 2000)
        grid = np.linspace(0.0, 1.0, len(fine))
        return np.column_stack([np.interp(fraction, grid, fine[:, k]) for k in range(fine.shape[1])])

    def expand(self, targets: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Task expansion: hook targets (n, 3) -> hand pose and the hook it implies.

        Returns
        -------
        hook : ndarray, shape (n, 3)
            Where the predicted hand pose puts the hook (m).
        rotation : ndarray, shape (n, 3, 3)
            The predicted hand orientation.
        """
        import pinocchio as pin
        predicted = self.expansion_.predict(np.asarray(targets, dtype=float))
        rotation = np.array([self.mean_rotation_ @ pin.exp3(w) for w in predicted[:, 3:]])
        return predicted[:, :3] + rotation @ self.robot_.tool, rotation

    @single_threaded
    def execute(self, decomposition: Decomposition | None = None) -> dict:
        """Run the skill on the robot: primitive sequence -> task expansion -> IK.

        Parameters
        ----------
        decomposition : Decomposition, optional
            The sequence to execute; default the bootstrapped one.

        Returns
        -------
        dict
            ``plane`` (n, 2): the reproduced sequence in the movement plane (m);
            ``targets`` (n, 3): lifted to 3-D; ``commanded`` (n, 3): the hook that the
            task expansion's hand pose implies; ``hook`` (n, 3): the hook the executed
            joint angles give; ``ik``: the result of :func:`follow_path` (``q``,
            margins, timing).
        """
        check_fitted(self, "decomposition_", "fit(demo)")
        decomposition = self.decomposition_ if decomposition is None else decomposition
        plane = self._timed(decomposition.reproduce())
        targets = self.pca_.inverse_transform(plane)
        commanded, rotation = self.expand(targets)
        ik = follow_path(self.robot_, commanded, self.demo_.q[0], dt=float(np.median(np.diff(self.demo_.t))),
                         rotations=rotation)
        return {"plane": plane, "targets": targets, "commanded": commanded, "hook": ik["reached"], "ik": ik}

    def evaluate(self) -> dict:
        """Errors of each level of the architecture, in millimetres, and the library.

        Returns
        -------
        dict
            ``n_segments_initial``, ``n_segments`` (Fig. 8.8 (a) and (b)), ``n_library``;
            the hook path's errors in mm at every stage: ``projection_rmse_mm`` (marker
            against its PCA-plane reconstruction), ``decomposition_rmse_mm`` (the
            bootstrapped sequence against the projected demonstration, in the plane),
            ``expansion_rmse_mm`` (the hook that the expanded hand pose implies against
            the 3-D target), ``ik_rmse_mm`` and ``ik_max_mm`` (the executed hook against
            that commanded hook), ``hook_rmse_mm`` (executed hook against the
            demonstrated marker, at equal arc-length steps), ``hook_rmse_initial_mm``
            (the same for the straight primitives of Fig. 8.8(a)), ``intended_rmse_mm``
            and ``intended_rmse_initial_mm`` (against the path the teacher meant; only
            when the demonstration has it); the joint limits: ``joint_limit_margin_rad``
            (smallest distance to a limit), ``joint_range_used`` and ``joint_speed_used``
            (largest shares, at most 1), ``time_scaling``; ``bootstrap_seconds``,
            ``execute_seconds``.
        """
        started = time.perf_counter()
        run, initial = self.execute(), self.execute(self.initial_)
        marker = self.demo_.marker
        ik = run["ik"]
        result = {
            "n_segments_initial": self.initial_.n_segments,
            "n_segments": self.decomposition_.n_segments,
            "n_library": len(self.bootstrapper_.library_),
            "projection_rmse_mm": _MM * metrics.rmse(marker, self.pca_.inverse_transform(self.plane_path_)),
            "decomposition_rmse_mm": _MM * path_rmse(run["plane"], self.plane_path_),
            "expansion_rmse_mm": _MM * metrics.rmse(run["commanded"], run["targets"]),
            "ik_rmse_mm": _MM * metrics.rmse(run["hook"], run["commanded"]),
            "ik_max_mm": _MM * float(ik["position_error"].max()),
            "ik_rotation_max_deg": float(np.rad2deg(ik["rotation_error"].max())),
            "hook_rmse_mm": _MM * path_rmse(run["hook"], marker),
            "hook_rmse_initial_mm": _MM * path_rmse(initial["hook"], marker),
        }
        if self.demo_.intended is not None:
            result["intended_rmse_mm"] = _MM * path_rmse(run["hook"], self.demo_.intended)
            result["intended_rmse_initial_mm"] = _MM * path_rmse(initial["hook"], self.demo_.intended)
        result.update({"joint_limit_margin_rad": ik["limit_margin"], "joint_range_used": ik["range_used"],
                       "joint_speed_used": ik["speed_used"], "time_scaling": ik["time_scaling"],
                       "bootstrap_seconds": self.bootstrapper_.result_.seconds,
                       "execute_seconds": time.perf_counter() - started})
        return result


def _mean_rotation(rotations: np.ndarray) -> np.ndarray:
    """The rotation nearest to the mean of rotation matrices (projection by SVD), shape (3, 3)."""
    u, _, vt = np.linalg.svd(np.mean(rotations, axis=0))
    return u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt
