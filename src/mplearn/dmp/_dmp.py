"""The dynamic movement primitive: imitation, configuration, rollouts, refinement.

A :class:`DMP` is a scikit-learn style estimator: ``fit`` (alias ``imitate``) learns
the forcing term from demonstrations; the learned primitive is then left unchanged by
rollouts. ``configure`` returns a :class:`DMPRollout`, the small mutable object that
holds the state of a batch of executions (positions, velocities, time) and offers
``step`` (closed loop: the caller may overwrite the state) and ``open_loop``.
``partial_fit`` refines the forcing term with new demonstrations by OS-ELM
(Eq. 5.10-5.13; for locally weighted regression by accumulating its sums).

Read-out objective (``fit_target``): the thesis fits the read-out to the forcing term
of Eq. (5.3) (``"forcing"``, the default). ``"trajectory"`` fits it to the positions
the primitive produces instead (:func:`trajectory_rows`, shared with
:class:`~mplearn.dmp.PrimitiveNetwork`): the transformation system is linear in the
read-out, so the rollout from a demo's start is ``u = u_free + G W`` exactly, with
``u_free`` the rollout without forcing term and the columns of ``G`` the rollouts of
the single features from rest; ridge regression of ``u_demo - u_free`` on ``G``
minimises the reproduction error itself. Small forcing errors integrate into large
path errors when the stiffness is low (the primitives of Ch. 8, K = 20), which the
forcing fit does not see. Same features, read-out, OS-ELM recursion and rollouts;
only the regression rows differ. The same ``epsilon`` does not regularise both alike:
the rollout attenuates the features (most in the directions that carry fine detail), so
the penalty weighs more in the trajectory fit. Measured: LASA ``Angle`` (first demo,
K = 20, defaults otherwise) 0.051 mm RMSE against 0.093 mm with the forcing fit; but
with 15 neurons, weights in [-1, 1] and epsilon = 1e-10 (Tab. 8.1) on ``Worm`` 1.10 mm
against 0.95 mm.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._limits import check_limit, limit
from mplearn._params import POSITIVE, Interval, Options
from mplearn._persist import Persistent, array_entry, check_params, meta_number
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, Seed
from mplearn.dmp._canonical import CANONICAL_SYSTEMS, DEFAULT_ALPHA_S, check_canonical, phase
from mplearn.dmp._checks import _vector
from mplearn.dmp._forcing import ELMFeatures, GaussianBasis, _per_start, gaussian_basis
from mplearn.dmp._rollout import DMPRollout
from mplearn.dmp._spatial import similarity_transform
from mplearn.dmp._transformation import SYSTEMS, check_system, forcing_residual, integrate, system_gains
from mplearn.elm import OnlineReadout, ridge_readout
from mplearn.metrics import rmse
from mplearn.trajectory import Trajectory, as_trajectories

__all__ = ["DMP", "demo_derivatives", "reproduction_rmse", "shape_extent", "trajectory_rows"]

FORCINGS = ("gbf", "elm")
REGRESSIONS = ("ridge", "lwr")
SPATIAL = ("similarity", "translation")
FIT_TARGETS = ("forcing", "trajectory")


def shape_extent(demos: Trajectory | Sequence[Trajectory]) -> float:
    """The largest side of the bounding box of all demonstrations (units of ``x``)."""
    points = np.concatenate([demo.x for demo in as_trajectories(demos)])
    return float(np.ptp(points, axis=0).max())


def reproduction_rmse(demos: Sequence[Trajectory | ArrayLike],
                      reproductions: Sequence[Trajectory | ArrayLike]) -> float:
    """Point-wise RMSE of Sec. 5.4.2: mean over demos of ``sqrt(mean_i ||u(i) - u^(i)||^2)``.

    Parameters
    ----------
    demos, reproductions : sequence of Trajectory, or arrays of shape (n_steps, n_dims)
        Pairs of equal length (units of ``x``; LASA: millimetres).
    """
    values = []
    for demo, copy in zip(demos, reproductions, strict=True):
        x = demo.x if isinstance(demo, Trajectory) else np.asarray(demo)
        y = copy.x if isinstance(copy, Trajectory) else np.asarray(copy)
        if x.shape != y.shape:
            raise MplearnValueError(f"a demo of shape {x.shape} cannot be compared with {y.shape}")
        values.append(float(rmse(x, y)))
    return float(np.mean(values))


def demo_derivatives(demo: Trajectory, recorded: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and acceleration of a demo, (n_steps, n_dims) each, for the targets of Eq. (5.3).

    With ``recorded`` (the default) a demo's recorded derivatives are used where it has
    them, otherwise they are derived from the positions by second-order finite
    differences. Measured on the 210 LASA demos (Park, 50 Gaussians, each demo alone):
    recorded ones give mean RMSE 0.19 mm and at most 1.81 mm; derived ones give a lower
    median (0.024 mm instead of 0.077 mm) but up to 2.9 mm on demos with sharp corners
    (``WShape``), where the finite differences of the positions are noisy.
    """
    if recorded or not demo.has_recorded_derivatives:
        return demo.v, demo.a
    plain = Trajectory(demo.t, demo.x)
    return plain.v, plain.a


def uniform_positions(demo: Trajectory):
    """A demo's times and positions on the uniform grid of its rollout (``n_steps`` samples)."""
    t = np.linspace(demo.t[0], demo.t[-1], demo.n_steps)
    if np.allclose(t, demo.t):
        return t, demo.x
    return t, np.column_stack([np.interp(t, demo.t, demo.x[:, d]) for d in range(demo.n_dims)])


def evenly_sampled(demo: Trajectory) -> Trajectory:
    """``demo`` at evenly spaced times (as many samples, positions interpolated linearly)
    when it was sampled unevenly and records no derivatives; otherwise ``demo`` itself.

    The forcing targets of Eq. (5.3) need the velocity and acceleration, and finite
    differences of uneven samples spike where two lie close in time: a pad recording of
    "ab" with two pen events 0.1 ms apart gave its DMP a reproduction RMSE of 106 mm,
    0.83 mm when resampled first.
    """
    if demo.has_recorded_derivatives:
        return demo
    t, x = uniform_positions(demo)
    return demo if x is demo.x else Trajectory(t, x)


def trajectory_rows(features, s, offset, positions, tau: float, dt: float, K: float, D: float,
                    system: str = "park"):
    """Regression rows of the trajectory fit: ``(G, positions - u_free)``, shapes (n, R), (n, d).

    The transformation system with goal at the origin, started at rest at ``offset``
    (start minus goal) and integrated by :func:`~mplearn.dmp.integrate` with step ``dt``
    at the samples of the phases ``s`` (duration ``tau``), is linear in the forcing
    term. For Park's system (Eq. 5.1, coupling ``K (f - s (g - u0))``) with
    ``f = features @ W`` the rollout is exactly ``u = u_free + G @ W``: ``u_free`` is the
    rollout with ``f = 0`` and column ``r`` of ``G`` the rollout of ``K features[:, r]``
    from rest at the origin. For Ijspeert's (coupling ``s (g - u0) f``, element-wise)
    the columns are the rollouts of ``s features[:, r]``, and dimension ``k`` of the
    rollout is ``u_free_k + (g - u0)_k G @ W_k``; ``u_free`` then has no input.

    Parameters
    ----------
    features : ndarray, shape (n, R)
        The read-out features at ``s`` (pinned where the model pins them).
    s : ndarray, shape (n,)
        Phases at the times ``k dt`` (they may run past the duration).
    offset : ndarray, shape (n_dims,)
    positions : ndarray, shape (n, n_dims)
        The demo on the same grid, relative to its goal.
    """
    check_system(system)
    s = np.asarray(s, dtype=float)
    offset = np.asarray(offset, dtype=float)
    n, R = features.shape
    gain = K if system == "park" else s[:, None]
    q = (gain * features)[:, None, :] / tau**2
    G = integrate(np.zeros((1, R)), np.zeros((1, R)), q, dt, K, D, tau)[0][:, 0, :]
    drive = (K * s[:, None] * offset[None]) if system == "park" else np.zeros((n, len(offset)))
    free = integrate(offset[None], np.zeros((1, len(offset))), drive[:, None, :] / tau**2,
                     dt, K, D, tau)[0][:, 0, :]
    return G, np.asarray(positions, dtype=float) - free


def _lwr_solve(numerator, denominator) -> np.ndarray:
    ok = denominator > 1e-12
    return np.where(ok, numerator / np.where(ok, denominator, 1.0), 0.0)


class DMP(Persistent, BaseEstimator):
    r"""Dynamic movement primitive with a Gaussian-basis or ELM forcing term.

    Transformation system (``system``): Ijspeert et al. 2013, Eq. (2.3), or Park et
    al. 2008, Eq. (2.5) / (5.1); canonical system linear (Eq. 5.2) or exponential
    (Eq. 2.4); forcing term normalised Gaussian basis functions (Eq. 2.6 / 6.1) or an
    ELM (Eq. 6.2-6.3), learned from Eq. (5.3) in the normalised space (goal at the
    origin) by ridge regression (Eq. 5.9, solved by OS-ELM, Eq. 5.10-5.13) or, for
    Gaussians, locally weighted regression. Any number of dimensions.

    Generalisation to a new start ``u0`` and goal ``g``: Ijspeert's system scales the
    forcing term per dimension by ``g - u0`` (its classic, not rotation-invariant,
    behaviour; a dimension in which a demo starts at the goal's coordinate gets no
    forcing at all, so such a demo cannot be learned: 26 mm RMSE on the worst LASA demo); for Park's system the forcing term is carried by the similarity
    transform that maps the learned start onto ``u0 - g`` (``spatial_transform=
    "similarity"``, see :func:`~mplearn.dmp.similarity_transform`) or only translated
    (``"translation"``). With several demonstrations, each is first mapped by the
    inverse transform onto the mean start, so that they all teach one shape.

    Parameters
    ----------
    system : {"park", "ijspeert"}, default "park"
    forcing : {"elm", "gbf"}, default "elm"
    n_basis : int, default 50
        ``R``: Gaussians or hidden neurons.
    canonical : {"linear", "exponential"}, optional
        Default: linear for Park (Ch. 5), exponential for Ijspeert.
    stiffness : float, optional
        Park: ``K`` (default 200, Sec. 5.4.2); Ijspeert: ``alpha_u`` (default 25).
        Damping is critical in both.
    alpha_s : float, default ln(100)
        Decay of the exponential canonical system (phase 0.01 at the end).
    epsilon : float, default 1e-8
        Ridge regularisation (Tab. 4.2). The network of Ch. 5 uses ``epsilon_MP = 1e-5``
        (Sec. 5.4.4); for one primitive 1e-8 is measured better (mean RMSE 0.071 mm
        instead of 0.079 mm on ten LASA demos with 50 neurons).
    regression : {"ridge", "lwr"}, default "ridge"
        ``"lwr"`` (locally weighted regression) only for ``forcing="gbf"``.
    overlap : float, default 0.8
        Gaussian width parameter (see :func:`~mplearn.dmp.gaussian_basis`).
    input_scaling : float, default 20
        ELM input weights uniform in ``[-input_scaling, input_scaling]`` on the phase
        mapped onto ``[-1, 1]``.
    bias_range : (float, float), default (-20, 20)
        ELM biases. The thesis draws weights in [-10, 10] and biases in ``[-1, 1]`` for
        the network of Ch. 5, whose other inputs spread the neurons; with the phase
        alone that would put nearly all sigmoid transitions near ``s = 0.5`` (measured:
        mean RMSE 0.14 mm on ten LASA demos with 50 neurons). Biases as wide as the
        weights spread the transitions over the movement; 20 is the best of the ranges
        10, 20, 30, 50 we measured (0.071, against 0.081 mm for 10 and 0.063 mm for 50
        Gaussians).
    spatial_transform : {"similarity", "translation"}, default "similarity"
        Park only (see above).
    condition_on_start : bool, default True
        Keep, besides the pooled read-out ``coef_`` (all demos, refined by OS-ELM), one
        read-out per demonstration, and blend them for a rollout by normalised Gaussian
        weights of the distance between its start (relative to the goal) and the
        demonstrated starts: ``W(u_l) = sum_i k_i(u_l) W_i``. LASA demonstrations of one
        shape differ in shape and timing by several per cent of its size, so a single
        phase-only forcing term reproduces only their average (measured 3-10 % RMSE);
        the blend reproduces each demo from its own start, changes continuously between
        them, and far from all of them tends to the nearest one (never beyond the convex
        hull of learned forcing terms). It is the forcing-term blending of
        :meth:`PrimitiveNetwork.blend` (``mode="forcing"``) applied to demonstrations.
        With False, rollouts use the pooled read-out.
    start_scale : float, optional
        Bandwidth of the blending weights (units of ``x``); default 0.3 times the
        smallest distance between two distinct demonstrated starts, so that each demo's
        own read-out carries > 99 % of the weight at its start (LASA starts of one shape
        can lie 0.3 mm apart yet differ in shape). Between demonstrations the blend then
        changes over a band of about that width; a larger value smooths it at the cost
        of reproduction accuracy.
    recorded_derivatives : bool, default True
        Learn from recorded velocities/accelerations where a demo has them; with False
        they are always derived from the positions (see :func:`demo_derivatives`).
        Unused by the trajectory fit.
    fit_target : {"forcing", "trajectory"}, default "forcing"
        What the read-out is fitted to (see the module notes): the forcing term of
        Eq. (5.3), or the demo's positions through the rollouts of the features
        (:func:`trajectory_rows`; on the uniform time grid of :meth:`reproduce`).
        ``"trajectory"`` needs ``regression="ridge"``; ``partial_fit`` accumulates its
        rows in the same OS-ELM read-out.
    fit_settle : float, default 0
        Trajectory fit only: also fit this many durations of rest at the demo's end
        after it (the rollout goes on after the duration; without these rows only
        ``[0, tau]`` is fitted, and a primitive that arrives with some velocity then
        drifts on). Ignored by the forcing fit.
    random_state : int, Generator or None
        Seed of the ELM hidden layer.

    Attributes
    ----------
    features_ : GaussianBasis or ELMFeatures
    coef_ : ndarray, shape (n_basis, n_dims)
        The read-out ``W`` of the forcing term ``f(s) = h(s) @ W`` (normalised space).
    reference_start_ : ndarray, shape (n_dims,)
        Start of the learned primitive in the normalised space (mean demo start minus goal).
    start_, goal_ : ndarray, shape (n_dims,)
        Mean start and goal of the demonstrations (defaults of :meth:`configure`).
    duration_, dt_ : float
        Mean duration and sampling step of the demonstrations (seconds).
    demo_starts_ : ndarray, shape (n_demos, n_dims)
        Each demonstration's start relative to its goal.
    demo_coef_ : ndarray, shape (n_demos, n_basis, n_dims)
        Each demonstration's own read-out (used with ``condition_on_start``).
    start_bandwidth_ : float
        The bandwidth of :meth:`blend_weights`.
    stiffness_, damping_ : float
        ``K`` and ``D`` of the transformation system.

    See Also
    --------
    mplearn.dmp.PrimitiveNetwork : many primitives and their sequence in one network (Ch. 5).

    Notes
    -----
    The transformation system of Park et al. (``system="park"``, Eq. 5.1),

    .. math::

       \tau^2 \ddot{u} = K (g - u) - D \tau \dot{u} - K (g - u_0) s + K f(s),

    with the phase :math:`s` of the canonical system and the forcing term
    :math:`f(s) = W^\top h(s)` (ELM features, Sec. 5.2, or Gaussian basis functions).

    References
    ----------
    .. [1] A. J. Ijspeert, J. Nakanishi, H. Hoffmann, P. Pastor, S. Schaal. Dynamical
       movement primitives: learning attractor models for motor behaviors. *Neural
       Computation* 25(2), 328-373, 2013. :doi:`10.1162/NECO_a_00393`
    .. [2] D.-H. Park, H. Hoffmann, P. Pastor, S. Schaal. Movement reproduction and
       obstacle avoidance with dynamic movement primitives and potential fields.
       IEEE-RAS Humanoids, 91-98, 2008. :doi:`10.1109/ICHR.2008.4755937`

    Examples
    --------
    >>> from mplearn.data import load
    >>> from mplearn.dmp import DMP
    >>> hello = load("words:Hello")                 # one pen path, mm
    >>> model = DMP(random_state=0).fit(hello)
    >>> bool(model.rmse(hello) < 2.0)               # reproduction RMSE, mm
    True
    >>> t, u = model.open_loop(start=hello[0].start + [5.0, 0.0], goal=hello[0].goal)
    >>> u.shape[1]                                  # positions from the new start, mm
    2
    """

    _KIND = "DMP"

    def __init__(self, system: str = "park", forcing: str = "elm", *, n_basis: int | None = None,
                 canonical: str | None = None, stiffness: float | None = None,
                 alpha_s: float = DEFAULT_ALPHA_S, epsilon: float | None = None,
                 regression: str = "ridge", overlap: float = 0.8, input_scaling: float = 20.0,
                 bias_range: tuple[float, float] = (-20.0, 20.0), spatial_transform: str = "similarity",
                 condition_on_start: bool = True, start_scale: float | None = None,
                 recorded_derivatives: bool = True, fit_target: str = "forcing",
                 fit_settle: float = 0.0, random_state: Seed = None):
        self.system = system
        self.forcing = forcing
        self.n_basis = n_basis
        self.canonical = canonical
        self.stiffness = stiffness
        self.alpha_s = alpha_s
        self.epsilon = epsilon
        self.regression = regression
        self.overlap = overlap
        self.input_scaling = input_scaling
        self.bias_range = bias_range
        self.spatial_transform = spatial_transform
        self.condition_on_start = condition_on_start
        self.start_scale = start_scale
        self.recorded_derivatives = recorded_derivatives
        self.fit_target = fit_target
        self.fit_settle = fit_settle
        self.random_state = random_state

    # ------------------------------------------------------------ parameters
    _constraints = {
        "system": [Options(*SYSTEMS)],
        "forcing": [Options(*FORCINGS)],
        "regression": [Options(*REGRESSIONS)],
        "fit_target": [Options(*FIT_TARGETS)],
        "fit_settle": [Interval(float, 0, None)],
        "spatial_transform": [Options(*SPATIAL)],
        "n_basis": [Interval(int, 2, None), None],
        "start_scale": [POSITIVE, None],
        "alpha_s": [POSITIVE],
        "epsilon": [POSITIVE, None],
        "canonical": [Options(*CANONICAL_SYSTEMS), None],
    }

    def _check_relations(self) -> None:
        if self.regression == "lwr" and self.forcing != "gbf":
            raise MplearnValueError("regression='lwr' needs forcing='gbf' (LWR is local to each Gaussian)")
        if self.fit_target == "trajectory" and self.regression != "ridge":
            raise MplearnValueError("fit_target='trajectory' needs regression='ridge' (LWR fits the forcing term)")

    def _n_basis(self) -> int:
        return 50 if self.n_basis is None else self.n_basis

    def _canonical(self) -> str:
        if self.canonical is not None:
            return self.canonical
        return "exponential" if self.system == "ijspeert" else "linear"

    def _epsilon(self) -> float:
        return 1e-8 if self.epsilon is None else self.epsilon

    def _phase(self, t, duration) -> np.ndarray:
        return phase(t, duration, self.canonical_, self.alpha_s)

    # --------------------------------------------------------------- learning
    @single_threaded
    def fit(self, demos: Trajectory | Sequence[Trajectory]) -> DMP:
        """Learn the forcing term from demonstrations (all of them in one batch).

        Parameters
        ----------
        demos : Trajectory or sequence of Trajectory
            Each with positions ``x`` (n_steps, n_dims) and velocities/accelerations
            (recorded or derived); they may differ in length and duration.

        Returns
        -------
        self

        Notes
        -----
        Park's forcing term enters without a phase factor (Eq. 5.1), so a read-out
        error at ``s = 0`` would leave a constant offset ``f(0)`` from the goal after the
        movement. With ridge regression its features are therefore pinned,
        ``h(s) - h(0)``, which makes ``f(0) = 0`` exactly and the goal the attractor (the
        demonstrations' targets are zero there anyway). Ijspeert's term carries ``s``.
        """
        self.validate_params()
        demos = as_trajectories(demos)
        self.n_dims_ = demos[0].n_dims
        self.canonical_ = self._canonical()
        self.stiffness_, self.damping_ = system_gains(self.system, self.stiffness)
        n = int(self._n_basis())
        offsets = np.array([demo.start - demo.goal for demo in demos])
        self.features_: GaussianBasis | ELMFeatures
        if self.forcing == "gbf":
            self.features_ = gaussian_basis(n, self.canonical_, self.alpha_s, self.overlap)
        else:
            self.features_ = ELMFeatures.draw(n, input_scaling=self.input_scaling,
                                              bias_range=self.bias_range,
                                              random_state=self.random_state)
        self.reference_start_ = offsets.mean(axis=0)
        self.start_ = np.mean([demo.start for demo in demos], axis=0)
        self.goal_ = np.mean([demo.goal for demo in demos], axis=0)
        self.duration_ = float(np.mean([demo.duration for demo in demos]))
        self.dt_ = float(np.mean([demo.duration / (demo.n_steps - 1) for demo in demos]))
        n_outputs = self.n_dims_
        if self.regression == "lwr":
            self._lwr = [np.zeros((n, n_outputs)), np.zeros((n, n_outputs))]
            self._readouts: list[OnlineReadout] = []          # LWR keeps sums instead
        elif self.system == "park":
            self._readouts = [OnlineReadout(n, n_outputs, self._epsilon())]
        else:
            self._readouts = [OnlineReadout(n, 1, self._epsilon()) for _ in range(n_outputs)]
        self.n_seen_ = 0
        self.demo_starts_ = np.zeros((0, self.n_dims_))
        self.demo_coef_ = np.zeros((0, n, self.n_dims_))
        return self.partial_fit(demos)

    imitate = fit

    def _check_fitted(self) -> None:
        check_fitted(self, "features_", "fit (imitate)")

    @single_threaded
    def partial_fit(self, demos: Trajectory | Sequence[Trajectory]) -> DMP:
        """Refine the forcing term with more demonstrations (OS-ELM, Eq. 5.10-5.13).

        A DMP not yet fitted is fitted. The result equals a batch fit on all
        demonstrations seen so far, except that the reference start, default
        start/goal and duration stay those of the first fit.
        """
        if not hasattr(self, "_readouts"):
            return self.fit(demos)
        demos = as_trajectories(demos)
        if demos[0].n_dims != self.n_dims_:
            raise MplearnValueError(f"demos have {demos[0].n_dims} dimensions, the DMP has {self.n_dims_}")
        K, D = self.stiffness_, self.damping_
        for demo in demos:
            tau = demo.duration
            if self.fit_target == "trajectory":
                own = self._fit_trajectory(demo, K, D)
                self.demo_starts_ = np.vstack([self.demo_starts_, demo.start - demo.goal])
                self.demo_coef_ = np.concatenate([self.demo_coef_, own[None]])
                self.n_seen_ += 1
                continue
            demo = evenly_sampled(demo)
            s = self._phase(demo.t - demo.t[0], tau)
            v, a = demo_derivatives(demo, self.recorded_derivatives)
            residual = forcing_residual(demo.x, v, a, demo.goal, tau, K, D)
            scale = s[:, None] * (demo.goal - demo.start)[None, :]
            if self.system == "park":
                target = residual / K + scale
                if self.spatial_transform == "similarity":
                    A = similarity_transform(self.reference_start_, demo.start - demo.goal)
                    target = np.linalg.solve(A, target.T).T
                regressor = np.ones_like(target)
            else:
                target, regressor = residual, scale
            if self.regression == "lwr":
                H = cast(GaussianBasis, self.features_).activations(s)    # LWR: forcing="gbf" only
                sums = (H.T @ (regressor * target), H.T @ (regressor * regressor))
                self._lwr[0] += sums[0]
                self._lwr[1] += sums[1]
                own = _lwr_solve(*sums)
            else:
                H = self._states(s)
                if self.system == "park":
                    self._readouts[0].update(H, target)
                    own = ridge_readout(H, target, self._epsilon())
                else:
                    for d, readout in enumerate(self._readouts):
                        readout.update(H * regressor[:, d:d + 1], target[:, d])
                    own = np.hstack([ridge_readout(H * regressor[:, d:d + 1], target[:, d], self._epsilon())
                                     for d in range(self.n_dims_)])
            self.demo_starts_ = np.vstack([self.demo_starts_, demo.start - demo.goal])
            self.demo_coef_ = np.concatenate([self.demo_coef_, own[None]])
            self.n_seen_ += 1
        self.start_bandwidth_ = self._bandwidth()
        if self.regression == "lwr":
            self.coef_ = _lwr_solve(*self._lwr)
        elif self.system == "park":
            self.coef_ = self._readouts[0].W.copy()
        else:
            self.coef_ = np.hstack([readout.W for readout in self._readouts])
        self.coef_.setflags(write=False)
        return self

    def _fit_trajectory(self, demo, K, D) -> np.ndarray:
        """Accumulate one demo's trajectory rows (:func:`trajectory_rows`); returns its own read-out."""
        t, x = uniform_positions(demo)
        dt = demo.duration / (demo.n_steps - 1)
        extra = int(round(self.fit_settle * (demo.n_steps - 1)))
        if extra:  # rest at the demo's end after it
            t = np.concatenate([t, t[-1] + dt * np.arange(1, extra + 1)])
            x = np.vstack([x, np.repeat(x[-1:], extra, axis=0)])
        s = self._phase(t - t[0], demo.duration)
        offset = demo.start - demo.goal
        G, target = trajectory_rows(self._states(s), s, offset, x - demo.goal, demo.duration, dt, K, D,
                                    self.system)
        if self.system == "park":
            if self.spatial_transform == "similarity":  # u - u_free = G W A^T
                A = similarity_transform(self.reference_start_, offset)
                target = np.linalg.solve(A, target.T).T
            self._readouts[0].update(G, target)
            return ridge_readout(G, target, self._epsilon())
        scale = demo.goal - demo.start  # dimension k: (g - u0)_k G W_k
        for d, readout in enumerate(self._readouts):
            readout.update(G * scale[d], target[:, d])
        return np.hstack([ridge_readout(G * scale[d], target[:, d], self._epsilon())
                          for d in range(self.n_dims_)])

    def _pinned(self) -> bool:
        return self.system == "park" and self.regression == "ridge"

    def _states(self, s) -> np.ndarray:
        """Features of the read-out; for Park's system ``h(s) - h(0)`` (see ``fit``)."""
        H = self.features_.states(s)
        return H - self.features_.states(np.zeros(1)) if self._pinned() else H

    def _bandwidth(self) -> float:
        if self.start_scale is not None:
            return float(self.start_scale)
        starts = self.demo_starts_
        if len(starts) < 2:
            return 1.0
        distances = np.linalg.norm(starts[:, None] - starts[None], axis=-1)
        np.fill_diagonal(distances, np.inf)
        nearest = distances.min(axis=1)
        nearest = nearest[np.isfinite(nearest) & (nearest > 0)]
        return 0.3 * float(nearest.min()) if len(nearest) else 1.0

    def blend_weights(self, starts: ArrayLike) -> np.ndarray:
        """Weights ``k_i(u_l)`` of the demonstrations' read-outs, shape (n_starts, n_demos).

        Normalised Gaussians of ``|u_l - u_l,i| / start_bandwidth_``, computed in the log
        domain so that far-away starts get the nearest demonstration, not NaN.
        """
        self._check_fitted()
        starts = _vector("starts", starts, self.n_dims_)
        squared = ((starts[:, None, :] - self.demo_starts_[None]) ** 2).sum(-1)
        logits = -0.5 * squared / self.start_bandwidth_**2
        weights = np.exp(logits - logits.max(axis=1, keepdims=True))
        return weights / weights.sum(axis=1, keepdims=True)

    # ------------------------------------------------------------- execution
    def forcing_term(self, s: ArrayLike, starts: ArrayLike | None = None) -> np.ndarray:
        """The forcing term in the normalised space (goal at the origin).

        Parameters
        ----------
        s : array-like, shape (m,)
            Phases.
        starts : array-like, shape (n_starts, n_dims), optional
            Starts relative to the goal (in the normalised frame before any similarity
            transform). With them and ``condition_on_start`` the read-out is the blend
            of :meth:`blend_weights`; otherwise the pooled ``coef_``.

        Returns
        -------
        ndarray, shape (m, n_dims), or (m, n_starts, n_dims) when ``starts`` is given
        """
        self._check_fitted()
        H = self._states(np.asarray(s, dtype=float).ravel())
        if starts is None:
            return H @ self.coef_
        starts = _vector("starts", starts, self.n_dims_)
        if not self.condition_on_start:
            return np.repeat((H @ self.coef_)[:, None, :], len(starts), axis=1)
        return _per_start(H, self._start_coef(starts))

    def _start_coef(self, starts) -> np.ndarray:
        """The blended read-out of each start, shape (n_starts, n_basis, n_dims)."""
        n_demos, n_basis, d = self.demo_coef_.shape
        blended = self.blend_weights(starts) @ self.demo_coef_.reshape(n_demos, n_basis * d)
        return blended.reshape(len(blended), n_basis, d)

    def configure(self, start: ArrayLike | None = None, goal: ArrayLike | None = None, duration: float | None = None,
                  dt: float | None = None,
                  start_velocity: ArrayLike | None = None) -> DMPRollout:
        """Set start, goal and duration of an execution; returns its rollout state.

        Parameters
        ----------
        start : array-like, shape (n_dims,) or (n_starts, n_dims), optional
            One start or a batch (default: the mean demo start).
        goal : array-like, shape (n_dims,) or (n_starts, n_dims), optional
            Default: the mean demo goal.
        duration : float, optional
            ``tau`` in seconds (default: the mean demo duration).
        dt : float, optional
            Step in seconds (default: the mean demo step).
        start_velocity : array-like, shape (n_dims,) or (n_starts, n_dims), optional
            Default: at rest.

        Returns
        -------
        DMPRollout
        """
        self._check_fitted()
        return DMPRollout(self, start, goal, duration, dt, start_velocity)

    def open_loop(self, start: ArrayLike | None = None, goal: ArrayLike | None = None, duration: float | None = None,
                  dt: float | None = None, run_time: float | None = None,
                  start_velocity: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Roll out without feedback.

        Returns
        -------
        t : ndarray, shape (n_steps,)
            Times from 0 in steps of ``dt`` up to ``run_time`` (default: the duration).
        U : ndarray, shape (n_starts, n_steps, n_dims)
            Or (n_steps, n_dims) when neither ``start`` nor ``goal`` is a batch (2-D).
        """
        rollout = self.configure(start, goal, duration, dt, start_velocity)
        t, U = rollout.open_loop(run_time)
        single = (start is None or np.ndim(start) == 1) and (goal is None or np.ndim(goal) == 1)
        return t, (U[0] if single else U)

    @single_threaded
    def reproduce(self, demos: Trajectory | Sequence[Trajectory]) -> list[Trajectory]:
        """Roll out from each demo's start (at rest) to its goal over its duration and times."""
        self._check_fitted()
        copies = []
        for demo in as_trajectories(demos):
            n = demo.n_steps
            dt = demo.duration / (n - 1)
            rollout = self.configure(demo.start, demo.goal, demo.duration, dt)
            t, U = rollout.open_loop(n_steps=n)
            t = t + demo.t[0]
            x = U[0]
            if not np.allclose(t, demo.t, rtol=0.0, atol=1e-9 * max(1.0, demo.duration)):
                x = np.column_stack([np.interp(demo.t, t, x[:, d]) for d in range(x.shape[1])])
            copies.append(Trajectory(demo.t, x))
        return copies

    def rmse(self, demos: Trajectory | Sequence[Trajectory]) -> float:
        """Reproduction RMSE of Sec. 5.4.2 over ``demos`` (units of ``x``)."""
        demos = as_trajectories(demos)
        return reproduction_rmse(demos, self.reproduce(demos))

    # ------------------------------------------------------------ persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The versioned model format (see :mod:`mplearn._persist`), OS-ELM state included."""
        self._check_fitted()
        params = self.get_params()
        del params["random_state"]
        params["bias_range"] = np.asarray(self.bias_range, dtype=float).tolist()
        fitted = {"n_dims": self.n_dims_, "canonical": self.canonical_, "stiffness": self.stiffness_,
                  "damping": self.damping_, "duration": self.duration_, "dt": self.dt_,
                  "n_seen": self.n_seen_}
        arrays = {f"features.{k}": v for k, v in self.features_.to_arrays().items()}
        arrays.update(coef=self.coef_, reference_start=self.reference_start_, start=self.start_,
                      goal=self.goal_, demo_starts=self.demo_starts_, demo_coef=self.demo_coef_)
        fitted["start_bandwidth"] = self.start_bandwidth_
        if self.regression == "lwr":
            arrays.update(lwr_numerator=self._lwr[0], lwr_denominator=self._lwr[1])
        else:
            for i, readout in enumerate(self._readouts):
                arrays[f"readout{i}.S"], arrays[f"readout{i}.Z"] = readout.S, readout.Z
            fitted["n_readouts"] = len(self._readouts)
        return {"params": params, "fitted": fitted}, arrays

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> DMP:
        """A DMP written by :meth:`save`; it can be rolled out and refined further.

        Every array's shape and every metadata value's type and range are checked before
        use (a rollout of ``duration / dt`` steps must stay within the limit ``STEPS``).
        """
        params, fitted = check_params(cls, meta["params"]), meta["fitted"]
        if "bias_range" in params:
            params["bias_range"] = tuple(params["bias_range"])
        model = cls(**params)
        model.validate_params()
        d = meta_number(fitted, "n_dims", 1, limit("DIMS"), integer=True)
        check_canonical(fitted.get("canonical"))
        features = {k.split(".", 1)[1]: v for k, v in arrays.items() if k.startswith("features.")}
        model.features_ = (GaussianBasis if model.forcing == "gbf" else ELMFeatures).from_arrays(features)
        n = check_limit("N_BASIS", model.features_.n_features, "the number of features")
        model.n_dims_, model.canonical_ = d, fitted["canonical"]
        model.stiffness_, model.damping_ = system_gains(model.system, model.stiffness)
        for key, derived in (("stiffness", model.stiffness_), ("damping", model.damping_)):
            if not np.isclose(meta_number(fitted, key, positive=True), derived, rtol=1e-9):
                raise MplearnValueError(f"metadata {key!r} is {fitted[key]}, the parameters give {derived}")
        model.duration_ = meta_number(fitted, "duration", positive=True)
        model.dt_ = meta_number(fitted, "dt", positive=True)
        if model.dt_ > model.duration_:
            raise MplearnValueError(f"metadata 'dt' ({model.dt_}) exceeds 'duration' ({model.duration_})")
        check_limit("STEPS", model.duration_ / model.dt_, "the rollout length duration/dt")
        model.n_seen_ = meta_number(fitted, "n_seen", 0, integer=True)
        model.reference_start_, model.start_, model.goal_ = (
            array_entry(arrays, name, (d,)) for name in ("reference_start", "start", "goal"))
        model.demo_starts_ = array_entry(arrays, "demo_starts", (None, d))
        model.demo_coef_ = array_entry(arrays, "demo_coef", (len(model.demo_starts_), n, d))
        model.start_bandwidth_ = model._bandwidth()
        if not np.isclose(meta_number(fitted, "start_bandwidth", positive=True), model.start_bandwidth_, rtol=1e-9):
            raise MplearnValueError(f"metadata 'start_bandwidth' is {fitted['start_bandwidth']}, the demos' starts "
                                    f"give {model.start_bandwidth_}")
        if model.regression == "lwr":
            model._lwr = [array_entry(arrays, name, (n, d)) for name in ("lwr_numerator", "lwr_denominator")]
            model._readouts = []
        else:
            n_readouts, width = (1, d) if model.system == "park" else (d, 1)
            if meta_number(fitted, "n_readouts", 1, integer=True) != n_readouts:
                raise MplearnValueError(f"metadata 'n_readouts' is {fitted['n_readouts']}, expected {n_readouts}")
            model._readouts = [OnlineReadout.from_state(array_entry(arrays, f"readout{i}.S", (n, n)),
                                                        array_entry(arrays, f"readout{i}.Z", (n, width)),
                                                        model._epsilon(), 0)
                               for i in range(n_readouts)]
        model.coef_ = array_entry(arrays, "coef", (n, d))
        model.coef_.setflags(write=False)
        return model
