"""QP-constrained ELM read-out (Sec. 3.3.1, Eq. 3.10-3.12; Neumann et al. 2013).

The read-out ``W`` of shape ``(n_hidden, n_outputs)`` minimises the regularised
squared error of Eq. (3.10),

    ||H W - T||^2 + epsilon ||W||^2,

subject to linear constraints on the read-out, ``G vec(W) <= h`` and optionally
``A vec(W) = b``. Constraints on the network output at a point ``u`` such as the
Lyapunov condition (Eq. 3.8-3.9, 3.11) ``dL/dt(u) = grad L(u)^T W^T h(u) < 0`` or the
workspace condition (Eq. 3.12) ``n(u)^T W^T h(u) <= 0`` are linear in ``W``;
:func:`output_constraint_rows` turns them into rows of ``G``. Solvers cannot
enforce strict inequalities: a condition ``< 0`` is passed as ``<= -margin`` with a
margin that the caller chooses.

``vec`` is output-major: ``vec(W) = W.T.ravel()``, so entry ``j * n_hidden + r`` is
``W[r, j]`` and the quadratic form is block diagonal with the same block
``H^T H + epsilon I`` for each output.

That block is badly conditioned (about 1e12 for NiVF's epsilon = 1e-8, Tab. 4.2), so
the QP is solved in whitened coordinates: with ``R`` the triangular QR factor of
``[H; sqrt(epsilon) I]`` (``R^T R = H^T H + epsilon I``) and ``Y = R W``, Eq. (3.10) is
``||Y - Y0||^2 + const`` with ``Y0 = R^-T H^T T``, an identity Hessian, and every
constraint row ``g`` of an output block becomes ``g R^-1``. The QP is solved through
:mod:`qpsolvers`; :data:`DEFAULT_QP_SOLVER` is the solver that
``benchmarks/qp_solvers.py`` measured fastest among the accurate ones.
"""

from __future__ import annotations

import numpy as np
import qpsolvers
from scipy import sparse
from scipy.linalg import solve_triangular

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike
from mplearn.elm._readout import _check_epsilon, _check_pair

__all__ = ["DEFAULT_QP_SOLVER", "ConstrainedReadout", "QPSolverError", "constrained_readout",
           "output_constraint_rows"]

DEFAULT_QP_SOLVER = "daqp"

# Solvers whose qpsolvers (4.x) wrappers use ``initvals``; the others warn and ignore it.
_WARM_STARTED = frozenset({"cvxopt", "kvxopt", "osqp", "proxqp", "qpalm", "scs"})


class QPSolverError(MplearnValueError):
    """The QP solver returned no solution: the constraints are infeasible or it failed."""


def output_constraint_rows(states: ArrayLike, coefficients: ArrayLike) -> np.ndarray:
    """Rows of ``G`` for constraints ``c(u)^T v(u)`` on the network output ``v(u) = W^T h(u)``.

    ``c^T W^T h = sum_j sum_r c_j h_r W[r, j] = g^T vec(W)`` with ``g = vec(h c^T)``
    (output-major): the Lyapunov condition of Eq. (3.8)-(3.9) has ``c = grad L(u)``, the
    workspace condition of Eq. (3.12) ``c = n(u)``.

    Parameters
    ----------
    states : array-like, shape (n_points, n_hidden)
        Hidden states ``h(u)`` at the constraint points.
    coefficients : array-like, shape (n_points, n_outputs)
        ``c(u)`` at the same points.

    Returns
    -------
    ndarray, shape (n_points, n_outputs * n_hidden)
    """
    states, coefficients = np.asarray(states, dtype=float), np.asarray(coefficients, dtype=float)
    if states.ndim != 2:
        raise MplearnValueError(f"states must have shape (n_points, n_hidden), got {states.shape}")
    if coefficients.ndim != 2 or len(coefficients) != len(states):
        raise MplearnValueError(f"coefficients must have shape ({len(states)}, n_outputs), "
                                f"got {coefficients.shape}")
    return (coefficients[:, :, None] * states[:, None, :]).reshape(len(states), -1)


def _check_rows(name_matrix: str, name_vector: str, matrix, vector, n_variables: int):
    """Validate constraint rows ``matrix (k, n_variables)`` and right-hand side ``vector (k,)``."""
    if (matrix is None) != (vector is None):
        raise MplearnValueError(f"give both {name_matrix} and {name_vector}, or neither")
    if matrix is None:
        return None, None
    matrix, vector = np.asarray(matrix, dtype=float), np.asarray(vector, dtype=float)
    if matrix.ndim != 2 or matrix.shape[1] != n_variables:
        raise MplearnValueError(f"{name_matrix} must have shape (n_constraints, {n_variables}) "
                                f"(n_outputs * n_hidden), got {matrix.shape}")
    if vector.shape != (len(matrix),):
        raise MplearnValueError(f"{name_vector} must have shape ({len(matrix)},), got {vector.shape}")
    if not (np.all(np.isfinite(matrix)) and np.all(np.isfinite(vector))):
        raise MplearnValueError(f"{name_matrix} and {name_vector} must be finite")
    return matrix, vector


def _check_solver(solver) -> str:
    solver = DEFAULT_QP_SOLVER if solver is None else solver
    if solver not in qpsolvers.available_solvers:
        raise MplearnValueError(f"solver must be one of the installed QP solvers "
                                f"{sorted(qpsolvers.available_solvers)}, got {solver!r}")
    return solver


class ConstrainedReadout:
    """Incremental QP read-out for adaptive constraint sampling (Alg. 3.1).

    The quadratic form of Eq. (3.10) is factorised once (whitened, see
    :mod:`mplearn.elm._qp`); constraint rows are then added a few at a time and each
    :meth:`solve` starts from the previous solution where the solver accepts a warm start.

    Parameters
    ----------
    H : array-like, shape (n_samples, n_hidden)
        Hidden states of the training inputs.
    T : array-like, shape (n_samples, n_outputs) or (n_samples,)
        Targets (for NiVF the demonstrated velocities, e.g. mm/s).
    epsilon : float
        Regularisation ``epsilon`` of Eq. (3.10), > 0.
    solver : str, optional
        A name in ``qpsolvers.available_solvers``; default :data:`DEFAULT_QP_SOLVER`.

    Attributes
    ----------
    W_ : ndarray, shape (n_hidden, n_outputs) or None
        The last solution, ``None`` before the first :meth:`solve`.
    """

    def __init__(self, H: ArrayLike, T: ArrayLike, epsilon: float, solver: str | None = None):
        H, T = _check_pair(H, T)
        self.epsilon = _check_epsilon(epsilon)
        self.solver = _check_solver(solver)
        self.n_hidden, self.n_outputs = H.shape[1], T.shape[1]
        stacked = np.vstack([H, np.sqrt(self.epsilon) * np.eye(self.n_hidden)])
        self._R = np.linalg.qr(stacked, mode="r")
        Y0 = solve_triangular(self._R, H.T @ T, trans="T")
        # qpsolvers minimises 1/2 y^T y + q^T y = 1/2 (||Y - Y0||^2 - ||Y0||^2), y = vec(Y).
        self._q = -Y0.T.ravel()
        self._offset = float(np.sum(T * T) - np.sum(Y0 * Y0))
        self._sparse = self.solver not in qpsolvers.dense_solvers   # solvers that take CSC only
        self._P = (sparse.identity(self.n_variables, format="csc") if self._sparse
                   else np.eye(self.n_variables))
        # rows live in buffers that double when full: adding k rows copies k rows, not all
        self._G_buffer, self._h_buffer, self._rows = np.empty((0, self.n_variables)), np.empty(0), 0
        self._A = self._b = None
        self._duals = None
        self.W_ = None

    @property
    def n_variables(self) -> int:
        """Length of ``vec(W)``: ``n_outputs * n_hidden``."""
        return self.n_outputs * self.n_hidden

    @property
    def n_inequalities(self) -> int:
        return self._rows

    @property
    def _G(self) -> np.ndarray:
        """The whitened inequality rows so far, shape (n_inequalities, n_variables) (a view)."""
        return self._G_buffer[:self._rows]

    @property
    def _h(self) -> np.ndarray:
        return self._h_buffer[:self._rows]

    @property
    def n_equalities(self) -> int:
        return 0 if self._b is None else len(self._b)

    @property
    def n_constraints(self) -> int:
        """Inequalities plus equalities."""
        return self.n_inequalities + self.n_equalities

    def add_inequalities(self, G_rows: ArrayLike, h_rows: ArrayLike) -> ConstrainedReadout:
        """Append rows ``G_rows vec(W) <= h_rows``; returns self.

        Parameters
        ----------
        G_rows : array-like, shape (n_new, n_outputs * n_hidden)
        h_rows : array-like, shape (n_new,)
        """
        G_rows, h_rows = _check_rows("G_rows", "h_rows", G_rows, h_rows, self.n_variables)
        end = self._rows + len(G_rows)
        if end > len(self._h_buffer):
            capacity = max(end, 2 * len(self._h_buffer), 16)
            G_buffer, h_buffer = np.empty((capacity, self.n_variables)), np.empty(capacity)
            G_buffer[:self._rows], h_buffer[:self._rows] = self._G, self._h
            self._G_buffer, self._h_buffer = G_buffer, h_buffer
        self._G_buffer[self._rows:end] = self._whiten(G_rows)
        self._h_buffer[self._rows:end] = h_rows
        self._rows = end
        return self

    def set_equalities(self, A: ArrayLike | None, b: ArrayLike | None) -> ConstrainedReadout:
        """Replace the equalities by ``A vec(W) = b`` (``None, None`` removes them); returns self.

        Parameters
        ----------
        A : array-like, shape (n_equalities, n_outputs * n_hidden) or None
        b : array-like, shape (n_equalities,) or None
        """
        A, self._b = _check_rows("A", "b", A, b, self.n_variables)
        self._A = None if A is None else self._whiten(A)
        return self

    def objective(self, W: ArrayLike) -> float:
        """Eq. (3.10), ``||H W - T||^2 + epsilon ||W||^2``, at ``W`` of shape (n_hidden, n_outputs)."""
        y = self._whitened_vec(W, "W")
        return float(np.sum((y + self._q) ** 2) + self._offset)

    def _whiten(self, rows: np.ndarray) -> np.ndarray:
        """Rows on ``vec(W)`` as rows on ``vec(Y)``: each output block ``g`` becomes ``g R^-1``."""
        blocks = rows.reshape(-1, self.n_hidden)
        return solve_triangular(self._R, blocks.T, trans="T").T.reshape(rows.shape)

    def _whitened_vec(self, W, name: str) -> np.ndarray:
        """``vec(R W)`` for a read-out ``W`` (n_hidden, n_outputs)."""
        W = np.asarray(W, dtype=float)
        if W.shape != (self.n_hidden, self.n_outputs):
            raise MplearnValueError(f"{name} must have shape ({self.n_hidden}, {self.n_outputs}), "
                                    f"got {W.shape}")
        return (self._R @ W).T.ravel()

    def solve(self, initvals: ArrayLike | None = None) -> np.ndarray:
        """Solve Eq. (3.10)-(3.11) with the constraints added so far.

        Parameters
        ----------
        initvals : array-like, shape (n_hidden, n_outputs), optional
            Warm start; default the previous solution, if the solver uses warm starts.

        Returns
        -------
        ndarray, shape (n_hidden, n_outputs)

        Raises
        ------
        QPSolverError
            If the solver finds no solution (infeasible constraints or a solver failure).
        """
        if initvals is not None:
            initvals = self._whitened_vec(initvals, "initvals")
        elif self.W_ is not None and self.solver in _WARM_STARTED:
            initvals = self._whitened_vec(self.W_, "W_")
        G, h = (self._G, self._h) if self.n_inequalities else (None, None)
        A = self._A
        if self._sparse:
            G, A = (None if M is None else sparse.csc_matrix(M) for M in (G, A))
        problem = qpsolvers.Problem(self._P, self._q, G, h, A, self._b)
        try:
            solution = qpsolvers.solve_problem(problem, self.solver, initvals=initvals,
                                               **self._dual_start())
        except (qpsolvers.QPError, ValueError) as error:
            raise QPSolverError(f"QP solver {self.solver!r} failed with {self.n_inequalities} "
                                f"inequalities and {self.n_equalities} equalities: {error}") from error
        if not solution.found or solution.x is None or not np.all(np.isfinite(solution.x)):
            raise QPSolverError(f"QP solver {self.solver!r} found no solution with "
                                f"{self.n_inequalities} inequalities and {self.n_equalities} "
                                "equalities: the constraints may be infeasible")
        self.W_ = solve_triangular(self._R, solution.x.reshape(self.n_outputs, self.n_hidden).T)
        if self.solver == "daqp":
            self._duals = (np.asarray(solution.z if solution.z is not None else [], dtype=float),
                           np.asarray(solution.y if solution.y is not None else [], dtype=float))
        return self.W_

    def _dual_start(self) -> dict:
        """DAQP's warm start: the previous multipliers, zero for the rows added since.

        DAQP (a dual active-set method) then starts from the previous active set instead
        of an empty one; the solution is the same (measured: 1e-13 apart) at a fraction
        of the iterations when one round adds a few rows to hundreds.
        """
        if self.solver != "daqp" or self._duals is None:
            return {}
        inequality, equality = self._duals
        if len(inequality) > self.n_inequalities or len(equality) != self.n_equalities:
            return {}
        return {"dual_start": np.concatenate([inequality, np.zeros(self.n_inequalities - len(inequality)),
                                              equality])}


def constrained_readout(H: ArrayLike, T: ArrayLike, epsilon: float, G: ArrayLike | None = None,
                        h: ArrayLike | None = None, A: ArrayLike | None = None, b: ArrayLike | None = None, *,
                        solver: str | None = None, initvals: ArrayLike | None = None) -> np.ndarray:
    """Read-out minimising Eq. (3.10) subject to ``G vec(W) <= h``, ``A vec(W) = b`` (Eq. 3.11).

    ``vec(W) = W.T.ravel()`` (output-major, see :mod:`mplearn.elm._qp`); strict
    conditions such as Eq. (3.11) are passed as ``<= -margin``.

    Parameters
    ----------
    H : array-like, shape (n_samples, n_hidden)
    T : array-like, shape (n_samples, n_outputs) or (n_samples,)
    epsilon : float
        Regularisation, > 0.
    G : array-like, shape (n_inequalities, n_outputs * n_hidden), optional
    h : array-like, shape (n_inequalities,), optional
    A : array-like, shape (n_equalities, n_outputs * n_hidden), optional
    b : array-like, shape (n_equalities,), optional
    solver : str, optional
        A name in ``qpsolvers.available_solvers``; default :data:`DEFAULT_QP_SOLVER`.
    initvals : array-like, shape (n_hidden, n_outputs), optional
        Warm start, passed to the solver.

    Returns
    -------
    ndarray, shape (n_hidden, n_outputs)

    Raises
    ------
    QPSolverError
        A ``ValueError``: the constraints are infeasible or the solver failed.
    """
    readout = ConstrainedReadout(H, T, epsilon, solver=solver)
    G, h = _check_rows("G", "h", G, h, readout.n_variables)
    if G is not None:
        readout.add_inequalities(G, h)
    readout.set_equalities(A, b)
    return readout.solve(initvals)
