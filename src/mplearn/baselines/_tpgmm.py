"""Task-parameterised Gaussian mixture model (TP-GMM; Calinon et al. 2013, Calinon 2016).

The participant of Sec. 4.3 that "implements a virtual spring damper system with
variable stiffness and damping". Each demonstration is observed from ``P = 2`` frames,
at its start and at its goal (translations ``b_j``, axes of the world, ``A_j = I``), as
``xi^(j) = [s, x - b_j]`` with the phase ``s = (t - t_0) / T`` in ``[0, 1]``. One mixture
of ``K`` components with per-frame means ``mu_k^(j)`` and covariances ``Sigma_k^(j)`` is
fitted by EM, the responsibilities sharing all frames:

    gamma_kn ∝ pi_k prod_j N(xi_n^(j) | mu_k^(j), Sigma_k^(j)).

For new task parameters (start ``x_0``, goal ``g``) the frames' Gaussians are moved
there and multiplied (Calinon 2016, Eq. 4-5)

    Sigma_k = (sum_j Sigma_k^(j)^-1)^-1,   mu_k = Sigma_k sum_j Sigma_k^(j)^-1 (mu_k^(j) + [0; b_j]),

and Gaussian mixture regression on the phase gives the reference ``x^(s)`` and its
covariance ``Sigma^x(s)``. A spring-damper tracks the reference with a stiffness that
is high where the demonstrations agree (small covariance) and low where they vary:
``x'' = K^P (x^ - x) + K^V (x^' - x')``, ``K^P = V diag(k) V^T`` from the eigenvectors of
``Sigma^x(s)^-1`` with eigenvalues mapped onto ``[k_min, k_max]``, critically damped
``K^V = V diag(2 sqrt(k)) V^T``.

Shapes: ``n`` samples or draws, ``K`` components, ``P`` frames, ``D = 1 + d``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._limits import check_limit
from mplearn._params import RANGE, Check, Interval
from mplearn._persist import Persistent, array_entry, check_params, meta_number, saved_params
from mplearn._threads import single_threaded
from mplearn._typing import ArrayLike, Seed
from mplearn.baselines._gmr import _logsumexp, log_gaussian, precision_cholesky
from mplearn.trajectory import as_trajectories

if TYPE_CHECKING:
    from mplearn.trajectory import Trajectory

__all__ = ["TPGMM"]


def _stiffness_range(value) -> bool:
    return RANGE.accepts(value) and value[0] > 0


class TPGMM(Persistent, BaseEstimator):
    """TP-GMM with start and goal frames, EM-fitted, reproduced by GMR on the phase.

    Parameters
    ----------
    n_components : int, default 5
        ``K``.
    n_iter : int, default 100
        Most EM iterations (stops earlier when the log-likelihood gains less than
        ``tol`` per sample).
    tol : float, default 1e-6
    reg : float, default 1e-4
        Added to the covariances' diagonal, relative to each coordinate's variance.
    stiffness : (float, float), default (20, 400)
        ``(k_min, k_max)`` in 1/s^2 for the spring-damper.
    n_phases : int, default 100
        Samples of each demonstration used for fitting (equally spaced in time).
    random_state : int, Generator or None
        Seeds the initialisation (k-means++ seeding of the phase-position data).

    Attributes
    ----------
    priors_ : ndarray, shape (K,)
    means_ : ndarray, shape (P, K, D)
    covariances_ : ndarray, shape (P, K, D, D)
    precisions_ : ndarray, shape (P, K, D, D)
        Their inverses.
    product_covariances_ : ndarray, shape (K, D, D)
        ``(sum_j Sigma_k^(j)^-1)^-1``, the covariances of the product (any task parameters).
    duration_ : float
        Mean demonstration duration (s): the reproduction's length.
    n_iter_ : int
    """

    _constraints = {
        "n_components": [Interval(int, 1, None)],
        "stiffness": [Check(_stiffness_range, "(k_min, k_max) with 0 < k_min <= k_max")],
    }

    _KIND = "TPGMM"

    def __init__(self, n_components: int = 5, *, n_iter: int = 100, tol: float = 1e-6, reg: float = 1e-4,
                 stiffness: tuple[float, float] = (20.0, 400.0), n_phases: int = 100, random_state: Seed = None):
        self.n_components = n_components
        self.n_iter = n_iter
        self.tol = tol
        self.reg = reg
        self.stiffness = stiffness
        self.n_phases = n_phases
        self.random_state = random_state

    def _frame_data(self, demos) -> np.ndarray:
        """``xi^(j)`` of every sample, shape (P, n, D)."""
        s = np.linspace(0.0, 1.0, self.n_phases)
        frames: list[list[np.ndarray]] = [[], []]
        for demo in demos:
            x = np.column_stack([np.interp(demo.t[0] + s * demo.duration, demo.t, demo.x[:, j])
                                 for j in range(demo.n_dims)])
            for j, origin in enumerate((demo.start, demo.goal)):
                frames[j].append(np.column_stack([s, x - origin]))
        return np.array([np.vstack(f) for f in frames])

    @single_threaded
    def fit(self, demos: Trajectory | Sequence[Trajectory]) -> TPGMM:
        """EM on the demonstrations seen from their start and goal frames."""
        self.validate_params()
        K = self.n_components
        demos = as_trajectories(demos)
        xi = self._frame_data(demos)                                  # (P, n, D)
        P, n, D = xi.shape
        if n < K * D:
            raise MplearnValueError(f"{n} samples are too few for {K} components in {D} dimensions")
        rng = np.random.default_rng(self.random_state)
        ridge = self.reg * np.var(xi, axis=1)[:, None, None, :] * np.eye(D)   # (P, 1, D, D)
        # Initial responsibilities: equal phase bins, the usual TP-GMM start (Calinon 2016).
        edges = np.quantile(xi[0, :, 0] + 1e-9 * rng.standard_normal(n), np.linspace(0, 1, K + 1))
        labels = np.clip(np.searchsorted(edges, xi[0, :, 0], side="right") - 1, 0, K - 1)
        gamma = np.eye(K)[labels].T                                   # (K, n)
        previous = -np.inf
        for self.n_iter_ in range(1, int(self.n_iter) + 1):  # noqa: B020 - the count is the fitted attribute
            weight = gamma.sum(axis=1) + 1e-12                        # M-step
            priors = weight / n
            means = np.einsum("kn,pnd->pkd", gamma, xi) / weight[None, :, None]
            e = xi[:, None, :, :] - means[:, :, None, :]              # (P, K, n, D)
            covariances = (np.einsum("kn,pkni,pknj->pkij", gamma, e, e) / weight[None, :, None, None]
                           + ridge)
            log_p = np.log(priors)[:, None] + sum(                    # E-step
                log_gaussian(xi[j], means[j], precision_cholesky(covariances[j]))[0] for j in range(P))
            total = _logsumexp(log_p, 0)
            gamma = np.exp(log_p - total[None])
            likelihood = float(np.mean(total))
            if likelihood - previous < self.tol:
                break
            previous = likelihood
        self.priors_, self.means_, self.covariances_ = priors, means, covariances
        # With A_j = I the product's covariance does not depend on the task parameters:
        # computed once here rather than at every step of a rollout.
        self.precisions_ = np.linalg.inv(covariances)
        self.product_covariances_ = np.linalg.inv(self.precisions_.sum(axis=0))
        self.duration_ = float(np.mean([demo.duration for demo in demos]))
        self.n_dims_ = D - 1
        return self

    def _product(self, starts, goals):
        """Product of the frames' Gaussians for each draw: means (n, K, D), covariances (K, D, D)."""
        precisions, covariance = self.precisions_, self.product_covariances_
        offsets = np.stack([np.column_stack([np.zeros(len(b)), b]) for b in (starts, goals)])  # (P, n, D)
        moved = self.means_[:, None] + offsets[:, :, None, :]        # (P, n, K, D)
        weighted = np.einsum("pkij,pnkj->nki", precisions, moved)
        return np.einsum("kij,nkj->nki", covariance, weighted), covariance

    def reference(self, starts: ArrayLike, goals: ArrayLike, s: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """GMR of the product mixture on the phase: the reference and its stiffness.

        Parameters
        ----------
        starts, goals : array-like, shape (n, d)
            Task parameters of each draw.
        s : array-like, shape (m,)
            Phases in ``[0, 1]``.

        Returns
        -------
        x : ndarray, shape (m, n, d)
            Reference positions.
        stiffness, damping : ndarray, shape (m, n, d, d)
            ``K^P`` and ``K^V`` (1/s^2, 1/s) along the reference.
        """
        check_fitted(self, "means_", "fit(demos)")
        starts, goals = np.atleast_2d(starts).astype(float), np.atleast_2d(goals).astype(float)
        s = np.atleast_1d(np.asarray(s, dtype=float))
        mu, sigma = self._product(starts, goals)                     # (n, K, D), (K, D, D)
        var_t = sigma[:, 0, 0]                                       # (K,)
        gain = sigma[:, 1:, 0] / var_t[:, None]                      # (K, d)
        conditional = sigma[:, 1:, 1:] - np.einsum("ki,kj->kij", gain, sigma[:, 0, 1:])
        log_h = (np.log(self.priors_)[None, None] - 0.5 * np.log(var_t)[None, None]
                 - 0.5 * (s[:, None, None] - mu[None, :, :, 0]) ** 2 / var_t[None, None])   # (m, n, K)
        h = np.exp(log_h - _logsumexp(log_h, 2)[..., None])
        local = mu[None, :, :, 1:] + gain[None, None] * (s[:, None, None, None] - mu[None, :, :, :1])
        x = np.einsum("mnk,mnkd->mnd", h, local)
        covariance = np.einsum("mnk,kij->mnij", h, conditional)
        values, vectors = np.linalg.eigh(np.linalg.inv(covariance))  # precisions, ascending
        low, high = self.stiffness
        k = low + (high - low) * values / values[..., -1:]
        stiffness = np.einsum("...ij,...j,...kj->...ik", vectors, k, vectors)
        damping = np.einsum("...ij,...j,...kj->...ik", vectors, 2.0 * np.sqrt(k), vectors)
        return x, stiffness, damping

    # -------------------------------------------------------------- persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The versioned model format (JSON + arrays, see ``mplearn._persist``)."""
        check_fitted(self, "priors_")
        return ({"params": saved_params(self), "fitted": {"duration": self.duration_, "n_iter": self.n_iter_}},
                {"priors": self.priors_, "means": self.means_, "covariances": self.covariances_})

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> TPGMM:
        """A model written by :meth:`save`; every array's shape and value is checked first."""
        params = check_params(cls, meta["params"])
        params["stiffness"] = tuple(params.get("stiffness", (20.0, 400.0)))
        model = cls(**params)
        priors = array_entry(arrays, "priors", (None,))
        K = check_limit("COMPONENTS", priors.shape[0], "the number of components")
        means = array_entry(arrays, "means", (2, K, None))
        D = check_limit("DIMS", means.shape[2] - 1, "the number of dimensions") + 1
        covariances = array_entry(arrays, "covariances", (2, K, D, D))
        if D < 2 or np.any(priors <= 0) or not np.isclose(priors.sum(), 1.0):
            raise MplearnValueError("the priors must be positive and sum to 1, and the frames hold (phase, x)")
        np.linalg.cholesky(covariances)     # symmetric positive definite, or LinAlgError (a damaged file)
        model.priors_, model.means_, model.covariances_ = priors, means, covariances
        model.precisions_ = np.linalg.inv(covariances)
        model.product_covariances_ = np.linalg.inv(model.precisions_.sum(axis=0))
        model.duration_ = meta_number(meta["fitted"], "duration", positive=True)
        model.n_iter_ = meta_number(meta["fitted"], "n_iter", 0, integer=True)
        model.n_dims_ = D - 1
        return model

