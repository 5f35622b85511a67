"""SEDS: the Stable Estimator of Dynamical Systems (Khansari-Zadeh & Billard 2011).

A Gaussian mixture model over ``(x, xdot)`` read out by Gaussian mixture regression
(thesis Sec. 2.2.3, Eq. 2.7-2.9) gives the autonomous vector field

    xdot = f(x) = sum_k h_k(x) (A_k x + b_k),   A_k = Sigma_k^{xdot x} (Sigma_k^x)^-1,
                                               b_k = mu_k^xdot - A_k mu_k^x,

with the target ``x*`` moved to the origin. SEDS (Theorem 1 of the paper) makes the target
globally asymptotically stable, with the Lyapunov function ``L(x) = x^T x``, by learning
the mixture under the conditions

    (i)   b_k = 0, i.e. mu_k^xdot = A_k mu_k^x,
    (ii)  A_k + A_k^T negative definite,
    (iii) Sigma_k positive definite,  0 < pi_k,  sum_k pi_k = 1,

for every component ``k``: then ``dL/dt = sum_k h_k(x) x^T (A_k + A_k^T) x < 0`` for
``x != 0`` and ``f(0) = 0``.

Formulation (how this implementation meets the paper's feasible set exactly)
-----------------------------------------------------------------------------
The original (SEDS toolbox v1.7) solves a nonlinear program: MATLAB's ``fmincon`` with the
eigenvalues of ``A_k + A_k^T`` as nonlinear inequality constraints, its own SQP solver, or
(its default) ``fminunc`` with those eigenvalues as a quadratic penalty, so that its
iterates, and possibly its result, may be infeasible. Here the constraints are instead built
into a smooth, unconstrained parametrisation of the feasible set, so that L-BFGS-B with
analytic gradients can be used and every iterate is feasible:

* priors ``pi = softmax(a)``, ``a`` in R^K                          -> (iii) on pi;
* position means ``mu_k^x`` in R^d, free;
* position covariances through the lower Cholesky factor ``P_k`` of the precision,
  ``(Sigma_k^x)^-1 = P_k P_k^T`` with ``P_ii = exp(p_ii)``           -> Sigma_k^x > 0;
* system matrices ``A_k = -(M_k M_k^T + eps I) + (S_k - S_k^T)``, ``M_k`` lower
  triangular, ``S_k`` strictly upper triangular (d^2 numbers, as many as ``A_k`` has).
  Every real matrix whose symmetric part is ``<= -eps I`` has exactly this form (the
  symmetric part is ``-(M M^T + eps I)``, any negative definite matrix minus ``eps I``
  has a Cholesky factor ``M``; the skew part is free)             -> (ii), with margin eps;
* the cross covariance is *defined* by the paper's relation, ``Sigma_k^{xdot x} = A_k
  Sigma_k^x``, the velocity mean by (i), ``mu_k^xdot = A_k mu_k^x``, and the velocity
  covariance by its Schur complement, ``Sigma_k^xdot = A_k Sigma_k^x A_k^T + C_k`` with
  ``C_k > 0`` (the covariance of ``xdot`` given ``x``).  A symmetric block matrix is
  positive definite iff its upper block and the Schur complement are, so
  ``(Sigma_k^x > 0, A_k, C_k > 0)`` <-> ``Sigma_k > 0`` is a bijection      -> (iii).

So the parameters range over exactly the paper's feasible set, the strict inequality
(ii) being realised as ``<= -2 eps`` on the eigenvalues (``eps`` in units of the
normalised data; see ``epsilon``), and no constraint has to be checked or enforced by
the optimiser. The original parametrises the same way except for ``A_k``: priors through
a sigmoid, ``mu^x`` free, ``Sigma^x = L L^T`` (Cholesky), ``A_k`` free with
``Sigma^{xdot x} = A_k Sigma^x`` and ``mu^xdot = A_k mu^x``. ``n_constraints_`` reports the number of eigenvalue conditions the
original passes to ``fmincon`` (``K d``); here they all hold by construction.

Objectives (Eq. 2.9 and Sec. III-B of the paper)
------------------------------------------------
* ``"mse"``: ``J = 1/(2N) sum_n |f(x_n) - xdot_n|^2``. ``C_k`` does not enter ``f``; it is
  set after the fit to its maximum-likelihood value given the learned field.
* ``"likelihood"``: ``J = -1/N sum_n log sum_k pi_k N([x_n; xdot_n] | mu_k, Sigma_k)``,
  which with (i) factorises as ``N(x_n | mu_k^x, Sigma_k^x) N(xdot_n | A_k x_n, C_k)``;
  ``C_k`` is optimised too (Cholesky factor of its precision).

Initialisation: EM on the normalised ``(x, xdot)`` (scikit-learn ``GaussianMixture``, full
covariances), then projection onto the feasible set: ``A_k`` of the EM mixture is
replaced by the nearest matrix (Frobenius norm) whose symmetric part has eigenvalues
``<= -delta`` (eigenvalues clipped, skew part kept), ``delta`` being the larger of 10 %
of the mean absolute eigenvalue of the symmetric parts and ``10 eps`` (so that no
direction starts at or near the flat point ``M = 0`` of the factorisation, where the
gradient w.r.t. ``M`` vanishes), ``mu_k^xdot := A_k mu_k^x``, and ``C_k`` the covariance of
``xdot - A_k x`` under the component's responsibilities.

Optimisation: L-BFGS-B until the objective changes by less than ``tol`` (1e-6) per
iteration, from ``n_restarts`` (3) EM starts, keeping the one whose reproductions of the
training demonstrations are closest to them (``select``; a departure from the published
single fit, whose lowest objective can reproduce badly); the log
diagonals of the precision factors are bounded (``|log P_ii| <= 10``, see
:meth:`SEDSParameters.bounds`). The thesis (Sec. 3.5.3) ran the published SEDS once for at
most 500 iterations, which on LASA stops 124 of 130 fits at the cap; that reading is
``SEDS(n_restarts=1, max_iter=500, tol=1e-9)``.

Data: positions are divided by their RMS distance to the target and velocities by their
RMS speed before the fit (both scalars, which leaves conditions (i)-(iii) invariant), and
the learned parameters are mapped back to the data units (LASA: mm and mm/s). Samples at
the target itself (``x = x*``, where every feasible field is exact) are left out; they
would only let the likelihood degenerate.

References
----------
S. M. Khansari-Zadeh and A. Billard, "Learning Stable Nonlinear Dynamical Systems With
Gaussian Mixture Models", IEEE Transactions on Robotics 27(5), 943-957, 2011.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import minimize

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._params import POSITIVE, Interval, Options
from mplearn._persist import Persistent, saved_params
from mplearn._threads import single_thread
from mplearn._typing import ArrayLike, Seed
from mplearn.baselines._gmr import (
    _LOG_2PI,
    _logsumexp,
    gmr_weights,
    log_gaussian,
    precision_cholesky,
)
from mplearn.trajectory import as_trajectories

if TYPE_CHECKING:
    from mplearn.trajectory import Trajectory

__all__ = ["SEDS", "SEDSParameters", "seds_objective"]

_OBJECTIVES = ("mse", "likelihood")
_INITS = ("projected", "diagonal")
_SELECT = ("objective", "reproduction")
_LOG_DIAGONAL_LIMIT = 10.0
_KIND = "seds"


class SEDSParameters:
    """Packing of the unconstrained SEDS parameters into one vector ``theta``.

    Layout (``T = d (d + 1) / 2`` lower-triangular entries, ``U = d (d - 1) / 2``
    strictly upper ones): ``a`` (K,) prior logits | ``mu`` (K, d) position means |
    ``p`` (K, T) precision Cholesky of ``Sigma^x`` (log diagonal) | ``m`` (K, T) factor
    ``M`` of ``A`` | ``s`` (K, U) skew part of ``A`` | (likelihood only) ``q`` (K, T)
    precision Cholesky of ``C`` (log diagonal).

    Parameters
    ----------
    n_components, n_dims : int
    likelihood : bool
        Whether ``q`` is part of ``theta``.
    epsilon : float
        Margin of condition (ii): ``A + A^T <= -2 epsilon I``.
    """

    def __init__(self, n_components: int, n_dims: int, likelihood: bool, epsilon: float):
        K, d = n_components, n_dims
        self.K, self.d, self.likelihood, self.epsilon = K, d, likelihood, epsilon
        self.tril = np.tril_indices(d)
        self.triu = np.triu_indices(d, 1)
        self.diag_in_tril = np.flatnonzero(self.tril[0] == self.tril[1])
        T, U = len(self.tril[0]), len(self.triu[0])
        sizes = [K, K * d, K * T, K * T, K * U] + ([K * T] if likelihood else [])
        self.splits = np.cumsum(sizes)[:-1]
        self.size = int(np.sum(sizes))
        self.T, self.U = T, U

    def bounds(self, limit: float = _LOG_DIAGONAL_LIMIT) -> list[tuple[float | None, float | None]]:
        """L-BFGS-B bounds: ``|log P_ii| <= limit`` (and ``|log Q_ii|``), the rest free.

        In normalised units (RMS distance and speed 1) ``limit = 10`` allows standard
        deviations from 5e-5 to 2e4. Without a bound, a component whose prior vanishes
        can drift to an infinite covariance over a few thousand iterations (LASA
        BendedLine, 5000 iterations: an eigenvalue of 1e51), which no longer survives
        the round trip through the covariance that the model keeps.
        """
        free: list[tuple[float | None, float | None]] = [(None, None)] * self.size
        starts = [self.splits[1]] + ([self.splits[4]] if self.likelihood else [])
        for start in starts:
            for k in range(self.K):
                for index in self.diag_in_tril:
                    free[start + k * self.T + index] = (-limit, limit)
        return free

    def _triangular(self, values, log_diagonal: bool) -> np.ndarray:
        values = values.reshape(self.K, self.T)
        if log_diagonal:
            values = values.copy()
            values[:, self.diag_in_tril] = np.exp(values[:, self.diag_in_tril])
        out = np.zeros((self.K, self.d, self.d))
        out[:, self.tril[0], self.tril[1]] = values
        return out

    def unpack(self, theta: np.ndarray) -> dict:
        """Model quantities from ``theta``: logits, mu, P, M, W (skew), A and Q."""
        parts = np.split(np.asarray(theta, dtype=float), self.splits)
        K, d = self.K, self.d
        M = self._triangular(parts[3], False)
        W = np.zeros((K, d, d))
        W[:, self.triu[0], self.triu[1]] = parts[4].reshape(K, self.U)
        W = W - np.swapaxes(W, 1, 2)
        A = -(M @ np.swapaxes(M, 1, 2)) - self.epsilon * np.eye(d) + W
        out = {"logits": parts[0], "mu": parts[1].reshape(K, d),
               "P": self._triangular(parts[2], True), "M": M, "A": A}
        if self.likelihood:
            out["Q"] = self._triangular(parts[5], True)
        return out

    def pack(self, logits: np.ndarray, mu: np.ndarray, P: np.ndarray, M: np.ndarray, S_upper: np.ndarray,
             Q: np.ndarray | None = None) -> np.ndarray:
        """``theta`` from logits (K,), mu (K, d), P (K, d, d), M (K, d, d), the strictly
        upper entries of the skew part (K, U) and, for the likelihood, Q (K, d, d)."""
        def tri(matrix, log_diagonal):
            values = matrix[:, self.tril[0], self.tril[1]].copy()
            if log_diagonal:
                values[:, self.diag_in_tril] = np.log(values[:, self.diag_in_tril])
            return values.ravel()
        parts = [np.ravel(logits), np.ravel(mu), tri(P, True), tri(M, False), np.ravel(S_upper)]
        if self.likelihood:
            parts.append(tri(Q, True))
        return np.concatenate(parts)

    def pack_gradient(self, g_logits: np.ndarray, g_mu: np.ndarray, g_P: np.ndarray, g_A: np.ndarray,
                      g_Q: np.ndarray | None, unpacked: dict) -> np.ndarray:
        """Chain rule from gradients w.r.t. the model quantities to ``theta``."""
        g_M = -np.einsum("kij,kjl->kil", g_A + np.swapaxes(g_A, 1, 2), unpacked["M"])
        parts = [g_logits, g_mu.ravel(),
                 self._tri_gradient(g_P, unpacked["P"]),
                 g_M[:, self.tril[0], self.tril[1]].ravel(),
                 (g_A[:, self.triu[0], self.triu[1]] - g_A[:, self.triu[1], self.triu[0]]).ravel()]
        if self.likelihood:
            parts.append(self._tri_gradient(g_Q, unpacked["Q"]))
        return np.concatenate(parts)

    def _tri_gradient(self, gradient, factor) -> np.ndarray:
        values = gradient[:, self.tril[0], self.tril[1]].copy()
        diagonal = np.diagonal(factor, axis1=1, axis2=2)
        values[:, self.diag_in_tril] *= diagonal  # d/dlog(P_ii) = P_ii d/dP_ii
        return values.ravel()


def seds_objective(theta: np.ndarray, X: np.ndarray, V: np.ndarray, layout: SEDSParameters,
                   objective: str = "mse") -> tuple[float, np.ndarray]:
    """SEDS objective and its analytic gradient, vectorised over samples and components.

    Parameters
    ----------
    theta : ndarray, shape (layout.size,)
    X, V : ndarray, shape (n, d)
        Positions relative to the target and velocities (normalised units).
    layout : SEDSParameters
    objective : {"mse", "likelihood"}
        ``"mse"``: ``J = 1/(2N) sum_n |f(x_n) - v_n|^2`` (thesis Eq. 2.9);
        ``"likelihood"``: ``J = -1/N sum_n log sum_k pi_k N(x_n | mu_k, Sigma_k^x)
        N(v_n | A_k x_n, C_k)``.

    Returns
    -------
    value : float
    gradient : ndarray, shape (layout.size,)
    """
    u = layout.unpack(theta)
    n, d = X.shape
    logits, mu, P, A = u["logits"], u["mu"], u["P"], u["A"]
    log_pi = logits - _logsumexp(logits, 0)
    # sample-last layout, (K, d, n) and (K, n): reductions over d run on contiguous rows
    Xt, Vt = X.T, V.T
    log_nx, e, y = log_gaussian(X, mu, P)                   # e = x_n - mu_k, y = P_k^T e
    diag_p = np.diagonal(P, axis1=1, axis2=2)
    z = A @ Xt                                              # A_k x_n, (K, d, n)
    if objective == "mse":
        log_a = log_nx + log_pi[:, None]
        h = np.exp(log_a - _logsumexp(log_a, 0)[None, :])  # (K, n)
        r = np.sum(h[:, None, :] * z, axis=0) - Vt          # f(x_n) - v_n, (d, n)
        value = 0.5 * np.sum(r * r) / n
        g_A = (h[:, None, :] * r[None, :, :]) @ X / n
        g = np.sum(z * r[None, :, :], axis=1) / n           # dJ/dh_kn
        w = h * (g - np.sum(h * g, axis=0)[None, :])        # dJ/dlog a_kn (softmax)
        g_Q = None
    elif objective == "likelihood":
        Q = u["Q"]
        ev = Vt[None, :, :] - z                             # v_n - A_k x_n
        yv = np.swapaxes(Q, 1, 2) @ ev
        diag_q = np.diagonal(Q, axis1=1, axis2=2)
        log_nv = -0.5 * np.sum(yv * yv, axis=1) + np.log(diag_q).sum(axis=1)[:, None] - 0.5 * d * _LOG_2PI
        log_a = log_nx + log_nv + log_pi[:, None]
        lse = _logsumexp(log_a, 0)
        value = -float(np.mean(lse))
        w = -np.exp(log_a - lse[None, :]) / n               # dJ/dlog a_kn
        # d log N(v | A x, C) / dA = Q y x^T ;  / dQ = -e y^T + diag(1 / Q_ii)
        wyv = w[:, None, :] * yv
        g_A = Q @ (wyv @ X)
        g_Q = -(w[:, None, :] * ev) @ np.swapaxes(yv, 1, 2)
        g_Q += w.sum(axis=1)[:, None, None] * np.eye(d) / diag_q[:, :, None]
    else:
        raise MplearnValueError(f"objective must be one of {_OBJECTIVES}, got {objective!r}")
    w_sum = w.sum(axis=1)
    g_logits = w_sum - np.exp(log_pi) * w_sum.sum()
    # d log N(x | mu, Sigma) / dmu = P y ;  / dP = -e y^T + diag(1 / P_ii)
    wy = np.sum(w[:, None, :] * y, axis=2)                  # (K, d)
    g_mu = np.sum(P * wy[:, None, :], axis=2)
    g_P = -(w[:, None, :] * e) @ np.swapaxes(y, 1, 2)
    g_P += w_sum[:, None, None] * np.eye(d) / diag_p[:, :, None]
    return float(value), layout.pack_gradient(g_logits, g_mu, g_P, g_A, g_Q, u)


def _as_samples(X, V, subsample: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Positions, velocities and (for trajectories) the demonstrated end points."""
    if V is None:
        demos = as_trajectories(X, name="X")
        positions = np.vstack([demo.x[::subsample] for demo in demos])
        velocities = np.vstack([demo.v[::subsample] for demo in demos])
        ends = np.array([demo.goal for demo in demos])
        return positions, velocities, ends
    arrays = []
    for name, value in (("X", X), ("V", V)):
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise MplearnTypeError(f"{name} must be a numeric array of shape (n_samples, n_dims)") from None
        if array.ndim != 2 or array.shape[0] == 0 or array.shape[1] == 0:
            raise MplearnValueError(f"{name} must have shape (n_samples, n_dims), got {array.shape}")
        if not np.all(np.isfinite(array)):
            raise MplearnValueError(f"{name} contains NaN or infinite values")
        arrays.append(array)
    if arrays[0].shape != arrays[1].shape:
        raise MplearnValueError(f"X and V must have the same shape, got {arrays[0].shape} and {arrays[1].shape}")
    return arrays[0], arrays[1], None


def _project_initial(gmm, X, V, epsilon: float, init: str = "projected"):
    """Feasible start from an EM mixture over (x, v): nearest A_k with A + A^T < 0.

    ``init="diagonal"`` first reduces the mixture as the SEDS toolbox's
    ``initialize_SEDS`` does: diagonal ``Sigma_k^x`` and ``A_k = -diag(|cov_vx_ii| /
    var_x_ii)``; the projection then leaves such an ``A_k`` as it is (up to the margin).
    """
    d = X.shape[1]
    cov = gmm.covariances_
    cov_x, cov_vx = cov[:, :d, :d], cov[:, d:, :d]
    if init == "diagonal":
        var_x = np.diagonal(cov_x, axis1=1, axis2=2)
        cov_x = np.einsum("ki,ij->kij", var_x, np.eye(d))
        A = -np.einsum("ki,ij->kij", np.abs(np.diagonal(cov_vx, axis1=1, axis2=2)) / var_x, np.eye(d))
    else:
        A = np.einsum("kij,kjl->kil", cov_vx, np.linalg.inv(cov_x))
    sym, skew = 0.5 * (A + np.swapaxes(A, 1, 2)), 0.5 * (A - np.swapaxes(A, 1, 2))
    eigenvalues, vectors = np.linalg.eigh(sym)
    delta = max(0.1 * float(np.mean(np.abs(eigenvalues))), 10.0 * epsilon)
    eigenvalues = np.minimum(eigenvalues, -delta)
    negative_sym = -np.einsum("kij,kj,klj->kil", vectors, eigenvalues, vectors)
    M = np.linalg.cholesky(negative_sym - epsilon * np.eye(d))
    # the skew part of A is S - S^T with S strictly upper triangular: S_ij = skew_ij
    upper = np.triu_indices(d, 1)
    S_upper = skew[:, upper[0], upper[1]]
    A = -negative_sym + skew
    resp = gmm.predict_proba(np.hstack([X, V]))
    C = _conditional_covariance(resp, X, V, A)
    return (np.log(gmm.weights_), gmm.means_[:, :d], precision_cholesky(cov_x), M, S_upper,
            precision_cholesky(C))


def _restart_seeds(random_state: Seed, n_restarts: int) -> list:
    """EM seeds of the restarts: the first is ``random_state`` itself (so one restart is
    the plain fit), the others are drawn from ``SeedSequence([random_state, r])``, so that
    the restarts of seed ``s`` are not the first fits of seeds ``s + 1, s + 2, ...``."""
    seed = random_state
    if isinstance(seed, np.random.Generator):  # scikit-learn takes ints or RandomState
        seed = int(seed.integers(2**32 - 1))
    if seed is None:
        return [None] * n_restarts
    return [seed] + [int(np.random.SeedSequence([int(seed), r]).generate_state(1)[0])
                     for r in range(1, n_restarts)]


def _conditional_covariance(resp, X, V, A, reg: float = 1e-6) -> np.ndarray:
    """Weighted covariance of the residuals ``v - A_k x`` per component (ML estimate of C_k)."""
    d = X.shape[1]
    residual = V[None, :, :] - np.einsum("kij,nj->kni", A, X)
    weights = resp / np.maximum(resp.sum(axis=0, keepdims=True), 1e-12)
    C = np.einsum("nk,kni,knj->kij", weights, residual, residual)
    return C + reg * np.eye(d)


class SEDS(Persistent, BaseEstimator):
    """Stable Estimator of Dynamical Systems (Khansari-Zadeh & Billard 2011).

    Learns ``xdot = f(x) = sum_k h_k(x) A_k (x - x*)`` (thesis Eq. 2.7-2.8 with the SEDS
    conditions ``b_k = 0`` and ``A_k + A_k^T < 0``), globally asymptotically stable at the
    target ``x*``. See the module docstring for the formulation and why it covers the
    paper's feasible set exactly.

    Parameters
    ----------
    n_components : int, default 5
        K, the number of Gaussians (thesis Sec. 3.5.3: K = 5).
    objective : {"mse", "likelihood"}, default "mse"
        The thesis uses the *mse* mode (Eq. 2.9).
    max_iter : int, default 2000
        Cap on the L-BFGS-B iterations of each restart; a safety net, the fits stop at
        ``tol`` first (LASA, 26 shapes x 5 seeds: all 130 fits, 263 iterations on
        average). The thesis ran the published SEDS for at most 500 iterations;
        ``n_restarts=1, max_iter=500, tol=1e-9`` is that reading (and this class's earlier default),
        where 124 of the 130 fits stop at the cap without converging.
    subsample : int, default 5
        Every ``subsample``-th sample of each trajectory is used for training (LASA:
        1000 -> 200 points per demonstration); ignored when arrays are given.
    epsilon : float, default 0.05
        Margin of the stability condition: the eigenvalues of ``A_k + A_k^T`` are at most
        ``-2 epsilon`` in normalised units (positions over their RMS distance ``s_x`` to the
        target, velocities over their RMS speed ``s_v``), i.e. ``-2 epsilon s_v / s_x`` in
        1/s. Any ``epsilon > 0`` gives the paper's strict condition; it also bounds the
        convergence rate from below, ``|x(t) - x*| <= |x(0) - x*| exp(-epsilon s_v t / s_x)``.
        With a vanishing margin the optimiser leaves components far from the data with
        ``A_k`` close to a pure rotation, and starts there converge arbitrarily slowly
        (LASA, ``epsilon = 1e-6``: 90 % of the random starts of Leaf_1 reach the target
        within 60 s); 0.05 lets every start converge, 0.01 does not (A-shape: 94 %) and is
        no more accurate (docs/results/seds.md).
    tol : float, default 1e-6
        L-BFGS-B stops when the objective (normalised units, below 1) changes by less than
        ``tol`` in one iteration (``ftol``). Iterating further fits the velocities
        better but not the reproductions: on LASA (one fit) 1e-9 with 500 or 2000 iterations gives
        a mean E_traj of 0.0272 (± 0.0004, ± 0.0009 over 5 seeds), 1e-6 0.0275 ± 0.0005,
        at 1.6 and 6 times the fit time (docs/results/seds.md).
    n_init : int, default 1
        EM restarts of each initial mixture (scikit-learn ``GaussianMixture``, kept by
        EM likelihood; no effect on LASA).
    n_restarts : int, default 3
        SEDS fits from as many EM initialisations (the first seeded by ``random_state``);
        ``select`` decides which is kept, for about ``n_restarts`` times the fit time.
        ``n_restarts=1`` is the published single fit.
    select : {"reproduction", "objective"}, default "reproduction"
        ``"reproduction"`` keeps the restart whose reproductions from the demonstrations'
        starts (Euler over 5 times the longest demo) are closest to the demonstrations
        (E_traj, Eq. 3.22, on the training data); ``"objective"`` the lowest objective,
        which is also used when arrays instead of trajectories are given. The mse objective has local optima whose velocities fit better
        and whose reproductions are far worse (LASA Khamesh: half the objective of a good
        fit, 7 to 10 times its E_traj, at 3 of 10 seeds), so the lowest objective is no
        better than one fit on LASA, and the reproduction check removes those failures:
        mean E_traj over the 26 single-pattern shapes and 10 seeds 0.0249 ± 0.0004 against
        0.0299 ± 0.0036 for one fit, every fit stable, for about 6 times the time of one fit
        (3 fits and 3 reproductions; docs/results/seds.md, seds_seeds.md).
    init : {"projected", "diagonal"}, default "projected"
        The feasible start: ``"projected"`` keeps the EM mixture and replaces each
        ``A_k`` by the nearest matrix meeting the conditions (module docstring);
        ``"diagonal"`` is the SEDS toolbox's ``initialize_SEDS``: diagonal covariances
        and ``A_k = -diag(|Sigma_k^{xdot x}|_ii / Sigma_k^x_ii)``, fields that point at the
        target (no more accurate on LASA).
    random_state : int, Generator or None
        Seeds the EM initialisation, the only random draw.

    Attributes
    ----------
    target_ : ndarray, shape (d,)
        The attractor ``x*``: the mean end point of the demonstrations (the origin when
        arrays are given).
    priors_ : ndarray, shape (K,)
    means_ : ndarray, shape (K, 2 d)
        ``[mu_k^x; mu_k^xdot]`` in data units (``mu^x`` absolute, ``mu^xdot = A_k (mu^x - x*)``).
    covariances_ : ndarray, shape (K, 2 d, 2 d)
        Joint covariances ``[[S^x, S^x A^T], [A S^x, A S^x A^T + C]]``.
    A_ : ndarray, shape (K, d, d)
        System matrices in 1/s.
    n_constraints_ : int
        ``K d``: eigenvalue conditions on ``A_k + A_k^T`` (as passed to fmincon by the
        original), all satisfied by construction here.
    n_iter_, objective_value_, converged_ : optimiser report (L-BFGS-B) of the kept restart.
    restart_objectives_ : ndarray, shape (n_restarts,)
        Final objective of every restart (with ``select="objective"`` the kept one is the
        smallest; with ``"reproduction"`` the one that reproduces the demonstrations best).
    fit_seconds_ : float
        Wall time of :meth:`fit` (EM initialisation and optimisation; the one-time import of
        scikit-learn is not counted).

    References
    ----------
    .. [1] S. M. Khansari-Zadeh, A. Billard. Learning stable nonlinear dynamical systems
       with Gaussian mixture models. *IEEE Transactions on Robotics* 27(5), 943-957,
       2011. :doi:`10.1109/TRO.2011.2159412`

    Examples
    --------
    >>> from mplearn.data import load
    >>> from mplearn.baselines import SEDS
    >>> demos = load("lasa:Angle")
    >>> model = SEDS(n_components=3, random_state=0).fit(demos)
    >>> model.predict(demos[0].x[:2]).shape         # velocities, mm/s
    (2, 2)
    """

    _KIND = _KIND

    def __init__(self, n_components: int = 5, objective: str = "mse", max_iter: int = 2000,
                 subsample: int = 5, epsilon: float = 0.05, tol: float = 1e-6, n_init: int = 1,
                 n_restarts: int = 3, select: str = "reproduction", init: str = "projected",
                 random_state: Seed = None):
        self.n_components = n_components
        self.objective = objective
        self.max_iter = max_iter
        self.subsample = subsample
        self.epsilon = epsilon
        self.tol = tol
        self.n_init = n_init
        self.n_restarts = n_restarts
        self.select = select
        self.init = init
        self.random_state = random_state

    # ------------------------------------------------------------------ fitting
    _constraints = {
        **{name: [Interval(int, 1, None)] for name in ("n_components", "max_iter", "subsample", "n_init", "n_restarts")},
        "objective": [Options(*_OBJECTIVES)], "init": [Options(*_INITS)], "select": [Options(*_SELECT)],
        "epsilon": [POSITIVE], "tol": [POSITIVE],
    }

    def fit(self, X: Sequence[Trajectory] | ArrayLike, V: ArrayLike | None = None) -> SEDS:
        """Learn the mixture from demonstrations.

        Parameters
        ----------
        X : sequence of Trajectory, or array-like of shape (n_samples, n_dims)
            Demonstrations (their recorded or derived velocities are used; LASA: mm and
            mm/s), or positions when ``V`` is given.
        V : array-like, shape (n_samples, n_dims), optional
            Velocities at ``X`` (target at the origin).

        Returns
        -------
        self
        """
        from sklearn.mixture import GaussianMixture  # noqa: F401  (imported before the clock starts)
        self.validate_params()
        start = time.perf_counter()
        # the problem is tiny: thread pools (OpenMP in k-means, BLAS) only add overhead,
        # and spin badly on a loaded machine (k-means: 0.4 s instead of 0.01 s)
        with single_thread():
            self._fit(X, V)
        self.fit_seconds_ = time.perf_counter() - start
        return self

    def _fit(self, X, V):
        positions, velocities, ends = _as_samples(X, V, int(self.subsample))
        d = positions.shape[1]
        target = np.zeros(d) if ends is None else ends.mean(axis=0)
        offsets = positions - target
        keep = np.linalg.norm(offsets, axis=1) > 1e-9 * max(np.abs(offsets).max(), 1.0)
        offsets, velocities = offsets[keep], velocities[keep]
        K = int(self.n_components)
        if len(offsets) < 2 * K:
            raise MplearnValueError(f"need at least {2 * K} samples away from the target for "
                                    f"n_components={K}, got {len(offsets)}")
        scale_x = float(np.sqrt(np.mean(np.sum(offsets**2, axis=1))))
        scale_v = float(np.sqrt(np.mean(np.sum(velocities**2, axis=1))))
        if scale_v == 0.0:
            raise MplearnValueError("the demonstrated velocities are all zero; nothing to learn")
        Xn, Vn = offsets / scale_x, velocities / scale_v
        likelihood = self.objective == "likelihood"
        layout = SEDSParameters(K, d, likelihood, float(self.epsilon))
        # every restart: EM start, projection, L-BFGS-B; one is kept (``select``)
        fits = [self._optimise(Xn, Vn, layout, seed) for seed in _restart_seeds(self.random_state,
                                                                                 int(self.n_restarts))]
        units = (target, scale_x, scale_v)
        scores = [fit[1].fun if np.isfinite(fit[1].fun) else np.inf for fit in fits]
        if self.select == "reproduction" and ends is not None and len(fits) > 1:
            demos = as_trajectories(X, name="X")
            scores = [self._reproduction_error(demos, theta, Xn, Vn, layout, units) for theta, _ in fits]
        theta, result = fits[int(np.argmin(scores))]
        self._adopt(theta, Xn, Vn, layout, units)
        self.scales_ = np.array([scale_x, scale_v])
        self.n_iter_ = int(result.nit)
        self.objective_value_ = float(result.fun)
        self.converged_ = bool(result.success)
        self.restart_objectives_ = np.array([fit[1].fun for fit in fits], dtype=float)
        self.n_constraints_ = K * d
        self.n_samples_ = len(Xn)

    def _adopt(self, theta, Xn, Vn, layout: SEDSParameters, units) -> None:
        """Set the model's parameters (data units) from ``theta`` (normalised units)."""
        target, scale_x, scale_v = units
        u = layout.unpack(theta)
        log_pi = u["logits"] - _logsumexp(u["logits"], 0)
        if layout.likelihood:
            C = np.linalg.inv(u["Q"] @ np.swapaxes(u["Q"], 1, 2))
        else:
            resp = gmr_weights(Xn, log_pi, u["mu"], u["P"]).T
            C = _conditional_covariance(resp, Xn, Vn, u["A"])
        cov_x = np.linalg.inv(u["P"] @ np.swapaxes(u["P"], 1, 2))
        self._set_parameters(target, np.exp(log_pi), u["mu"] * scale_x + target,
                             cov_x * scale_x**2, u["A"] * (scale_v / scale_x), C * scale_v**2)

    def _reproduction_error(self, demos, theta, Xn, Vn, layout: SEDSParameters, units) -> float:
        """E_traj (Eq. 3.22) of the restart ``theta`` on the training demonstrations:
        reproductions from their starts over the whole horizon (5x the longest demo)."""
        from mplearn.metrics import trajectory_error
        from mplearn.stable._measures import finite_reproductions
        self._adopt(theta, Xn, Vn, layout, units)
        paths = finite_reproductions(self._field, demos, tolerance=0.0)
        if paths is None:
            return float("inf")
        return float(trajectory_error(paths, demos))

    def _optimise(self, Xn, Vn, layout: SEDSParameters, seed):
        """One SEDS fit from one EM start: ``(theta, scipy OptimizeResult)``."""
        from sklearn.mixture import GaussianMixture
        gmm = GaussianMixture(n_components=layout.K, covariance_type="full", reg_covar=1e-6,
                              n_init=int(self.n_init), random_state=seed)
        gmm.fit(np.hstack([Xn, Vn]))
        logits, mu, P, M, S_upper, Q = _project_initial(gmm, Xn, Vn, layout.epsilon, self.init)
        theta0 = layout.pack(logits, mu, P, M, S_upper, Q if layout.likelihood else None)
        result = minimize(seds_objective, theta0, args=(Xn, Vn, layout, self.objective),
                          jac=True, method="L-BFGS-B", bounds=layout.bounds(),
                          options={"maxiter": int(self.max_iter), "ftol": float(self.tol),
                                   "gtol": 1e-9})
        if not np.all(np.isfinite(result.x)):  # keep the feasible start
            result.x, result.fun = theta0, seds_objective(theta0, Xn, Vn, layout, self.objective)[0]
        return result.x, result

    def _set_parameters(self, target, priors, means_x, cov_x, A, C):
        cov_x = 0.5 * (cov_x + np.swapaxes(cov_x, 1, 2))
        C = 0.5 * (C + np.swapaxes(C, 1, 2))
        self.target_ = np.asarray(target, dtype=float)
        self.priors_ = np.asarray(priors, dtype=float)
        self.A_ = np.asarray(A, dtype=float)
        means_v = np.einsum("kij,kj->ki", self.A_, means_x - self.target_)
        self.means_ = np.hstack([means_x, means_v])
        cross = np.einsum("kij,kjl->kil", self.A_, cov_x)                 # A S^x
        lower_right = np.einsum("kij,klj->kil", cross, self.A_) + C        # A S^x A^T + C
        self.covariances_ = np.block([[cov_x, np.swapaxes(cross, 1, 2)], [cross, lower_right]])
        self._prec_chol = precision_cholesky(cov_x)
        self._log_priors = np.log(self.priors_)
        # prediction in one matrix product: rows [P_k^T; A_k] applied to (x - x*)
        K, d = self.A_.shape[:2]
        self._rows = np.vstack([np.swapaxes(self._prec_chol, 1, 2).reshape(K * d, d),
                                self.A_.reshape(K * d, d)])
        whitened_means = np.einsum("kji,kj->ki", self._prec_chol, means_x - self.target_)
        self._row_offsets = np.concatenate([whitened_means.ravel(), np.zeros(K * d)])[:, None]
        self._log_weights = (self._log_priors + np.log(np.diagonal(self._prec_chol, axis1=1, axis2=2)).sum(axis=1))

    # ------------------------------------------------------------------ inference
    def _check_fitted(self):
        check_fitted(self, "A_")

    @property
    def n_dims_(self) -> int:
        self._check_fitted()
        return self.A_.shape[1]

    def predict(self, x: ArrayLike) -> np.ndarray:
        """Velocities ``f(x)`` of the learned field (data units, LASA: mm/s).

        Parameters
        ----------
        x : array-like, shape (n, d) or (d,)

        Returns
        -------
        ndarray, shape (n, d) (or (d,) for a single position)
        """
        self._check_fitted()
        array = np.asarray(x, dtype=float)
        single = array.ndim == 1
        array = np.atleast_2d(array)
        d = self.n_dims_
        if array.ndim != 2 or array.shape[1] != d:
            raise MplearnValueError(f"x must have shape (n, {d}), got {np.shape(x)}")
        if not np.all(np.isfinite(array)):
            raise MplearnValueError("x contains NaN or infinite values")
        out = self._field(array)
        return out[0] if single else out

    def _field(self, x) -> np.ndarray:
        """``f(x)`` for validated ``x`` of shape (n, d): the GMR sum of :func:`gmr_field`,
        evaluated with one matrix product (whitened offsets and ``A_k x`` together)."""
        K, d = self.A_.shape[:2]
        rows = self._rows @ (x - self.target_).T - self._row_offsets       # (2 K d, n)
        y, z = rows[:K * d].reshape(K, d, -1), rows[K * d:].reshape(K, d, -1)
        log_a = self._log_weights[:, None] - 0.5 * np.sum(y * y, axis=1)   # (K, n), up to a constant
        h = np.exp(log_a - log_a.max(axis=0, keepdims=True))
        return (np.sum(h[:, None, :] * z, axis=0) / h.sum(axis=0)).T

    __call__ = predict

    def stability_margin(self) -> float:
        """Largest eigenvalue of any ``A_k + A_k^T`` (1/s); negative means stable."""
        self._check_fitted()
        return float(np.linalg.eigvalsh(self.A_ + np.swapaxes(self.A_, 1, 2)).max())

    def lyapunov_gradient(self, x: ArrayLike) -> np.ndarray:
        """Gradient ``2 (x - x*)`` of SEDS's Lyapunov function ``L(x) = |x - x*|^2``."""
        self._check_fitted()
        return 2.0 * (np.atleast_2d(np.asarray(x, dtype=float)) - self.target_)

    # ------------------------------------------------------------------ persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The versioned model format (JSON + arrays, see ``mplearn._persist``)."""
        self._check_fitted()
        d = self.n_dims_
        report = {"n_iter": self.n_iter_, "objective_value": self.objective_value_,
                  "converged": self.converged_, "n_constraints": self.n_constraints_,
                  "fit_seconds": self.fit_seconds_}
        return ({"params": saved_params(self), "report": report},
                {"target": self.target_, "priors": self.priors_, "A": self.A_,
                    "means_x": self.means_[:, :d], "cov_x": self.covariances_[:, :d, :d],
                    "cov_c": self.covariances_[:, d:, d:] - np.einsum(
                        "kij,kjl,kml->kim", self.A_, self.covariances_[:, :d, :d], self.A_),
                    "scales": self.scales_})

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> SEDS:
        """A model written by :meth:`save`; ``ValueError`` for a corrupt or foreign file."""
        from mplearn._limits import check_limit
        from mplearn._persist import array_entry, check_params, meta_number
        model = cls(**check_params(cls, meta["params"]))
        target, priors = array_entry(arrays, "target", (None,)), array_entry(arrays, "priors", (None,))
        K = check_limit("COMPONENTS", priors.shape[0], "the number of components")
        d = check_limit("DIMS", target.shape[0], "the number of dimensions")
        A, means_x, cov_x, cov_c = (arrays[name] for name in ("A", "means_x", "cov_x", "cov_c"))
        shapes = {"A": (A, (K, d, d)), "means_x": (means_x, (K, d)), "cov_x": (cov_x, (K, d, d)),
                  "cov_c": (cov_c, (K, d, d))}
        for name, (array, shape) in shapes.items():
            if array.shape != shape:
                raise MplearnValueError(f"array {name} has shape {array.shape}, expected {shape}")
        if not all(np.all(np.isfinite(a)) for a in (target, priors, A, means_x, cov_x, cov_c)):
            raise MplearnValueError("non-finite parameters")
        if np.any(priors <= 0):
            raise MplearnValueError("priors must be positive")
        model._set_parameters(target, priors, means_x, cov_x, A, cov_c)
        model.scales_ = array_entry(arrays, "scales", (2,))
        report = meta["report"]
        model.n_iter_ = meta_number(report, "n_iter", 0, integer=True)
        model.objective_value_ = meta_number(report, "objective_value")
        model.converged_ = bool(report["converged"])
        model.n_constraints_ = meta_number(report, "n_constraints", 0, integer=True)
        model.fit_seconds_ = meta_number(report, "fit_seconds", 0)
        if model.stability_margin() >= 0:
            raise MplearnValueError("the model violates A + A^T < 0")
        return model
