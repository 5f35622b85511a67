"""The spatial transform that carries a primitive to a new start-goal relation.

A primitive learned in the normalised space (goal at the origin, start ``r``) is
carried to a new start ``u0`` and goal ``g`` by the similarity transform ``A`` (a
rotation in the plane spanned by ``r`` and ``u0 - g`` and a uniform scaling by
``|u0 - g| / |r|``) that maps ``r`` onto ``u0 - g``. Park's transformation system
(Eq. 2.5 / 5.1) is linear, so mapping the forcing term by ``A`` maps the whole
movement by ``A`` (its shape is kept, only turned and scaled).
"""

from __future__ import annotations

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

__all__ = ["similarity_transform"]


def _rotation_onto(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation (d, d) in the plane of unit vectors ``a`` and ``b`` that maps ``a`` onto ``b``."""
    d = len(a)
    cos = float(np.clip(a @ b, -1.0, 1.0))
    w = b - cos * a
    norm = np.linalg.norm(w)
    if norm < 1e-12:
        if cos > 0:
            return np.eye(d)
        if d == 1:
            return -np.eye(1)
        # antiparallel: turn by pi in a plane through a and any vector orthogonal to it
        helper = np.eye(d)[np.argmin(np.abs(a))]
        w = helper - (helper @ a) * a
        norm = np.linalg.norm(w)
        cos = -1.0
    w = w / norm
    sin = np.sqrt(max(0.0, 1.0 - cos * cos))
    return (np.eye(d) + sin * (np.outer(w, a) - np.outer(a, w))
            + (cos - 1.0) * (np.outer(a, a) + np.outer(w, w)))


def similarity_transform(source: ArrayLike, target: ArrayLike) -> np.ndarray:
    """Matrices ``A`` with ``A @ source = target``: rotation times uniform scaling.

    Parameters
    ----------
    source : array-like, shape (n_dims,)
        The start of the primitive in its normalised space (goal at the origin).
    target : array-like, shape (n_dims,) or (n, n_dims)
        New start minus new goal, one or a batch.

    Returns
    -------
    ndarray, shape (n_dims, n_dims) or (n, n_dims, n_dims)
        The identity where ``source`` or ``target`` has length zero (a movement that
        ends where it starts cannot be turned or scaled; it is only translated).
    """
    source = np.asarray(source, dtype=float)
    target = np.asarray(target, dtype=float)
    single = target.ndim == 1
    targets = np.atleast_2d(target)
    d = len(source)
    if targets.shape[1] != d:
        raise MplearnValueError(f"target must have {d} coordinates, got shape {target.shape}")
    norm_source = np.linalg.norm(source)
    out = np.empty((len(targets), d, d))
    for i, vector in enumerate(targets):
        norm_target = np.linalg.norm(vector)
        if norm_source == 0.0 or norm_target == 0.0:
            out[i] = np.eye(d)
        elif d == 1:
            out[i] = np.array([[vector[0] / source[0]]])
        else:
            out[i] = (norm_target / norm_source) * _rotation_onto(source / norm_source, vector / norm_target)
    return out[0] if single else out
