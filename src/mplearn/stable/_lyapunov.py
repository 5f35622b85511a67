"""Lyapunov candidates for NiVF learning (Sec. 3.4): ``L_q``, ``L_P`` and ``L_ELM``.

A candidate is a scalar function ``L`` of the position relative to the target
``x* = 0`` with ``L(0) = 0``, ``L > 0`` elsewhere and ``grad L(0) = 0`` (Eq. 3.6-3.7,
conditions (i)-(iii)). Every candidate offers ``value(x)`` (n,) and ``gradient(x)``
(n, d) for a batch ``x`` of shape (n, d), in the units of the data (LASA: mm).

- :class:`QuadraticLyapunov` with ``P = I`` is ``L_q`` (up to the factor 1/2, which
  changes neither ``M`` nor the constraints' directions), with a fitted ``P`` it is
  ``L_P`` (Eq. 3.13); :func:`fit_pquadratic` chooses ``P`` by Eq. (3.14).
- :class:`ELMLyapunov` is ``L_ELM`` (Eq. 3.18-3.20), learned by
  :func:`learn_elm_lyapunov` (Alg. 3.2).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm
from scipy.optimize import minimize
from scipy.special import expit

from mplearn._blocks import for_each_block
from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, LyapunovFunction, Seed
from mplearn.elm import HiddenLayer, draw_hidden_layer
from mplearn.elm._hidden import _logistic_of_negated
from mplearn.stable._readout import WhitenedReadout
from mplearn.stable._sampling import ConstraintType, sample_constraints
from mplearn.stable._workspace import Box

__all__ = ["ELMLyapunov", "QuadraticLyapunov", "fit_pquadratic", "learn_elm_lyapunov",
           "violation"]


def _effective_weights(layer: HiddenLayer) -> np.ndarray:
    """``a_j W_ji g_i``, shape (R, d): d(activation_j) / d x_i of the layer."""
    return layer.slopes[:, None] * layer.weights * layer.input_gain[None, :]


def violation(candidate: LyapunovFunction, X: ArrayLike, V: ArrayLike) -> float:
    """Violation ``M(L)`` of Eq. (3.17): share of samples with ``grad L(x)^T v > 0``.

    Parameters
    ----------
    candidate : object with ``gradient(x) -> (n, d)``
    X, V : ndarray, shape (n, d)
        Positions relative to the target and velocities.
    """
    return float(np.mean(np.sum(candidate.gradient(X) * V, axis=1) > 0.0))


@dataclass(frozen=True, eq=False)
class QuadraticLyapunov:
    """``L(x) = 1/2 x^T P x`` (Eq. 3.13), ``P`` symmetric positive definite; immutable.

    Attributes
    ----------
    matrix : ndarray, shape (d, d)
        ``P``; the identity gives ``L_q``.
    """

    matrix: np.ndarray

    kind = "quadratic"

    def __post_init__(self):
        P = np.asarray(self.matrix, dtype=float)
        if P.ndim != 2 or P.shape[0] != P.shape[1] or not np.all(np.isfinite(P)):
            raise MplearnValueError(f"matrix must be a finite square matrix, got shape {P.shape}")
        if not np.allclose(P, P.T, atol=1e-12 * max(1.0, np.abs(P).max())):
            raise MplearnValueError("matrix must be symmetric")
        if np.linalg.eigvalsh(P).min() <= 0:
            raise MplearnValueError("matrix must be positive definite")
        object.__setattr__(self, "matrix", 0.5 * (P + P.T))

    @classmethod
    def identity(cls, n_dims: int) -> QuadraticLyapunov:
        """``L_q`` in ``n_dims`` dimensions."""
        return cls(np.eye(int(n_dims)))

    @property
    def n_dims(self) -> int:
        return self.matrix.shape[0]

    def value(self, x: ArrayLike) -> np.ndarray:
        """``L(x)``, shape (n,), for ``x`` (n, d)."""
        x = np.asarray(x, dtype=float)
        return 0.5 * np.einsum("ni,ij,nj->n", x, self.matrix, x)

    def gradient(self, x: ArrayLike) -> np.ndarray:
        """``grad L(x) = P x``, shape (n, d)."""
        return np.asarray(x, dtype=float) @ self.matrix

    def to_arrays(self) -> dict:
        return {"lyapunov_matrix": self.matrix}


@functools.cache
def _upper(d: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the strict upper triangle of a (d, d) matrix (the angles of ``S``)."""
    return np.triu_indices(d, 1)


def _skew(theta: np.ndarray, d: int) -> np.ndarray:
    S = np.zeros((d, d))
    S[_upper(d)] = theta
    return S - S.T


def _expm_frechet(A: np.ndarray, E: np.ndarray) -> np.ndarray:
    """The Frechet derivative ``L_expm(A, E)``: the upper right block of
    ``expm([[A, E], [0, A]])`` (Higham 2008, Functions of Matrices, Thm. 3.6), one small
    exponential, 6x faster than ``scipy.linalg.expm_frechet`` at d = 2 (35 against 209 us)."""
    d = len(A)
    block = np.zeros((2 * d, 2 * d))
    block[:d, :d] = block[d:, d:] = A
    block[:d, d:] = E
    return expm(block)[:d, d:]


def _factors(params: np.ndarray, d: int, alpha: float):
    """``S``, ``Q = expm(S)`` and ``lambda = alpha + (1 - alpha) sigmoid(z)`` of the parameters."""
    n_angles = d * (d - 1) // 2
    S = _skew(params[:n_angles], d)
    return S, expm(S), alpha + (1.0 - alpha) * expit(params[n_angles:])


def _matrix(params: np.ndarray, d: int, alpha: float) -> np.ndarray:
    """P = Q diag(lambda) Q^T with Q = expm(skew) and lambda = alpha + (1-alpha) sigmoid(z)."""
    _, Q, lam = _factors(params, d, alpha)
    return (Q * lam) @ Q.T


def _surrogate_and_gradient(params, tau, Xs, Vn, alpha):
    """``mean sigmoid(cos(P x, v) / tau)`` and its exact gradient in the parameters.

    With ``Y = X P``: ``dF/dY`` row by row, ``dF/dP = X^T dF/dY``; through
    ``P = Q diag(lambda) Q^T``: ``dF/dlambda_i = (Q^T dF/dP Q)_ii`` and
    ``dF/dQ = (dF/dP + dF/dP^T) Q diag(lambda)``; through ``Q = expm(S)`` the adjoint
    of the Frechet derivative, ``dF/dS = L_expm(S^T, dF/dQ)``, and the angle of
    ``(i, j)``, ``S_ij = -S_ji = theta``, gets ``dF/dS_ij - dF/dS_ji``.
    """
    d = Xs.shape[1]
    S, Q, lam = _factors(params, d, alpha)
    Y = Xs @ ((Q * lam) @ Q.T)
    norm = np.linalg.norm(Y, axis=1)
    along = np.sum(Y * Vn, axis=1)
    sig = 0.5 * (1.0 + np.tanh(0.5 * along / norm / tau))
    weight = sig * (1.0 - sig) / (tau * len(Xs))
    dY = weight[:, None] * (Vn / norm[:, None] - (along / norm ** 3)[:, None] * Y)
    dP = Xs.T @ dY
    n_angles = d * (d - 1) // 2
    dlam = np.einsum("ji,jk,ki->i", Q, dP, Q) * (lam - alpha) * (1.0 - (lam - alpha) / (1.0 - alpha)) \
        if alpha < 1 else np.zeros(d)
    dS = _expm_frechet(S.T, (dP + dP.T) @ Q * lam)
    upper = _upper(d)
    grad = np.empty(n_angles + d)
    grad[:n_angles] = dS[upper] - dS.T[upper]
    grad[n_angles:] = dlam
    return float(np.mean(sig)), grad


def fit_pquadratic(X: ArrayLike, V: ArrayLike, *, alpha: float = 0.1, temperature: float = 0.05,
                   n_starts: int = 4, max_samples: int = 1000, random_state: Seed = None) -> tuple[QuadraticLyapunov, dict]:
    """Choose ``P`` of ``L_P`` by Eq. (3.14): minimise the violation ``M`` of Eq. (3.15).

    ``M`` counts samples with ``x^T P v > 0`` and is piecewise constant in ``P``; it is
    replaced by the smooth surrogate ``mean sigmoid(cos(P x, v) / temperature)`` (the
    cosine of the angle between ``grad L_P`` and ``v``, so that long and short samples
    weigh alike), which is minimised by L-BFGS (exact gradient) over the parameterisation
    ``P = Q diag(lambda) Q^T``, ``Q = expm(S)`` with ``S`` skew-symmetric and
    ``lambda = alpha + (1 - alpha) sigmoid(z)``, i.e. eigenvalues in ``[alpha, 1]``
    (the set ``script P`` of Sec. 3.4.1), from ``n_starts`` starts, with the
    temperature annealed 4 -> 1 times ``temperature``. The result with the smallest
    exact ``M`` wins; the identity (``L_q``) is always among the candidates, so
    ``M(L_P) <= M(L_q)``.

    Parameters
    ----------
    X, V : array-like, shape (n, d)
        Positions relative to the target and velocities (LASA: mm, mm/s).
    alpha : float, default 0.1
        Smallest allowed eigenvalue (Sec. 3.4.1), in (0, 1].
    temperature : float, default 0.05
    n_starts : int, default 4
        The first start is the identity; on the 26 LASA shapes 4 starts find the same
        ``M`` as 8.
    max_samples : int, default 1000
        Samples used for the optimisation (an even subsample); M is reported on all.
    random_state : int, Generator or None

    Returns
    -------
    candidate : QuadraticLyapunov
    info : dict
        ``{"violation": M(L_P), "violation_quadratic": M(L_q), "surrogate": ...,
        "eigenvalues": [...]}``.
    """
    X, V = np.asarray(X, dtype=float), np.asarray(V, dtype=float)
    if X.ndim != 2 or X.shape != V.shape or len(X) == 0:
        raise MplearnValueError(f"X and V must have one shape (n, d), got {X.shape} and {V.shape}")
    if not 0 < alpha <= 1:
        raise MplearnValueError(f"alpha must lie in (0, 1], got {alpha}")
    if not temperature > 0:
        raise MplearnValueError(f"temperature must be > 0, got {temperature}")
    d = X.shape[1]
    moving = (np.linalg.norm(V, axis=1) > 0) & (np.linalg.norm(X, axis=1) > 0)
    Xs, Vs = X[moving], V[moving]
    if len(Xs) > max_samples:
        keep = np.linspace(0, len(Xs) - 1, int(max_samples)).astype(int)
        Xs, Vs = Xs[keep], Vs[keep]
    Vn = Vs / np.linalg.norm(Vs, axis=1, keepdims=True)

    def surrogate(params, tau):
        return _surrogate_and_gradient(params, tau, Xs, Vn, alpha)[0]

    def exact(P):
        return float(np.mean(np.sum((X @ P) * V, axis=1) > 0.0))

    rng = np.random.default_rng(random_state)
    n_angles = d * (d - 1) // 2
    best_P, best = np.eye(d), (exact(np.eye(d)), surrogate(np.r_[np.zeros(n_angles), 20 * np.ones(d)], temperature))
    for start in range(int(n_starts)):
        angles = rng.uniform(-np.pi, np.pi, n_angles) if start else np.zeros(n_angles)
        params = np.r_[angles, rng.normal(0.0, 1.5, d)]
        for tau in (4 * temperature, 2 * temperature, temperature):
            params = minimize(_surrogate_and_gradient, params, args=(tau, Xs, Vn, alpha),
                              jac=True, method="L-BFGS-B", options={"maxiter": 200}).x
        P = _matrix(params, d, alpha)
        score = (exact(P), surrogate(params, temperature))
        if score < best:
            best_P, best = P, score
    candidate = QuadraticLyapunov(best_P)  # symmetrised: M by `violation`, as every learner reports it
    return candidate, {"violation": violation(candidate, X, V), "violation_quadratic": exact(np.eye(d)),
                       "surrogate": best[1], "eigenvalues": np.linalg.eigvalsh(best_P).tolist()}


@dataclass(frozen=True, eq=False)
class ELMLyapunov:
    """``L_ELM(x) = w^T h(x) - w^T h(0)`` (Sec. 3.4.2); immutable.

    Attributes
    ----------
    layer : HiddenLayer
        Random hidden layer, inputs relative to the target.
    weights : ndarray, shape (n_hidden,)
    """

    layer: HiddenLayer
    weights: np.ndarray

    kind = "elm"

    @property
    def n_dims(self) -> int:
        return self.layer.n_inputs

    def value(self, x: ArrayLike) -> np.ndarray:
        """``L(x)``, shape (n,); exactly 0 at the target (condition (a) of Eq. 3.19)."""
        offset = self.layer.states(np.zeros((1, self.n_dims))) @ self.weights
        return self.layer.states(x) @ self.weights - offset[0]

    def gradient(self, x: ArrayLike) -> np.ndarray:
        """``grad L(x)`` (Eq. 3.20), shape (n, d): ``sum_j w_j h_j (1 - h_j) a_j W_ji g_i``.

        Evaluated in blocks of rows (:func:`~mplearn._blocks.for_each_block`, on the
        cores): the (block, R) states stay in the cache and are reused, where one (n, R)
        array for a scan grid (22 801 points at 2-D) costs a fresh round of page faults
        on every call.
        """
        return self._evaluate(x, with_value=False)[1]

    def value_and_gradient(self, x: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """``(value(x), gradient(x))``, shapes (n,) and (n, d), from one evaluation of the
        hidden states (a scan that needs both pays for the states once)."""
        return self._evaluate(x, with_value=True)

    def _evaluate(self, x: ArrayLike, with_value: bool) -> tuple[np.ndarray | None, np.ndarray]:
        x = self.layer._check(x)
        effective = _effective_weights(self.layer)
        out = np.empty((len(x), self.n_dims))
        value = np.empty(len(x)) if with_value else None
        offset = float((self.layer.states(np.zeros((1, self.n_dims))) @ self.weights)[0]) if with_value else 0.0

        def fill(rows):
            h = self.layer.states(x[rows])
            if value is not None:
                np.subtract(h @ self.weights, offset, out=value[rows])
            slope = 1.0 - h  # h (1 - h) w, in place (same numbers, no further temporaries)
            slope *= h
            slope *= self.weights
            np.matmul(slope, effective, out=out[rows])

        for_each_block(len(x), fill)
        return value, out

    @classmethod
    def mean(cls, members: Sequence[ELMLyapunov]) -> ELMLyapunov:
        """``(1/K) sum_k L^(k)``, the mean of ``K`` candidates, as one ``ELMLyapunov``.

        ``L_ELM`` is linear in its read-out, so the mean is a network whose hidden layer
        is the members' layers side by side (``sum_k R_k`` neurons,
        :meth:`HiddenLayer.concatenate`) and whose read-out is the members' read-outs
        side by side, divided by ``K``. The conditions of Eq. (3.19) are linear in ``L``:
        wherever every member meets (a)-(d) (with its margins), so does the mean.

        Parameters
        ----------
        members : sequence of ELMLyapunov
            Candidates on one input normalisation (drawn for one Omega).
        """
        members = list(members)
        layer = HiddenLayer.concatenate([member.layer for member in members])
        return cls(layer, np.concatenate([member.weights for member in members]) / len(members))

    def to_arrays(self) -> dict:
        arrays = {f"lyapunov_{k}": v for k, v in self.layer.to_arrays().items()}
        arrays["lyapunov_readout"] = self.weights
        return arrays

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> ELMLyapunov:
        layer = HiddenLayer.from_arrays({k[len("lyapunov_"):]: v for k, v in arrays.items()
                                         if k.startswith("lyapunov_") and k not in ("lyapunov_readout", "lyapunov_matrix")})
        weights = np.asarray(arrays["lyapunov_readout"], dtype=float)
        if weights.shape != (layer.n_hidden,):
            raise MplearnValueError(f"lyapunov_readout must have shape ({layer.n_hidden},), got {weights.shape}")
        return cls(layer, weights)


def learn_elm_lyapunov(X: ArrayLike, V: ArrayLike, box: Box, *, n_hidden: int = 100, epsilon: float = 1e-8,
                       input_scaling: float = 1.0, bias_range: float | tuple[float, float] = (-1.0, 1.0),
                       slope: float | tuple[float, float] = 1.0,
                       n_candidates: int = 5000, p: float = 1.0, max_rounds: int = 1000,
                       margin: float = 0.01, max_samples: int = 3000, targets: str = "direction",
                       solver: str | None = None, constraints_per_round: int = 10,
                       random_state: Seed = None) -> tuple[ELMLyapunov, dict]:
    """Learn ``L_ELM`` by Alg. 3.2: ``-grad L`` follows the data, under Eq. (3.19).

    Minimises Eq. (3.18), ``sum_k ||-grad L(x_k) - v_k||^2 + epsilon ||w||^2`` (``grad L``
    is linear in ``w``, Eq. 3.20; velocities divided by their median speed), subject
    to the equalities (a) ``L(0) = 0`` and (c) ``grad L(0) = 0`` and to sampled
    inequalities (b) ``L(u) > 0`` and (d) ``dL/dt = -u^T grad L(u) < 0`` for the
    reference system ``dx/dt = -x``, both in Omega. Each round the most violating
    candidate of each condition (argmin ``L`` for (b), argmax of the (d) derivative;
    Alg. 3.2 as printed swaps argmin and argmax) joins its pool. The sampled
    inequalities hold with margins ``margin |u|^2 / (2 l)`` and ``margin |u|^2 / l``
    (``l`` the half diagonal of Omega), so ``L`` grows at least quadratically.

    Parameters
    ----------
    X, V : array-like, shape (n, d)
        Positions relative to the target and velocities.
    box : Box
        Omega, relative to the target; also the input range of the hidden layer.
    n_hidden, epsilon : int, float
        ``R = 100`` and ``epsilon_RR = 1e-8`` in Sec. 3.5.3.
    input_scaling, bias_range, slope
        Hidden-layer initialisation (Tab. 3.3).
    n_candidates, p, max_rounds
        ``N_C``, ratio ``p`` and round limit of the sampling.
    margin : float, default 0.01
    max_samples : int, default 3000
        Data samples used in Eq. (3.18) (an even subsample).
    targets : {"direction", "velocity"}, default "direction"
        What ``-grad L`` regresses on: the unit directions ``v / |v|`` (every sample
        weighs alike, as in ``M``; the default, which gives lower ``M`` on LASA) or the
        velocities ``v`` of Eq. (3.18) as printed.
    solver : str, optional
    constraints_per_round : int, default 10
        Points per condition and round (beyond the thesis; 1 is Alg. 3.2 as printed),
        see :class:`~mplearn.stable.NiVF`.
    random_state : int, Generator or None

    Returns
    -------
    candidate : ELMLyapunov
    info : dict
        ``{"violation": M(L_ELM), "n_positive": #U_1, "n_decrease": #U_2, "rounds",
        "converged", "message"}``.
    """
    X, V = np.asarray(X, dtype=float), np.asarray(V, dtype=float)
    rng = np.random.default_rng(random_state)
    d = X.shape[1]
    layer = draw_hidden_layer(d, n_hidden, input_scaling=input_scaling, slope=slope,
                              bias_range=bias_range, input_low=box.low, input_high=box.high,
                              random_state=rng)
    readout, speed = _gradient_readout(layer, X, V, epsilon, max_samples, targets, solver)
    types = _candidate_conditions(layer, box, margin)
    result = sample_constraints(readout, types, n_candidates=n_candidates, p=p,
                                max_rounds=max_rounds, random_state=rng,
                                point_of=lambda c, i: c[0][i], batch=constraints_per_round)
    candidate = ELMLyapunov(layer, result.W[:, 0] * speed)
    info = {"violation": violation(candidate, X, V), "n_positive": result.counts["positive"],
            "n_decrease": result.counts["decrease"], "rounds": result.rounds,
            "converged": result.converged, "message": result.message,
            "fulfilled": result.fulfilled}
    return candidate, info


def _gradient_readout(layer: HiddenLayer, X: np.ndarray, V: np.ndarray, epsilon: float, max_samples: int,
                      targets: str, solver: str | None) -> tuple[WhitenedReadout, float]:
    """Eq. (3.18) as a ridge regression of ``-grad L`` on the data, with (a) and (c) of Eq. (3.19).

    Returns the readout (``grad L`` is linear in the weights ``w``; equalities
    ``L(0) = 0``, ``grad L(0) = 0`` set) and the speed the targets were divided by.
    """
    if len(X) > max_samples:
        keep = np.linspace(0, len(X) - 1, int(max_samples)).astype(int)
        Xs, Vs = X[keep], V[keep]
    else:
        Xs, Vs = X, V
    if targets not in ("direction", "velocity"):
        raise MplearnValueError(f"targets must be 'direction' or 'velocity', got {targets!r}")
    norms = np.linalg.norm(Vs, axis=1, keepdims=True)
    if targets == "direction":
        Vs = np.where(norms > 0, Vs / np.where(norms > 0, norms, 1.0), 0.0)
        speed = 1.0
    else:
        speed = float(np.median(norms[norms > 0])) if np.any(norms > 0) else 1.0
    n_hidden = layer.n_hidden
    slope = layer.states(Xs)
    slope *= 1.0 - slope                                     # h (1 - h), (n, R)
    # row (k, i): d h / d x_i at x_k = h (1 - h) a W_i g_i (the Jacobian, rows by input)
    H_rows = (slope[:, None, :] * _effective_weights(layer).T[None, :, :]).reshape(-1, n_hidden)
    readout = WhitenedReadout(H_rows, -(Vs / speed).reshape(-1, 1), epsilon, solver=solver)
    h0, J0 = layer.states_and_jacobian(np.zeros((1, layer.n_inputs)))
    readout.set_equalities(np.vstack([h0, J0[0].T]), np.zeros(1 + layer.n_inputs))
    return readout, speed


def _candidate_conditions(layer: HiddenLayer, box: Box, margin: float) -> list[ConstraintType]:
    """The sampled conditions (b) ``L(u) > 0`` and (d) ``-u^T grad L(u) < 0`` of Eq. (3.19).

    Both share one candidate set per round: ``u`` in Omega with its hidden states ``h``
    and ``h (1 - h) (a(u) - a(0))`` (the states' derivative along ``u``); the margins of
    :func:`learn_elm_lyapunov`.
    """
    n_hidden, origin = layer.n_hidden, np.zeros((1, layer.n_inputs))
    h0, a0 = layer.states(origin), layer.activations(origin)
    half_diagonal = 0.5 * float(np.linalg.norm(box.span))
    buffers: dict = {}  # one (h, radial) pair for every round: its rows are read within the round

    def draw(rng_, n):
        u = box.sample_interior(rng_, n)
        if n not in buffers:
            buffers[n] = np.empty((n, n_hidden)), np.empty((n, n_hidden))
        h, radial = buffers[n]

        def fill(rows):  # block by block, in the cache
            a = layer.activations(u[rows])
            _logistic_of_negated(np.negative(a, out=h[rows]))
            # d h(u) / d u applied to u: h (1 - h) (a(u) - a(0)), shape (n, R), in place
            np.subtract(1.0, h[rows], out=radial[rows])
            radial[rows] *= h[rows]
            a -= a0
            radial[rows] *= a

        for_each_block(n, fill)
        return u, h, radial

    def positive_score(W, c):
        return -((c[1] - h0) @ W[:, 0])

    def positive_rows(c, i):
        u, h, _ = c
        return -(h[i] - h0[0])[None, :], [-0.5 * margin * float(u[i] @ u[i]) / half_diagonal]

    def decrease_score(W, c):
        return -(c[2] @ W[:, 0])

    def decrease_rows(c, i):
        u, _, radial = c
        return -radial[i][None, :], [-margin * float(u[i] @ u[i]) / half_diagonal]

    return [ConstraintType("positive", draw, positive_score, positive_rows),
            ConstraintType("decrease", draw, decrease_score, decrease_rows)]
