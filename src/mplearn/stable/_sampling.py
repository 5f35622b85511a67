"""Workspace boxes and the adaptive constraint sampling of Alg. 3.1 / Alg. 3.2 (Sec. 3.3.3).

The constraints of NiVF learning -- the Lyapunov condition ``grad L(u)^T v(u) < 0``
(Eq. 3.8-3.11), the workspace condition ``n(u)^T v(u) <= 0`` on the border of the
hypercube Omega (Eq. 3.12), and the conditions (b), (d) of Eq. (3.19) for a learned
Lyapunov candidate -- are all linear in the read-out ``W``. They are not imposed
everywhere: :func:`sample_constraints` draws ``N_C`` random candidates per constraint
type and round, adds the *most violating* candidate of every type whose share of
fulfilling candidates is below ``p``, and re-solves the quadratic program, until all
types reach ``p`` (Alg. 3.1). Optionally (``batch``, NiVF's
``constraints_per_round``) a round adds several well-spread violators per type: in
high dimensions Alg. 3.1 as printed needs a round per constraint (785 rounds for 7-D
joint-space demos), and each round re-solves the QP at a cost that barely depends on
how many rows it added (DAQP refactorises its active set from the previous
multipliers: about 20 ms at 7-D, 700 unknowns and some 300 active rows).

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

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.linalg import qr, solve_triangular

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, Seed
from mplearn.elm._qp import ConstrainedReadout, QPSolverError

__all__ = ["Box", "ConstraintType", "SamplingResult", "WhitenedReadout", "lies_flat", "relative_spread",
           "sample_constraints", "workspace_box"]


@dataclass(frozen=True, eq=False)
class Box:
    """An axis-aligned hypercube ``Omega = [low, high]`` (Sec. 3.3.2); immutable.

    Attributes
    ----------
    low, high : ndarray, shape (n_dims,)
        Corners, in the units of the data (LASA: mm), ``low < high``.
    """

    low: np.ndarray
    high: np.ndarray

    def __post_init__(self):
        low = np.asarray(self.low, dtype=float).ravel()
        high = np.asarray(self.high, dtype=float).ravel()
        if low.shape != high.shape or not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise MplearnValueError(f"low and high must be finite vectors of one length, got {low} and {high}")
        if np.any(low >= high):
            raise MplearnValueError(f"the box needs low < high in every dimension, got {low} and {high}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @property
    def n_dims(self) -> int:
        return len(self.low)

    @property
    def span(self) -> np.ndarray:
        return self.high - self.low

    def contains(self, x: ArrayLike) -> np.ndarray:
        """Boolean mask, shape (n,), of the points of ``x`` (n, d) inside the closed box."""
        x = np.asarray(x, dtype=float)
        return np.all((x >= self.low) & (x <= self.high), axis=-1)

    def project(self, x: ArrayLike) -> np.ndarray:
        """Closest points of the box (Alg. 4.3, line 3): outside points go onto the border."""
        return np.clip(np.asarray(x, dtype=float), self.low, self.high)

    def sample_interior(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` points uniform in the box, shape (n, d)."""
        return rng.uniform(self.low, self.high, size=(int(n), self.n_dims))

    def _faces(self):
        """Face areas (2 d,), each face given by (axis, side) with side 0 = low, 1 = high."""
        d = self.n_dims
        area = np.array([np.prod(np.delete(self.span, axis)) for axis in range(d)])
        return np.repeat(area, 2), np.repeat(np.arange(d), 2), np.tile([0, 1], d)

    def sample_border(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``n`` points uniform on the surface ``dOmega`` and their outward unit normals.

        Returns
        -------
        points, normals : ndarray, shape (n, d)
        """
        area, axes, sides = self._faces()
        face = rng.choice(len(area), size=int(n), p=area / area.sum())
        points = self.sample_interior(rng, n)
        normals = np.zeros_like(points)
        rows = np.arange(int(n))
        points[rows, axes[face]] = np.where(sides[face] == 1, self.high[axes[face]], self.low[axes[face]])
        normals[rows, axes[face]] = np.where(sides[face] == 1, 1.0, -1.0)
        return points, normals

    def grid(self, n_per_dim: int) -> np.ndarray:
        """Scan points covering the box, shape (n, d): a regular grid, or a linear-size set.

        The regular grid of ``n_per_dim ** d`` points when that is at most
        :data:`MAX_GRID_POINTS` (every grid of 1-D to 3-D NiVF and its check); beyond,
        where the grid grows exponentially with ``d`` (9^7 = 4.8 million points for the
        7-D refinement), ``SCAN_POINTS_PER_DIM * d`` points of a scrambled Halton
        sequence (seed 0, so the same box gives the same points): a low-discrepancy set
        that covers the box evenly at a cost linear in ``d``.
        """
        n_per_dim, d = int(n_per_dim), self.n_dims
        if n_per_dim ** d <= MAX_GRID_POINTS:
            axes = [np.linspace(lo, hi, n_per_dim) for lo, hi in zip(self.low, self.high)]
            return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, d)
        return self.low + _halton(d, SCAN_POINTS_PER_DIM * d) * self.span

    def border_grid(self, n_per_dim: int) -> tuple[np.ndarray, np.ndarray]:
        """Scan points on every face and their outward normals, shapes (n, d).

        Per face the regular ``(d - 1)``-dimensional grid of :meth:`grid` (low face
        before high face, axis by axis) while all ``2 d`` faces together hold at most
        :data:`MAX_GRID_POINTS`; beyond, ``SCAN_POINTS_PER_DIM / 2`` scrambled Halton
        points per face (``SCAN_POINTS_PER_DIM * d`` in all).
        """
        n_per_dim, d = int(n_per_dim), self.n_dims
        regular = 2 * d * n_per_dim ** (d - 1) <= MAX_GRID_POINTS
        points, normals = [], []
        for axis in range(d):
            others = [k for k in range(d) if k != axis]
            if d == 1:
                face = np.empty((1, 0))
            elif regular:
                face = Box(self.low[others], self.high[others]).grid(n_per_dim)
            else:
                face = self.low[others] + _halton(d - 1, SCAN_POINTS_PER_DIM // 2,
                                                  seed=axis) * self.span[others]
            for side, value in ((-1.0, self.low[axis]), (1.0, self.high[axis])):
                part = np.empty((len(face), d))
                part[:, others] = face
                part[:, axis] = value
                normal = np.zeros_like(part)
                normal[:, axis] = side
                points.append(part)
                normals.append(normal)
        return np.vstack(points), np.vstack(normals)


MAX_GRID_POINTS = 100_000
SCAN_POINTS_PER_DIM = 5000


@lru_cache(maxsize=32)
def _halton(d: int, n: int, seed: int = 0) -> np.ndarray:
    """``n`` points of a scrambled Halton sequence in ``[0, 1)^d`` (reproducible, read-only).

    Radical inverses ``i = 1 .. n`` in the first ``d`` primes, each digit level mapped
    through its own random permutation (seeded): the scrambling of Owen's random digit
    permutations that ``scipy.stats.qmc.Halton`` uses, computed here in a few
    vectorised passes (scipy.stats alone takes a second to import) and cached, since
    the refinement and the ex-post check ask for the same points again.
    """
    rng = np.random.default_rng(seed)
    index = np.arange(1, int(n) + 1)
    points = np.empty((int(n), int(d)))
    for axis, base in enumerate(_primes(int(d))):
        rest, scale, value = index.copy(), 1.0 / base, np.zeros(int(n))
        for _ in range(int(np.ceil(np.log(n + 1) / np.log(base))) + 1):
            value += rng.permutation(base)[rest % base] * scale
            rest //= base
            scale /= base
        points[:, axis] = value
    points.flags.writeable = False
    return points


def _primes(count: int) -> list[int]:
    found = []
    candidate = 2
    while len(found) < count:
        if all(candidate % p for p in found if p * p <= candidate):
            found.append(candidate)
        candidate += 1
    return found


def workspace_box(points: ArrayLike, margin: float = 0.4, include: ArrayLike | None = None) -> Box:
    """The workspace Omega: the bounding box of ``points`` enlarged by ``margin``.

    Tab. 4.2: "the workspace is 40% bigger than the area covered by the training
    data"; read here as each side of the bounding box being ``1 + margin`` times as long
    (``margin / 2`` of the side added at either end).

    Parameters
    ----------
    points : array-like, shape (n, d)
    margin : float, default 0.4
    include : array-like, shape (d,), optional
        A point the box must contain (the target).
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or len(points) == 0 or not np.all(np.isfinite(points)):
        raise MplearnValueError(f"points must be a finite (n, d) array, got shape {points.shape}")
    if not np.isfinite(margin) or margin < 0:
        raise MplearnValueError(f"margin must be a number >= 0, got {margin}")
    if include is not None:
        points = np.vstack([points, np.asarray(include, dtype=float)[None, :]])
    low, high = points.min(axis=0), points.max(axis=0)
    span = high - low
    span = np.where(span > 0, span, max(float(span.max()), 1.0))
    return Box(low - 0.5 * margin * span, high + 0.5 * margin * span)


#: Positions lie flat when their spread in some direction is below this share of their
#: largest spread (:func:`lies_flat`).
FLAT_SPREAD = 1e-6


def relative_spread(points: ArrayLike) -> float:
    """The smallest over the largest singular value of the centred ``points``: 0 when they
    lie in a proper affine subspace (a line in 2-D, a plane in 3-D; always for fewer than
    ``d + 1`` points), 1 when they spread alike in every direction.

    Parameters
    ----------
    points : array-like, shape (n, d)

    Returns
    -------
    float
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or len(points) == 0:
        raise MplearnValueError(f"points must be an (n, d) array, got shape {points.shape}")
    values = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    if len(values) < points.shape[1] or not values[0] > 0:
        return 0.0
    return float(values[-1] / values[0])


def lies_flat(points: ArrayLike) -> bool:
    """Whether ``points`` lie in a proper affine subspace: a straight stroke in 2-D, a
    planar motion in 3-D.

    True when their :func:`relative_spread` is at most ``FLAT_SPREAD`` (1e-6). Off such
    a subspace no sample constrains a field learned from the points (see NiVF's
    ``epsilon``). Data that are not exactly flat are far above the bound: the LASA shapes
    at least 0.16 (Line), a single LASA demonstration 0.009, a straight stroke with 0.1 %
    noise 0.0025 (docs/results/flat_demos.md).

    Parameters
    ----------
    points : array-like, shape (n, d)

    Returns
    -------
    bool
    """
    return relative_spread(points) <= FLAT_SPREAD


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


_WARM = frozenset({"cvxopt", "kvxopt", "osqp", "proxqp", "qpalm", "scs"})


@dataclass(frozen=True, eq=False)
class ConstraintType:
    """One type of sampled constraint of Alg. 3.1 / 3.2.

    Attributes
    ----------
    name : str
    draw : callable, (rng, n) -> candidates
        Draws ``N_C`` candidates (any object ``score`` and ``rows`` understand); types
        sharing one ``draw`` function share one candidate set per round (Alg. 3.2).
    score : callable, (W, candidates) -> ndarray (n,)
        The constrained quantity (e.g. ``dL/dt``); the condition is ``score < 0``
        (or ``<= 0`` when ``strict`` is False); the most violating candidate is the
        argmax.
    rows : callable, (candidates, index) -> (G, h)
        The QP rows ``G vec(W) <= h`` for the candidate ``index``.
    strict : bool
    """

    name: str
    draw: Callable
    score: Callable
    rows: Callable
    strict: bool = True


@dataclass
class SamplingResult:
    """Outcome of :func:`sample_constraints`.

    Attributes
    ----------
    W : ndarray, shape (n_hidden, n_outputs)
    counts : dict of str to int
        Constraint points added per type (``#U_1``, ``#U_2``).
    points : dict of str to ndarray
        The points added per type, shape (count, d).
    fulfilled : dict of str to float
        Share of the last round's candidates fulfilling each condition.
    rounds : int
    converged : bool
        All types reached ``p`` in one round.
    message : str
    """

    W: np.ndarray
    counts: dict = field(default_factory=dict)
    points: dict = field(default_factory=dict)
    fulfilled: dict = field(default_factory=dict)
    rounds: int = 0
    converged: bool = False
    message: str = ""


def sample_constraints(readout: WhitenedReadout, types: Sequence[ConstraintType], *, n_candidates: int = 5000,
                       p: float = 1.0, max_rounds: int = 1000, random_state: Seed = None,
                       point_of: Callable | None = None, batch: int = 1) -> SamplingResult:
    """Adaptive constraint sampling, Alg. 3.1 (and Alg. 3.2 with its constraint types).

    Round ``k``: solve the QP with the pools ``U_i^k`` (round 0: no constraints, ridge
    regression, Eq. 3.5); draw ``N_C`` candidates per type; for each type whose share of
    fulfilling candidates ``v_i / N_C`` is below ``p``, add the most violating
    candidate to its pool; stop when no type needed a new point. With ``batch`` above 1 a
    round adds several well-spread violators per type (fewer rounds, and every
    round's re-solve costs about the same); the test and the stopping rule stay
    Alg. 3.1's.

    Parameters
    ----------
    readout : WhitenedReadout
        The QP, with its equalities already set; grown in place.
    types : sequence of ConstraintType
    n_candidates : int, default 5000
        ``N_C`` (Tab. 4.2: 5000).
    p : float, default 1.0
        Required share of fulfilling candidates, in (0, 1].
    max_rounds : int, default 1000
    random_state : int, Generator or None
    point_of : callable, (candidates, index) -> ndarray (d,), optional
        Extracts the position of a candidate for :attr:`SamplingResult.points` (and,
        with an index array, the positions that keep a batch apart).
    batch : int, default 1
        Beyond the thesis: up to ``batch`` violating candidates per type and round, the
        most violating first, each at least :data:`SPREAD` of the candidates' diagonal
        from those chosen before (with ``point_of``; else the ``batch`` worst). 1 is
        Alg. 3.1's argmax.

    Returns
    -------
    SamplingResult
        ``converged`` is False when ``max_rounds`` ran out or the QP became infeasible;
        ``W`` is then the last feasible solution.
    """
    _check_sampling(n_candidates, p, max_rounds, batch)
    rng = np.random.default_rng(random_state)
    types = list(types)
    batch = int(batch)
    result = SamplingResult(W=readout.solve(), counts={t.name: 0 for t in types},
                            points={t.name: [] for t in types})
    for round_index in range(int(max_rounds) + 1):
        added = 0
        drawn = {}  # types with the same draw function share one candidate set per round
        for kind in types:
            key = id(kind.draw)
            if key not in drawn:
                drawn[key] = kind.draw(rng, int(n_candidates))
            candidates = drawn[key]
            score = np.asarray(kind.score(result.W, candidates), dtype=float)
            ok = score < 0 if kind.strict else score <= 0
            result.fulfilled[kind.name] = float(np.mean(ok))
            if result.fulfilled[kind.name] < p and round_index < max_rounds:
                chosen = _most_violating(score, ~ok, candidates, point_of, batch)
                rows = [kind.rows(candidates, i) for i in chosen]
                readout.add_inequalities(np.vstack([G for G, _ in rows]),
                                         np.concatenate([np.ravel(h) for _, h in rows]))
                result.counts[kind.name] += len(chosen)
                if point_of is not None:
                    result.points[kind.name].extend(np.asarray(point_of(candidates, i)) for i in chosen)
                added += len(chosen)
        result.rounds = round_index
        if added == 0:
            result.converged = all(share >= p for share in result.fulfilled.values())
            result.message = "converged" if result.converged else f"max_rounds={max_rounds} reached"
            break
        try:
            result.W = readout.solve()
        except QPSolverError as error:
            result.message = f"QP infeasible after {round_index + 1} rounds: {error}"
            break
    for name, points in result.points.items():
        result.points[name] = (np.array(points, dtype=float).reshape(len(points), -1) if points
                               else np.empty((0, 0)))
    return result


def _check_sampling(n_candidates, p, max_rounds, batch) -> None:
    """The settings of :func:`sample_constraints`, or a MplearnValueError naming the bad one."""
    if int(n_candidates) != n_candidates or n_candidates < 1:
        raise MplearnValueError(f"n_candidates (N_C) must be a positive integer, got {n_candidates}")
    if not 0 < p <= 1:
        raise MplearnValueError(f"p must lie in (0, 1], got {p}")
    if int(max_rounds) != max_rounds or max_rounds < 0:
        raise MplearnValueError(f"max_rounds must be an integer >= 0, got {max_rounds}")
    if isinstance(batch, bool) or int(batch) != batch or batch < 1:
        raise MplearnValueError(f"batch must be a positive integer, got {batch!r}")


#: Chosen violators of one round lie at least this far apart, in units of the diagonal of the
#: bounding box of that round's candidates (a tenth of it).
SPREAD = 0.1


def _most_violating(score, violated, candidates, point_of, batch: int) -> list[int]:
    """Indices of up to ``batch`` violating candidates, the most violating first.

    ``batch = 1`` is Alg. 3.1's argmax. Beyond, greedily the most violating candidate
    not closer than :data:`SPREAD` (of the candidates' bounding-box diagonal) to one
    already chosen: neighbours of a chosen point are mostly fixed by its constraint, so
    one round spends its rows on separate regions. Without ``point_of`` the ``batch``
    most violating candidates.
    """
    order = np.flatnonzero(violated)
    order = order[np.argsort(-score[order], kind="stable")]
    if batch == 1 or len(order) <= 1 or point_of is None:
        return [int(i) for i in order[:batch]]
    points = np.asarray(point_of(candidates, order), dtype=float).reshape(len(order), -1)
    span = np.ptp(np.asarray(point_of(candidates, np.arange(len(score))), dtype=float), axis=0)
    points = points / np.where(span > 0, span, 1.0)
    radius = SPREAD * np.sqrt(points.shape[1])
    free = np.ones(len(order), dtype=bool)
    chosen = []
    while len(chosen) < batch and free.any():
        k = int(np.argmax(free))  # the most violating candidate still free
        chosen.append(int(order[k]))
        free &= np.sum((points - points[k]) ** 2, axis=1) >= radius ** 2
    return chosen

