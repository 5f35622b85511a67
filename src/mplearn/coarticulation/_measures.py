"""Measures of the via-point task (Sec. 6.3): via-point timing, target error.

R^2 to the baseline (Fig. 6.6, 6.7) is :func:`mplearn.metrics.r_squared`.
"""

from __future__ import annotations

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

__all__ = ["target_distance", "via_timing"]


def _paths(x, name: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim not in (2, 3):
        raise MplearnValueError(f"{name} must have shape (n_steps, n_dims) or (n_paths, n_steps, n_dims), got {x.shape}")
    return x


def via_timing(x: ArrayLike, via: ArrayLike) -> np.ndarray:
    """When a path passes a via point, as a fraction of the duration (Tab. 6.1).

    The sample closest to ``via`` is the "estimated" via point; its index divided by
    ``n_steps - 1`` is returned (0 at the start, 1 at the end of the movement).

    Parameters
    ----------
    x : array-like, shape (n_steps, n_dims) or (n_paths, n_steps, n_dims)
    via : array-like, shape (n_dims,)

    Returns
    -------
    float or ndarray, shape (n_paths,)
    """
    x = _paths(x, "x")
    via = np.asarray(via, dtype=float)
    index = np.argmin(np.sum((x - via) ** 2, axis=-1), axis=-1)
    value = index / (x.shape[-2] - 1)
    return float(value) if x.ndim == 2 else value


def target_distance(x: ArrayLike, target: ArrayLike) -> np.ndarray:
    """Euclidean distance of the last sample of each path to the target (units of ``x``)."""
    x = _paths(x, "x")
    distance = np.linalg.norm(x[..., -1, :] - np.asarray(target, dtype=float), axis=-1)
    return float(distance) if x.ndim == 2 else distance
