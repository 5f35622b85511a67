"""Signal-dependent noise on the hidden states, Eq. (6.4).

``h^(s) = h(s) + epsilon(s)`` with ``epsilon`` drawn from a zero-mean normal
distribution with independent components of standard deviation
``theta = sigma * std(H_k(S_k))``: the per-neuron standard deviation of the states
harvested from the current batch, scaled by the noise level ``sigma``. A neuron whose
activity varies a lot over the movement is perturbed a lot; a nearly constant one
hardly at all.
"""

from __future__ import annotations

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, Seed

__all__ = ["noise_scale", "signal_dependent_noise"]


#: The largest noise level: sigma times a neuron's spread; beyond it the noise drowns the
#: command a thousand times over, and squared roll-out errors overflow.
MAX_SIGMA = 1e3


def _check_sigma(sigma) -> float:
    if isinstance(sigma, bool) or not np.isscalar(sigma) or not np.isfinite(sigma) or not 0 <= sigma <= MAX_SIGMA:
        raise MplearnValueError(f"noise (sigma) must be a number from 0 to {MAX_SIGMA:g}, got {sigma!r}")
    return float(sigma)


def noise_scale(H: ArrayLike, sigma: float) -> np.ndarray:
    """``theta = sigma * std(H)``, the per-neuron noise level of Eq. (6.4).

    Parameters
    ----------
    H : array-like, shape (n_samples, n_hidden)
        Harvested hidden states ``H_k(S_k)`` of one batch.
    sigma : float
        Noise level (>= 0).

    Returns
    -------
    ndarray, shape (n_hidden,)
    """
    H = np.asarray(H, dtype=float)
    if H.ndim != 2 or len(H) < 2:
        raise MplearnValueError(f"H must have shape (n_samples >= 2, n_hidden), got {H.shape}")
    return _check_sigma(sigma) * H.std(axis=0)


def signal_dependent_noise(H: ArrayLike, sigma: float, random_state: Seed = None, *,
                           size: int | tuple[int, ...] | None = None, theta: ArrayLike | None = None) -> np.ndarray:
    """Noisy states ``h^ = h + epsilon``, ``epsilon ~ N(0, diag(theta^2))``, Eq. (6.4).

    Parameters
    ----------
    H : array-like, shape (n_samples, n_hidden)
        Noise-free states ``h(s)``.
    sigma : float
        Noise level (>= 0).
    random_state : int, numpy.random.Generator or None
    size : int, optional
        Draw ``size`` independent noisy copies; the result then has shape
        (n_samples, size, n_hidden) (time-major, one column per roll-out).
    theta : array-like, shape (n_hidden,), optional
        Per-neuron standard deviation; default ``noise_scale(H, sigma)``.

    Returns
    -------
    ndarray, shape (n_samples, n_hidden) or (n_samples, size, n_hidden)
    """
    H = np.asarray(H, dtype=float)
    theta = noise_scale(H, sigma) if theta is None else np.asarray(theta, dtype=float)
    rng = np.random.default_rng(random_state)
    if size is None:
        return H + rng.standard_normal(H.shape) * theta
    return H[:, None, :] + rng.standard_normal((H.shape[0], int(size), H.shape[1])) * theta
