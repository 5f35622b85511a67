"""Gaussian mixture regression (GMR) for dynamical systems: the maths behind SEDS.

A Gaussian mixture over the joint ``(x, xdot)`` with priors ``pi_k``, means
``mu_k = [mu_k^x; mu_k^xdot]`` and covariances ``Sigma_k`` gives, conditioned on ``x``,
the vector field (Khansari-Zadeh & Billard 2011, Eq. 7-9; thesis Eq. 2.7-2.8)

    xdot = f(x) = sum_k h_k(x) (A_k x + b_k),
    h_k(x) = pi_k N(x | mu_k^x, Sigma_k^x) / sum_j pi_j N(x | mu_j^x, Sigma_j^x),
    A_k = Sigma_k^{xdot x} (Sigma_k^x)^-1,   b_k = mu_k^xdot - A_k mu_k^x.

Gaussians are evaluated through the lower Cholesky factor ``P`` of the *precision*,
``Sigma^-1 = P P^T``: ``log N(x | mu, Sigma) = -|P^T (x - mu)|^2 / 2 + sum_i log P_ii
- d/2 log(2 pi)``, which needs no solve. Everything is vectorised over samples and
components; shapes use ``n`` samples, ``K`` components, ``d`` dimensions.
"""

from __future__ import annotations

import numpy as np

__all__ = ["log_gaussian", "gmr_weights", "gmr_field", "precision_cholesky"]

_LOG_2PI = np.log(2.0 * np.pi)


def precision_cholesky(covariances: np.ndarray) -> np.ndarray:
    """Lower Cholesky factors ``P_k`` with ``Sigma_k^-1 = P_k P_k^T``.

    Parameters
    ----------
    covariances : array-like, shape (K, d, d)
        Symmetric positive definite.

    Returns
    -------
    ndarray, shape (K, d, d)
    """
    covariances = np.asarray(covariances, dtype=float)
    precisions = np.linalg.inv(covariances)
    precisions = 0.5 * (precisions + np.swapaxes(precisions, 1, 2))
    return np.linalg.cholesky(precisions)


def log_gaussian(X: np.ndarray, means: np.ndarray, prec_chol: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Log densities ``log N(x_n | mu_k, Sigma_k)`` with ``Sigma_k^-1 = P_k P_k^T``.

    Parameters
    ----------
    X : ndarray, shape (n, d)
    means : ndarray, shape (K, d)
    prec_chol : ndarray, shape (K, d, d)
        Lower triangular ``P_k`` with positive diagonal.

    Returns
    -------
    log_density : ndarray, shape (K, n)
    e : ndarray, shape (K, d, n)
        ``x_n - mu_k`` (sample-last, so that sums over ``d`` run on contiguous rows).
    y : ndarray, shape (K, d, n)
        ``P_k^T (x_n - mu_k)`` (whitened offsets; the gradients reuse them).
    """
    d = X.shape[1]
    e = X.T[None, :, :] - means[:, :, None]
    y = np.swapaxes(prec_chol, 1, 2) @ e
    log_det = np.log(np.diagonal(prec_chol, axis1=1, axis2=2)).sum(axis=1)
    log_density = -0.5 * np.sum(y * y, axis=1) + log_det[:, None] - 0.5 * d * _LOG_2PI
    return log_density, e, y


def _logsumexp(a, axis: int) -> np.ndarray:
    """``log sum exp`` along ``axis`` (max-shifted; lighter than scipy's for small arrays)."""
    top = np.max(a, axis=axis, keepdims=True)
    return np.squeeze(top, axis=axis) + np.log(np.sum(np.exp(a - top), axis=axis))


def gmr_weights(X: np.ndarray, log_priors: np.ndarray, means: np.ndarray, prec_chol: np.ndarray) -> np.ndarray:
    """Activations ``h_k(x)`` of GMR (normalised in log space, safe far from the data).

    Parameters
    ----------
    X : ndarray, shape (n, d)
    log_priors : ndarray, shape (K,)
    means : ndarray, shape (K, d)
        Position means ``mu_k^x``.
    prec_chol : ndarray, shape (K, d, d)
        Cholesky factors of the position precisions ``(Sigma_k^x)^-1``.

    Returns
    -------
    ndarray, shape (K, n)
        Columns sum to one.
    """
    log_a = log_gaussian(X, means, prec_chol)[0] + log_priors[:, None]
    return np.exp(log_a - _logsumexp(log_a, 0)[None, :])


def gmr_field(X: np.ndarray, log_priors: np.ndarray, means: np.ndarray, prec_chol: np.ndarray, A: np.ndarray,
              b: np.ndarray | None = None) -> np.ndarray:
    """The GMR vector field ``f(x) = sum_k h_k(x) (A_k x + b_k)`` (thesis Eq. 2.7-2.8).

    Parameters
    ----------
    X : ndarray, shape (n, d)
    log_priors, means, prec_chol : see :func:`gmr_weights`
    A : ndarray, shape (K, d, d)
    b : ndarray, shape (K, d), optional
        Offsets; SEDS has ``b_k = 0`` (target at the origin).

    Returns
    -------
    ndarray, shape (n, d)
    """
    h = gmr_weights(X, log_priors, means, prec_chol)
    z = A @ X.T                                            # (K, d, n)
    if b is not None:
        z = z + b[:, :, None]
    return np.sum(h[:, None, :] * z, axis=0).T
