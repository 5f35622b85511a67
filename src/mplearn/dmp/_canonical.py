"""Canonical systems: the phase ``s`` that drives a DMP from 1 towards 0.

Two canonical systems are provided, both written in the time ``t`` since the start
of the movement and the duration ``tau``:

* exponential (Ijspeert et al. 2013; Eq. 2.4): ``tau ds/dt = -alpha_s s``, so
  ``s(t) = exp(-alpha_s t / tau)``. The default ``alpha_s = ln(100)`` lets the phase
  reach 0.01 at ``t = tau`` (the choice of the ``movement_primitives`` package).
* linear (Eq. 5.2): ``ds/dk = -1 / M_mp`` per time step, i.e. ``s`` falls linearly
  from 1 at the first sample to 0 at the last one, ``s(t) = 1 - t / tau``. After
  ``t = tau`` the phase stays at 0 (the thesis stops the movement once ``s < 0``;
  keeping ``s = 0`` lets a rollout continue on the now linear spring-damper system).
"""

from __future__ import annotations

import math

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

__all__ = ["CANONICAL_SYSTEMS", "DEFAULT_ALPHA_S", "phase"]

CANONICAL_SYSTEMS = ("linear", "exponential")
DEFAULT_ALPHA_S = math.log(100.0)


def check_canonical(kind: str) -> str:
    if kind not in CANONICAL_SYSTEMS:
        raise MplearnValueError(f"canonical must be one of {CANONICAL_SYSTEMS}, got {kind!r}")
    return kind


def phase(t: ArrayLike, duration: float, kind: str = "linear", alpha_s: float = DEFAULT_ALPHA_S) -> np.ndarray:
    """The phase ``s`` at times ``t`` since the start, Eq. (2.4) or Eq. (5.2).

    Parameters
    ----------
    t : array-like, shape (n,)
        Time since the start of the movement in seconds.
    duration : float
        ``tau``, the movement duration in seconds (> 0).
    kind : {"linear", "exponential"}
    alpha_s : float
        Decay of the exponential system (ignored by the linear one).

    Returns
    -------
    ndarray, shape (n,)
        ``1 - t/tau`` clipped to ``[0, 1]`` (linear) or ``exp(-alpha_s t/tau)``.
    """
    check_canonical(kind)
    if not np.isfinite(duration) or duration <= 0:
        raise MplearnValueError(f"duration must be a positive number of seconds, got {duration}")
    fraction = np.maximum(np.asarray(t, dtype=float), 0.0) / duration
    if kind == "linear":
        return np.clip(1.0 - fraction, 0.0, 1.0)
    return np.exp(-alpha_s * fraction)


def phase_to_time(s, kind: str = "linear", alpha_s: float = DEFAULT_ALPHA_S) -> np.ndarray:
    """Inverse of :func:`phase` in units of the duration: ``t / tau`` for phases ``s`` in (0, 1]."""
    s = np.asarray(s, dtype=float)
    return 1.0 - s if kind == "linear" else -np.log(s) / alpha_s
