"""CLF-DM: a GMR estimate stabilised online by a learned control Lyapunov function.

Khansari-Zadeh & Billard (2014), "Learning control Lyapunov function to ensure
stability of dynamical system-based robot reaching motions", Robotics and Autonomous
Systems 62(6), 752-765. Positions are relative to the target ``x* = 0``.

**Energy (the paper's WSAQF).** A Weighted Sum of Asymmetric Quadratic Functions

    V(x) = x^T P^0 x + sum_{l=1..L} beta^l(x) (x^T P^l (x - mu^l))^2,
    beta^l(x) = 1 if x^T P^l (x - mu^l) >= 0 else 0,        P^l > 0 (l = 0..L).

``V(0) = 0``, ``V(x) >= x^T P^0 x > 0`` otherwise (radially unbounded), it is C^1, and
``x^T grad V(x) = 2 x^T P^0 x + 2 sum_l beta^l a_l (a_l + x^T P^l x) > 0`` for ``x != 0``
(``a_l = x^T P^l (x - mu^l)``), so ``grad V`` vanishes only at the target.

**Learning (the paper's constrained optimisation).** With ``psi_n = grad V(x_n)^T v_n / (|grad V(x_n)| |v_n|)``
(the cosine of the angle between ``grad V`` and the demonstrated velocity; ``psi_n > 0``
violates ``Vdot < 0``),

    min  J = 1/N sum_n [ (1 + w)/2 sign(psi_n) psi_n^2 + (1 - w)/2 psi_n^2 ]
    s.t. P^l > 0,

i.e. violations cost ``psi^2`` and compliant samples earn ``w psi^2`` (``w = 1e-4``, small).
``P^l = L_l L_l^T + epsilon I`` (lower Cholesky factor ``L_l``) makes the problem
unconstrained; it is solved with L-BFGS-B (finite-difference gradients) on subsampled,
scale-normalised demonstrations, warm-started from the best quadratic ``x^T P^0 x``
(``L = 0``). ``J`` is invariant to rescaling ``V``; the result is normalised to
``trace P^0 = 1`` (so ``V`` is in squared data units, mm^2 for LASA). Default ``L = 3``.

**Online correction (the paper's CLF control law).** With ``f_hat`` a GMR estimate,

    u(x) = -(grad V^T f_hat + rho(|x|)) / (grad V^T grad V) grad V   if grad V^T f_hat + rho > 0,
    u(x) = 0                                                         otherwise,
    rho(|x|) = rho0 (1 - exp(-kappa0 |x|)),

so that ``Vdot = grad V^T (f_hat + u) <= -rho(|x|) < 0`` for every ``x != 0``; at the
target ``u(0) = -f_hat(0)`` (``xdot = 0``). Defaults ``rho0 = 1`` (units of ``V`` per
second; ``V`` is in squared data units) and ``kappa0 = 0.1`` (per unit of ``x``) are the
values of the authors' CLF-DM demo code as we recall them (not verified here; the thesis does
not state them). They only impose a small margin: far from the demonstrations, where the
GMR estimate may have spurious attractors, ``V`` then decreases at about ``rho0`` per second
only, so convergence there is slow; pass a larger ``rho0`` for faster convergence.

Section and equation numbers of the paper are deliberately not cited (not checked here).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import minimize

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._estimator import BaseEstimator, check_fitted
from mplearn._limits import check_limit
from mplearn._params import POSITIVE, Interval
from mplearn._persist import Persistent, array_entry, check_params, meta_number, saved_params
from mplearn._threads import single_thread
from mplearn._typing import ArrayLike, Seed, VectorField
from mplearn.baselines._gmr import gmr_field, precision_cholesky
from mplearn.trajectory import as_trajectories

if TYPE_CHECKING:
    from mplearn.trajectory import Trajectory

__all__ = ["CLFDM"]


def _check_points(x, d: int) -> np.ndarray:
    try:
        x = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise MplearnTypeError("x must be a numeric array of shape (n, n_dims)") from None
    if x.ndim != 2 or x.shape[1] != d:
        raise MplearnValueError(f"x must have shape (n, {d}), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise MplearnValueError("x contains NaN or infinite values")
    return x


def _wsaqf(X, P0, P, mu):
    """``V`` and ``grad V`` of the WSAQF at ``X`` (n, d); ``P`` (L, d, d), ``mu`` (L, d)."""
    V = np.einsum("ni,ij,nj->n", X, P0, X)
    G = X @ (P0 + P0.T)
    for Pl, ml in zip(P, mu):
        a = np.einsum("ni,ij,nj->n", X, Pl, X - ml)
        on = a >= 0.0
        V = V + np.where(on, a * a, 0.0)
        # d a / dx = P^l (x - mu^l) + P^l^T x
        da = (X - ml) @ Pl.T + X @ Pl
        G = G + np.where(on, 2.0 * a, 0.0)[:, None] * da
    return V, G


class CLFDM(Persistent, BaseEstimator):
    """CLF-DM (Khansari-Zadeh & Billard 2014): GMR + WSAQF control Lyapunov correction.

    See the module docstring for the equations.

    Parameters
    ----------
    n_asymmetric : int, default 3
        ``L``, the number of asymmetric components of the WSAQF (0: ``V = x^T P^0 x``).
    n_components : int, default 6
        Gaussians of the GMR estimate fitted when there is no ``dynamics``.
    w : float, default 1e-4
        Weight of the reward for compliant samples in the objective (paper's ``w``).
    rho0, kappa0 : float, default 1.0, 0.1
        ``rho(|x|) = rho0 (1 - exp(-kappa0 |x|))``, the minimal decrease rate of ``V``.
    subsample : int, default 4
        Every ``subsample``-th demonstration sample is used for learning.
    max_iter : int, default 200
        L-BFGS-B iterations (per stage).
    epsilon : float, default 1e-4
        ``P^l = L_l L_l^T + epsilon I`` (scale-normalised coordinates).
    dynamics : callable, (n, d) -> (n, d), optional
        The estimate ``f_hat`` (of positions relative to the target) that the energy
        corrects; default a GMR with ``n_components`` Gaussians fitted to the
        demonstrations (EM, scikit-learn).
    random_state : int, Generator or None
        Seeds the initial centres ``mu^l`` and the GMM.

    Attributes
    ----------
    P0_, P_, mu_ : ndarray, shapes (d, d), (L, d, d) and (L, d)
        WSAQF parameters in data coordinates relative to ``target_``.
    target_ : ndarray (d,)
        Mean demonstrated end point.
    objective_value_, quadratic_objective_value_ : float
        ``J`` of the learned WSAQF and of the best quadratic ``x^T P^0 x``.
    gmr_ : dict of ndarray or None
        The GMR estimate (``log_priors`` (K,), ``means`` (K, d), ``prec_chol`` (K, d, d),
        ``A`` (K, d, d), ``b`` (K, d); :func:`gmr_field`), None with ``dynamics``.

    A model with its own GMR estimate saves and loads (:meth:`save`, :meth:`load`); one
    with a user's ``dynamics`` cannot (a function is not data).
    """

    _KIND = "CLFDM"

    def __init__(self, n_asymmetric: int = 3, n_components: int = 6, w: float = 1e-4,
                 rho0: float = 1.0, kappa0: float = 0.1, subsample: int = 4,
                 max_iter: int = 200, epsilon: float = 1e-4, bound: float = 1.5,
                 dynamics: VectorField | None = None, random_state: Seed = None):
        self.n_asymmetric = n_asymmetric
        self.n_components = n_components
        self.w = w
        self.rho0 = rho0
        self.kappa0 = kappa0
        self.subsample = subsample
        self.max_iter = max_iter
        self.epsilon = epsilon
        self.bound = bound
        self.dynamics = dynamics
        self.random_state = random_state

    # ------------------------------------------------------------------ checks
    _constraints = {
        "n_asymmetric": [Interval(int, 0, None)], "n_components": [Interval(int, 1, None)],
        "subsample": [Interval(int, 1, None)], "max_iter": [Interval(int, 1, None)],
        "w": [Interval(float, 0, 1, closed="neither")],
        **{name: [POSITIVE] for name in ("rho0", "kappa0", "epsilon", "bound")},
    }

    def _check_relations(self) -> None:
        if self.dynamics is not None and not callable(self.dynamics):
            raise MplearnTypeError("dynamics must be a callable (n, d) -> (n, d) or None")

    # --------------------------------------------------------------------- fit
    def fit(self, demos: Trajectory | Sequence[Trajectory]) -> CLFDM:
        """Learn the energy (and, without ``dynamics``, the GMR estimate) from demonstrations.

        Parameters
        ----------
        demos : Trajectory or sequence of Trajectory
            Demonstrations converging to one target (LASA: mm, mm/s).

        Returns
        -------
        self
        """
        self.validate_params()
        demos = as_trajectories(demos, name="demos")
        k = int(self.subsample)
        X = np.vstack([demo.x[::k] - demo.goal for demo in demos])
        Vd = np.vstack([demo.v[::k] for demo in demos])
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Vd))):
            raise MplearnValueError("demos contain NaN or infinite values")
        self.target_ = np.mean([demo.goal for demo in demos], axis=0)
        self.n_dims_ = X.shape[1]
        speed = np.linalg.norm(Vd, axis=1)
        if speed.max() == 0.0:
            raise MplearnValueError("the demonstrated velocities are all zero; nothing to learn")
        keep = (speed > 1e-6 * speed.max()) & (np.linalg.norm(X, axis=1) > 0)
        if keep.sum() < max(10, 2 * int(self.n_components)):
            raise MplearnValueError(f"need at least {max(10, 2 * int(self.n_components))} moving samples "
                                    f"away from the target, got {int(keep.sum())}")
        rng = np.random.default_rng(self.random_state)
        with single_thread():
            self._learn_energy(X[keep], Vd[keep] / speed[keep, None], rng)
            self.gmr_ = None if self.dynamics is not None else self._fit_gmr(X, Vd, rng)
        return self

    def _fit_gmr(self, X, V, rng):
        from sklearn.mixture import GaussianMixture
        gmm = GaussianMixture(n_components=int(self.n_components), covariance_type="full",
                              reg_covar=1e-6, random_state=int(rng.integers(2**31 - 1)))
        gmm.fit(np.hstack([X, V]))
        d = X.shape[1]
        cov = gmm.covariances_
        A = np.einsum("kij,kjl->kil", cov[:, d:, :d], np.linalg.inv(cov[:, :d, :d]))
        b = gmm.means_[:, d:] - np.einsum("kij,kj->ki", A, gmm.means_[:, :d])
        return {"log_priors": np.log(gmm.weights_), "means": gmm.means_[:, :d],
                "prec_chol": precision_cholesky(cov[:, :d, :d]), "A": A, "b": b}

    def _learn_energy(self, X, U, rng):
        """Minimise ``J`` (scaled coordinates ``X / s``), warm-started from the quadratic."""
        d, L = X.shape[1], int(self.n_asymmetric)
        s = float(np.max(np.linalg.norm(X, axis=1)))
        Xs = X / s
        rows, cols = np.tril_indices(d)
        m, eye, eps, w = len(rows), np.eye(d), float(self.epsilon), float(self.w)

        def unpack(theta, n_asym):
            mats = theta[: m * (n_asym + 1)].reshape(n_asym + 1, m)
            Lc = np.zeros((n_asym + 1, d, d))
            Lc[:, rows, cols] = mats
            P = Lc @ np.swapaxes(Lc, 1, 2)
            P[0] /= np.trace(P[0]) + 1e-300  # J is scale-invariant: fix trace P^0 = 1
            P += eps * eye
            return P[0], P[1:], theta[m * (n_asym + 1):].reshape(n_asym, d)

        def objective(theta, n_asym):
            G = _wsaqf(Xs, *unpack(theta, n_asym))[1]
            psi = np.sum(G * U, axis=1) / (np.linalg.norm(G, axis=1) + 1e-300)
            return float(np.mean(np.where(psi > 0, psi * psi, -w * psi * psi)))

        options = {"maxiter": int(self.max_iter)}
        start = eye[rows, cols]
        quad = minimize(objective, start, args=(0,), method="L-BFGS-B", options=options)
        best, value = (quad.x, quad.fun) if quad.fun <= objective(start, 0) else (start, objective(start, 0))
        self.quadratic_objective_value_ = float(value)
        theta = best
        if L > 0:
            # asymmetric parts start small, centred on random demonstration samples
            centres = Xs[rng.choice(len(Xs), size=L, replace=len(Xs) < L)]
            theta0 = np.concatenate([best, np.tile(0.5 * eye[rows, cols], L), centres.ravel()])
            bound = float(self.bound)
            bounds = ([(None, None)] * m + [(-bound, bound)] * (m * L)
                      + [(-1.5, 1.5)] * (d * L))
            full = minimize(objective, theta0, args=(L,), method="L-BFGS-B", bounds=bounds,
                            options=options)
            if np.all(np.isfinite(full.x)) and full.fun <= objective(theta0, L):
                theta, value = full.x, full.fun
            else:
                theta, value = theta0, objective(theta0, L)
        P0, P, mu = unpack(theta, L)
        # back to data units: V(x) = s^2 V_s(x / s)  =>  P^l -> P^l / s, mu^l -> s mu^l
        self.P0_, self.P_, self.mu_ = P0, P / s, mu * s
        self.scale_ = s
        self.objective_value_ = float(value)

    # ----------------------------------------------------------------- predict
    def _check_fitted(self):
        check_fitted(self, "P0_", "fit(demos)")

    def energy(self, x: ArrayLike, gradient: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """``V(x)`` (n,) at positions ``x`` (n, d) relative to the target; with
        ``gradient=True`` also ``grad V(x)`` (n, d)."""
        self._check_fitted()
        V, G = _wsaqf(_check_points(x, self.n_dims_), self.P0_, self.P_, self.mu_)
        return (V, G) if gradient else V

    def rho(self, x: ArrayLike) -> np.ndarray:
        """``rho(|x|) = rho0 (1 - exp(-kappa0 |x|))`` (n,) for ``x`` (n, d) relative to the target."""
        self._check_fitted()
        r = np.linalg.norm(_check_points(x, self.n_dims_), axis=1)
        return self.rho0 * (1.0 - np.exp(-self.kappa0 * r))

    def predict(self, x: ArrayLike) -> np.ndarray:
        """The corrected velocity ``f_hat(x) + u(x)`` (n, d) at positions ``x`` (n, d),
        relative to the target (``x - target_``)."""
        self._check_fitted()
        x = _check_points(x, self.n_dims_)
        if len(x) == 0:
            return np.zeros((0, self.n_dims_))
        estimate = gmr_field(x, **self.gmr_) if self.gmr_ is not None else self.dynamics(x)  # type: ignore[misc]
        f = np.array(estimate, dtype=float).reshape(x.shape)
        _, G = _wsaqf(x, self.P0_, self.P_, self.mu_)
        excess = np.sum(G * f, axis=1) + self.rho(x)
        norm2 = np.sum(G * G, axis=1)
        at_target = norm2 <= 1e-300
        active = (excess > 0) & ~at_target
        f[active] -= (excess[active] / norm2[active])[:, None] * G[active]
        f[at_target] = 0.0
        return f

    def violation_fraction(self, demos: Trajectory | Sequence[Trajectory], energy: str = "wsaqf") -> float:
        """Fraction of demonstration samples with ``grad V^T v > 0`` (thesis Eq. 3.17's
        count), for the learned ``V`` (``"wsaqf"``) or ``V = x^T x`` (``"quadratic"``)."""
        self._check_fitted()
        if energy not in ("wsaqf", "quadratic"):
            raise MplearnValueError(f"energy must be 'wsaqf' or 'quadratic', got {energy!r}")
        demos = as_trajectories(demos, name="demos")
        X = np.vstack([demo.x - demo.goal for demo in demos])
        V = np.vstack([demo.v for demo in demos])
        G = self.energy(X, gradient=True)[1] if energy == "wsaqf" else 2.0 * X
        return float(np.mean(np.sum(G * V, axis=1) > 0))

    # -------------------------------------------------------------- persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The versioned model format (JSON + arrays, see ``mplearn._persist``)."""
        self._check_fitted()
        if self.gmr_ is None:
            raise MplearnValueError("a CLF-DM with a user's dynamics cannot be saved (a function is not data); "
                                    "fit it without dynamics, or save the dynamics' own model")
        params = {**saved_params(self), "dynamics": None}
        fitted = {"objective_value": self.objective_value_, "quadratic_objective_value": self.quadratic_objective_value_,
                  "scale": self.scale_}
        return ({"params": params, "fitted": fitted},
                {"target": self.target_, "P0": self.P0_, "P": self.P_, "mu": self.mu_,
                 **{f"gmr_{key}": value for key, value in self.gmr_.items()}})

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> CLFDM:
        """A model written by :meth:`save`; every array's shape and value is checked first."""
        model = cls(**check_params(cls, meta["params"]))
        target = array_entry(arrays, "target", (None,))
        d = check_limit("DIMS", target.shape[0], "the number of dimensions")
        model.target_, model.n_dims_ = target, d
        model.P0_ = array_entry(arrays, "P0", (d, d))
        model.P_ = array_entry(arrays, "P", (model.n_asymmetric, d, d))
        model.mu_ = array_entry(arrays, "mu", (model.n_asymmetric, d))
        np.linalg.cholesky(np.concatenate([model.P0_[None], model.P_]))   # positive definite, or LinAlgError
        log_priors = array_entry(arrays, "gmr_log_priors", (None,))
        K = check_limit("COMPONENTS", log_priors.shape[0], "the number of components")
        model.gmr_ = {"log_priors": log_priors, "means": array_entry(arrays, "gmr_means", (K, d)),
                      "prec_chol": array_entry(arrays, "gmr_prec_chol", (K, d, d)),
                      "A": array_entry(arrays, "gmr_A", (K, d, d)), "b": array_entry(arrays, "gmr_b", (K, d))}
        fitted = meta["fitted"]
        model.objective_value_ = meta_number(fitted, "objective_value")
        model.quadratic_objective_value_ = meta_number(fitted, "quadratic_objective_value")
        model.scale_ = meta_number(fitted, "scale", positive=True)
        return model

