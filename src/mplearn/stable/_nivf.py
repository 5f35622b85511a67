"""Neurally imprinted vector fields, NiVF (Ch. 3; Lemme et al. 2014).

An ELM ``v(x) = W^T h(x - x*)`` (Sec. 3.2.2) learns the demonstrated velocities by the
quadratic program of Eq. (3.10) under sampled linear constraints: the Lyapunov
condition ``grad L(u)^T v(u) < 0`` in the workspace Omega (Eq. 3.8-3.11) for a
candidate ``L`` (``L_q``, ``L_P`` or ``L_ELM``, Sec. 3.4) and the workspace condition
``n(u)^T v(u) <= 0`` on its border (Eq. 3.12), placed by Alg. 3.1.

Fitting, in order: (1) the candidate (``L_P`` by a smooth surrogate of ``M`` and
L-BFGS, ``L_ELM`` by Alg. 3.2); (2) ridge regression (round 0), then Alg. 3.1 with
warm QP re-solves of one growing problem, by default with up to 10 well-spread points
per condition and round (``constraints_per_round``; 1 is the thesis's one point);
(3) beyond the thesis, gaps left between samples are closed: the worst violators of a regular grid (not the verification grid)
and the end points of random rollouts that do not reach the target join the
constraints, and Alg. 3.1 runs again (at most 4 passes; the last pass is Alg. 3.1
alone, so its stop criterion decides ``sampling_["converged"]``); (4) the ex-post check
(grid scan and random starts, :mod:`mplearn.stable._verify`) is stored with the model;
a fit that fails it is redone with the next random draw, at most twice
(``sampling_["attempts"]``; LASA CShape and Line had one failing L_ELM seed in 26 x 3);
so is, once, a fit that reproduces one demo much worse than the others
(``outlier_ratio``).
Optionally (``n_draws``), several initialisations are fitted and the first whose
reproductions cover the demonstrations is kept, before the check.
A model that misses its stability target is flagged (``stable_`` is False, a warning
names the achieved ratio) or, with ``on_unstable="raise"``, refused.

This module is the estimator: its parameters, the choice among draws and their check,
prediction and control. One draw (steps 1-3) is :mod:`mplearn.stable._nivf_passes`, the
file format :mod:`mplearn.stable._nivf_file`.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted, clone
from mplearn._params import POSITIVE, Interval, Options
from mplearn._persist import Persistent
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, LyapunovFunction, Seed
from mplearn.stable._candidates import LYAPUNOV_CANDIDATES, lyapunov_learner
from mplearn.stable._control import controlled_velocity
from mplearn.stable._elm_field import ELMControl
from mplearn.stable._measures import finite_reproductions, trajectory_error
from mplearn.stable._nivf_file import nivf_document, nivf_from_document
from mplearn.stable._nivf_passes import fit_draw
from mplearn.stable._verify import verify_field
from mplearn.trajectory import Trajectory, as_trajectories

__all__ = ["NiVF", "UnstableModelError", "LYAPUNOV_CANDIDATES"]

_KIND = "NiVF"
_COVERAGE = 1.25  # reverse / forward E_traj that accepts a draw (n_draws)
_RETRIES = 2  # new draws after a fit that fails its own stability check


class UnstableModelError(MplearnValueError):
    """The learned field missed its stability target (raised with ``on_unstable="raise"``)."""


#: The smallest ridge ``epsilon``: below it the ridge vanishes beside the Gram matrix's
#: rounding, and subnormal values slow every product down by orders of magnitude.
MIN_RIDGE = 1e-15


#: The fewest samples of one demonstration: fewer give a field no shape to imitate
#: (and its constraint sampling nothing to converge on).
MIN_SAMPLES = 10
#: The most dimensions of a field: the iCub's torso and arm have 10 joints (Sec. 3.6 uses 3-D).
MAX_DIMS = 10
#: The smallest extent of a demonstration (its speeds and Omega are scaled by it).
MIN_EXTENT = 1e-9


def _check_point_to_point(demos) -> None:
    """Refuse demonstrations a stable field toward their end cannot reproduce (Sec. 3.1).

    At most :data:`MAX_DIMS` dimensions; each needs :data:`MIN_SAMPLES` samples and must end away from its start: a path back
    to its start (a loop, a gesture out and back) leaves the attractor and comes back, which
    no field with a single stable point at the target does.
    """
    if demos[0].n_dims > MAX_DIMS:
        raise MplearnValueError(f"the demonstrations have {demos[0].n_dims} dimensions; NiVF learns fields of at most "
                                f"{MAX_DIMS} (its constraint sampling and check cover Omega by samples whose need grows "
                                "with the dimension): reduce them, e.g. to the task space or by PCA")
    for i, demo in enumerate(demos):
        if demo.n_steps < MIN_SAMPLES:
            raise MplearnValueError(f"demonstration {i} has {demo.n_steps} samples; a vector field needs at least "
                                    f"{MIN_SAMPLES} per demonstration")
        extent = float(np.max(np.ptp(demo.x, axis=0)))
        if 0 < extent < MIN_EXTENT:
            raise MplearnValueError(f"demonstration {i} spans {extent:.3g}: below {MIN_EXTENT:g} the field's "
                                    "normalisation overflows; rescale the data (e.g. to millimetres)")
        if np.linalg.norm(demo.x[0] - demo.goal) <= 0.01 * extent:
            raise MplearnValueError(f"demonstration {i} ends where it starts (within 1 % of its extent): a stable "
                                    "vector field toward its end point cannot leave that point and come back; "
                                    "decompose it or fit a DMP instead")


class NiVF(Persistent, BaseEstimator):
    r"""Neurally imprinted stable vector field for point-to-point motions (Ch. 3).

    Parameters
    ----------
    lyapunov : {"quadratic", "pquadratic", "elm"}, candidate learner or candidate, default "pquadratic"
        The Lyapunov candidate, a sub-estimator (:mod:`mplearn.stable._candidates`):
        :class:`QuadraticCandidate` (``L_q``), :class:`PQuadraticCandidate` (``L_P``,
        Eq. 3.13-3.15; its ``alpha``) or :class:`ELMCandidate` (``L_ELM``, Eq.
        3.18-3.20, Alg. 3.2; its network), a name for one of them with its defaults, or a
        fixed candidate object (``value``, ``gradient`` of positions relative to the
        target). Nested parameters: ``set_params(lyapunov__n_hidden=50)``.
    n_hidden : int, default 100
        ``R`` (Tab. 4.2).
    epsilon : float, optional
        Ridge regularisation of Eq. (3.10) (Tab. 4.2: 1e-8). Default: 1e-8 up to
        three dimensions, as the thesis on LASA
        (2-D) and in Sec. 3.6 (3-D); 1e-5 beyond, where 1e-8 leaves a field too stiff for
        its Euler steps to settle (joint-space demos: none of 100 random starts within
        0.01 rad of the target at 5-D and 6-D, against all of them with 1e-5, at a fifth of
        the fit time; ``benchmarks/performance.py``). Up to three dimensions, demonstrations
        that lie flat (:func:`~mplearn.stable.lies_flat`: a straight stroke in 2-D, a planar
        motion in 3-D) get 1e-4, and L_ELM's candidate 1e-5: no sample constrains the
        field off their line or plane, and with 1e-8 the QP drives it there to tens or
        hundreds of times the demonstrated speed. On five such cases x 5 seeds x both
        candidates, 26 of 50 fits then passed their own check (the slowest after 161 s of
        repairs and redraws) and reproduced with a mean E_traj of 1.6, against 49 of 50
        in at most 5 s and 0.0038 (docs/results/flat_demos.md). The value used is
        ``epsilon_``.
    input_scaling : float, optional
        Input weights of the field's hidden layer, uniform in ``[-s, s]`` on Omega
        mapped to ``[-1, 1]^d`` (Tab. 4.2: 1). Default: 2 with ``L_ELM``, 1 otherwise.
        With ``s = 1`` the data span only about ``[-0.7, 0.7]`` of the inputs and the
        logistic features are nearly linear there; with ``L_ELM`` the result then
        depends strongly on the draw where the demos start against the candidate
        (Leaf_2, seeds 0-5: E_traj 0.006-0.021, against 0.007-0.010 with ``s = 2``;
        docs/results/nivf_speed.md). ``L_P`` and ``L_q`` do better with ``s = 1``.
    slope, bias_range
        Hidden layer (Tab. 4.2: 1, [-1, 1]).
    workspace_margin : float, default 0.4
        Omega is the data's bounding box with sides ``1 + margin`` as long (Tab. 4.2: 40 %).
    workspace : (array-like, array-like), optional
        Omega as absolute ``(low, high)``, overriding ``workspace_margin``.
    n_candidates : int, default 5000
        ``N_C`` of Alg. 3.1 (Tab. 4.2: 5000).
    p : float, default 1.0
        Share of the ``N_C`` candidates that must fulfil each condition (Alg. 3.1).
    max_rounds : int, default 2000
        Round limit of Alg. 3.1.
    constraints_per_round : int, default 10
        Beyond the thesis (1: Alg. 3.1 and 3.2 as printed, one point per condition and
        round). Each round still tests ``N_C`` fresh candidates and stops when every
        condition reaches ``p`` (the thesis's rule, unchanged); a condition that misses
        it gets up to this many of its violating candidates, the most violating first,
        each at least a tenth of the candidates' diagonal from those chosen before.
        Every round re-solves the QP at a cost that barely depends on the rows it
        added, so fewer rounds are faster where Alg. 3.1 needs many (7-D joint-space
        demos: about 700 -> 200 rounds); LASA E_traj and stability are not worse
        (docs/results/nivf_sampling.md).
    refine_rounds, refine_batch : int, default 10 and 2
        After Alg. 3.1, up to ``refine_rounds`` rounds that add the ``refine_batch``
        worst violators of a regular grid (151^2 in 2-D, 31^3 in 3-D; not the
        verification grid) as constraints; 0 switches this off (the thesis's Alg. 3.1 alone).
    border : bool, default True
        Sample the workspace constraints of Eq. (3.12).
    border_margin : float, default 0.1
        The inward speed those constraints demand on Omega's border, ``n^T v <= -margin``
        in units of the median demonstrated speed (Eq. 3.12 reads ``n^T v <= 0``; 0.001
        before issue 33). A start outside Omega moves as a border point under
        :meth:`predict`, so this is how fast it comes back: with 0.001 it crept (26 LASA
        shapes x 2 candidates x 10 seeds: 467 of 520 fits brought every start around
        Omega home within their horizon), with 0.1, 511 of 520, at the same E_traj and
        fit time (``docs/results/nivf_predict.md``).
    constraint_region : callable, optional
        ``mask = region(x)`` for absolute positions ``x`` (n, d): Lyapunov constraints
        are sampled only where it is True (Fig. 3.7).
    fixed_point : bool, default True
        Add the equalities ``v(x*) = 0`` (Sec. 3.2.1 asks ``v(x*) = 0``); False as in
        the thesis's QP.
    lyapunov_margin : float, default 0.003
        The strict ``dL/dt < 0`` is imposed as
        ``grad L^T v <= -margin s |grad L| min(|u| / r, 1)``: an inward speed along
        ``-grad L`` of at least ``margin`` times the median demo speed ``s``, ramped down
        linearly within ``r`` = 5 % of half of Omega's diagonal around the target (so
        that ``v(x*) = 0`` stays feasible and the field still converges quickly there).
        A setting of the field's constraints, whatever the candidate, so it is NiVF's.
    solver : str, optional
        QP solver name for qpsolvers; default DAQP.
    verify : bool, default True
        Run the ex-post check after fitting.
    n_starts : int, default 100
        Random starts of the check (``N_s``).
    radius : float, default 1.0
        Convergence radius of the check (LASA: 1 mm).
    on_unstable : {"warn", "raise", "ignore"}, default "warn"
        What to do when the check's convergence share is below 1 or sampling did not
        converge: ``stable_`` is False in every case.
    n_draws : int, optional
        Beyond the thesis, off by default (None: 1). Fit up to ``n_draws`` random
        initialisations (candidate network and hidden layer), one after the other,
        until one *covers* the training demos: its reproductions from the demo starts
        skip no part of them (E_traj demonstration -> reproduction at most 1.25 times
        reproduction -> demonstration, Eq. 3.22 both ways; see
        :func:`~mplearn.stable.trajectory_error`); if none does, the one with the
        lowest sum of both is kept. A draw can leave a shortcut from a demo's start to
        the target: LASA demos start at rest, moving against the candidate, where the
        field follows ``-grad L`` of that draw (Leaf_2, ``input_scaling=1``, seeds 0-5:
        mean E_traj 0.013 with one draw, 0.009 with up to 5). Each draw costs a fit;
        only the kept one is verified; ``sampling_["draws"]`` lists each draw's
        (forward, reverse) E_traj.
    outlier_ratio : float or None, default 5
        Beyond the thesis. After a fit, the reproductions from the demos' starts (Alg.
        4.3) are compared with their demos (E_traj per demo, Eq. 3.22); when the worst
        demo's error exceeds ``outlier_ratio`` times the median demo's, the fit is redone
        once with the next draw (``sampling_["demo_spread"]`` lists each draw's ratio).
        Such a draw follows all demos but one, which it leaves where the candidate
        disagrees with that demo, at an angle that depends on the draw (LASA L_ELM, 10
        seeds: std/mean of E_traj LShape 0.25 -> 0.07, Leaf_2 0.18 -> 0.08; about one fit
        in nine is redone; docs/results/nivf_speed.md). None or 0 switches it off.
    random_state : int, Generator or None
        Seeds every draw: the candidate's, the hidden layer, the constraint samples.

    Attributes
    ----------
    target_ : ndarray, shape (d,)
        The attractor ``x*`` (the mean demo end point), absolute.
    box_ : Box
        Omega relative to the target; ``workspace_`` is Omega in absolute coordinates.
    layer_ : HiddenLayer
    coef_ : ndarray, shape (n_hidden, d)
        The read-out ``W`` (velocities in data units, LASA mm/s).
    candidate_learner_ : BaseEstimator
        The candidate learner that ``lyapunov`` names (cloned), fitted: the one owner of
        the candidate's settings within the model (its file saves them).
    lyapunov_ : QuadraticLyapunov or ELMLyapunov
    violation_ : float
        ``M`` of Eq. (3.17) of the candidate on the training data.
    n_constraints_ : dict
        ``{"lyapunov": #U_1, "border": #U_2}`` (and the candidate's own pools for L_ELM).
    epsilon_ : float
        The ridge regularisation used (``epsilon`` or its default).
    train_seconds_ : float
    sampling_ : dict
        Rounds, convergence, shares of fulfilling candidates.
    verification_ : dict
        See :func:`~mplearn.stable.verify_field`.
    stable_ : bool

    See Also
    --------
    mplearn.baselines.SEDS : stable by construction (a GMM with constraints), the thesis's comparison.
    mplearn.stable.Rollout : step-by-step motion with Alg. 4.3's stop rule.

    Notes
    -----
    The read-out solves the quadratic program of Eq. (3.10),

    .. math::

       \min_W \; \lVert H W - V \rVert^2 + \varepsilon \lVert W \rVert^2

    subject to

    .. math::

       \nabla L(u)^\top W^\top h(u) < 0 \quad (u \in U_1), \qquad
       n(u)^\top W^\top h(u) \le 0 \quad (u \in U_2),

    with the Lyapunov constraints (Eq. 3.8) at the points :math:`U_1` that Alg. 3.1
    samples in the workspace and the workspace constraints (Eq. 3.12) at points
    :math:`U_2` of its border.

    References
    ----------
    .. [1] A. Lemme, K. Neumann, R. F. Reinhart, J. J. Steil. Neural learning of vector
       fields for encoding stable dynamical systems. *Neurocomputing* 141, 3-14, 2014.
    .. [2] K. Neumann, M. Rolf, J. J. Steil. Reliable integration of continuous
       constraints into extreme learning machines. *Int. J. of Uncertainty, Fuzziness and
       Knowledge-Based Systems* 21 (Suppl. 2), 35-50, 2013. :doi:`10.1142/S021848851340014X`

    Examples
    --------
    >>> from mplearn.data import load
    >>> from mplearn.stable import NiVF
    >>> demos = load("lasa:Angle")                  # 7 tablet recordings, mm and mm/s
    >>> model = NiVF("pquadratic", random_state=0).fit(demos)
    >>> model.stable_
    True
    >>> model.predict(demos[0].x[:2]).shape         # velocities, mm/s
    (2, 2)
    """

    _KIND = _KIND

    def __init__(self, lyapunov: str | BaseEstimator | LyapunovFunction = "pquadratic", *, n_hidden: int = 100,
                 epsilon: float | None = None, input_scaling: float | None = None,
                 slope: float | tuple[float, float] = 1.0, bias_range: float | tuple[float, float] = (-1.0, 1.0),
                 workspace_margin: float = 0.4, workspace: tuple[ArrayLike, ArrayLike] | None = None,
                 n_candidates: int = 5000, p: float = 1.0, max_rounds: int = 2000, constraints_per_round: int = 10,
                 refine_rounds: int = 10, refine_batch: int = 2, border: bool = True, border_margin: float = 0.1,
                 constraint_region: Callable[[np.ndarray], ArrayLike] | None = None, fixed_point: bool = True,
                 lyapunov_margin: float = 0.003, solver: str | None = None, verify: bool = True,
                 n_starts: int = 100, radius: float = 1.0, on_unstable: str = "warn", n_draws: int | None = None,
                 outlier_ratio: float | None = 5.0, random_state: Seed = None):
        self.lyapunov = lyapunov
        self.n_hidden = n_hidden
        self.epsilon = epsilon
        self.input_scaling = input_scaling
        self.slope = slope
        self.bias_range = bias_range
        self.workspace_margin = workspace_margin
        self.workspace = workspace
        self.n_candidates = n_candidates
        self.p = p
        self.max_rounds = max_rounds
        self.constraints_per_round = constraints_per_round
        self.refine_rounds = refine_rounds
        self.refine_batch = refine_batch
        self.border = border
        self.border_margin = border_margin
        self.constraint_region = constraint_region
        self.fixed_point = fixed_point
        self.lyapunov_margin = lyapunov_margin
        self.solver = solver
        self.verify = verify
        self.n_starts = n_starts
        self.radius = radius
        self.on_unstable = on_unstable
        self.n_draws = n_draws
        self.outlier_ratio = outlier_ratio
        self.random_state = random_state

    # ----------------------------------------------------------------- fitting
    _constraints = {
        "on_unstable": [Options("warn", "raise", "ignore")],
        "epsilon": [Interval(float, MIN_RIDGE, None), None],
        "lyapunov_margin": [Interval(float, 0, None)],
        "border_margin": [Interval(float, 0, None)],
        "radius": [POSITIVE],
        "constraints_per_round": [Interval(int, 1, None)],
        "n_draws": [Interval(int, 1, None), None],
        "outlier_ratio": [Interval(float, 0, None), None],
    }

    def _check_relations(self) -> None:
        epsilon = getattr(lyapunov_learner(self.lyapunov), "epsilon", None)   # the candidate's own ridge
        if epsilon is not None and not (np.isfinite(epsilon) and epsilon >= MIN_RIDGE):
            raise MplearnValueError(f"lyapunov__epsilon must be a number of at least {MIN_RIDGE:g} (a smaller ridge "
                                    f"is lost to rounding and only slows the solver), got {epsilon}")

    @single_threaded
    def fit(self, demos: Trajectory | Sequence[Trajectory]) -> NiVF:
        """Learn the field from demonstrations (Alg. 3.1, preceded by Alg. 3.2 for L_ELM).

        Parameters
        ----------
        demos : Trajectory or sequence of Trajectory
            Each with positions ``x`` (n_i, d) and velocities ``v`` (LASA: mm, mm/s);
            the target is the mean end point.

        Returns
        -------
        self
        """
        self.validate_params()
        demos = as_trajectories(demos)
        _check_point_to_point(demos)
        started = time.perf_counter()
        n_draws = 1 if self.n_draws is None else int(self.n_draws)
        rng = np.random.default_rng(self.random_state)
        spreads: list[float] = []
        for attempt in range(_RETRIES + 1):
            # a draw that fails its own check is replaced by the next one (at most _RETRIES),
            # and once a draw that leaves one demo (outlier_ratio)
            if n_draws == 1:
                fit_draw(self, demos, rng)
            else:
                self._fit_best_draw(demos, rng, int(n_draws))
            self.verification_ = {}
            if self.verify:
                self.verification_ = verify_field(self, n_starts=self.n_starts, radius=self.radius,
                                                  random_state=0)
            if self.verify and self._problems():
                continue
            if self.outlier_ratio and len(spreads) == 0 and attempt < _RETRIES and len(demos) > 2:
                spreads.append(self._demo_spread(demos))
                if spreads[-1] > self.outlier_ratio:
                    continue
            break
        if spreads and len(spreads) < attempt + 1:
            spreads.append(self._demo_spread(demos))
        self.sampling_ = {**self.sampling_, "attempts": attempt + 1, "demo_spread": spreads}
        self.train_seconds_ = time.perf_counter() - started
        self._judge()
        return self

    def _demo_spread(self, demos) -> float:
        """Worst over median of the demos' E_traj (Eq. 3.22) of reproductions from their starts."""
        paths = finite_reproductions(self._control, demos, tolerance=self.radius)
        if paths is None:
            return float("inf")
        errors = np.array([trajectory_error([path], [demo]) for path, demo in zip(paths, demos)])
        median = float(np.median(errors))
        return float(errors.max() / median) if median > 0 else 1.0

    def _fit_best_draw(self, demos, rng, n_draws: int) -> None:
        """Fit up to ``n_draws`` initialisations; keep the first that covers the demos.

        A draw *covers* the demos when its reproductions from the demo starts skip no
        part of them: E_traj demonstration -> reproduction is at most 1.25 times E_traj
        reproduction -> demonstration (Eq. 3.22). If none does, the draw with the lowest
        sum of both is kept.
        """
        best, scores = None, []
        for seed in rng.integers(2**63 - 1, size=n_draws):
            draw = clone(self).set_params(n_draws=1, verify=False)
            fit_draw(draw, demos, np.random.default_rng(seed))
            paths = finite_reproductions(draw._control, demos, tolerance=self.radius)
            forward, reverse = np.inf, np.inf
            if paths is not None:
                forward = trajectory_error(paths, demos)
                reverse = trajectory_error(paths, demos, reverse=True)
            scores.append([float(forward), float(reverse)])
            if best is None or forward + reverse < best[0]:
                best = (forward + reverse, draw)
            if reverse <= _COVERAGE * forward:
                break
        self.__dict__.update({k: v for k, v in vars(best[1]).items() if k.endswith("_")})
        self.sampling_ = {**self.sampling_, "draws": scores}

    def _problems(self) -> list[str]:
        """Why the fitted field misses its stability target (empty if it does not)."""
        share = self.verification_.get("convergence_share")
        problems = []
        if not self.sampling_["converged"]:
            problems.append(f"constraint sampling stopped early ({self.sampling_['message']})")
        if self.lyapunov_info_.get("converged") is False:
            problems.append(f"L_ELM candidate sampling stopped early ({self.lyapunov_info_['message']})")
        if share is not None and share < 1.0:
            problems.append(f"only {share:.2f} of {self.verification_['n_starts']} random starts "
                            f"converge within {self.radius:g} of the target")
        return problems

    def _judge(self):
        problems = self._problems()
        self.stable_ = not problems
        if problems and self.on_unstable != "ignore":
            message = "NiVF missed its stability target: " + "; ".join(problems)
            if self.on_unstable == "raise":
                raise UnstableModelError(message)
            warnings.warn(message, RuntimeWarning, stacklevel=3)

    # --------------------------------------------------------------- prediction
    def _check_fitted(self):
        check_fitted(self, "coef_")

    def _positions(self, x, name="x") -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1 and x.shape == (self.n_dims_,):
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.n_dims_:
            raise MplearnValueError(f"{name} must have shape (n, {self.n_dims_}), got {x.shape}")
        return x

    def predict_relative(self, u: ArrayLike) -> np.ndarray:
        """``v(u) = W^T h(u)`` for positions ``u`` (n, d) relative to the target."""
        return self.layer_.states(u) @ self.coef_

    def predict(self, x: ArrayLike, *, raw: bool = False) -> np.ndarray:
        """The velocity, shape (n, d), at absolute positions ``x`` (n, d) toward the target.

        By default the field that the stability guarantee covers, Alg. 4.3 lines 1-5
        (:meth:`control`): the learned field ``v(x) = W^T h(x - x*)`` (Eq. 3.2.2) inside
        Omega (``workspace_``), and outside it the field at the projection of ``x``
        onto Omega's border.

        Parameters
        ----------
        x : array-like, shape (n, d) or (d,)
        raw : bool, default False
            The network's output ``v(x)`` everywhere, without the projection.

        Notes
        -----
        Where convergence is guaranteed: the fit constrains the field at sampled points
        of Omega to decrease the Lyapunov candidate (Eq. 3.10) and at sampled points of
        its border to point inwards (Eq. 3.12), and ``stable_`` is True only when the
        verification (:func:`~mplearn.stable.verify_field`) found no violation on its
        grid over Omega and ``n_starts`` uniform random starts in Omega reached within
        ``radius`` of the target. That is the region covered: starts in Omega, checked
        by samples. Outside Omega this velocity carries a start to the border point it
        projects to, and from there on it moves as a start on the border, which
        converges where the border constraints hold between their samples (they are not
        verified), at least as fast as they demand (``border_margin``). Measured on the
        26 LASA shapes x 2 candidates x 10 seeds (``docs/results/nivf_predict.md``), from
        100 new starts in Omega this velocity reached the target in 519 of 520 fits (the
        raw field in 470), and from starts in a box three times as wide, most of them
        outside Omega, in 511 of 520 fits within the model's horizon (the raw field in
        58): use it, and keep the starts that must arrive in ``workspace_`` (or widen
        it, ``workspace_margin``).
        """
        self._check_fitted()
        if raw:
            return self.predict_relative(self._positions(x) - self.target_)
        return self.control(x)

    __call__ = predict

    def control(self, x: ArrayLike, goal: ArrayLike | None = None) -> np.ndarray:
        """Alg. 4.3 lines 1-5: velocity at ``x`` (n, d) toward ``goal`` (default ``target_``).

        The position relative to the goal is projected onto Omega's border when it
        lies outside; returns shape (n, d).
        """
        self._check_fitted()
        goal = self.target_ if goal is None else np.asarray(goal, dtype=float)
        return controlled_velocity(self.predict_relative, self.box_, self._positions(x), goal)

    @property
    def _control(self) -> ELMControl:
        """:meth:`control` toward the target without the checks, for the fit's own roll-outs
        (positions (n, d) already validated; the checks cost a third of a 100-start step),
        on arrays prepared once (:class:`~mplearn.stable._elm_field.ELMControl`)."""
        return ELMControl(self.layer_, self.coef_, self.box_, self.target_)

    def lyapunov_value(self, x: ArrayLike) -> np.ndarray:
        """The candidate ``L(x - x*)``, shape (n,), at absolute positions (n, d)."""
        self._check_fitted()
        return self.lyapunov_.value(self._positions(x) - self.target_)

    def lyapunov_gradient(self, x: ArrayLike) -> np.ndarray:
        """``grad L(x - x*)``, shape (n, d), at absolute positions (n, d)."""
        self._check_fitted()
        return self.lyapunov_.gradient(self._positions(x) - self.target_)

    def summary(self) -> dict:
        """Training statistics as a JSON-able dict."""
        self._check_fitted()
        return {"lyapunov": self.candidate_learner_.kind, "train_seconds": self.train_seconds_,
                "n_constraints": int(self.n_constraints_["lyapunov"] + self.n_constraints_["border"]),
                "n_constraints_detail": {k: int(v) for k, v in self.n_constraints_.items()},
                "violation": self.violation_, "sampling": self.sampling_,
                "verification": self.verification_, "stable": self.stable_}

    # -------------------------------------------------------------- persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The versioned model format (:func:`~mplearn.stable._nivf_file.nivf_document`)."""
        self._check_fitted()
        return nivf_document(self)

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> NiVF:
        """A model written by :meth:`save` (:func:`~mplearn.stable._nivf_file.nivf_from_document`)."""
        return nivf_from_document(cls, meta, arrays)
