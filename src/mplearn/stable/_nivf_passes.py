"""One draw of an NiVF fit: the candidate, the hidden layer and the constrained read-out.

Alg. 3.1 (:func:`~mplearn.stable._sampling.sample_constraints`) places the Lyapunov constraints
(Eq. 3.8-3.11) and the workspace constraints (Eq. 3.12) of :func:`constraint_types`; then
the passes beyond the thesis close the gaps it leaves: the worst violators of a regular
grid (:func:`refine_scan`, :func:`refine`) and the ends of random roll-outs that miss the
target (:func:`repair`) join the constraints, and Alg. 3.1 runs again (at most
``_PASSES`` passes; the last is Alg. 3.1 alone). Each function reads the hyperparameters
of the :class:`~mplearn.stable.NiVF` it is given and :func:`fit_draw` sets its fitted
attributes; the estimator (:mod:`mplearn.stable._nivf`) chooses among draws and checks them.
"""

from __future__ import annotations

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn.elm import draw_hidden_layer
from mplearn.elm._qp import QPSolverError, output_constraint_rows
from mplearn.stable._candidates import ELMCandidate, flat_up_to_3d, lyapunov_learner
from mplearn.stable._elm_field import ELMControl
from mplearn.stable._lyapunov import violation
from mplearn.stable._measures import simulation_settings
from mplearn.stable._readout import WhitenedReadout
from mplearn.stable._sampling import ConstraintType, sample_constraints
from mplearn.stable._verify import convergence_share
from mplearn.stable._workspace import Box, workspace_box

__all__ = ["FLAT_EPSILON", "candidate", "constraint_types", "default_epsilon", "fit_draw", "refine", "refine_scan",
           "repair"]

_REFINE_GRID = {1: 1501, 2: 151, 3: 31}
_PASSES = 4

#: NiVF's default ``epsilon`` for demonstrations that lie flat in at most three dimensions
#: (:func:`~mplearn.stable.lies_flat`; see :class:`~mplearn.stable.NiVF`).
FLAT_EPSILON = 1e-4


def default_epsilon(n_dims: int, flat: bool = False) -> float:
    """NiVF's ridge regularisation ``epsilon`` for data of ``n_dims`` dimensions.

    1e-8 (Tab. 4.2) up to three dimensions, :data:`FLAT_EPSILON` there for demonstrations
    that lie flat (``flat``, :func:`~mplearn.stable._candidates.flat_up_to_3d`), 1e-5
    beyond (see :class:`NiVF`).
    """
    if n_dims > 3:
        return 1e-5
    return FLAT_EPSILON if flat else 1e-8


def candidate(model, X, V, box, rng):
    """Fit the draw's candidate learner (``candidate_learner_``); returns ``(L, info)``."""
    learner = model.candidate_learner_
    learner.fit(X, V, box, random_state=rng, bias_range=model.bias_range, slope=model.slope,
                n_candidates=model.n_candidates, p=model.p, max_rounds=model.max_rounds,
                constraints_per_round=model.constraints_per_round,
                solver=model.solver)
    return learner.candidate_, learner.info_

def fit_draw(model, demos, rng) -> None:
    """One initialisation: candidate, hidden layer and constrained read-out (no verification)."""
    model.candidate_learner_ = lyapunov_learner(model.lyapunov)     # the one resolution of `lyapunov` a draw makes
    d = demos[0].n_dims
    model.n_dims_ = d
    model.target_ = np.mean([demo.goal for demo in demos], axis=0)
    X = np.vstack([demo.x for demo in demos]) - model.target_
    V = np.vstack([demo.v for demo in demos])
    if model.workspace is None:
        box = workspace_box(X, model.workspace_margin, include=np.zeros(d))
    else:
        low, high = (np.asarray(b, dtype=float) for b in model.workspace)
        if low.shape != (d,) or high.shape != (d,):
            raise MplearnValueError(f"workspace must be (low, high) with {d} coordinates each")
        box = Box(low - model.target_, high - model.target_)
        if not box.contains(np.zeros((1, d)))[0]:
            raise MplearnValueError("workspace must contain the target (the mean demo end point)")
    model.box_ = box
    model.workspace_ = Box(box.low + model.target_, box.high + model.target_)
    speeds = np.linalg.norm(V, axis=1)
    model.speed_scale_ = float(np.median(speeds[speeds > 0])) if np.any(speeds > 0) else 1.0
    model.sim_dt_, model.sim_steps_ = simulation_settings(demos)

    model.lyapunov_, model.lyapunov_info_ = candidate(model, X, V, box, rng)
    # a learner reports M (Eq. 3.17) of the candidate it returns, computed by `violation`
    # on these samples; a fixed candidate or L_q reports nothing
    learned = model.lyapunov_info_.get("violation")
    model.violation_ = violation(model.lyapunov_, X, V) if learned is None else float(learned)

    scaling = model.input_scaling
    if scaling is None:
        scaling = 2.0 if isinstance(model.candidate_learner_, ELMCandidate) else 1.0
    model.layer_ = draw_hidden_layer(d, model.n_hidden, input_scaling=scaling,
                                    slope=model.slope, bias_range=model.bias_range,
                                    input_low=box.low, input_high=box.high, random_state=rng)
    model.epsilon_ = default_epsilon(d, flat_up_to_3d(X)) if model.epsilon is None else float(model.epsilon)
    readout = WhitenedReadout(model.layer_.states(X), V / model.speed_scale_, model.epsilon_,
                              solver=model.solver)
    if model.fixed_point:
        h0 = model.layer_.states(np.zeros((1, d)))
        readout.set_equalities(output_constraint_rows(np.repeat(h0, d, axis=0), np.eye(d)),
                               np.zeros(d))
    types = constraint_types(model)
    counts = {t.name: 0 for t in types}
    points = {t.name: [] for t in types}
    rounds, refined, scan = 0, 0, None
    for pass_index in range(_PASSES):
        # Alg. 3.1; then close gaps on a grid and at stuck rollouts, and sample again,
        # since every re-solve may open new gaps elsewhere.
        try:
            result = sample_constraints(readout, types, n_candidates=model.n_candidates, p=model.p,
                                        max_rounds=model.max_rounds, random_state=rng,
                                        point_of=lambda c, i: c[0][i],
                                        batch=model.constraints_per_round)
        except QPSolverError:
            if pass_index == 0:
                raise
            # a refinement made the QP infeasible (LASA Line, seed 1): keep the last pass
            break
        rounds += result.rounds
        for name in counts:
            points[name].append(result.points[name].reshape(-1, d))
        added = 0
        if result.converged and model.refine_rounds and pass_index < _PASSES - 1:
            scan = refine_scan(model) if scan is None else scan
            added = refine(model, readout, result, scan)
            added += repair(model, readout, result)
        for name in counts:
            counts[name] += result.counts.get(name, 0)
        refined += added
        if added == 0 or not result.converged:
            break  # the last pass is Alg. 3.1 alone, so `converged` is its criterion
    model.coef_ = result.W * model.speed_scale_
    model.constraint_points_ = {name: np.vstack(pts) + model.target_ for name, pts in points.items()}
    model.n_constraints_ = {"lyapunov": counts.get("lyapunov", 0), "border": counts.get("border", 0)}
    if model.lyapunov_info_.get("n_positive") is not None:
        model.n_constraints_.update(candidate_positive=model.lyapunov_info_["n_positive"],
                                   candidate_decrease=model.lyapunov_info_["n_decrease"])
    model.sampling_ = {"rounds": rounds, "passes": pass_index + 1, "converged": result.converged,
                      "message": result.message, "fulfilled": result.fulfilled,
                      "grid_refinements": refined}

def constraint_types(model):
    layer, box, candidate = model.layer_, model.box_, model.lyapunov_
    ramp = 0.05 * 0.5 * float(np.linalg.norm(box.span))
    margin = float(model.lyapunov_margin)
    region = model.constraint_region
    target = model.target_

    def draw_interior(rng, n):
        if region is None:
            u = box.sample_interior(rng, n)
        else:
            kept, total = [], 0
            for _ in range(100):
                batch = box.sample_interior(rng, n)
                batch = batch[np.asarray(region(batch + target), dtype=bool)]
                kept.append(batch)
                total += len(batch)
                if total >= n:
                    break
            u = np.vstack(kept)[:n]
            if len(u) == 0:
                raise MplearnValueError("constraint_region holds no point of the workspace")
        return u, layer.states(u), candidate.gradient(u)

    def lyapunov_score(W, c):
        u, h, grad = c
        return np.sum(grad * (h @ W), axis=1)

    def lyapunov_rows(c, i):
        u, h, grad = c
        bound = margin * np.linalg.norm(grad[i]) * min(np.linalg.norm(u[i]) / ramp, 1.0)
        return output_constraint_rows(h[i:i + 1], grad[i:i + 1]), [-bound]

    types = [ConstraintType("lyapunov", draw_interior, lyapunov_score, lyapunov_rows)]
    if model.border:
        border_margin = float(model.border_margin)

        def draw_border(rng, n):
            u, normals = box.sample_border(rng, n)
            return u, layer.states(u), normals

        def border_rows(c, i):
            u, h, normals = c
            return output_constraint_rows(h[i:i + 1], normals[i:i + 1]), [-border_margin]

        types.append(ConstraintType("border", draw_border, lyapunov_score, border_rows,
                                    strict=False))
    return types

def refine_scan(model) -> tuple:
    """The refinement's scan points and what :func:`refine` reads there, per draw.

    Returns ``(grid, H, G), (border, Hb, normals)``: the interior grid (``REFINE_GRID``
    points per dimension, deliberately not the verification grid; inputs relative
    to the target) with its hidden states and candidate gradients, and the border
    grid with its hidden states and outward normals. Neither the hidden layer nor
    the candidate changes between passes, so one scan serves all of them.
    """
    d, box = model.n_dims_, model.box_
    n_grid = _REFINE_GRID.get(d, 9)
    grid = box.grid(n_grid)
    grid = grid[np.linalg.norm(grid, axis=1) > 1e-9]
    if model.constraint_region is not None:
        grid = grid[np.asarray(model.constraint_region(grid + model.target_), dtype=bool)]
    border, normals = box.border_grid(n_grid)
    return ((grid, model.layer_.states(grid), model.lyapunov_.gradient(grid)),
            (border, model.layer_.states(border), normals))

def refine(model, readout, result, scan) -> int:
    """Close the gaps that sampling left on a regular grid (after Alg. 3.1).

    The interior points of ``scan`` (:func:`refine_scan`) are checked for
    ``dL/dt >= 0`` and its border points for ``n^T v > 0``; the ``refine_batch``
    worst points of each kind join the constraints and the QP is re-solved, for at
    most ``refine_rounds`` rounds. Returns the number of points added (also counted
    in ``n_constraints_``).
    """
    (grid, H, G), (border, Hb, normals) = scan
    rows = [t.rows for t in constraint_types(model)]
    added = 0
    for _ in range(int(model.refine_rounds)):
        new = 0
        score = np.sum(G * (H @ result.W), axis=1)
        for i in np.argsort(score)[::-1][:model.refine_batch]:
            if score[i] < 0:
                break
            readout.add_inequalities(*rows[0]((grid, H, G), i))
            result.counts["lyapunov"] += 1
            new += 1
        if model.border:
            flux = np.sum(normals * (Hb @ result.W), axis=1)
            for i in np.argsort(flux)[::-1][:model.refine_batch]:
                if flux[i] <= 0:
                    break
                readout.add_inequalities(*rows[1]((border, Hb, normals), i))
                result.counts["border"] += 1
                new += 1
        if new == 0:
            break
        try:
            result.W = readout.solve()
        except QPSolverError:
            break
        added += new
    return added

def repair(model, readout, result) -> int:
    """Counterexample-guided repair: constrain where random rollouts get stuck.

    A spurious attractor or cycle can hide between sampled and grid points (``v = 0``
    where ``grad L != 0``, so ``dL/dt = 0``). Rollouts from ``n_starts`` random
    starts (seeds 1, 2, ...; the final check uses seed 0) that end farther than
    ``radius`` from the target give their end points as new Lyapunov constraints;
    at most ``refine_rounds`` rounds. Returns the number of points added.
    """
    rows = constraint_types(model)[0].rows
    scale = model.speed_scale_
    added = 0
    for attempt in range(int(model.refine_rounds)):
        field = ELMControl(model.layer_, result.W * scale, model.box_, model.target_)
        share, distances, ends = convergence_share(
            field, model.workspace_, model.target_, dt=model.sim_dt_, n_steps=model.sim_steps_,
            n_starts=model.n_starts, radius=model.radius, random_state=attempt + 1,
            return_ends=True)
        stuck = (distances >= model.radius) & np.isfinite(distances)
        if not stuck.any():
            break
        u = model.box_.project(ends[stuck] - model.target_)
        _, unique = np.unique(np.round(u / (1e-3 * model.box_.span), 0), axis=0, return_index=True)
        u = u[np.sort(unique)][:model.refine_batch]
        candidates = (u, model.layer_.states(u), model.lyapunov_.gradient(u))
        for i in range(len(u)):
            readout.add_inequalities(*rows(candidates, i))
            result.counts["lyapunov"] += 1
        try:
            result.W = readout.solve()
        except QPSolverError:
            break
        added += len(u)
    return added
