"""Expected-cost refinement: co-articulation from noisy roll-outs (an extension of Ch. 6).

The text's loop (:class:`~mplearn.coarticulation.Coarticulation`) is linear in the
read-out and has no task in it, so it cannot move the primitive towards the
co-articulated path (``docs/results/fig6_6_ceiling.md``). This loop adds the two
ingredients Sec. 6.1 points at:

* **signal-dependent noise** (Harris & Wolpert 1998): the motor command is perturbed by
  noise that grows with it, and
* **roll-out based optimisation** (Stulp & Schaal 2011, PI^BB with covariance
  adaptation, here the CMA-ES updates it derives from): candidate read-outs,
  perturbations of the current one, are rolled out and the read-out moves towards
  the better ones.

Each candidate is scored by the **mean over several of its noisy roll-outs** of how far
they are from the via points at their passage times and from the goal at the end
(position, and where the hand would drift in the next ``settle`` seconds); nothing
about jerk or smoothness is in the cost. Because the score is the expected error
under the noise, the variance that a larger command induces is paid for; the
minimum-jerk model never enters the loop, it is only the yardstick of ``history_``.
The task fixes a handful of conditions and leaves most directions of the read-out
free; the variance curves the cost in them, so its minimum is unique: for small noise
the path that fulfils the task with the least command variance (Harris & Wolpert's
minimum-variance path). Without noise the search drifts along the free directions
and loses the primitive (``docs/results/fig6_9_expected_cost.md``).

One epoch (all candidates x noise samples in one batched roll-out):

1. ``M`` candidates ``W_k = W + B z_k``, ``z_k ~ N(0, sigma^2 C)`` (CMA-ES, Hansen 2016;
   :class:`~mplearn.coarticulation._cma.Exploration`) in orthonormal coordinates of the
   forcing term: from the SVD ``H = U S V^T`` over the directions that the ridge with
   ``epsilon`` resolves (``S^2 > epsilon``), so a unit step of ``z`` changes ``f = h W``
   by a unit of function norm over the samples. The candidates vary the movement
   after its onset: ``B`` spans only the changes that leave the command at the start,
   ``f(s = 1)``, as it is, and that is pinned to 0 once before the first epoch. The
   primitive starts from rest without a step in its force, as the strokes it was first
   fitted to do (Eq. 5.3 gives ``f(1) = 0`` for any demonstration that starts at rest
   with zero acceleration; the ridge fit of the corner strokes misses it, ELM ``f(1)``
   about 2); without the pin the cost's optimum starts with a force step and lies
   further from minimum jerk (``docs/results/fig6_9_expected_cost.md``).
2. ``L`` noisy roll-outs of each, with the same noise draws for every candidate
   (common random numbers: candidates are compared on the same noise).
3. Costs ``J_k`` = mean of :func:`task_cost` over the ``L``; the best ``M / 2`` are
   recombined with log-rank weights, and the search distribution adapts (CMA-ES
   rank-one and rank-mu updates, cumulative step-size control).
4. The read-out moves ``learning_rate`` of the way to the recombined candidate, by an
   OS-ELM fit (Eq. 5.10-5.11) of that change of the noise-free command (the ridge acts
   on the step, not on the read-out, so it is not shrunk epoch by epoch). A learning
   rate below 1 averages the noisy selection over epochs (Hansen's ``c_m``).
"""

from __future__ import annotations

import time

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._estimator import check_fitted
from mplearn._params import Interval, Options
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, Seed
from mplearn.coarticulation._cma import Exploration
from mplearn.coarticulation._encoding import REGULARISATION
from mplearn.coarticulation._loop import Coarticulation
from mplearn.coarticulation._noise import _check_sigma
from mplearn.coarticulation._response import LinearRollout
from mplearn.elm import OnlineReadout

__all__ = ["LOOPS", "NOISE_MODELS", "ExpectedCostRefinement", "task_cost"]

#: The largest exploration level and settle time (s): beyond it the costs of squared
#: roll-out errors overflow (a settle of 1e308 finished with infinite costs).
_MAX_SETTING = 1e3

NOISE_MODELS = ("command", "states")

#: The refinement loops: the text's (Fig. 6.2, :class:`Coarticulation`) and this one.
LOOPS = ("text", "expected")

#: Seconds after the end at which the goal must still be held (:func:`task_cost`). The
#: text says only that C is reached; 0.2 s is the weight of arriving at rest that serves
#: the grid of Fig. 6.7 (100 of 100 via points >= 0.96, against 72 with 0.1 s;
#: ``docs/results/fig6_7_via_point_grid.md``); 0.1 s is the earlier reading, an option.
SETTLE = 0.2


def task_cost(U: np.ndarray, V: np.ndarray, points: ArrayLike, indices: ArrayLike,
              settle: float = SETTLE) -> np.ndarray:
    """Squared task error of roll-outs: via points at their times, goal at the end.

    ``J = (sum_i |u(t_i) - p_i|^2 + |u(T) - g|^2 + |u(T) + settle v(T) - g|^2) / L^2``
    with ``p_i`` the via points, ``g`` the goal and ``L`` the length of the polygon
    through the points (dimensionless). The last term is where the movement would be
    ``settle`` seconds after its end: reaching the goal means arriving there at rest.

    Parameters
    ----------
    U, V : ndarray, shape (n_steps, n_paths, n_dims)
        Positions and velocities.
    points : ndarray, shape (n_points, n_dims)
        Start, via points, goal.
    indices : sequence of int
        Sample index of each via point.
    settle : float, default :data:`SETTLE` (0.2)
        Seconds; ``settle^2`` weighs the squared end velocity.

    Returns
    -------
    ndarray, shape (n_paths,)
    """
    goal = points[-1]
    length = np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1))
    via = U[list(indices)] - points[1:-1, None, :]
    cost = np.sum(via ** 2, axis=(0, 2))
    cost += np.sum((U[-1] - goal) ** 2, axis=-1) + np.sum((U[-1] + settle * V[-1] - goal) ** 2, axis=-1)
    return cost / length ** 2


class ExpectedCostRefinement(Coarticulation):
    """Co-articulation by expected-cost refinement of the read-out (extension of Ch. 6).

    Same task, DMP, encodings, initial data and measures as
    :class:`~mplearn.coarticulation.Coarticulation`; the epochs differ (see the module
    docstring): ``n_rollouts`` candidate read-outs, each rolled out ``n_samples`` times
    with signal-dependent noise, scored by their mean task error, the read-out refitted
    by OS-ELM towards the better candidates.

    Parameters
    ----------
    encoding : {"elm", "gbf"}, default "elm"
    n_features : int, default 15
    n_epochs : int, default 100
    n_rollouts : int, default 20
        ``M`` candidate read-outs per epoch. Twice the text's ``M``: the cost is noisy, and
        CMA-ES copes with noise by a larger population (measured: 1000 epochs on the single
        via point, five seeds, R^2 0.980 +- 0.003 with 10 candidates, 0.985 +- 0.002 with
        20, every seed >= 0.98; ``docs/results/fig6_7_via_point_grid.md`` for the grid).
    n_samples : int, default 10
        ``L`` noisy roll-outs per candidate.
    noise : float, default 0.3
        Noise level ``sigma``.
    noise_model : {"command", "states"}, default "command"
        ``"command"``: the forcing term (the motor command) is perturbed in proportion
        to its size, ``f^ = f (1 + sigma xi)``, ``xi ~ N(0, 1)`` per time step and
        dimension (Harris & Wolpert 1998). ``"states"``: the hidden states, as in the
        text's Eq. (6.4), ``h^ = h + epsilon``, ``epsilon ~ N(0, diag(theta^2))``,
        ``theta = sigma std(H)``; its variance is a ridge on the read-out, whose
        optimum is far from minimum jerk (``docs/results/fig6_9_expected_cost.md``).
    exploration : float, default 0.5
        Initial CMA-ES step size ``sigma`` of ``z`` (units of the forcing term's function
        norm over the ``n_steps`` samples, i.e. ``exploration / sqrt(n_steps)`` per
        sample on average).
    min_exploration : float, default 0.005
        Floor of the search's largest standard deviation.
    learning_rate : float, default 0.2
        Share of the recombined step the read-out takes per epoch.
    settle : float, default 0.2
        Seconds after the end at which the goal must still be held (see
        :func:`task_cost`): how much arriving at rest counts, against passing B and
        reaching C. A departure from the earlier 0.1 (the text has no such term; it says
        only that C is reached): with 0.1 the noise makes it cheaper to arrive at C still
        moving than to brake, most of all for via points behind the start (the longest,
        fastest B -> C stroke), and the cost's optimum there lies below R^2 0.96 to
        minimum jerk; 0.2 quadruples the price of the end speed. Measured on the grid of
        Fig. 6.7 after 1000 epochs: R^2 >= 0.96 at 72 of 100 via points with 0.1 (2
        trials), 100 of 100 with 0.2 (5 trials); single via point, five seeds, 0.985 and
        0.988 (``docs/results/fig6_7_via_point_grid.md``, ``fig6_9_expected_cost.md``).
        Longer settling (0.5, 1) over-weighs the rest and lowers R^2 again.
    stiffness, n_steps, duration, epsilon, random_state
        As for :class:`~mplearn.coarticulation.Coarticulation`.

    Attributes
    ----------
    history_ : list of dict
        As for :class:`~mplearn.coarticulation.Coarticulation`, plus ``cost`` (mean
        expected task cost of the epoch's candidates) and ``exploration`` (the search's
        root-mean-square standard deviation).
    last_rollouts_ : ndarray, shape (n_samples, n_steps, n_dims)
        The noisy roll-outs of the epoch's best candidate.

    Notes
    -----
    The initial fit uses the noise-free states (``noisy_initial=False``): the noise here
    scores candidates and is never harvested, so it does not regularise the read-out.
    The default noise is larger than the text's: the optimum of the cost hardly depends
    on it (single via point, ELM: R^2 0.9871-0.9878 for sigma from 0.01 to 0.5), but a
    larger noise trades more task error for less variance and curves the cost more
    steeply where the task leaves it flat, and the search converges sooner (after 100
    epochs R^2 0.970 at 0.3, 0.967 at 0.1; ``docs/results/fig6_9_expected_cost.md``).
    With ``noise=0`` the loop runs but drifts (see the module docstring).
    """

    harvest = "clean"
    noisy_initial = False

    def __init__(self, encoding: str = "elm", *, n_features: int = 15, n_epochs: int = 100,
                 n_rollouts: int = 20, n_samples: int = 10, noise: float = 0.3,
                 noise_model: str = "command", exploration: float = 0.5, min_exploration: float = 0.005,
                 learning_rate: float = 0.2, settle: float = SETTLE,
                 stiffness: float = 7.0, n_steps: int = 100, duration: float = 1.0,
                 epsilon: float = REGULARISATION, random_state: Seed = None):
        # not super().__init__: harvest and noisy_initial are fixed here (class attributes),
        # and a scikit-learn estimator's __init__ sets its own parameters only
        self._store_loop_params(encoding, n_features, n_epochs, n_rollouts, noise, stiffness, n_steps,
                                duration, epsilon, random_state)
        self.n_samples = n_samples
        self.noise_model = noise_model
        self.exploration = exploration
        self.min_exploration = min_exploration
        self.learning_rate = learning_rate
        self.settle = settle

    _constraints = {
        **Coarticulation._constraints,
        "noise_model": [Options(*NOISE_MODELS)], "n_samples": [Interval(int, 1, None)],
        "exploration": [Interval(float, 0, _MAX_SETTING)], "min_exploration": [Interval(float, 0, _MAX_SETTING)],
        "settle": [Interval(float, 0, _MAX_SETTING)],
        "learning_rate": [Interval(float, 0, 1, closed="right")],
    }

    def _prepare(self) -> None:
        """Search basis and distribution for the states drawn by ``fit``; pin the onset.

        The basis spans the read-out changes that (a) the ridge with ``epsilon``
        resolves (``S^2 > epsilon``) and (b) leave the command at the onset,
        ``f(s = 1)``, as it is; it is orthonormal in the function norm of ``H dW``.
        Before the first epoch the initial read-out is moved, by the smallest change of
        ``f`` in (a), to ``f(s = 1) = 0`` (epoch 0 of ``history_`` is measured after it).
        """
        H = self._H
        U, S, Vt = np.linalg.svd(H, full_matrices=False)
        keep = S ** 2 > self.epsilon
        onset = U[0, keep]                                      # f(s = 1) = onset @ z
        to_coef = Vt[keep].T / S[keep]                          # (R, r): unit z -> unit norm of H dW
        complement = np.linalg.svd(np.eye(len(onset)) - np.outer(onset, onset) / (onset @ onset))[0][:, :-1]
        self._basis = to_coef @ complement                      # (R, r - 1)
        # OS-ELM fit (Eq. 5.10-5.11) of a fresh read-out to the command change H dW of each
        # basis direction: the fit is linear in its targets, so fitting a step is one product
        readout = OnlineReadout(H.shape[1], self._basis.shape[1], self.epsilon).update(H, H @ self._basis)
        self._refit = readout.W                                 # (R, r - 1)
        self._basis_of = H
        n = self.n_steps
        via = [int(i) for i in np.rint(self.times_[1:-1] / self.duration * (n - 1))]
        self._cost_response = LinearRollout.of_dmp(self.points_[0], self.points_[-1], n, self.duration,
                                                   self.stiffness, positions=via + [n - 1], velocities=[n - 1])
        self._search = Exploration(complement.shape[1] * self.points_.shape[1], self.n_rollouts,
                                   self.exploration, self.min_exploration)
        if self.n_epochs_ == 0:
            start = self._H[0] @ self.coef_                     # f(s = 1), (d,)
            self.coef_ = self.coef_ - np.outer(to_coef @ onset, start) / (onset @ onset)
            self.coef_.setflags(write=False)
            self.history_[0] = self._measure(0, None)

    @single_threaded
    def refine(self, n_epochs: int = 1) -> ExpectedCostRefinement:
        """Run ``n_epochs`` more epochs of candidate roll-outs and refinement."""
        check_fitted(self, "coef_", "fit(points)")
        if isinstance(n_epochs, bool) or not isinstance(n_epochs, (int, np.integer)) or n_epochs < 1:
            raise MplearnValueError(f"n_epochs must be an integer >= 1, got {n_epochs!r}")
        if getattr(self, "_basis_of", None) is not self._H:
            self._prepare()
        clock = time.perf_counter()
        for _ in range(int(n_epochs)):
            self._epoch()
        self.seconds_ += time.perf_counter() - clock
        return self

    def rollout(self, n_rollouts: int | None = None, noise: float | None = None,
                random_state: Seed = None) -> np.ndarray:
        """Roll the current primitive out under this loop's noise model; the model is not changed.

        As :meth:`Coarticulation.rollout`, but with ``noise_model="command"`` the noise
        multiplies the command, ``f^ = f (1 + sigma xi)``.

        Returns
        -------
        ndarray, shape (n_rollouts, n_steps, n_dims)
        """
        if self.noise_model == "states" or not noise:
            return super().rollout(n_rollouts, noise, random_state)
        sigma = _check_sigma(noise)
        n_rollouts = self.n_samples if n_rollouts is None else int(n_rollouts)
        xi = np.random.default_rng(random_state).standard_normal((self.n_steps, n_rollouts, self.points_.shape[1]))
        f = (self._H @ self.coef_)[:, None, :] * (1.0 + sigma * xi)
        return np.swapaxes(self._linear()(f), 0, 1)

    def trajectory(self) -> np.ndarray:
        """The noise-free roll-out of the current primitive, shape (n_steps, n_dims)."""
        check_fitted(self, "coef_", "fit(points)")
        return self._linear()((self._H @ self.coef_)[:, None, :])[:, 0]

    def _linear(self) -> LinearRollout:
        """The exact linear roll-out of this task's DMP (all positions), built once per ``fit``."""
        if getattr(self, "_linear_of", None) is not self.points_:
            self._response = LinearRollout.of_dmp(self.points_[0], self.points_[-1], self.n_steps,
                                                  self.duration, self.stiffness)
            self._linear_of = self.points_
        return self._response

    def _epoch(self) -> None:
        rng, H, M, L = self._rng, self._H, self.n_rollouts, self.n_samples
        n, d = self.n_steps, self.points_.shape[1]
        r = self._basis.shape[1]
        z = self._search.ask(rng, M).reshape(M, r, d)                                    # (M, r, d)
        coef = self.coef_[None] + np.einsum("rj,kjd->krd", self._basis, z)               # (M, R, d)
        f = np.swapaxes(H @ coef, 0, 1)                                                  # (n, M, d)
        # all candidates x noise samples at once, and only the samples the cost reads:
        # positions at the via points and the end, the velocity at the end
        if self.noise_model == "command":
            xi = self.noise * rng.standard_normal((n, L, d))                             # f^ = f (1 + xi)
            read = self._cost_response.under_command_noise(f, xi).reshape(-1, M * L, d)
        else:
            states = H[:, None, :] + rng.standard_normal((n, L, H.shape[1])) * self.theta_
            noisy = np.einsum("nlr,krd->nkld", states, coef).reshape(n, M * L, d)
            read = self._cost_response(noisy)
        n_via = len(self.points_) - 2
        cost = task_cost(read[:-1], read[-1:], self.points_, range(n_via), self.settle).reshape(M, L).mean(axis=1)
        step = self.learning_rate * self._search.tell(z.reshape(M, -1), cost).reshape(r, d)
        # the OS-ELM refit of the change of the noise-free command towards the recombined
        # better candidates (``_refit``); the ridge acts on the step, not on the read-out
        self.coef_ = self.coef_ + self._refit @ step
        self.coef_.setflags(write=False)
        best = int(cost.argmin())
        if self.noise_model == "command":
            noisy = f[:, best, None, :] * (1.0 + xi)
        else:
            noisy = noisy[:, best * L:(best + 1) * L]
        self.last_rollouts_ = np.swapaxes(self._linear()(noisy), 0, 1)
        self.n_epochs_ += 1
        record = self._measure(self.n_epochs_, self.last_rollouts_)
        record["cost"] = float(cost.mean())
        record["exploration"] = float(self._search.sigma * np.sqrt(np.mean(np.diag(self._search.C))))
        self.history_.append(record)
