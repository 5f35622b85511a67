"""Transformation systems of DMPs and their exact discrete-time integration.

Both systems are second order in the position ``u`` with duration ``tau``, written as
a spring-damper with stiffness ``K`` and damping ``D`` plus a *coupling* term ``c``
that carries the forcing term ``f``:

    tau^2 u'' = K (g - u) - D tau u' + c(s)

* Ijspeert et al. 2013 (Eq. 2.3): ``K = alpha_u beta_u``, ``D = alpha_u``,
  ``c = s (g - u0) * f(s)`` (element-wise). Defaults ``alpha_u = 25``,
  ``beta_u = alpha_u / 4`` (critically damped). The thesis writes Eq. (2.3) with
  Ijspeert's scaled velocity ``z = tau u'``; here the velocity is ``u'`` itself.
* Park et al. 2008 (Eq. 2.5 / 5.1): ``c = K (f(s) - s (g - u0))``, ``D = 2 sqrt(K)``
  (critically damped). Default ``K = 200`` (Sec. 5.4.2).

Because the phase ``s(t)`` is a known function of time, the system is linear and
time-invariant in ``(u, u')`` with a known input ``q(t) = (K g + c(t)) / tau^2``. It is
integrated *exactly* for an input that is linear between the samples (first-order
hold): one 4 x 4 matrix exponential per step size, then two multiply-adds per step,
vectorised over a batch of starts and any number of dimensions. There is no inner
Euler or Runge-Kutta loop and no integration error beyond the hold of ``q``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike

__all__ = ["SYSTEMS", "system_gains", "forcing_residual", "coupling", "discretise",
           "integrate"]

SYSTEMS = ("ijspeert", "park")


def check_system(system: str) -> str:
    if system not in SYSTEMS:
        raise MplearnValueError(f"system must be one of {SYSTEMS}, got {system!r}")
    return system


def system_gains(system: str, stiffness: float | None = None) -> tuple[float, float]:
    """Stiffness ``K`` and damping ``D`` of a transformation system (critically damped).

    ``stiffness`` is ``alpha_u`` for Ijspeert (default 25; ``K = alpha_u^2 / 4``,
    ``D = alpha_u``) and ``K`` for Park (default 200; ``D = 2 sqrt(K)``).
    """
    check_system(system)
    if stiffness is None:
        stiffness = 25.0 if system == "ijspeert" else 200.0
    if not np.isfinite(stiffness) or stiffness <= 0:
        raise MplearnValueError(f"stiffness must be a positive number, got {stiffness}")
    if system == "ijspeert":
        alpha = float(stiffness)
        return alpha * alpha / 4.0, alpha
    return float(stiffness), 2.0 * math.sqrt(stiffness)


def forcing_residual(u: ArrayLike, v: ArrayLike, a: ArrayLike, goal: ArrayLike, tau: float, K: float,
                     D: float) -> np.ndarray:
    """``F = tau^2 u'' - K (g - u) + D tau u'``: the coupling a demonstration needs.

    This is Eq. (5.3) before the system-specific terms: Park's forcing target is
    ``f = F / K + s (g - u0)`` (Eq. 5.3), Ijspeert's satisfies ``s (g - u0) f = F``.

    Parameters
    ----------
    u, v, a : array-like, shape (n, n_dims)
        Position, velocity and acceleration of a demonstration.
    goal : array-like, shape (n_dims,)
    """
    return tau * tau * np.asarray(a) - K * (np.asarray(goal) - np.asarray(u)) + D * tau * np.asarray(v)


def coupling(system: str, f: np.ndarray, s: np.ndarray, start: np.ndarray, goal: np.ndarray, K: float) -> np.ndarray:
    """The coupling term ``c`` of the transformation system for forcing values ``f``.

    Parameters
    ----------
    f : ndarray, shape (n_steps, n_starts, n_dims)
    s : ndarray, shape (n_steps,)
    start, goal : ndarray, shape (n_starts, n_dims)

    Returns
    -------
    ndarray, shape (n_steps, n_starts, n_dims)
        ``s (g - u0) * f`` (Eq. 2.3) or ``K (f - s (g - u0))`` (Eq. 2.5 / 5.1).
    """
    offset = (goal - start)[None, :, :] * s[:, None, None]
    if system == "ijspeert":
        return offset * f
    return K * (f - offset)


def discretise(K: float, D: float, tau: float, dt: float) -> np.ndarray:
    """Exact one-step map for ``u'' = -K/tau^2 u - D/tau u' + q(t)``, ``q`` linear in the step.

    Returns
    -------
    ndarray, shape (2, 4)
        Rows for ``u`` and ``u'`` at ``t + dt`` as combinations of
        ``(u, u', q(t), (q(t + dt) - q(t)) / dt)`` at ``t``.
    """
    generator = np.zeros((4, 4))
    generator[0, 1] = 1.0
    generator[1, 0], generator[1, 1], generator[1, 2] = -K / tau**2, -D / tau, 1.0
    generator[2, 3] = 1.0
    return expm(generator * dt)[:2]


def integrate(u0: np.ndarray, v0: np.ndarray, q: np.ndarray, dt: float, K: float, D: float,
              tau: float) -> tuple[np.ndarray, np.ndarray]:
    """Roll out the transformation system for given inputs at the sample times.

    Parameters
    ----------
    u0, v0 : ndarray, shape (n_starts, n_dims)
        Initial position and velocity.
    q : ndarray, shape (n_steps, n_starts, n_dims)
        ``(K g + c(t_k)) / tau^2`` at ``t_k = k dt``.
    dt, K, D, tau : float

    Returns
    -------
    U, V : ndarray, shape (n_steps, n_starts, n_dims)
        Position and velocity at the sample times; ``U[0] = u0``.
    """
    E = discretise(K, D, tau, dt)
    U = np.empty(q.shape)                                    # C order: flat views below
    V = np.empty(q.shape)
    u, v = np.array(u0, dtype=float), np.array(v0, dtype=float)
    U[0], V[0] = u, v
    slopes = np.diff(q, axis=0) / dt
    uq = E[0, 2] * q[:-1] + E[0, 3] * slopes
    vq = E[1, 2] * q[:-1] + E[1, 3] * slopes
    e00, e01, e10, e11 = (float(e) for e in (E[0, 0], E[0, 1], E[1, 0], E[1, 1]))
    if u.size > _SCALAR_SIZE:
        for k in range(len(q) - 1):
            u, v = e00 * u + e01 * v + uq[k], e10 * u + e11 * v + vq[k]
            U[k + 1], V[k + 1] = u, v
        return U, V
    # a few components (one roll-out of a 2-D primitive): the same operations on Python
    # floats, IEEE doubles in the same order, so the same numbers without numpy's cost per call
    U_flat, V_flat = U.reshape(len(q), u.size), V.reshape(len(q), u.size)
    uq_flat, vq_flat = (w.reshape(len(q) - 1, u.size).T.tolist() for w in (uq, vq))
    for j, (uj, vj) in enumerate(zip(u.ravel().tolist(), v.ravel().tolist())):
        us, vs, uqj, vqj = [uj], [vj], uq_flat[j], vq_flat[j]
        for k in range(len(q) - 1):
            uj, vj = e00 * uj + e01 * vj + uqj[k], e10 * uj + e11 * vj + vqj[k]
            us.append(uj)
            vs.append(vj)
        U_flat[:, j], V_flat[:, j] = us, vs
    return U, V


#: Roll-outs of at most this many components (starts x dimensions) step on Python floats.
_SCALAR_SIZE = 16
