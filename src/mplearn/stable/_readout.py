"""The constrained read-out of NiVF (Eq. 3.10-3.12) as one quadratic program grown row by row.

The quadratic program is assembled once (:class:`WhitenedReadout`) and rows are
appended round by round. With the thesis's ``epsilon = 1e-8`` the Hessian
``H^T H + epsilon I`` of Eq. (3.10) has a condition number near ``1e18``, which the
dense active-set solvers refuse; the read-out is therefore solved in whitened
coordinates ``Y = R W`` (``R`` from the QR factorisation of ``[H; sqrt(epsilon) I]``),
where the objective is the least-distance form ``||Y - Y0||^2`` and the ill
conditioning moves into the constraint rows, which DAQP handles well. Each round
re-solves the same, grown problem: the previous solution is passed as a warm start to
solvers whose qpsolvers wrapper accepts one (OSQP, proxqp, ...); DAQP gets the previous
multipliers (:class:`mplearn.elm._qp.ConstrainedReadout`); a 2-D re-solve with ~100 rows
and 200 variables takes well under 1 ms.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import qr, solve_triangular

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike
from mplearn.elm._qp import ConstrainedReadout

__all__ = ["WhitenedReadout"]

_WARM = frozenset({"cvxopt", "kvxopt", "osqp", "proxqp", "qpalm", "scs"})   # solvers that take a warm start


class WhitenedReadout:
    """The QP read-out of Eq. (3.10)-(3.12) in whitened coordinates, grown row by row.

    Minimises ``||H W - T||^2 + epsilon ||W||^2`` subject to ``G vec(W) <= h`` and
    ``A vec(W) = b`` (``vec`` output-major as in :mod:`mplearn.elm._qp`). With
    ``[H; sqrt(epsilon) I] = Q R`` the objective is ``||R W - Y0||^2 + const``; the
    problem is passed to :class:`mplearn.elm._qp.ConstrainedReadout` in ``Y = R W``
    (identity Hessian) and the rows as ``G (I kron R^-1)``.

    Parameters
    ----------
    H : ndarray, shape (n_samples, n_hidden)
    T : ndarray, shape (n_samples, n_outputs)
    epsilon : float
        Ridge regularisation of Eq. (3.10), > 0.
    solver : str, optional
        A qpsolvers name; default ``mplearn.elm._qp.DEFAULT_QP_SOLVER``.
    """

    def __init__(self, H: ArrayLike, T: ArrayLike, epsilon: float, solver: str | None = None):
        H, T = np.asarray(H, dtype=float), np.asarray(T, dtype=float)
        if T.ndim == 1:
            T = T[:, None]
        if not np.isfinite(epsilon) or epsilon <= 0:
            raise MplearnValueError(f"epsilon (the ridge regularisation) must be > 0, got {epsilon}")
        n_hidden = H.shape[1]
        self.n_hidden, self.n_outputs = n_hidden, T.shape[1]
        # Householder QR in place; "raw" returns the (R, R) triangle, where "r" would copy
        # the whole (n + R, R) factored matrix into a triangular one
        _, R = qr(np.vstack([H, np.sqrt(epsilon) * np.eye(n_hidden)]), mode="raw", overwrite_a=True)
        self._R_inv = solve_triangular(R, np.eye(n_hidden))
        Y0 = solve_triangular(R, H.T @ T, trans="T")
        # ||Y - Y0||^2 + 1e-12 ||Y||^2: the tiny extra ridge only keeps ConstrainedReadout's check happy.
        self._qp = ConstrainedReadout(np.eye(n_hidden), Y0, 1e-12, solver=solver)
        self.W_ = None

    @property
    def n_inequalities(self) -> int:
        return self._qp.n_inequalities

    def _rows(self, G) -> np.ndarray:
        G = np.asarray(G, dtype=float).reshape(len(G), self.n_outputs, self.n_hidden)
        return (G @ self._R_inv).reshape(len(G), -1)

    def add_inequalities(self, G: ArrayLike, h: ArrayLike) -> None:
        """Append rows ``G vec(W) <= h``; G (k, n_outputs * n_hidden), h (k,)."""
        G = np.atleast_2d(np.asarray(G, dtype=float))
        scale = np.linalg.norm(self._rows(G), axis=1, keepdims=True)
        scale = np.where(scale > 0, scale, 1.0)
        # Rows are normalised so that margins are comparable across constraint points.
        self._qp.add_inequalities(self._rows(G) / scale, np.asarray(h, dtype=float) / scale[:, 0])

    def set_equalities(self, A: ArrayLike, b: ArrayLike) -> None:
        """Equalities ``A vec(W) = b``; A (k, n_outputs * n_hidden), b (k,)."""
        self._qp.set_equalities(self._rows(np.atleast_2d(A)), np.asarray(b, dtype=float))

    def solve(self) -> np.ndarray:
        """Solve the QP with the rows so far; returns W, shape (n_hidden, n_outputs).

        Raises
        ------
        QPSolverError
            Infeasible constraints or a solver failure.
        """
        previous = self._qp.W_
        Y = self._qp.solve(initvals=previous if self._qp.solver in _WARM else None)
        self.W_ = self._R_inv @ Y
        return self.W_

