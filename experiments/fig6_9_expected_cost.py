"""Expected-cost refinement (extension of Ch. 6) beside the text's loop: Fig. 6.6-6.8 on it.

Single via-point task of Sec. 6.3.2 (A = (-1, 0), B = (0.6510, -0.4276), C = (0, 0), B at
t = 50 of 100 steps): the loop of :class:`mplearn.coarticulation.ExpectedCostRefinement`
(M = 20 candidate read-outs x L = 10 noisy roll-outs per epoch, cost = mean squared
error at B and at C, at rest, nothing about smoothness) against the text's loop, ELM and
GBF, three command-noise levels, 1000 epochs, five seeds; the ELM also with the earlier
settle = 0.1 s and without noise (two seeds). Then:

* the exact optimum of the loop's expected cost under command noise in its search
  space, which bounds what any optimiser of that cost reaches, with the onset command
  pinned (the loop's design) or free;
* the three via points of Fig. 6.8.

The grid of Fig. 6.7 on both loops: ``fig6_7_via_point_grid.py``. Writes
``docs/results/fig6_9_expected_cost.{md,png}``. ``MPLEARN_QUICK=1``: 100 epochs, two
seeds. At most two worker processes.
"""

from __future__ import annotations

import os

import numpy as np
from threadpoolctl import threadpool_limits

from _fig6 import TASK, cost_optimum, quick, run_jobs, speed, write
from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement
from mplearn.coarticulation._search import SETTLE
from mplearn.metrics import r_squared

EPOCHS = 100 if quick() else 1000
SEEDS = range(2 if quick() else 5)
CHECKPOINTS = tuple(e for e in (0, 10, 100, 1000) if e <= EPOCHS)
#: Command-noise levels of the expected-cost loop: the default 0.3 and below it (the
#: thesis's state-noise levels, 0.05 and below, barely perturb a command).
EXPECTED_NOISE = (0.3, 0.1, 0.05)
#: The text's loop on the same task, 1000 epochs, seeds 0-4, R^2 at the end (from
#: ``docs/results/tab6_1_via_timing.md``, made by ``tab6_1_via_timing.py``), by sigma of Eq. 6.4.
TEXT_LOOP = {"elm": {0.05: 0.8656, 0.01: 0.9153, 0.005: 0.9206, 0.001: 0.9611},
             "gbf": {0.05: 0.9610, 0.01: 0.9572, 0.005: 0.9523, 0.001: 0.9373}}
DIAMOND = np.array([[0.0, 0.0], [0.5, 0.6], [1.0, 0.0], [0.5, -0.6], [0.0, 0.0]])
LENGTH = float(np.sum(np.linalg.norm(np.diff(TASK, axis=0), axis=1)))  # stroke length A -> B -> C


def cell(values) -> str:
    """``mean +- std``; a diverged run's in powers of ten."""
    mean, std = float(np.mean(values)), float(np.std(values))
    return f"{mean:.4f} +- {std:.4f}" if abs(mean) < 1e3 else f"{mean:.1e} +- {std:.1e}"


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


def optimum(encoding, seed, sigma, pinned, settle=SETTLE):
    """R^2, B error and C error of the exact minimiser of the loop's expected cost (``cost_optimum``)."""
    model = ExpectedCostRefinement(encoding, n_epochs=1, noise=sigma, settle=settle, random_state=seed).fit(TASK)
    x = cost_optimum(model, pinned)
    return (r_squared(model.baseline_, x), np.linalg.norm(x - TASK[1], axis=1).min() / LENGTH,
            np.linalg.norm(x[-1] - TASK[2]) / LENGTH)


def main():
    single = [("expected", enc, sigma, seed, TASK, EPOCHS, {}) for enc in ("elm", "gbf")
              for sigma in EXPECTED_NOISE for seed in SEEDS]
    single += [("text", "elm", 0.005, seed, TASK, EPOCHS, {}) for seed in SEEDS[:1]]  # for the picture
    single += [("expected", enc, 0.005, seed, TASK, EPOCHS, {"noise_model": "states"})
               for enc in ("elm", "gbf") for seed in SEEDS[:2]]
    single += [("expected", "elm", 0.3, seed, TASK, EPOCHS, {"settle": 0.1}) for seed in SEEDS]
    single += [("expected", "elm", 0.0, seed, TASK, EPOCHS, {}) for seed in SEEDS[:2]]
    diamond = [("expected", "elm", sigma, 0, DIAMOND, EPOCHS, {}) for sigma in (0.3, 0.1)]
    jobs = single + diamond
    workers = 1 if os.environ.get("MPLEARN_WORKERS") == "1" else 2
    results, seconds = run_jobs(run, jobs, workers, chunksize=4)
    out = dict(zip(range(len(jobs)), results))
    by = {}
    for i, job in enumerate(single):
        key = (job[0], job[1], job[2], job[6].get("noise_model", "command" if job[0] == "expected" else "states"),
               job[6].get("settle", SETTLE) if job[0] == "expected" else None)
        by.setdefault(key, []).append(out[i])

    lines = ["# Expected-cost refinement: co-articulation from noisy roll-outs (extension of Ch. 6)", "",
             f"Made by `experiments/fig6_9_expected_cost.py` (shared 2-core machine, {workers} worker(s), "
             f"{seconds:.0f} CPU s). Single via-point task",
             "of Sec. 6.3.2, Park DMP K = 7, R = 15, epsilon = 1e-10. Loop `expected`",
             "(`ExpectedCostRefinement`): 20 candidate read-outs x 10 noisy roll-outs per epoch, scored by",
             f"their mean squared error at B (t = 0.5) and at C (and settle = {SETTLE} s later, i.e. at rest,",
             "unless the table says otherwise);",
             "CMA-ES search, OS-ELM refit; noise on the command f (Harris & Wolpert) unless 'states' (Eq. 6.4).",
             f"Loop `text`: Fig. 6.2 as specified. {EPOCHS} epochs, seeds {list(SEEDS)}, mean +- std.",
             "B and C errors: closest distance of the noise-free primitive to B, distance of its end to C,",
             f"over the stroke length A -> B -> C ({LENGTH:.3f}).", "",
             "![learning curves and paths](fig6_9_expected_cost.png)", "",
             "| loop | noise on | settle (s) | encoding | sigma | " + " | ".join(f"R^2 @ {e}" for e in CHECKPOINTS)
             + " | B error | C error | via timing | s / 100 epochs |",
             "|---|---|---|---|---|" + "---|" * (len(CHECKPOINTS) + 4)]
    for (loop, enc, sigma, model_noise, settle), runs in by.items():
        r2 = np.array([r["r2"] for r in runs])
        lines.append(f"| {loop} | {model_noise} | {settle if settle is not None else '-'} | {enc.upper()} | {sigma} | "
                     + " | ".join(cell(r2[:, e]) for e in CHECKPOINTS)
                     + f" | {cell([r['via'] for r in runs])} | {cell([r['goal'] for r in runs])} | "
                     f"{np.mean([r['timing'][0] for r in runs]):.3f} | "
                     f"{100 * np.mean([r['seconds'] for r in runs]) / EPOCHS:.2f} |")
    lines += ["", "The text's loop, same task, 1000 epochs, seeds 0-4, R^2 at the end "
              "([tab6_1](tab6_1_via_timing.md)): "
              + "; ".join(f"{enc.upper()} " + ", ".join(f"{v:.4f} (sigma = {k})" for k, v in TEXT_LOOP[enc].items())
                          for enc in TEXT_LOOP) + ".",
              "", "Thesis (Fig. 6.6): the ELM rises to R^2 = 0.98, the GBF diverges; Tab. 6.1: the ELM passes",
              "B at 0.45, the GBF at 0.35-0.43. Targets of issue 19: R^2 >= 0.98, B within 0.02, C within 0.01.",
              "", "## The best any optimiser of these costs can do", "",
              "Exact minimiser of the expected cost of the loop (quadratic in the read-out: the squared",
              "errors at B, C and C settle s later plus the variance the noise adds there, propagated through",
              "the integrator) over the loop's search space, seeds 0-4 (the GBF has no random draw):",
              "R^2 to minimum jerk / B error / C error (over the stroke length). 'pinned': the onset",
              "command f(s = 1) held at 0 (the loop's design); 'free': all directions the ridge resolves.", "",
              "| encoding | settle (s) | command noise sigma | pinned | free |", "|---|---|---|---|---|"]
    optima = {}
    for enc in ("elm", "gbf"):
        for settle, sigma in [(SETTLE, 0.5), (SETTLE, 0.3), (SETTLE, 0.1), (SETTLE, 0.01), (0.1, 0.3), (0.1, 0.01),
                              (0.3, 0.3), (0.5, 0.3), (1.0, 0.3)]:
            cells = []
            for pinned in (True, False):
                v = np.array([optimum(enc, seed, sigma, pinned, settle) for seed in range(5)])
                optima[enc, settle, sigma, pinned] = v[:, 0].mean()
                cells.append(f"{v[:, 0].mean():.4f} (min {v[:, 0].min():.4f}) / {v[:, 1].mean():.4f} / "
                             f"{v[:, 2].mean():.4f}")
            lines.append(f"| {enc.upper()} | {settle} | {sigma} | " + " | ".join(cells) + " |")
    offset = len(single)
    lines += ["", "## Grid of Fig. 6.7", "", "Both loops over the 100 via points: [fig6_7](fig6_7_via_point_grid.md).", "",
              "## Three via points (Fig. 6.8 setting), ELM, seed 0", "",
              "The text's loop on this task: [fig6_8](fig6_8_multi_via_points.md).", "",
              "| loop | sigma | R^2 @ 0 | R^2 @ end | mean via error / length | end error / length |",
              "|---|---|---|---|---|---|"]
    for i, job in enumerate(diamond):
        r = out[offset + i]
        lines.append(f"| {job[0]} | {job[2]} | {r['r2'][0]:.4f} | {r['r2'][-1]:.4f} | {r['via']:.4f} | "
                     f"{r['goal']:.4f} |")
    shapes = [out[offset + i] for i in range(len(diamond))]
    write("fig6_9_expected_cost", lines + ["", *comment(by, optima, shapes)], figure(by))


def figure(by):
    from mplearn.plot import _pyplot
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6))
    for ax, enc in zip(axes[:2], ("elm", "gbf")):
        for color, sigma in zip(("C0", "C1", "C2"), EXPECTED_NOISE):
            r2 = np.mean([r["r2"] for r in by["expected", enc, sigma, "command", SETTLE]], axis=0)
            ax.semilogx(np.arange(len(r2)) + 1, r2, color=color, label=f"command noise sigma = {sigma}")
        r2 = np.mean([r["r2"] for r in by["expected", enc, 0.005, "states", SETTLE]], axis=0)
        ax.semilogx(np.arange(len(r2)) + 1, r2, color="C3", label="state noise (Eq. 6.4) sigma = 0.005")
        if enc == "elm":
            r2 = np.mean([r["r2"] for r in by["expected", "elm", 0.3, "command", 0.1]], axis=0)
            ax.semilogx(np.arange(len(r2)) + 1, r2, "--", color="C0",
                        label="command noise sigma = 0.3, settle = 0.1 s (earlier reading)")
            r2 = by["text", "elm", 0.005, "states", None][0]["r2"]
            ax.semilogx(np.arange(len(r2)) + 1, r2, ":", color="k", label="text's loop, sigma = 0.005, seed 0")
        ax.set_ylim(0.85, 1.0)
        ax.set_xlabel("epoch + 1")
        ax.set_ylabel("R^2 to minimum jerk (mean of seeds)")
        ax.set_title(f"{enc.upper()}: expected-cost loop (mean of seeds)", fontsize=9)
        ax.legend(fontsize=6)
    run = by["expected", "elm", 0.3, "command", SETTLE][0]
    ax = axes[2]
    ax.plot(*run["baseline"].T, color="tab:red", label="minimum jerk (yardstick)")
    ax.plot(*run["initial"].T, ":", color="gray", label="initial strokes")
    ax.plot(*run["x"].T, color="tab:blue", label="expected loop, ELM, sigma = 0.3, seed 0")
    ax.plot(*by["text", "elm", 0.005, "states", None][0]["x"].T, "--", color="tab:green",
            label="text's loop, ELM, sigma = 0.005, seed 0")
    ax.plot(*TASK.T, "ko", markersize=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x (task units)")
    ax.set_ylabel("y (task units)")
    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.5), ncol=2)
    ax.set_title(f"paths after {EPOCHS} epochs", fontsize=9)
    fig.tight_layout()
    return fig


def comment(by, optima, shapes) -> list[str]:
    """The page's discussion, with the numbers of this run."""
    def final(key, epoch=-1):
        return np.array([r["r2"][epoch] for r in by[key]])

    def errors(key):
        return np.mean([r["via"] for r in by[key]]), np.mean([r["goal"] for r in by[key]])

    elm, gbf = ("expected", "elm", 0.3, "command", SETTLE), ("expected", "gbf", 0.3, "command", SETTLE)
    text = ("text", "elm", 0.005, "states", None)
    earlier, silent = ("expected", "elm", 0.3, "command", 0.1), ("expected", "elm", 0.0, "command", SETTLE)
    states = ("expected", "elm", 0.005, "states", SETTLE)
    r2, r2_gbf = final(elm), final(gbf)
    b_err, c_err = errors(elm)
    low = {sigma: final(("expected", "elm", sigma, "command", SETTLE)) for sigma in EXPECTED_NOISE}
    at100 = {sigma: final(("expected", "elm", sigma, "command", SETTLE), 100) for sigma in EXPECTED_NOISE}
    run0 = by[elm][0]
    x, base, middle = run0["x"], run0["baseline"], 50
    return [
        "**What the extension delivers.** With noise that grows with the motor command (sigma = 0.3) and",
        "a cost that is only the expected error at B and at C at rest, the ELM primitive moves from its",
        f"initial fit (R^2 {final(elm, 0).mean():.3f}) to {r2.mean():.4f} +- {r2.std():.4f} after {EPOCHS} "
        f"epochs (five seeds, the lowest {r2.min():.4f};",
        f"target >= 0.98), passing B within {100 * b_err:.2f} % and ending within {100 * c_err:.2f} % of the "
        "stroke length from C (targets 2 % and 1 %).",
        f"That is the exact optimum of its cost ({optima['elm', SETTLE, 0.3, True]:.4f}, 'pinned' above): the "
        "search has converged. The text's",
        f"loop on the same task falls to {final(text).mean():.3f} and misses B by "
        f"{100 * errors(text)[0]:.1f} % (ELM, sigma = 0.005). With the earlier settle = 0.1 s the",
        f"ELM reaches {final(earlier).mean():.4f} +- {final(earlier).std():.4f}. The optimum by settle (sigma = "
        "0.3): " + ", ".join(f"{optima['elm', st, 0.3, True]:.4f} at {st} s" for st in (0.1, 0.2, 0.3, 0.5, 1.0))
        + ";",
        "0.2 s, the default chosen for the grid ([fig6_7](fig6_7_via_point_grid.md)), is also the best here.",
        "",
        f"**ELM against GBF.** The GBF rises as well, more slowly ({final(gbf, 0).mean():.3f} -> "
        f"{final(gbf, 100).mean():.3f} after 100 epochs, ELM {final(elm, 100).mean():.3f})",
        f"and to nearly as far: {r2_gbf.mean():.4f} +- {r2_gbf.std():.4f} after {EPOCHS} epochs (its optimum "
        f"{optima['gbf', SETTLE, 0.3, True]:.4f}). **The thesis's",
        "difference does not appear as the thesis reports it**: the global encoding ends a little closer",
        "to minimum jerk and gets there sooner, but the GBF does not diverge, and both pass B at about",
        "half the duration (the cost fixes the time of B; Tab. 6.1's GBF passes it at 0.35).",
        "",
        "**What the noise does.** The task fixes a handful of conditions (B, C, rest) and leaves most",
        "directions of the read-out free. The variance that the command noise adds curves the cost in",
        "those directions, so that its minimum is unique; in the limit of small noise it is the path",
        "that fulfils the task with the least command variance (Harris & Wolpert's minimum-variance",
        "path), which is why the optimum hardly depends on sigma (ELM, pinned: "
        + ", ".join(f"{optima['elm', SETTLE, sg, True]:.4f} at {sg}" for sg in (0.5, 0.3, 0.1, 0.01)) + ").",
        "The level sets how much task error is traded for less variance (B and C errors grow with sigma)",
        "and how steep the cost is in the free directions: after 100 epochs the loop is at "
        + ", ".join(f"{at100[sg].mean():.4f} (sigma = {sg})" for sg in EXPECTED_NOISE) + ",",
        "after 1000 at " + ", ".join(f"{low[sg].mean():.4f}" for sg in EXPECTED_NOISE) + ". Without noise "
        f"(sigma = 0, two seeds) nothing holds the free directions and the search drifts along them "
        f"until the primitive is lost (R^2 {cell(final(silent))}), the",
        "drift that the thesis's Sec. 6.4 reports signal-dependent noise to prevent. Two further",
        "findings behind the design: (1) Eq. (6.4)'s noise on the hidden states does not do it: its",
        "variance is a ridge on the read-out, and the ill-conditioned corner fit has weights of",
        f"1e3-1e5, so the expected-cost search shrinks them and loses the task ('states' rows, R^2 "
        f"{final(states).mean():.1f}).",
        "Noise proportional to the command f itself prices large commands instead. (2) The onset",
        "matters: with the first command f(s = 1) free, the cost's optimum starts with a force step and",
        f"stays at R^2 {optima['elm', SETTLE, 0.3, False]:.3f} ('free' column); pinned at 0, the value Eq. (5.3) "
        "gives for strokes that start at rest, it",
        f"reaches {optima['elm', SETTLE, 0.3, True]:.3f}. Neither uses the minimum-jerk model.",
        "",
        f"**Speed at B and three via points.** The ELM primitive (seed 0) passes B at "
        f"{speed(x)[middle]:.2f} task units/s",
        f"(minimum jerk {speed(base)[middle]:.2f}; the strokes "
        "stop there; [fig6_5_expected_cost](fig6_5_expected_cost.md)). Speed: all",
        "candidates x noise draws of an epoch are one matrix product of the DMP's exact linear response,",
        "read only at B and C (`benchmarks/coarticulation_speed.py`; target 100 epochs <= 2 s, the",
        "'s / 100 epochs' column on this shared machine). Three via points: the ELM primitive goes from",
        f"{shapes[0]['r2'][0]:.2f} to " + " and ".join(f"{r['r2'][-1]:.3f}" for r in shapes)
        + " (sigma = 0.3 and 0.1); its mean distance to B, C, D is "
        f"{100 * max(r['via'] for r in shapes):.1f} % of the path length at most,",
        "but it cuts B (picture and the text's loop: [fig6_8](fig6_8_multi_via_points.md)).",
    ]


if __name__ == "__main__":
    main()
