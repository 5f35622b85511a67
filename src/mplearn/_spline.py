"""Not-a-knot cubic splines through paths, as :class:`scipy.interpolate.CubicSpline` computes them.

The bootstrapping cycle (Ch. 8) resamples thousands of short paths per iteration by arc
length (:func:`mplearn.trajectory.arc_length_path`): 7545 in the first 4 iterations of
one demo trial, 10 of its 22 s. For such a path of about 100 points ``CubicSpline``
takes 0.38 ms to fit, most of it input checks and array-API dispatch; the arithmetic
alone takes 0.15 ms (measured on 2 AMD EPYC cores). Here is that arithmetic, in the same order: the tridiagonal
system of the first derivatives with the not-a-knot end conditions, solved by
``solve_banded`` as scipy does, and the Hermite coefficients, handed to scipy's own
``PPoly`` unchecked. The numbers are scipy's bit for bit (``tests/test_spline.py``
holds them equal on random paths), so nothing computed from a resampled path changes.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import PPoly
from scipy.linalg import solve_banded

from mplearn._errors import MplearnValueError

__all__ = ["path_spline"]


def path_spline(x: np.ndarray, y: np.ndarray) -> PPoly:
    """The not-a-knot cubic spline through ``y`` at the strictly increasing knots ``x``.

    ``CubicSpline(x, y, axis=0, bc_type="not-a-knot")``, bit for bit, without its checks.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Knots, strictly increasing, ``n >= 4`` (fewer knots: use ``CubicSpline``, whose
        not-a-knot conditions degenerate there).
    y : ndarray, shape (n, d)
        Values at the knots.

    Returns
    -------
    scipy.interpolate.PPoly
        Pieces in powers of ``u - x[i]``, extrapolating beyond the knots.
    """
    n = len(x)
    if n < 4:
        raise MplearnValueError(f"path_spline needs at least 4 knots, got {n}")
    dx = np.diff(x)
    dxr = dx[:, None]
    slope = np.diff(y, axis=0) / dxr
    # the first derivatives: CubicSpline's tridiagonal rows in banded form
    A = np.zeros((3, n))
    b = np.empty((n, y.shape[1]))
    A[1, 1:-1] = 2 * (dx[:-1] + dx[1:])
    A[0, 2:] = dx[:-1]
    A[-1, :-2] = dx[1:]
    b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
    A[1, 0] = dx[1]
    A[0, 1] = x[2] - x[0]
    d = x[2] - x[0]
    b[0] = ((dxr[0] + 2 * d) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / d
    A[1, -1] = dx[-2]
    A[-1, -2] = x[-1] - x[-3]
    d = x[-1] - x[-3]
    b[-1] = (dxr[-1] ** 2 * slope[-2] + (2 * d + dxr[-1]) * dxr[-2] * slope[-1]) / d
    dydx = solve_banded((1, 1), A, b, overwrite_ab=True, overwrite_b=True, check_finite=False)
    # CubicHermiteSpline's coefficients, highest power first
    t = (dydx[:-1] + dydx[1:] - 2 * slope) / dxr
    c = np.stack((t / dxr, (slope - dydx[:-1]) / dxr - t, dydx[:-1], y[:-1]))
    return PPoly.construct_fast(c, x, extrapolate=True)
