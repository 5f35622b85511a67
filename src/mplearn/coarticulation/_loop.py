"""The semi-supervised co-articulation loop of Fig. 6.2 (Sec. 6.2.2).

(1) Initial data: ``M`` roll-outs of straight minimum-jerk strokes that stop at every
    via point (A -> B -> C, Fig. 6.3; :func:`mplearn.data.compose_strokes`).
(2) Learning: one DMP with Park's transformation system (Eq. 5.1; ``K = 7``,
    ``D = 2 sqrt(K)``, linear canonical system Eq. 5.2, fixed duration) whose forcing
    term ``f(s) = h(s) W`` (Eq. 6.1 or 6.2-6.3) is fitted by OS-ELM (Eq. 5.10-5.13)
    to the targets of Eq. (5.3) computed from the recorded trajectories.
(3) Exploration: the DMP generates ``M`` new roll-outs with signal-dependent noise on
    its hidden states (Eq. 6.4), all ``M`` in one vectorised batch; their states and
    trajectories are harvested and refine the same read-out in (2).

One epoch is (2) + (3). The minimum-jerk trajectory through the same points at the
same passage times (Eq. 6.5) is the baseline the evolving primitive is compared with.
"""

from __future__ import annotations

import time

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._params import POSITIVE, Interval, Options
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, Seed
from mplearn.coarticulation._encoding import ENCODINGS, REGULARISATION, make_encoding
from mplearn.coarticulation._measures import target_distance, via_timing
from mplearn.coarticulation._noise import _check_sigma, noise_scale
from mplearn.data._synthetic import compose_strokes, minimum_jerk_via_points
from mplearn.dmp import ELMFeatures, GaussianBasis, coupling, forcing_residual, integrate, phase, system_gains
from mplearn.elm import OnlineReadout
from mplearn.metrics import r_squared

__all__ = ["Coarticulation", "HARVESTS", "forcing_targets", "integrate_forcing", "noisy_rollouts"]

HARVESTS = ("rollout", "fresh", "clean")


def noisy_rollouts(features: ELMFeatures | GaussianBasis, coef: ArrayLike, start: ArrayLike, goal: ArrayLike,
                   theta: ArrayLike, n_rollouts: int, *, n_steps: int = 100, duration: float = 1.0,
                   stiffness: float = 7.0, random_state: Seed = None) -> tuple[np.ndarray, np.ndarray]:
    """``M`` roll-outs of a Park DMP with signal-dependent noise on its hidden states.

    At every time step and for every roll-out the forcing term is ``f = h^(s) W`` with
    ``h^(s) = h(s) + epsilon``, ``epsilon ~ N(0, diag(theta^2))`` (Eq. 6.4), and drives
    ``tau^2 u'' = K (g - u) - D tau u' + K (f(s) - s (g - u0))`` (Eq. 5.1), integrated
    exactly for inputs linear between the samples (:func:`mplearn.dmp.integrate`), all
    roll-outs at once.

    Parameters
    ----------
    features : ELMFeatures or GaussianBasis
        ``states(s)`` of shape (n, R).
    coef : ndarray, shape (R, n_dims)
        The read-out ``W``.
    start, goal : array-like, shape (n_dims,)
    theta : array-like, shape (R,)
        Per-neuron noise standard deviation (0: noise-free).
    n_rollouts : int
    n_steps : int, default 100
        Samples from ``t = 0`` to ``t = duration``.
    duration : float, default 1
        ``tau`` (seconds); fixed for every roll-out (Sec. 6.2.2).
    stiffness : float, default 7
        ``K``; ``D = 2 sqrt(K)``.
    random_state : int, numpy.random.Generator or None

    Returns
    -------
    U : ndarray, shape (n_rollouts, n_steps, n_dims)
        Positions.
    states : ndarray, shape (n_steps, n_rollouts, R)
        The noisy hidden states ``h^`` that drove them.
    """
    rng = np.random.default_rng(random_state)
    K, D = system_gains("park", stiffness)
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    t = np.linspace(0.0, duration, n_steps)
    s = phase(t, duration, "linear")
    H = features.states(s)
    theta, coef = np.asarray(theta, dtype=float), np.asarray(coef, dtype=float)
    if coef.shape != (H.shape[1], start.size) or goal.shape != start.shape:
        raise MplearnValueError(f"coef must have shape ({H.shape[1]}, {start.size}) for start and goal of "
                                f"shape {start.shape}; got coef {coef.shape}, goal {goal.shape}")
    if theta.shape not in ((), (H.shape[1],)) or np.any(theta < 0):
        raise MplearnValueError(f"theta must be a non-negative vector of length {H.shape[1]}, got shape {theta.shape}")
    if isinstance(n_rollouts, bool) or int(n_rollouts) != n_rollouts or n_rollouts < 1:
        raise MplearnValueError(f"n_rollouts must be an integer >= 1, got {n_rollouts!r}")
    n_rollouts = int(n_rollouts)
    states = H[:, None, :] + rng.standard_normal((n_steps, n_rollouts, H.shape[1])) * theta
    U, _ = integrate_forcing(states @ coef, start, goal, duration, stiffness)
    return np.swapaxes(U, 0, 1), states


def integrate_forcing(f: ArrayLike, start: ArrayLike, goal: ArrayLike, duration: float = 1.0,
                      stiffness: float = 7.0) -> tuple[np.ndarray, np.ndarray]:
    """Roll Park's DMP (Eq. 5.1) out for given forcing values, all paths at once.

    ``tau^2 u'' = K (g - u) - D tau u' + K (f(s) - s (g - u0))`` from rest at ``start``,
    linear phase, samples evenly spaced from 0 to ``duration``; exact for forcing
    values linear between the samples (:func:`mplearn.dmp.integrate`).

    Parameters
    ----------
    f : ndarray, shape (n_steps, n_paths, n_dims)
    start, goal : array-like, shape (n_dims,)
    duration, stiffness : float

    Returns
    -------
    U, V : ndarray, shape (n_steps, n_paths, n_dims)
        Positions and velocities.
    """
    K, D = system_gains("park", stiffness)
    n_steps, n_paths, n_dims = f.shape
    t = np.linspace(0.0, duration, n_steps)
    s = phase(t, duration, "linear")
    starts = np.broadcast_to(np.asarray(start, dtype=float), (n_paths, n_dims))
    goals = np.broadcast_to(np.asarray(goal, dtype=float), (n_paths, n_dims))
    q = (K * goals[None] + coupling("park", f, s, starts, goals, K)) / duration**2
    return integrate(starts, np.zeros_like(starts), q, t[1] - t[0], K, D, duration)


def forcing_targets(U: ArrayLike, duration: float = 1.0, stiffness: float = 7.0) -> np.ndarray:
    """Forcing-term targets of Eq. (5.3) for Park's system from recorded paths.

    ``f = (tau^2 u'' - K (g - u) + D tau u') / K + s (g - u0)`` with velocity and
    acceleration by second-order finite differences of the positions (as for any
    demonstration, :class:`mplearn.Trajectory`), start ``u0`` and goal ``g`` the first
    and last sample of each path.

    Parameters
    ----------
    U : array-like, shape (n_paths, n_steps, n_dims)
        Paths sampled uniformly from ``t = 0`` to ``t = duration``.

    Returns
    -------
    ndarray, shape (n_paths, n_steps, n_dims)
    """
    U = np.asarray(U, dtype=float)
    K, D = system_gains("park", stiffness)
    n = U.shape[1]
    dt = duration / (n - 1)
    V = np.gradient(U, dt, axis=1, edge_order=2)
    A = np.gradient(V, dt, axis=1, edge_order=2)
    goal, start = U[:, -1:, :], U[:, :1, :]
    s = phase(np.linspace(0.0, duration, n), duration, "linear")[None, :, None]
    return forcing_residual(U, V, A, goal, duration, K, D) / K + s * (goal - start)


def _points(points) -> np.ndarray:
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or len(points) < 3:
        raise MplearnValueError(f"points must have shape (n_points >= 3, n_dims): start, via point(s), goal; "
                                f"got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        raise MplearnValueError("points (start, via points, goal) contain NaN or infinite values")
    repeated = np.flatnonzero(np.linalg.norm(np.diff(points, axis=0), axis=1) == 0)
    if repeated.size:
        names = ["start"] + [f"via point {i}" for i in range(1, len(points) - 1)] + ["goal"]
        i = int(repeated[0])
        raise MplearnValueError(f"the {names[i]} and the {names[i + 1]} are the same point {points[i].tolist()} "
                                "(a stroke of length 0)")
    return points


class Coarticulation(BaseEstimator):
    """Creation and refinement of a movement primitive by co-articulation (Ch. 6).

    Runs the semi-supervised loop of Fig. 6.2 on a via-point task: a DMP learned
    from straight strokes through the points is rolled out ``n_rollouts`` times per
    epoch with signal-dependent noise on its hidden states (Eq. 6.4) and refined by
    OS-ELM on its own roll-outs.

    Parameters
    ----------
    encoding : {"elm", "gbf"}, default "elm"
        Global (ELM, Eq. 6.2-6.3) or local (GBF, Eq. 6.1) forcing term.
    n_features : int, default 15
        ``R``.
    n_epochs : int, default 100
        Epochs run by :meth:`fit`.
    n_rollouts : int, default 10
        ``M`` roll-outs per epoch (and copies of the initial data).
    noise : float, default 0.005
        ``sigma`` of Eq. (6.4): the noise std of each neuron is ``sigma`` times the
        std of its harvested states.
    stiffness : float, default 7
        ``K`` of Park's system; ``D = 2 sqrt(K)`` (Sec. 6.3.2: 7 and 2.6458... the
        thesis's 2.6458 is ``sqrt(7)``; Sec. 6.3.3 uses ``2 sqrt(K) = 5.2915``).
    n_steps : int, default 100
        Samples per roll-out (Sec. 6.2.2: 100 time steps).
    duration : float, default 1
        Fixed movement duration ``tau`` in seconds.
    epsilon : float, default 1e-10
        Ridge regularisation of the read-out (Fig. 6.7).
    harvest : {"rollout", "fresh", "clean"}, default "rollout"
        Which hidden states are harvested with a roll-out's targets: those that drove
        it (the literal reading of Eq. 6.4: the noisy states are the harvest), a new
        independent draw of Eq. (6.4), or the noise-free ``h(s)`` (see Notes).
    noisy_initial : bool, default True
        Harvest the initial data with the noise of Eq. (6.4) too (see Notes); with
        False the initial fit uses the noise-free states.
    random_state : int, numpy.random.Generator or None
        Seeds the ELM draw and all noise.

    Attributes
    ----------
    features_ : ELMFeatures or GaussianBasis
    coef_ : ndarray, shape (R, n_dims)
        Current read-out ``W`` (read-only; replaced after each epoch).
    points_ : ndarray, shape (n_points, n_dims)
    times_ : ndarray, shape (n_points,)
        Passage times of the points (seconds).
    t_ : ndarray, shape (n_steps,)
    baseline_ : ndarray, shape (n_steps, n_dims)
        Minimum-jerk trajectory through ``points_`` at ``times_`` (Eq. 6.5).
    initial_ : ndarray, shape (n_steps, n_dims)
        The straight strokes of the initial data (Fig. 6.3).
    theta_ : ndarray, shape (R,)
        Per-neuron noise std of Eq. (6.4).
    history_ : list of dict
        Per epoch (0 = after the initial fit): ``epoch``, ``r2_min_jerk`` (of the
        noise-free roll-out), ``r2_rollouts`` (mean over the epoch's noisy roll-outs),
        ``target_distance``, ``via_timing`` (one per via point), ``spread`` (mean std of
        the noisy roll-outs around their mean, units of ``x``).
    last_rollouts_ : ndarray, shape (n_rollouts, n_steps, n_dims)
        The noisy roll-outs harvested in the latest epoch.
    n_epochs_ : int
        Epochs run so far.
    seconds_ : float
        Wall time of the epochs.

    Notes
    -----
    The noise std ``theta = sigma * std(H_k(S_k))`` is the per-neuron std of the
    noise-free states of a batch; as every roll-out has the same fixed duration and
    phases, it is the same in every epoch (``theta_``). By default the initial data are
    harvested with noisy states too (Eq. 6.4), whatever ``harvest`` says: with noise-free
    states and ``epsilon = 1e-10`` the 15 nearly collinear ELM neurons (weights and
    biases in [-1, 1] on ``s`` in [0, 1]) fit the corner strokes with large, cancelling
    read-out weights and the noisy roll-outs explode (measured, seed 0, sigma >= 0.005:
    R^2 below -1e6 within 10 epochs with ``harvest="clean"``, below -6 with
    ``"rollout"``; at sigma = 0.001 0.89 and 0.75 after 100 epochs). The noisy
    harvest acts as a per-neuron Tikhonov penalty ``N sum_j theta_j^2 W_j^2``
    (training with input noise; Bishop 1995) and keeps the read-out moderate, but it
    also caps how well the ELM can fit any path (``docs/results/fig6_6_ceiling.md``:
    R^2 0.945 even for the minimum-jerk path itself at sigma = 0.005). OS-ELM weighs every batch alike, so batch ``k``
    changes the read-out by about ``1/k`` of a fresh fit.
    Roll-out targets (Eq. 5.3) take velocity and acceleration by finite differences
    of the recorded positions and the recorded end as the goal, as for any
    demonstration.
    """

    def __init__(self, encoding: str = "elm", *, n_features: int = 15, n_epochs: int = 100,
                 n_rollouts: int = 10, noise: float = 0.005, stiffness: float = 7.0,
                 n_steps: int = 100, duration: float = 1.0, epsilon: float = REGULARISATION,
                 harvest: str = "rollout", noisy_initial: bool = True, random_state: Seed = None):
        self._store_loop_params(encoding, n_features, n_epochs, n_rollouts, noise, stiffness, n_steps,
                                duration, epsilon, random_state)
        self.harvest = harvest
        self.noisy_initial = noisy_initial

    def _store_loop_params(self, encoding, n_features, n_epochs, n_rollouts, noise, stiffness,
                           n_steps, duration, epsilon, random_state) -> None:
        """Store the parameters every co-articulation loop has (scikit-learn: as given)."""
        self.encoding = encoding
        self.n_features = n_features
        self.n_epochs = n_epochs
        self.n_rollouts = n_rollouts
        self.noise = noise
        self.stiffness = stiffness
        self.n_steps = n_steps
        self.duration = duration
        self.epsilon = epsilon
        self.random_state = random_state

    _constraints = {
        "encoding": [Options(*ENCODINGS)], "harvest": [Options(*HARVESTS)],
        "n_epochs": [Interval(int, 1, None)], "n_rollouts": [Interval(int, 1, None)],
        "n_steps": [Interval(int, 5, None)], "n_features": [Interval(int, 2, None)],
        "stiffness": [POSITIVE], "duration": [POSITIVE], "epsilon": [POSITIVE],
    }

    def _check_relations(self) -> None:
        _check_sigma(self.noise)

    # ----------------------------------------------------------------- fitting
    @single_threaded
    def fit(self, points: ArrayLike, times: ArrayLike | None = None) -> Coarticulation:
        """Initial data and fit (Fig. 6.2 (1)-(2)), then ``n_epochs`` epochs.

        Parameters
        ----------
        points : array-like, shape (n_points, n_dims)
            Start, via point(s) and goal, e.g. ``[A, B, C]``.
        times : array-like, shape (n_points,), optional
            Passage times in seconds, from 0 to ``duration``; default evenly spaced
            (Sec. 6.3: the via point at half the duration).

        Returns
        -------
        self
        """
        self.validate_params()
        points = _points(points)
        if times is None:
            times = np.linspace(0.0, self.duration, len(points))
        times = np.asarray(times, dtype=float)
        if times.shape != (len(points),) or not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise MplearnValueError(f"times must be {len(points)} strictly increasing finite numbers, got {times}")
        if not (np.isclose(times[0], 0.0) and np.isclose(times[-1], self.duration)):
            raise MplearnValueError(f"times must run from 0 to the duration {self.duration}, got {times}")
        self._rng = np.random.default_rng(self.random_state)
        self.points_, self.times_ = points, times
        self.t_ = np.linspace(0.0, self.duration, self.n_steps)
        self.baseline_ = minimum_jerk_via_points(points, times, self.t_)[0]
        self.initial_ = compose_strokes(points, times, self.t_)[0]
        self.features_ = make_encoding(self.encoding, self.n_features, random_state=self._rng)
        self._H = self.features_.states(phase(self.t_, self.duration, "linear"))
        # theta = sigma * std(H_k(S_k)): every batch harvests the same phases (fixed duration),
        # so the per-neuron std of a batch's states is that of h(s) over one movement.
        self.theta_ = noise_scale(self._H, self.noise)
        self._readout = OnlineReadout(self._H.shape[1], points.shape[1], self.epsilon)
        M = self.n_rollouts
        initial = np.broadcast_to(self.initial_, (M,) + self.initial_.shape)
        targets = forcing_targets(initial, self.duration, self.stiffness)
        states = np.broadcast_to(self._H[:, None, :], (self.n_steps, M, self._H.shape[1]))
        # The state harvest of Eq. (6.4) for the initial data, whatever ``harvest`` says (see
        # the Notes: with noise-free states the first noisy roll-outs explode).
        if self.noisy_initial:
            states = states + self._rng.standard_normal(states.shape) * self.theta_
        self._update(states, targets)
        self.history_ = [self._measure(0, None)]
        self.n_epochs_, self.seconds_ = 0, 0.0
        return self.refine(self.n_epochs)

    def _update(self, states, targets) -> None:
        """One OS-ELM step on states (n, M, R) and targets (M, n, d)."""
        X = np.swapaxes(states, 0, 1).reshape(-1, states.shape[-1])
        self._readout.update(X, targets.reshape(-1, targets.shape[-1]))
        self.coef_ = self._readout.W.copy()
        self.coef_.setflags(write=False)

    @single_threaded
    def refine(self, n_epochs: int = 1) -> Coarticulation:
        """Run ``n_epochs`` more epochs of exploration and refinement (Fig. 6.2 (3)-(2)).

        Not ``partial_fit``: that name means "learn from more data given as the
        argument" in every mplearn estimator (see :mod:`mplearn._estimator`); the
        batches here are the loop's own roll-outs.
        """
        check_fitted(self, "coef_", "fit(points)")
        if isinstance(n_epochs, bool) or not isinstance(n_epochs, (int, np.integer)) or n_epochs < 1:
            raise MplearnValueError(f"n_epochs must be an integer >= 1, got {n_epochs!r}")
        clock = time.perf_counter()
        for _ in range(int(n_epochs)):
            U, states = self._rollouts(self.theta_, self.n_rollouts)
            targets = forcing_targets(U, self.duration, self.stiffness)
            if self.harvest == "fresh":
                states = self._H[:, None, :] + self._rng.standard_normal(states.shape) * self.theta_
            elif self.harvest == "clean":
                states = np.broadcast_to(self._H[:, None, :], states.shape)
            self._update(states, targets)
            self.last_rollouts_ = U
            self.n_epochs_ += 1
            self.history_.append(self._measure(self.n_epochs_, U))
        self.seconds_ += time.perf_counter() - clock
        return self

    # --------------------------------------------------------------- roll-outs
    def _rollouts(self, theta, n_rollouts, random_state=None):
        rng = self._rng if random_state is None else random_state
        return noisy_rollouts(self.features_, self.coef_, self.points_[0], self.points_[-1], theta,
                              n_rollouts, n_steps=self.n_steps, duration=self.duration,
                              stiffness=self.stiffness, random_state=rng)

    def rollout(self, n_rollouts: int | None = None, noise: float | None = None,
                random_state: Seed = None) -> np.ndarray:
        """Roll the current primitive out; the model is not changed.

        Parameters
        ----------
        n_rollouts : int, optional
            Default 1 without noise, ``n_rollouts`` with.
        noise : float, optional
            ``sigma``; default 0 (the noise-free primitive).
        random_state : int, Generator or None
            Seed of the noise (default: unseeded). The model's own generator, which
            drives the epochs, is not touched.

        Returns
        -------
        ndarray, shape (n_rollouts, n_steps, n_dims)
        """
        check_fitted(self, "coef_", "fit(points)")
        sigma = 0.0 if noise is None else _check_sigma(noise)
        if n_rollouts is None:
            n_rollouts = 1 if sigma == 0 else self.n_rollouts
        rng = np.random.default_rng(random_state)
        return self._rollouts(noise_scale(self._H, sigma), int(n_rollouts), rng)[0]

    def trajectory(self) -> np.ndarray:
        """The noise-free roll-out of the current primitive, shape (n_steps, n_dims)."""
        return self.rollout()[0]

    def _measure(self, epoch: int, noisy) -> dict:
        x = self.trajectory()
        r2 = r_squared(self.baseline_, x[None] if noisy is None else np.concatenate([x[None], noisy]))
        record = {"epoch": epoch, "r2_min_jerk": float(r2[0]),
                  "target_distance": target_distance(x, self.points_[-1]),
                  "via_timing": [via_timing(x, via) for via in self.points_[1:-1]]}
        if noisy is not None:
            record["r2_rollouts"] = float(np.mean(r2[1:]))
            record["spread"] = float(np.mean(np.linalg.norm(noisy - noisy.mean(axis=0), axis=-1)))
        return record
