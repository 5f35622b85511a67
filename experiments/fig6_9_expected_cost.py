"""Expected-cost refinement (extension of Ch. 6) beside the text's loop: Fig. 6.6-6.8 on it.

Single via-point task of Sec. 6.3.2 (A = (-1, 0), B = (0.6510, -0.4276), C = (0, 0), B at
t = 50 of 100 steps): the loop of :class:`mplearn.coarticulation.ExpectedCostRefinement`
(M = 10 candidate read-outs x L = 10 noisy roll-outs per epoch, cost = mean squared
error at B and at C, nothing about smoothness) against the text's loop, ELM and GBF,
the four noise levels of Fig. 6.6, 1000 epochs, five seeds. Then:

* the exact optimum of the expected cost for small noise (B and C at rest as hard
  constraints, the noise variance minimised), which bounds what any optimiser of that
  cost reaches, for the two noise models and, as a yardstick, for a jerk penalty;
* the grid of Fig. 6.7 (100 via points, 100 epochs) for the ELM;
* the three via points of Fig. 6.8.

Writes ``docs/results/fig6_9_expected_cost.{md,png}``. ``MPLEARN_QUICK=1``: 100 epochs,
two seeds, a 4 x 4 grid. At most two worker processes.
"""

from __future__ import annotations

import os
import time
from multiprocessing import Pool

import numpy as np
from threadpoolctl import threadpool_limits

from _fig6 import NOISE_LEVELS, TASK, quick, write
from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement, integrate_forcing, r2_score
from mplearn.data._synthetic import minimum_jerk_via_points

EPOCHS = 100 if quick() else 1000
SEEDS = range(2 if quick() else 5)
CHECKPOINTS = tuple(e for e in (0, 10, 100, 1000) if e <= EPOCHS)
N_GRID, GRID_SEEDS, GRID_EPOCHS = (4, range(1), 100) if quick() else (10, range(3), 100)
#: Command-noise levels of the expected-cost loop: the default 0.3, above and below it (the
#: thesis's state-noise levels, 0.05 and below, barely perturb a command).
EXPECTED_NOISE = (0.5, 0.3, 0.1, 0.05, 0.01)
DIAMOND = np.array([[0.0, 0.0], [0.5, 0.6], [1.0, 0.0], [0.5, -0.6], [0.0, 0.0]])
LENGTH = float(np.sum(np.linalg.norm(np.diff(TASK, axis=0), axis=1)))  # stroke length A -> B -> C


def run(job):
    loop, encoding, sigma, seed, points, epochs, model_kw = job
    with threadpool_limits(1, user_api="blas"):
        cls = Coarticulation if loop == "text" else ExpectedCostRefinement
        model = cls(encoding, noise=sigma, n_epochs=epochs, random_state=seed, **model_kw).fit(points)
    x = model.trajectory()
    length = np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1))
    via = float(np.mean([np.linalg.norm(x - p, axis=1).min() for p in points[1:-1]]) / length)
    r2 = np.array([h["r2_min_jerk"] for h in model.history_])
    return {"r2": r2, "via": via, "goal": model.history_[-1]["target_distance"] / length,
            "timing": model.history_[-1]["via_timing"], "seconds": model.seconds_, "x": x,
            "baseline": model.baseline_, "initial": model.initial_}


def optimum(encoding, seed, penalty):
    """R^2 of the path minimising a quadratic penalty with B, C and rest at C as hard constraints."""
    model = Coarticulation(encoding, n_epochs=1, random_state=seed).fit(TASK)
    H, n = model._H, model.n_steps
    impulses = np.zeros((n, n + 1, 1))
    impulses[np.arange(n), np.arange(n), 0] = 1.0                  # column n: no forcing
    U, V = integrate_forcing(np.concatenate([impulses, impulses], axis=2), TASK[0], TASK[-1])
    free_u, free_v = U[:, n], V[:, n]
    G, Gv = U[:, :n, 0] - free_u[:, None, 0], V[:, :n, 0] - free_v[:, None, 0]   # (t, tau)
    M, Mv = G @ H, Gv @ H
    dt = model.t_[1]
    if penalty == "command":                                       # variance of f (1 + sigma xi)
        L, offset = H, np.zeros((n, 2))
    elif penalty == "states":                                      # variance of (h + epsilon) W
        L, offset = np.diag(model.features_.states(np.linspace(1, 0, n)).std(axis=0)), np.zeros((H.shape[1], 2))
    else:                                                          # jerk: the yardstick's own criterion
        jerk = lambda y: np.gradient(np.gradient(np.gradient(y, dt, axis=0, edge_order=2), dt, axis=0,  # noqa: E731
                                                 edge_order=2), dt, axis=0, edge_order=2)
        L, offset = jerk(M), jerk(free_u)
    middle = int(round(0.5 * (n - 1)))
    W = np.zeros((H.shape[1], 2))
    for d in range(2):
        A = np.vstack([M[[middle, n - 1]], Mv[[n - 1]]])
        b = np.array([TASK[1, d] - free_u[middle, d], TASK[2, d] - free_u[n - 1, d], -free_v[n - 1, d]])
        Q, q = L.T @ L, L.T @ offset[:, d]
        scale = np.trace(Q)
        kkt = np.block([[Q / scale + 1e-13 * np.eye(len(Q)), A.T], [A, np.zeros((3, 3))]])
        W[:, d] = np.linalg.lstsq(kkt, np.concatenate([-q / scale, b]), rcond=1e-14)[0][:len(Q)]
    return r2_score(free_u + M @ W, model.baseline_)


def main():
    clock = time.perf_counter()
    single = [("expected", enc, sigma, seed, TASK, EPOCHS, {}) for enc in ("elm", "gbf")
              for sigma in EXPECTED_NOISE for seed in SEEDS]
    single += [("text", enc, sigma, seed, TASK, EPOCHS, {}) for enc in ("elm", "gbf")
               for sigma in NOISE_LEVELS for seed in SEEDS]
    single += [("expected", enc, 0.005, seed, TASK, EPOCHS, {"noise_model": "states"})
               for enc in ("elm", "gbf") for seed in SEEDS[:2]]
    xs, ys = np.linspace(-1.5, 0.5, N_GRID), np.linspace(-0.95, 0.95, N_GRID)
    vias = np.array([(x, y) for y in ys for x in xs])
    grid = [("expected", "elm", 0.3, seed, np.array([TASK[0], via, TASK[2]]), GRID_EPOCHS, {})
            for via in vias for seed in GRID_SEEDS]
    diamond = [("expected", "elm", sigma, 0, DIAMOND, EPOCHS, {}) for sigma in (0.5, 0.3, 0.1)]
    diamond += [("text", "elm", sigma, 0, DIAMOND, EPOCHS, {}) for sigma in (0.01, 0.001, 0.0001)]
    jobs = single + grid + diamond
    workers = 1 if os.environ.get("MPLEARN_WORKERS") == "1" else 2
    with Pool(workers) as pool:
        results = pool.map(run, jobs, chunksize=4)
    seconds = time.perf_counter() - clock
    out = dict(zip(range(len(jobs)), results))
    by = {}
    for i, job in enumerate(single):
        key = (job[0], job[1], job[2], job[6].get("noise_model", "command" if job[0] == "expected" else "states"))
        by.setdefault(key, []).append(out[i])

    lines = ["# Expected-cost refinement: co-articulation from noisy roll-outs (extension of Ch. 6)", "",
             "Made by `experiments/fig6_9_expected_cost.py` (shared 2-core machine, two workers, "
             f"{seconds:.0f} s). Single via-point task",
             "of Sec. 6.3.2, Park DMP K = 7, R = 15, epsilon = 1e-10. Loop `expected`",
             "(`ExpectedCostRefinement`): 10 candidate read-outs x 10 noisy roll-outs per epoch, scored by",
             "their mean squared error at B (t = 0.5) and at C (and 0.1 s later, i.e. at rest);",
             "CMA-ES search, OS-ELM refit; noise on the command f (Harris & Wolpert) unless 'states' (Eq. 6.4).",
             f"Loop `text`: Fig. 6.2 as specified. {EPOCHS} epochs, seeds {list(SEEDS)}, mean +- std.",
             "B and C errors: closest distance of the noise-free primitive to B, distance of its end to C,",
             f"over the stroke length A -> B -> C ({LENGTH:.3f}).", "",
             "![learning curves and paths](fig6_9_expected_cost.png)", "",
             "| loop | noise on | encoding | sigma | " + " | ".join(f"R^2 @ {e}" for e in CHECKPOINTS)
             + " | B error | C error | via timing | s / 100 epochs |",
             "|---|---|---|---|" + "---|" * (len(CHECKPOINTS) + 4)]
    for (loop, enc, sigma, model_noise), runs in by.items():
        r2 = np.array([r["r2"] for r in runs])
        cell = lambda v: f"{np.mean(v):.4f} +- {np.std(v):.4f}"  # noqa: E731
        lines.append(f"| {loop} | {model_noise} | {enc.upper()} | {sigma} | "
                     + " | ".join(cell(r2[:, e]) for e in CHECKPOINTS)
                     + f" | {cell([r['via'] for r in runs])} | {cell([r['goal'] for r in runs])} | "
                     f"{np.mean([r['timing'][0] for r in runs]):.3f} | "
                     f"{100 * np.mean([r['seconds'] for r in runs]) / EPOCHS:.2f} |")
    lines += ["", "Thesis (Fig. 6.6): the ELM rises to R^2 = 0.98, the GBF diverges; Tab. 6.1: the ELM passes",
              "B at 0.45, the GBF at 0.35-0.43. Targets of issue 19: R^2 >= 0.98, B within 0.02, C within 0.01.",
              "", "## The best any optimiser of these costs can do", "",
              "Exact minimiser of the noise variance with B at t = 0.5 and C at rest as hard constraints",
              "(the small-noise limit of the expected cost), R^2 to minimum jerk, seeds 0-4 (the GBF has",
              "no random draw). 'jerk' minimises the jerk itself: what the noise would have to penalise.", "",
              "| encoding | command noise, f (1 + sigma xi) | state noise, Eq. (6.4) | jerk (yardstick only) |",
              "|---|---|---|---|"]
    for enc in ("elm", "gbf"):
        cells = [np.array([optimum(enc, seed, p) for seed in range(5)]) for p in ("command", "states", "jerk")]
        lines.append(f"| {enc.upper()} | " + " | ".join(f"{c.mean():.4f} +- {c.std():.4f}" for c in cells) + " |")
    offset = len(single)
    grid_r2 = np.array([out[offset + i]["r2"][-1] for i in range(len(grid))]).reshape(len(vias), len(GRID_SEEDS))
    mean = grid_r2.mean(axis=1)
    lines += ["", f"## Grid of Fig. 6.7: {len(vias)} via points, {GRID_EPOCHS} epochs, ELM, sigma = 0.3, "
              f"seeds {list(GRID_SEEDS)}", "",
              f"Via points with R^2 >= 0.96: {int(np.sum(mean >= 0.96))} of {len(vias)} (target >= 90; the "
              "thesis: all; the text's loop: 22, [fig6_7](fig6_7_via_point_grid.md)); min "
              f"{mean.min():.4f}, median {np.median(mean):.4f}, max {mean.max():.4f}.", "",
              "## Three via points (Fig. 6.8 setting), ELM, seed 0", "",
              "| loop | sigma | R^2 @ 0 | R^2 @ end | mean via error / length | end error / length |",
              "|---|---|---|---|---|---|"]
    offset += len(grid)
    for i, job in enumerate(diamond):
        r = out[offset + i]
        lines.append(f"| {job[0]} | {job[2]} | {r['r2'][0]:.4f} | {r['r2'][-1]:.4f} | {r['via']:.4f} | "
                     f"{r['goal']:.4f} |")
    write("fig6_9_expected_cost", lines + ["", *COMMENT], figure(by, mean, vias))


def figure(by, grid_mean, vias):
    from mplearn.plot import _pyplot
    plt = _pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(20, 4.6))
    for ax, enc in zip(axes[:2], ("elm", "gbf")):
        for loop, style, levels, model_noise in (("expected", "-", EXPECTED_NOISE, "command"),
                                                 ("text", ":", NOISE_LEVELS, "states")):
            for color, sigma in zip(("C0", "C1", "C2", "C3", "C4"), levels):
                r2 = np.mean([r["r2"] for r in by[loop, enc, sigma, model_noise]], axis=0)
                ax.semilogx(np.arange(len(r2)) + 1, r2, style, color=color, label=f"{loop}, sigma = {sigma}")
        ax.set_ylim(0.85, 1.0)
        ax.set_xlabel("epoch + 1")
        ax.set_ylabel("R^2 to minimum jerk (mean of seeds)")
        ax.set_title(f"{enc.upper()}: solid expected-cost loop, dotted text's loop", fontsize=9)
        ax.legend(fontsize=6)
    run = by["expected", "elm", 0.3, "command"][0]
    ax = axes[2]
    ax.plot(*run["baseline"].T, color="tab:red", label="minimum jerk (yardstick)")
    ax.plot(*run["initial"].T, ":", color="gray", label="initial strokes")
    ax.plot(*run["x"].T, color="tab:blue", label="expected loop, ELM, sigma = 0.3, seed 0")
    ax.plot(*by["text", "elm", 0.005, "states"][0]["x"].T, "--", color="tab:green",
            label="text's loop, ELM, sigma = 0.005, seed 0")
    ax.plot(*TASK.T, "ko", markersize=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x (task units)")
    ax.set_ylabel("y (task units)")
    ax.legend(fontsize=6)
    ax.set_title(f"paths after {EPOCHS} epochs", fontsize=9)
    ax = axes[3]
    points = ax.scatter(vias[:, 0], vias[:, 1], c=grid_mean, cmap="viridis", vmin=0.8, vmax=1.0, s=60)
    ax.plot(*TASK[[0, 2]].T, "rs")
    ax.set_aspect("equal")
    ax.set_xlabel("via point x")
    ax.set_ylabel("via point y")
    ax.set_title(f"grid: R^2 after {GRID_EPOCHS} epochs (expected loop, ELM)", fontsize=9)
    fig.colorbar(points, ax=ax, shrink=0.8)
    fig.tight_layout()
    return fig


COMMENT = ["(Discussion: see below.)"]

if __name__ == "__main__":
    main()
