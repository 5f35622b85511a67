"""Sec. 3.6 on the robot: stable reaching around an obstacle, learned from kinesthetic teach-ins.

The hand positions of the demonstrations (forward kinematics of the recorded joint
angles, or the tracked marker) are expressed in the task frame relative to the target
(:data:`~mplearn.robot.TASK_ROTATION`; the target at the origin, as in Fig. 3.12).
An NiVF (Ch. 3) with one of the Lyapunov candidates ``L_q``, ``L_P``, ``L_ELM`` learns
them on Omega; its reproductions from the demonstrations' starts and from random
starts in Omega (Fig. 3.12(b), ``N = 75``) are executed by the robot through inverse
kinematics (:func:`~mplearn.robot.follow_path`), each from the posture that puts the
hand at its start.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._params import Interval, Options
from mplearn._persist import Persistent, array_entry, check_params, meta_number, saved_params
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, Seed
from mplearn.robot._icub import (
    OBSTACLE_TARGET,
    REACHABLE_OMEGA,
    TASK_ROTATION,
    THESIS_WORKSPACE,
    is_icub_arm,
    rest_posture,
)
from mplearn.robot._ik import follow_path
from mplearn.robot._teach import KinestheticDemo, _default_robot
from mplearn.stable._nivf_file import nivf_document, nivf_from_document
from mplearn.trajectory import Trajectory

if TYPE_CHECKING:
    from mplearn.robot._model import Robot

__all__ = ["ReachingSkill"]

_MM = 1000.0
_SOURCES = ("joints", "marker")


class ReachingSkill(Persistent, BaseEstimator):
    """A stable reaching motion of Sec. 3.6 learned from teach-ins and run on the robot.

    Parameters
    ----------
    lyapunov : {"quadratic", "pquadratic", "elm"}, default "elm"
        The candidate (``L_q``, ``L_P``, ``L_ELM``).
    workspace : (array-like, array-like), default THESIS_WORKSPACE
        Omega relative to the target in the task frame (m), where the field is
        stabilised: the thesis's.
    starts : (array-like, array-like), default REACHABLE_OMEGA
        The box inside Omega where the executed random starts are drawn: the part of
        Omega that the robot reaches (the iCub's right hand does not reach all of it).
    source : {"joints", "marker"}, default "joints"
        Learn from the hand positions that the recorded joint angles give, or from
        the tracked marker.
    n_starts : int, default 75
        Random starts in Omega (Fig. 3.12(b)).
    radius : float, default 0.001
        A run has converged when it ends within this distance of the target (m).
    n_hidden, epsilon, lyapunov_epsilon
        ``R = 100``, ``eps_RR = 1e-5`` for the field and for ``L_ELM`` (Sec. 3.6).
    robot : Robot, optional
        Default the iCub's torso and right arm, the hand as end effector.
    random_state : int
        Seeds the networks and the random starts.

    Attributes
    ----------
    model_ : NiVF
    demos_ : list of Trajectory
        The demonstrations in the task frame relative to the target (m).
    fit_seconds_ : float

    A skill learned on the default robot saves and loads (:meth:`save`, :meth:`load`):
    its field (the NiVF's own format), task frame and demonstrations.
    """

    _KIND = "ReachingSkill"

    _constraints = {"source": [Options(*_SOURCES)], "n_starts": [Interval(int, 1, None)]}

    def __init__(self, lyapunov: str = "elm", *, workspace: tuple[ArrayLike, ArrayLike] = THESIS_WORKSPACE,
                 starts: tuple[ArrayLike, ArrayLike] = REACHABLE_OMEGA,
                 source: str = "joints",
                 n_starts: int = 75, radius: float = 0.001, n_hidden: int = 100, epsilon: float = 1e-5,
                 lyapunov_epsilon: float = 1e-5, robot: Robot | None = None, random_state: Seed = 0):
        self.lyapunov = lyapunov
        self.workspace = workspace
        self.starts = starts
        self.source = source
        self.n_starts = n_starts
        self.radius = radius
        self.n_hidden = n_hidden
        self.epsilon = epsilon
        self.lyapunov_epsilon = lyapunov_epsilon
        self.robot = robot
        self.random_state = random_state

    def _to_task(self, positions: np.ndarray) -> np.ndarray:
        """Base-frame positions (n, 3) -> task frame relative to the target."""
        return positions @ self.frame_ - self.origin_

    def _to_base(self, relative: np.ndarray) -> np.ndarray:
        return (relative + self.origin_) @ self.frame_.T

    @single_threaded
    def fit(self, demos: Sequence[KinestheticDemo]) -> ReachingSkill:
        """Learn the field from kinesthetic demonstrations (list of :class:`KinestheticDemo`)."""
        import warnings

        from mplearn.stable import NiVF, lyapunov_learner
        demos = [demos] if isinstance(demos, KinestheticDemo) else list(demos)
        if not demos or not all(isinstance(d, KinestheticDemo) for d in demos):
            raise MplearnTypeError("demos must be KinestheticDemo recordings")
        self.validate_params()
        self.robot_ = _default_robot(self.robot, rod=False)
        hands = [self.robot_.forward(self.robot_.check_joints(d.q, "demo.q")) if self.source == "joints"
                 else d.marker for d in demos]
        if is_icub_arm(self.robot_):
            self.frame_, self.origin_ = TASK_ROTATION, OBSTACLE_TARGET
        else:
            self.frame_, self.origin_ = np.eye(3), np.mean([h[-1] for h in hands], axis=0)
        self.demos_ = [Trajectory(d.t, self._to_task(h)) for d, h in zip(demos, hands)]
        low, high = (np.asarray(b, dtype=float) for b in self.workspace)
        lyapunov = lyapunov_learner(self.lyapunov)
        if "epsilon" in lyapunov.get_params():
            lyapunov.set_params(epsilon=self.lyapunov_epsilon)
        started = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.model_ = NiVF(lyapunov, n_hidden=self.n_hidden, epsilon=self.epsilon,
                               workspace=(low, high), radius=self.radius,
                               n_starts=self.n_starts, on_unstable="ignore",
                               random_state=self.random_state).fit(self.demos_)
        self.fit_seconds_ = time.perf_counter() - started
        return self

    def reproduce(self) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
        """The field's runs from the demonstrations' starts and from random starts.

        Returns
        -------
        demo_runs : list of ndarray, each shape (n_i, 3)
            From each demonstration's start, stopped below 1 mm/s (Alg. 4.3).
        random_runs : list of ndarray, each shape (n_i, 3)
            From ``n_starts`` uniform starts in the ``starts`` box, until within
            ``radius`` of the target or the simulation's end.
        converged : ndarray of bool, shape (n_starts,)
            Whether each random run ends within ``radius`` of the target.
        """
        from mplearn.stable import Box, integrate_field, reproduce
        check_fitted(self, "model_", "fit(demos)")
        model = self.model_
        with np.errstate(all="ignore"):
            demo_runs = reproduce(model.control, self.demos_, tolerance=self.radius)
            box = Box(*(np.asarray(b, dtype=float) + model.target_ for b in self.starts))
            starts = box.sample_interior(np.random.default_rng(self.random_state), self.n_starts)
            paths = integrate_field(model.control, starts, model.sim_dt_, model.sim_steps_)
        distance = np.linalg.norm(paths - model.target_, axis=2)
        converged = np.isfinite(distance[-1]) & (distance[-1] <= self.radius)
        runs = []
        for i in range(self.n_starts):
            inside = np.flatnonzero(distance[:, i] <= self.radius)
            runs.append(paths[: inside[0] + 1 if len(inside) else len(paths), i])
        return demo_runs, runs, converged

    def execute(self, relative_path: np.ndarray) -> dict:
        """Run one path of the task frame (relative to the target) on the robot.

        The robot first moves its hand from the rest posture to the path's start
        (not counted), then follows the path at the field's time step.
        """
        rest = rest_posture(self.robot_)
        path = self._to_base(np.asarray(relative_path, dtype=float))
        approach = follow_path(self.robot_, np.linspace(self.robot_.forward(rest), path[0], 60), rest, dt=0.02)
        return follow_path(self.robot_, path, approach["q"][-1], dt=self.model_.sim_dt_, rest=rest)

    @single_threaded
    def evaluate(self, return_runs: bool = False) -> dict:
        """Measures of Sec. 3.6 for this candidate, with every reproduction executed.

        Returns
        -------
        dict
            ``lyapunov``, ``e_traj`` (Eq. 3.22), ``violation`` (``M``, Eq. 3.17),
            ``stability_ratio`` (share of the executed random starts converged),
            ``stability_ratio_omega`` (the same for as many starts in all of Omega,
            not executed), ``n_starts``,
            ``n_constraints``; of the executions: ``ik_rmse_mm`` (RMS over every
            executed sample of the hand's distance to the reproduced path),
            ``ik_max_mm``, ``ik_share_over_1mm`` (share of the executed samples farther
            than 1 mm: where a run leaves the robot's reach), ``joint_limit_margin_rad`` (smallest distance to a limit),
            ``joint_range_used``, ``joint_speed_used``, ``time_scaling`` (the slowest
            execution against the field's timing); ``fit_seconds``, ``seconds``.
            With ``return_runs``, also ``runs``: the reproductions and executions.
        """
        from mplearn.stable import convergence_share, trajectory_error
        started = time.perf_counter()
        demo_runs, random_runs, converged = self.reproduce()
        model = self.model_
        with np.errstate(all="ignore"):
            omega_share = convergence_share(model.control, model.workspace_, model.target_, dt=model.sim_dt_,
                                            n_steps=model.sim_steps_, n_starts=self.n_starts, radius=self.radius,
                                            random_state=self.random_state)[0]
        executions = [self.execute(path) for path in demo_runs + random_runs]
        errors = np.concatenate([e["position_error"] for e in executions])
        result = {"lyapunov": self.lyapunov, "e_traj": trajectory_error(demo_runs, self.demos_),
                  "violation": float(self.model_.violation_), "stability_ratio": float(np.mean(converged)),
                  "stability_ratio_omega": float(omega_share),
                  "n_starts": int(self.n_starts), "n_constraints": dict(self.model_.n_constraints_),
                  "ik_rmse_mm": _MM * float(np.sqrt(np.mean(errors**2))), "ik_max_mm": _MM * float(errors.max()),
                  "ik_share_over_1mm": float(np.mean(errors > 0.001)),
                  "joint_limit_margin_rad": min(e["limit_margin"] for e in executions),
                  "joint_range_used": max(e["range_used"] for e in executions),
                  "joint_speed_used": max(e["speed_used"] for e in executions),
                  "time_scaling": max(e["time_scaling"] for e in executions),
                  "fit_seconds": self.fit_seconds_, "seconds": self.fit_seconds_ + time.perf_counter() - started}
        if return_runs:
            result["runs"] = {"demo": demo_runs, "random": random_runs, "converged": converged,
                              "executions": executions}
        return result

    # -------------------------------------------------------------- persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The versioned model format: the skill's settings and frame, its NiVF's document inside."""
        check_fitted(self, "model_", "fit(demos)")
        if self.robot is not None:
            raise MplearnValueError("a skill on a robot of one's own cannot be saved (the robot is not data); "
                                    "save the skill learned on the default iCub, or its NiVF (skill.model_.save)")
        field_meta, field_arrays = nivf_document(self.model_)
        arrays = {"frame": self.frame_, "origin": self.origin_,
                  **{f"field_{key}": value for key, value in field_arrays.items()}}
        for i, demo in enumerate(self.demos_):
            arrays[f"demo_t_{i}"], arrays[f"demo_x_{i}"] = demo.t, demo.x
        return {"params": saved_params(self), "field": field_meta, "fit_seconds": self.fit_seconds_}, arrays

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> ReachingSkill:
        """A skill written by :meth:`save`; the field is checked as :meth:`NiVF.load` checks it."""
        from mplearn.stable import NiVF
        params = check_params(cls, meta["params"])
        for key in ("workspace", "starts"):
            if key in params:
                params[key] = tuple(np.asarray(params[key], dtype=float))
        skill = cls(**params)
        skill.robot_ = _default_robot(None, rod=False)
        skill.frame_ = array_entry(arrays, "frame", (3, 3))
        skill.origin_ = array_entry(arrays, "origin", (3,))
        skill.model_ = nivf_from_document(NiVF, meta["field"], {key[len("field_"):]: value for key, value
                                                                in arrays.items() if key.startswith("field_")})
        n = sum(key.startswith("demo_t_") for key in arrays)
        skill.demos_ = [Trajectory(array_entry(arrays, f"demo_t_{i}", (None,)), array_entry(arrays, f"demo_x_{i}", (None, 3)))
                        for i in range(n)]
        skill.fit_seconds_ = meta_number(meta, "fit_seconds", 0)
        return skill

