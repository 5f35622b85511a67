"""The motion skill architecture of Sec. 8.4 (Fig. 8.7): from a teach-in to robot commands.

Three representational levels, each learned from the one demonstration:

* **Movement primitive sequence** — the marker path is projected onto its plane of
  largest variance by a PCA (scikit-learn), and a primitive library is bootstrapped
  from that 2-D path, starting from the straight primitive (Ch. 8; Tab. 8.1 with the
  error margin ``epsilon = 0.075`` of Sec. 8.4). The skill is the decomposition: the
  sequence of placed primitives.
* **Task expansion** — the 2-D target is lifted back to 3-D by the PCA, then mapped to
  the arm's end-effector pose (hand position and rod direction) by a feed-forward
  network learned from the recorded joint angles and marker positions (an ELM; the
  thesis's network of Reinhart et al. 2012 learns the same map).
* **Inverse kinematics** — damped least squares on the arm (:class:`Arm`), in place of
  the iCub's Cartesian controller.
"""

from __future__ import annotations

import time

import numpy as np

from mplearn._threads import single_threaded
from mplearn.bootstrap import Bootstrapper, BootstrapLibrary
from mplearn.elm import ELMRegressor
from mplearn.robot._arm import Arm
from mplearn.robot._teach import KinestheticDemo, path_rmse
from mplearn.trajectory import arc_length_path, cumulative_arc_length

__all__ = ["FishingSkill"]


class FishingSkill:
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
    arm : Arm, optional
    random_state : int, Generator or None
        Seeds the bootstrapping and the task-expansion ELM.

    Attributes
    ----------
    pca_ : sklearn.decomposition.PCA
        The plane of the movement (2 components of the marker positions).
    expansion_ : ELMRegressor
        Marker position (3,) -> hand position and rod direction (6,).
    bootstrapper_ : Bootstrapper
        With ``library_``, ``history_`` and ``result_``.
    initial_ : Decomposition
        The decomposition with only the straight primitive (Fig. 8.8(a)).
    decomposition_ : Decomposition
        The decomposition with the bootstrapped library (Fig. 8.8(b)).
    """

    def __init__(self, iterations: int = 4, *, error_margin: float = 0.075, n_hidden: int = 60,
                 arm: Arm | None = None, random_state=None):
        self.iterations = iterations
        self.error_margin = error_margin
        self.n_hidden = n_hidden
        self.arm = arm
        self.random_state = random_state

    @single_threaded
    def fit(self, demo: KinestheticDemo) -> "FishingSkill":
        """Learn the PCA plane, the task expansion and the primitive library from ``demo``."""
        from sklearn.decomposition import PCA

        if not isinstance(demo, KinestheticDemo):
            raise TypeError(f"demo must be a KinestheticDemo, got {type(demo).__name__}")
        self.arm_ = Arm() if self.arm is None else self.arm
        rng = np.random.default_rng(self.random_state)
        self.demo_ = demo
        self.pca_ = PCA(n_components=2).fit(demo.marker)
        self.plane_path_ = self.pca_.transform(demo.marker)
        self.expansion_ = ELMRegressor(self.n_hidden, epsilon=1e-8,
                                       random_state=int(rng.integers(2**31 - 1)))
        self.expansion_.fit(demo.marker, self.arm_.task(demo.q))
        self.bootstrapper_ = Bootstrapper(self.iterations, error_margin=self.error_margin,
                                          random_state=int(rng.integers(2**31 - 1)))
        self.bootstrapper_._check_params()      # bad parameters fail before any decomposition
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

    @single_threaded
    def execute(self, decomposition=None) -> dict:
        """Run the skill on the arm: primitive sequence -> task expansion -> IK.

        Parameters
        ----------
        decomposition : Decomposition, optional
            The sequence to execute; default the bootstrapped one.

        Returns
        -------
        dict
            ``plane`` (n, 2): the reproduced sequence in the movement plane (m);
            ``targets`` (n, 3): lifted to 3-D; ``q`` (n, 5): the executed joint angles;
            ``hook`` (n, 3): the hook's path they give (m).
        """
        if not hasattr(self, "decomposition_"):
            raise ValueError("this FishingSkill is not fitted yet; call fit(demo) first")
        decomposition = self.decomposition_ if decomposition is None else decomposition
        plane = self._timed(decomposition.reproduce())
        targets = self.pca_.inverse_transform(plane)
        q = self.arm_.inverse(self.expansion_.predict(targets), self.demo_.q[0])
        return {"plane": plane, "targets": targets, "q": q, "hook": self.arm_.hook(q)}

    def evaluate(self) -> dict:
        """Errors of each level of the architecture, in millimetres, and the library.

        Returns
        -------
        dict
            ``n_segments_initial``, ``n_segments`` (Fig. 8.8 (a) and (b)), ``n_library``,
            ``decomposition_rmse`` (bootstrapped sequence against the projected
            demonstration, in the plane), ``projection_rmse`` (the marker against its
            PCA reconstruction), ``tracking_rmse`` (executed hook against the targets
            it was given: task expansion and IK), ``hook_rmse`` (executed hook against
            the demonstrated marker), ``hook_rmse_initial`` (the same for the straight
            primitives of Fig. 8.8(a)), ``intended_rmse`` and ``intended_rmse_initial``
            (the same against the path the teacher meant, without tremor and noise; only
            when the demonstration has it), ``bootstrap_seconds``, ``execute_seconds``.
        """
        started = time.perf_counter()
        run, initial = self.execute(), self.execute(self.initial_)
        marker = self.demo_.marker
        mm = 1000.0
        reconstruction = self.pca_.inverse_transform(self.plane_path_)
        result = {
            "n_segments_initial": self.initial_.n_segments,
            "n_segments": self.decomposition_.n_segments,
            "n_library": len(self.bootstrapper_.library_),
            "decomposition_rmse": mm * path_rmse(run["plane"], self.plane_path_),
            "projection_rmse": mm * float(np.sqrt(np.mean(np.sum((marker - reconstruction) ** 2, axis=1)))),
            "tracking_rmse": mm * float(np.sqrt(np.mean(np.sum((run["hook"] - run["targets"]) ** 2, axis=1)))),
            "hook_rmse": mm * path_rmse(run["hook"], marker),
            "hook_rmse_initial": mm * path_rmse(initial["hook"], marker),
            "bootstrap_seconds": self.bootstrapper_.result_.seconds,
        }
        if self.demo_.intended is not None:
            result["intended_rmse"] = mm * path_rmse(run["hook"], self.demo_.intended)
            result["intended_rmse_initial"] = mm * path_rmse(initial["hook"], self.demo_.intended)
        result["execute_seconds"] = time.perf_counter() - started
        return result
