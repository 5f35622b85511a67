"""Ex-post checks of a learned field (Sec. 3.3.3): where does ``dL/dt >= 0`` remain?

Sampled constraints hold at their points only. :func:`verify_field` therefore scans a
fine regular grid of Omega for points with ``grad L(x)^T v(x) >= 0`` (Eq. 3.8) and the
border grid for ``n(x)^T v(x) > 0`` (Eq. 3.12), and integrates random starts under
the run-time control of Alg. 4.3 to measure the share that converges (Sec. 3.5:
``S / N_s``, end point within 1 mm). This is a numerical check on a grid, not the
Taylor-bound proof of Neumann et al. 2013.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mplearn._blocks import for_each_block
from mplearn._typing import ArrayLike, Seed, VectorField
from mplearn.stable._workspace import Box

if TYPE_CHECKING:
    from mplearn.stable._nivf import NiVF

__all__ = ["convergence_share", "verify_field"]

_GRID = {1: 2001, 2: 201, 3: 41}


def convergence_share(control: VectorField, box: Box, target: ArrayLike, *, dt: float, n_steps: int,
                      n_starts: int = 100, radius: float = 1.0, random_state: Seed = 0,
                      check_every: int = 20, return_ends: bool = False) -> tuple:
    """Share of ``n_starts`` uniform starts in Omega ending within ``radius`` of the target.

    Euler steps (Eq. 3.3) of the controlled field, without the stop rule, for at most
    ``n_steps`` steps. Every ``check_every`` steps a run that lies within
    ``radius / 100`` of the target (it has converged to the fixed point) or has blown
    up is set aside, and the others go on: the batch shrinks as runs arrive, and the
    integration ends when none is left.

    Parameters
    ----------
    control : callable, (n, d) -> (n, d)
        Velocity at absolute positions (e.g. ``NiVF.control``).
    box : Box
        Omega in absolute coordinates.
    target : array-like, shape (d,)
    check_every : int, default 20
        Steps between the checks that set arrived runs aside.

    Returns
    -------
    share : float
    distances : ndarray, shape (n_starts,)
        Final distances to the target (inf for a run that blew up).
    ends : ndarray, shape (n_starts, d)
        Final positions, only with ``return_ends=True``.
    """
    rng = np.random.default_rng(random_state)
    ends = box.sample_interior(rng, n_starts)
    target = np.asarray(target, dtype=float)
    moving, index = ends.copy(), np.arange(len(ends))
    with np.errstate(over="ignore", invalid="ignore"):
        for step in range(int(n_steps)):
            moving = moving + dt * control(moving)
            if (step + 1) % check_every == 0:
                distance = np.linalg.norm(moving - target, axis=1)
                arrived = ~np.isfinite(distance) | (distance < radius / 100)
                ends[index[arrived]] = moving[arrived]
                moving, index = moving[~arrived], index[~arrived]
                if len(index) == 0:
                    break
        ends[index] = moving
        distances = np.linalg.norm(ends - target, axis=1)
    distances = np.where(np.isfinite(distances), distances, np.inf)
    if return_ends:
        return float(np.mean(distances < radius)), distances, ends
    return float(np.mean(distances < radius)), distances


def _value_and_gradient(candidate, x) -> tuple[np.ndarray, np.ndarray]:
    """The candidate's value and gradient at ``x``, from one evaluation where it offers
    ``value_and_gradient`` (L_ELM: its hidden states once); any other candidate is asked twice."""
    both = getattr(candidate, "value_and_gradient", None)
    return both(x) if both is not None else (candidate.value(x), candidate.gradient(x))


def verify_field(model: NiVF, *, n_grid: int | None = None, n_starts: int = 100, radius: float = 1.0,
                 random_state: Seed = 0) -> dict:
    """Grid scan of ``dL/dt`` and ``n^T v`` and the convergence share of a fitted NiVF.

    Parameters
    ----------
    model : NiVF
        Fitted (``layer_``, ``coef_``, ``lyapunov_``, ``box_``, ``target_``).
    n_grid : int, optional
        Grid points per dimension; default 201 (2-D), 41 (3-D).
    n_starts : int, default 100
        ``N_s`` random starts.
    radius : float, default 1
        Convergence radius (LASA: 1 mm).

    Returns
    -------
    dict
        ``grid_points``, ``lyapunov_violations`` (grid points with ``dL/dt >= 0``),
        ``lyapunov_violation_share``, ``violation_max_distance`` (largest distance of
        such a point from the target, 0 if none), ``border_points``,
        ``border_violations``, ``candidate_violations`` (grid points where the
        candidate itself fails ``L > 0`` or ``x^T grad L > 0``), ``convergence_share``,
        ``max_end_distance``, ``n_starts``, ``radius``.
    """
    d = model.n_dims_
    n_grid = _GRID.get(d, 11) if n_grid is None else int(n_grid)
    box = model.box_
    grid = box.grid(n_grid)
    grid = grid[np.linalg.norm(grid, axis=1) > 1e-12]
    report = {"grid_points": int(len(grid))}
    lyap = np.empty(len(grid))
    cand = np.zeros(len(grid), dtype=bool)

    def scan(rows):  # block by block, in the cache
        part = grid[rows]
        value, gradient = _value_and_gradient(model.lyapunov_, part)
        lyap[rows] = np.sum(gradient * model.predict_relative(part), axis=1)
        cand[rows] = (value <= 0) | (np.sum(part * gradient, axis=1) <= 0)

    for_each_block(len(grid), scan)
    bad = lyap >= 0
    report["lyapunov_violations"] = int(bad.sum())
    report["lyapunov_violation_share"] = float(bad.mean())
    report["violation_max_distance"] = float(np.linalg.norm(grid[bad], axis=1).max()) if bad.any() else 0.0
    report["candidate_violations"] = int(cand.sum())
    border, normals = box.border_grid(n_grid)
    flux = np.sum(normals * model.predict_relative(border), axis=1)
    report["border_points"] = int(len(border))
    report["border_violations"] = int(np.sum(flux > 1e-9 * model.speed_scale_))
    share, distances = convergence_share(model._control, model.workspace_, model.target_,
                                         dt=model.sim_dt_, n_steps=model.sim_steps_,
                                         n_starts=n_starts, radius=radius, random_state=random_state)
    report.update(convergence_share=share, max_end_distance=float(distances.max()),
                  n_starts=int(n_starts), radius=float(radius))
    return report
