"""Shared helpers of the Ch. 6 experiments (``fig6_*.py``, ``tab6_1_*.py``).

``run_jobs`` maps a job function over jobs on at most two processes and keeps every
result in ``.cache/ch6/`` (gitignored), keyed by the job, the job function's code and
the constants it reads, and the code (without docstrings and comments) of
:mod:`mplearn.coarticulation` and of this module: a rerun after an edit of a page's
commentary costs nothing, a change of the loop starts afresh.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import pickle
import textwrap
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from _nivf_common import _code  # the code of a module without docstrings and comments
from _results import RESULTS, write  # noqa: F401  (used by the scripts)

#: The single via-point task of Sec. 6.3.2: A = (-1, 0), B = (0.6510, -0.4276), C = (0, 0).
TASK = np.array([[-1.0, 0.0], [0.6510, -0.4276], [0.0, 0.0]])

#: The four noise levels of Fig. 6.6 and Tab. 6.1.
NOISE_LEVELS = (0.05, 0.01, 0.005, 0.001)


def quick() -> bool:
    """``MPLEARN_QUICK=1`` shortens the experiments (for a smoke run)."""
    return os.environ.get("MPLEARN_QUICK", "") not in ("", "0")


ROOT = Path(__file__).resolve().parents[1]


def _code_digest(function) -> bytes:
    """Digest of the library's code, ``function``'s code and the constants it reads."""
    library = sorted((ROOT / "src" / "mplearn" / "coarticulation").glob("*.py")) + [Path(__file__)]
    parts = [_code(path.read_text()) for path in library]
    parts.append(_code(textwrap.dedent(inspect.getsource(function))))
    names = function.__code__.co_names
    constants = {name: function.__globals__[name] for name in names if name in function.__globals__
                 and isinstance(function.__globals__[name], (int, float, str, tuple, list, dict, range))}
    parts.append(repr(sorted(constants.items())).encode())
    return hashlib.sha1(b"\0".join(parts)).digest()


def _cached_call(task):
    function, job, path = task
    clock = time.process_time()
    result = function(job), time.process_time() - clock
    tmp = path.with_suffix(".tmp")
    tmp.write_bytes(pickle.dumps(result))
    tmp.replace(path)
    return result


def run_jobs(function, jobs, workers: int | None = None, chunksize: int = 2) -> tuple[list, float]:
    """``[function(job) for job in jobs]`` on at most two processes, each result cached.

    Parameters
    ----------
    function : callable
        A module-level function of one job (picklable).
    jobs : sequence
    workers : int, optional
        Default 2, or 1 with ``MPLEARN_WORKERS=1``.
    chunksize : int, default 2

    Returns
    -------
    results : list
        In the order of ``jobs``.
    seconds : float
        CPU seconds the jobs took when they were computed (cached ones included).
    """
    if workers is None:
        workers = 1 if os.environ.get("MPLEARN_WORKERS") == "1" else 2
    folder = ROOT / ".cache" / "ch6"
    folder.mkdir(parents=True, exist_ok=True)
    code = _code_digest(function)
    paths = [folder / f"{hashlib.sha1(code + repr(job).encode()).hexdigest()[:20]}.pkl" for job in jobs]
    results = [pickle.loads(path.read_bytes()) if path.exists() else None for path in paths]
    todo = [i for i, path in enumerate(paths) if not path.exists()]
    if todo:
        print(f"{len(todo)} of {len(jobs)} jobs to run on {workers} process(es)", flush=True)
        with Pool(workers) as pool:
            done = pool.map(_cached_call, [(function, jobs[i], paths[i]) for i in todo], chunksize=chunksize)
        for i, result in zip(todo, done):
            results[i] = result
    return [r[0] for r in results], float(sum(r[1] for r in results))


def speed(x: np.ndarray, duration: float = 1.0) -> np.ndarray:
    """Speed profile of paths (..., n_steps, n_dims) sampled uniformly over ``duration``."""
    dt = duration / (x.shape[-2] - 1)
    return np.linalg.norm(np.gradient(x, dt, axis=-2), axis=-1)




def cost_optimum(model, pinned: bool = True) -> np.ndarray:
    """Noise-free path of the exact minimiser of the expected-cost loop's cost (command noise).

    The loop's cost (:func:`mplearn.coarticulation.task_cost`: squared errors at the via
    points at their times, at the goal and ``settle`` s later) is quadratic in the
    read-out, and so is its expectation under the noise ``f^ = f (1 + sigma xi)``: the
    squared errors of the noise-free path plus the variance the noise adds there,
    ``sigma^2 sum_t G_i(t)^2 f(t)^2`` for each read sample ``i`` (propagated exactly by
    the DMP's linear response). Minimised over the loop's search space, the read-outs
    ``W0 + span(basis)``: the directions the ridge resolves with the onset command pinned
    (the loop's design, ``pinned=True``) or all of them. This bounds what any optimiser of
    the loop's cost reaches; the minimum-jerk model is not in it.

    Parameters
    ----------
    model : ExpectedCostRefinement
        Fitted (at least one epoch), with ``noise_model="command"``.
    pinned : bool, default True

    Returns
    -------
    ndarray, shape (n_steps, n_dims)
    """
    from mplearn.coarticulation._response import LinearRollout
    H, n, coef, sigma, points = model._H, model.n_steps, model.coef_, model.noise, model.points_
    via = [int(i) for i in np.rint(model.times_[1:-1] / model.duration * (n - 1))]
    picked = LinearRollout.of_dmp(points[0], points[-1], n, model.duration, model.stiffness,
                                  positions=via + [n - 1], velocities=[n - 1])
    settled = lambda a: np.vstack([a[:-1], a[-2] + model.settle * a[-1]])
    G, free = settled(picked.G), settled(picked.free)                    # rows: via points, C, C later
    targets = np.vstack([points[1:-1], points[-1], points[-1]])
    if pinned:
        basis = model._basis
    else:
        _, S, Vt = np.linalg.svd(H, full_matrices=False)
        keep = S ** 2 > model.epsilon
        basis = Vt[keep].T / S[keep]
    Hb, f0, W = H @ basis, H @ coef, coef.copy()
    A = G @ Hb
    weighted = sigma ** 2 * (Hb * np.sum(G ** 2, axis=0)[:, None]).T     # variance per unit command
    for d in range(points.shape[1]):
        b = targets[:, d] - free[:, d] - G @ f0[:, d]
        # least-norm step where the cost is flat (rcond): the smallest change of f
        W[:, d] += basis @ np.linalg.lstsq(A.T @ A + weighted @ Hb, A.T @ b - weighted @ f0[:, d],
                                           rcond=1e-12)[0]
    return model._linear()((H @ W)[:, None, :])[:, 0]
