"""The adaptive constraint sampling of Alg. 3.1 / Alg. 3.2 (Sec. 3.3.3).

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
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import Seed
from mplearn.elm._qp import QPSolverError
from mplearn.stable._readout import WhitenedReadout

__all__ = ["ConstraintType", "SamplingResult", "sample_constraints"]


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
