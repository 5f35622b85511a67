"""Lyapunov candidates as sub-estimators of :class:`~mplearn.stable.NiVF` (Sec. 3.4).

A candidate learner is a small scikit-learn estimator: its parameters are its own
(``alpha`` of ``L_P``, the network of ``L_ELM``), and ``fit(X, V, box, ...)`` learns the
candidate ``L`` from the demonstrations relative to the target (``candidate_``, with
``value`` and ``gradient``) and what its learning reports (``info_``; its
``"violation"``, where given, is ``M`` of Eq. 3.17 of ``candidate_`` on those samples as
:func:`~mplearn.stable.violation` computes it, which NiVF takes as ``violation_``). The NiVF passes
its random generator and the settings it shares with the candidate (hidden layer
shape, constraint sampling), so that one ``random_state`` controls the whole fit, and
tunes nested parameters the scikit-learn way: ``NiVF(lyapunov=ELMCandidate())
.set_params(lyapunov__n_hidden=50)``.

The names ``"quadratic"``, ``"pquadratic"`` and ``"elm"`` stand for these learners with
their defaults (:func:`lyapunov_learner`).
"""

from __future__ import annotations

import numpy as np

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._estimator import BaseEstimator, clone
from mplearn._limits import limit
from mplearn._params import Interval
from mplearn._typing import ArrayLike, LyapunovFunction, Seed
from mplearn.stable._lyapunov import (
    ELMLyapunov,
    QuadraticLyapunov,
    fit_pquadratic,
    learn_elm_lyapunov,
    violation,
)
from mplearn.stable._workspace import Box, lies_flat

__all__ = ["QuadraticCandidate", "PQuadraticCandidate", "ELMCandidate", "FixedCandidate",
           "LYAPUNOV_CANDIDATES", "lyapunov_learner"]


class QuadraticCandidate(BaseEstimator):
    """``L_q(u) = u^T u`` (Sec. 3.4): nothing to learn."""

    kind = "quadratic"

    def fit(self, X: ArrayLike, V: ArrayLike, box: Box | None = None, **shared: object) -> QuadraticCandidate:
        """Set ``candidate_`` to the identity quadratic in ``X.shape[1]`` dimensions."""
        self.candidate_, self.info_ = QuadraticLyapunov.identity(X.shape[1]), {}
        return self


class PQuadraticCandidate(BaseEstimator):
    """``L_P(u) = u^T P u`` fitted to the demonstrations (Eq. 3.13-3.15).

    Parameters
    ----------
    alpha : float, default 0.1
        Smallest eigenvalue of ``P`` (Sec. 3.4.1).
    """

    kind = "pquadratic"

    def __init__(self, alpha: float = 0.1):
        self.alpha = alpha

    def fit(self, X: ArrayLike, V: ArrayLike, box: Box | None = None, *, random_state: Seed = None,
            **shared: object) -> PQuadraticCandidate:
        """Minimise the violation ``M`` of Eq. (3.17) over ``P`` (smooth surrogate, L-BFGS)."""
        self.candidate_, self.info_ = fit_pquadratic(X, V, alpha=self.alpha, random_state=random_state)
        return self


#: L_ELM's default ``epsilon`` for demonstrations that lie flat in at most three dimensions.
FLAT_CANDIDATE_EPSILON = 1e-5


def flat_up_to_3d(X: np.ndarray) -> bool:
    """Whether positions ``X`` (n, d) have at most three dimensions and lie flat
    (:func:`~mplearn.stable.lies_flat`): where NiVF's and L_ELM's default ``epsilon``
    regularise more (see :class:`~mplearn.stable.NiVF`)."""
    return X.shape[1] <= 3 and lies_flat(X)


class ELMCandidate(BaseEstimator):
    """``L_ELM``, a network learned under sampled constraints (Eq. 3.18-3.20, Alg. 3.2).

    Parameters
    ----------
    n_hidden : int, default 100
        Hidden neurons (Sec. 3.5.3: 100).
    epsilon : float, optional
        Ridge regularisation (Sec. 3.5.3: 1e-8). Default: 1e-8, and 1e-5 for
        demonstrations that lie flat in at most three dimensions
        (:func:`~mplearn.stable.lies_flat`, see NiVF's ``epsilon``).
    input_scaling : float, default 4
        Input weights uniform in ``[-s, s]`` on Omega mapped to ``[-1, 1]^d``. With
        ``s = 1`` the candidate is too smooth to follow curved demonstrations (J-2:
        ``M`` 0.08 against 0.01 with ``s = 4``); the thesis's inputs were not normalised
        to ``[-1, 1]`` (Omega of Sec. 3.5 spans 2.6 x 3.6).
    targets : {"direction", "velocity"}, default "direction"
        What ``-grad L`` regresses on in Eq. (3.18): the unit directions of the
        velocities (every sample alike, as in ``M``) or the velocities as printed
        (samples weigh by their speed, so the slow starts of demos that begin at rest
        count less). Measured over 10 seeds without the outlier redraw:
        "velocity" narrows the std/mean of L_ELM's E_traj on DoubleBendedLine (0.23 ->
        0.15) but widens it on Leaf_2 (0.18 -> 0.55) and Khamesh (0.05 -> 0.30, mean
        0.015 -> 0.050), so the default stays "direction"
        (docs/results/tab3_2_seed_spread.md).
    n_members : int, default 3
        ``K``, beyond the thesis (Alg. 3.2 learns one network: ``K = 1``, bit for bit
        as before). The candidate is the mean of ``K`` candidates, each learned by Alg.
        3.2 from its own draw (network and constraint samples, one after the other from
        the same generator), ``L = (1/K) sum_k L^(k)``. The conditions of Eq. (3.19) are
        linear in ``L``, so the mean meets them wherever every member does; it is one
        :class:`~mplearn.stable.ELMLyapunov` of ``K * n_hidden`` neurons
        (:meth:`ELMLyapunov.mean`), saved like any other. Averaging removes most of the
        candidate draw's share of the spread of E_traj over seeds. Measured with NiVF's
        defaults, 26 single-pattern LASA shapes x 10 seeds
        (docs/results/tab3_2_ensemble_all.md): ``K = 3`` brings every shape's std/mean of
        E_traj to <= 0.15 (worst 0.13, BendedLine; ``K = 1``: 3 shapes above 0.15, worst
        0.22 on DoubleBendedLine) at the same mean E_traj (0.0141 against 0.0142) and
        stability 1.0 on all 260 fits, for a fit about 1.6 times as long (three
        candidate fits, and the field's sampling against 300 neurons). ``K = 2`` leaves
        DoubleBendedLine at 0.26 (tab3_2_seed_spread.md); 3 members of 50 neurons (about
        the cost of one) raise the mean to 0.0149 and GShape's std/mean to 0.29; 3 of 70
        (``n_hidden=70``) keep the mean (0.0142) and every shape within 0.15, but only
        just (BendedLine 0.148 against 0.135), for a median fit of 0.88 against 1.13 s
        (2 fits at once, tab3_2_ensemble_all.md). The default keeps the margin.

    Attributes
    ----------
    candidate_ : ELMLyapunov
    info_ : dict
        That of :func:`~mplearn.stable.learn_elm_lyapunov`; for ``K > 1``,
        ``violation`` is ``M`` of the mean, ``n_positive``, ``n_decrease`` and ``rounds``
        are summed over the members, ``converged`` is true if every member converged,
        ``message`` and ``fulfilled`` are the first non-converged member's (else the
        last member's), and ``member_violations`` lists each member's ``M``.
    """

    kind = "elm"

    _constraints = {"n_members": [Interval(int, 1, None)]}

    def __init__(self, n_hidden: int = 100, epsilon: float | None = None, input_scaling: float = 4.0,
                 targets: str = "direction", n_members: int = 3):
        self.n_hidden = n_hidden
        self.epsilon = epsilon
        self.input_scaling = input_scaling
        self.targets = targets
        self.n_members = n_members

    def fit(self, X: ArrayLike, V: ArrayLike, box: Box, *, random_state: Seed = None,
            **shared: object) -> ELMCandidate:
        """Alg. 3.2 in Omega ``box`` (``n_members`` times); ``shared`` are the NiVF's
        ``bias_range, slope, n_candidates, p, max_rounds, constraints_per_round, solver``.

        Raises
        ------
        ValueError
            If ``n_members`` is not a positive integer, or ``n_members * n_hidden``
            exceeds the limit on a saved network's hidden neurons (``N_HIDDEN``).
        """
        self.validate_params()
        K = self.n_members
        if isinstance(self.n_hidden, (int, np.integer)) and K * self.n_hidden > limit("N_HIDDEN"):
            raise MplearnValueError(f"n_members * n_hidden = {K * self.n_hidden} exceeds the limit of "
                                    f"{limit('N_HIDDEN')} hidden neurons of a Lyapunov network")
        rng = np.random.default_rng(random_state)  # a Generator passes through: members in sequence
        epsilon = self.epsilon
        if epsilon is None:
            epsilon = FLAT_CANDIDATE_EPSILON if flat_up_to_3d(np.asarray(X, dtype=float)) else 1e-8
        fits = [learn_elm_lyapunov(X, V, box, n_hidden=self.n_hidden, epsilon=epsilon,
                                   input_scaling=self.input_scaling, targets=self.targets,
                                   random_state=rng, **shared) for _ in range(int(K))]
        if K == 1:
            self.candidate_, self.info_ = fits[0]
            return self
        members, infos = zip(*fits)
        self.candidate_ = ELMLyapunov.mean(members)
        reported = next((info for info in infos if not info["converged"]), infos[-1])
        self.info_ = {"violation": violation(self.candidate_, X, V),
                      **{key: int(sum(info[key] for info in infos))
                         for key in ("n_positive", "n_decrease", "rounds")},
                      "converged": all(info["converged"] for info in infos),
                      "message": reported["message"], "fulfilled": reported["fulfilled"],
                      "member_violations": [info["violation"] for info in infos]}
        return self


class FixedCandidate(BaseEstimator):
    """A given candidate object (``value``, ``gradient`` of positions relative to the target)."""

    def __init__(self, candidate: LyapunovFunction | None = None):
        self.candidate = candidate

    @property
    def kind(self) -> str:
        return getattr(self.candidate, "kind", "fixed")

    def fit(self, X: ArrayLike, V: ArrayLike, box: Box | None = None, **shared: object) -> FixedCandidate:
        """Use ``candidate`` as it is."""
        self.candidate_, self.info_ = self.candidate, {}
        return self


#: The names NiVF's ``lyapunov`` accepts, each for its learner with default parameters.
LYAPUNOV_CANDIDATES = {"quadratic": QuadraticCandidate, "pquadratic": PQuadraticCandidate,
                       "elm": ELMCandidate}


def lyapunov_learner(spec: str | BaseEstimator | LyapunovFunction) -> BaseEstimator:
    """A fresh candidate learner for NiVF's ``lyapunov`` parameter.

    Parameters
    ----------
    spec : {"quadratic", "pquadratic", "elm"}, candidate learner, or fixed candidate
        A name (its learner with default parameters), an estimator with ``fit`` (cloned),
        or an object with ``value`` and ``gradient`` (wrapped in :class:`FixedCandidate`).

    Raises
    ------
    ValueError, TypeError
        For an unknown name or an object that is neither.
    """
    if isinstance(spec, str):
        if spec not in LYAPUNOV_CANDIDATES:
            raise MplearnValueError(f"lyapunov must be one of {tuple(LYAPUNOV_CANDIDATES)} or a candidate "
                                    f"object, got {spec!r}")
        return LYAPUNOV_CANDIDATES[spec]()
    if isinstance(spec, BaseEstimator) and hasattr(spec, "fit"):
        return clone(spec)
    if hasattr(spec, "gradient") and hasattr(spec, "value"):
        return FixedCandidate(spec)
    raise MplearnTypeError("lyapunov must be a name, a candidate learner (fit) or an object with "
                           "value() and gradient()")
