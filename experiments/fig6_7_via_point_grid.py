"""Fig. 6.7: co-articulation for a grid of 100 via points, the text's loop and the extension.

A = (-1, 0), C = (0, 0); via points B on a 10 x 10 grid over Omega = [-1.5, 0.5] x
[-0.95, 0.95] (the thesis's [0.5, -1.5] x [0.95, -0.95]), passed at half the duration;
R^2 of the noise-free primitive to the minimum-jerk trajectory through B, mean over
trials (seeds). The loops side by side:

* the text's loop (``Coarticulation``) as the thesis runs it: 100 epochs x 10 roll-outs,
  sigma = 0.005, epsilon = 1e-10, R = 15, ELM and GBF, 2 trials (the thesis: 5; the
  shared machine's time went to the extension);
* the expected-cost loop (``ExpectedCostRefinement`` defaults: 20 candidates x 10 noisy
  roll-outs, command noise sigma = 0.3, settle = 0.2 s), ELM, 1000 epochs (R^2 also at
  100 and 300), 5 trials; the earlier settle = 0.1 s with 2 trials, and settle = 0.1 s
  with command noise 0.1 with 1 trial;
* the exact optimum of the expected cost (``_fig6.cost_optimum``; what any optimiser of
  that cost reaches, no minimum jerk in it) for settle x noise readings, 5 trials.

Writes ``docs/results/fig6_7_via_point_grid.{md,png}``. Two worker processes
(``MPLEARN_WORKERS=1``: one); results cached (``_fig6.run_jobs``). ``MPLEARN_QUICK=1``: 4 x 4 grid, two trials, 150 epochs.
"""

from __future__ import annotations

import os

import numpy as np
from threadpoolctl import threadpool_limits

from _fig6 import cost_optimum, quick, run_jobs, write
from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement
from mplearn.metrics import r_squared
from mplearn.plot import _pyplot

N_GRID = 4 if quick() else 10
TRIALS = range(2 if quick() else 5)
TEXT_TRIALS = TRIALS[:2]
EPOCHS, SIGMA = 100, 0.005
LONG = 150 if quick() else 1000
CHECKPOINTS = tuple(e for e in (100, 300, 1000) if e <= LONG)
A, C = np.array([-1.0, 0.0]), np.array([0.0, 0.0])
#: Readings of the expected-cost loop run on the grid: (settle, command noise) -> trials.
DEFAULT = (0.2, 0.3)
READINGS = {DEFAULT: TRIALS, (0.1, 0.3): TRIALS[:2], (0.1, 0.1): TRIALS[:1]}
#: Readings whose exact cost optimum is tabulated (settle, command noise).
OPTIMA = [(settle, noise) for settle in (0.1, 0.2, 0.3) for noise in (0.3, 0.1, 0.01)]
#: Regions of the grid by the via point's x: behind A, between A and C, beyond C.
REGIONS = (("behind A (x < -1)", lambda x: x < -1), ("between A and C", lambda x: (x > -1) & (x < 0)),
           ("beyond C (x > 0)", lambda x: x > 0))


def run(job):
    """R^2 after each epoch, and for the expected loop the R^2 of its cost's optima."""
    loop, encoding, seed, via, epochs, settle, noise = job
    points = np.array([A, via, C])
    with threadpool_limits(1, user_api="blas"):
        if loop == "text":
            model = Coarticulation(encoding, noise=SIGMA, n_epochs=epochs, random_state=seed).fit(points)
        else:
            model = ExpectedCostRefinement(encoding, n_epochs=epochs, settle=settle, noise=noise,
                                           random_state=seed).fit(points)
    r2 = np.array([h["r2_min_jerk"] for h in model.history_])
    optima = np.full(len(OPTIMA), np.nan)
    if loop == "expected" and (settle, noise) == DEFAULT:
        # the optimum depends on the search space (the initial read-out and basis), not on the epoch
        for k, (model.settle, model.noise) in enumerate(OPTIMA):
            optima[k] = r_squared(model.baseline_, cost_optimum(model))
    return r2, optima


def main():
    xs, ys = np.linspace(-1.5, 0.5, N_GRID), np.linspace(-0.95, 0.95, N_GRID)
    vias = np.array([(x, y) for y in ys for x in xs])
    setups = {("expected", "elm", LONG, reading): seeds for reading, seeds in READINGS.items()}
    setups.update({("text", "elm", EPOCHS, None): TEXT_TRIALS, ("text", "gbf", EPOCHS, None): TEXT_TRIALS})
    jobs = [(loop, enc, seed, via, epochs) + (reading or (None, None))
            for (loop, enc, epochs, reading), seeds in setups.items() for via in vias for seed in seeds]
    # the default first (each job is cached as it ends: an interrupted run keeps the most useful part)
    workers = 1 if os.environ.get("MPLEARN_WORKERS") == "1" else 2
    out, seconds = run_jobs(run, jobs, workers)
    result, i = {}, 0
    for key, seeds in setups.items():
        block = [out[i + k] for k in range(len(vias) * len(seeds))]
        i += len(block)
        result[key] = (np.array([b[0] for b in block]).reshape(len(vias), len(seeds), -1).mean(axis=1),
                       np.array([b[1] for b in block]).reshape(len(vias), len(seeds), -1).mean(axis=1))
    expected, optima = result["expected", "elm", LONG, DEFAULT]

    lines = ["# Fig. 6.7: R^2 to the minimum-jerk trajectory over a grid of via points", "",
             f"Made by `experiments/fig6_7_via_point_grid.py` (shared 2-core machine, {workers} workers, "
             f"{seconds:.0f} CPU s): A = (-1, 0), C = (0, 0),",
             f"{len(vias)} via points on a {N_GRID} x {N_GRID} grid over [-1.5, 0.5] x [-0.95, 0.95], passed at half",
             "the duration; R^2 of the noise-free primitive, mean over trials. Text's loop: 10 roll-outs",
             f"per epoch, sigma = {SIGMA}, epsilon = 1e-10, R = 15, harvest = 'rollout'. Expected-cost loop",
             "(extension, `ExpectedCostRefinement`): 20 candidates x 10 noisy roll-outs per epoch, command",
             "noise sigma and settle (the seconds after the end at which C must still be held, i.e. the",
             "weight of arriving at rest) as given; the defaults are settle = 0.2 s, sigma = 0.3. In the",
             "picture: one circle per via point, coloured by R^2, black rim where >= 0.96; red squares A and C.",
             "",
             "![grid](fig6_7_via_point_grid.png)", "",
             "| loop | encoding | reading | trials | epoch | min R^2 | median | mean | via points >= 0.96 | >= 0.98 |",
             "|---|---|---|---|---|---|---|---|---|---|"]

    def row(name, enc, reading, trials, epoch, values):
        return (f"| {name} | {enc.upper()} | {reading} | {trials} | {epoch} | {values.min():.4f} | "
                f"{np.median(values):.4f} | {values.mean():.4f} | {int(np.sum(values >= 0.96))} of {len(values)} | "
                f"{int(np.sum(values >= 0.98))} |")

    for (loop, enc, epochs, reading), seeds in setups.items():
        r2 = result[loop, enc, epochs, reading][0]
        if loop == "text":
            name, label = "text", f"sigma = {SIGMA} (Eq. 6.4)"
            marks = (0, EPOCHS)
        else:
            name = "expected (extension)" + (", default" if reading == DEFAULT else "")
            label = f"settle = {reading[0]} s, sigma = {reading[1]}"
            marks = (0,) + CHECKPOINTS if reading == DEFAULT else (CHECKPOINTS[-1],)
        lines += [row(name, enc, label, len(seeds), epoch, r2[:, epoch]) for epoch in marks]

    lines += ["", f"Exact optimum of the expected cost by reading ({len(READINGS[DEFAULT])} trials; via points >= 0.96, "
              "and by region of the grid):", "",
              "| settle | command noise sigma | mean R^2 | min R^2 | >= 0.96 | behind A | between A and C | beyond C |",
              "|---|---|---|---|---|---|---|---|"]
    for k, (settle, noise) in enumerate(OPTIMA):
        values = optima[:, k]
        regions = " | ".join(f"{int(np.sum(values[select(vias[:, 0])] >= 0.96))} of {int(select(vias[:, 0]).sum())}"
                             for _, select in REGIONS)
        lines.append(f"| {settle} | {noise} | {values.mean():.4f} | {values.min():.4f} | "
                     f"{int(np.sum(values >= 0.96))} | {regions} |")
    lines += ["", f"Expected-cost loop after {LONG} epochs by region of the grid (via points >= 0.96, "
              "median R^2):", "",
              "| region | via points | " + " | ".join(f"settle {s} s, sigma {n}" for s, n in READINGS) + " |",
              "|---|---|" + "---|" * len(READINGS)]
    for name, select in REGIONS:
        sel = select(vias[:, 0])
        cells = []
        for reading in READINGS:
            final = result["expected", "elm", LONG, reading][0][:, LONG]
            cells.append(f"{int(np.sum(final[sel] >= 0.96))} ({np.median(final[sel]):.4f})")
        lines.append(f"| {name} | {int(sel.sum())} | " + " | ".join(cells) + " |")
    final = expected[:, LONG]
    worst = int(final.argmin())
    at_default = OPTIMA.index(DEFAULT)
    lines += ["", f"Worst via point of the expected loop (default): ({vias[worst][0]:.3f}, {vias[worst][1]:.3f}), "
              f"R^2 {final[worst]:.4f} (cost optimum {optima[worst, at_default]:.4f}).", "",
              "Thesis (Fig. 6.7, ELM only, 100 epochs): every via point of the grid above 0.96. "
              "Target of issue 19: >= 0.96 at >= 90 of the 100 (5 trials, mean).", "",
              *comment(vias, result, optima)]
    write("fig6_7_via_point_grid", lines, figure(vias, result))


def figure(vias, result):
    plt = _pyplot()
    panels = [(("text", "elm", EPOCHS, None), f"text's loop, ELM, {EPOCHS} epochs"),
              (("text", "gbf", EPOCHS, None), f"text's loop, GBF, {EPOCHS} epochs"),
              (("expected", "elm", LONG, (0.1, 0.3)), f"expected-cost loop, ELM, {LONG} epochs,\nsettle 0.1 s "
                                                      "(earlier reading)"),
              (("expected", "elm", LONG, DEFAULT), f"expected-cost loop, ELM, {LONG} epochs,\nsettle 0.2 s "
                                                   "(default)")]
    fig, axes = plt.subplots(1, 4, figsize=(22, 5.6))
    for ax, (key, title) in zip(axes, panels):
        values = result[key][0][:, key[2]]
        points = ax.scatter(vias[:, 0], vias[:, 1], c=values, cmap="viridis", vmin=0.9, vmax=1.0, s=110,
                            edgecolors=np.where(values >= 0.96, "k", "none"))
        for via, value in zip(vias, values):
            ax.annotate(f"{value:.3f}", via, fontsize=5, ha="center", va="center", color="w")
        ax.plot(*np.array([A, C]).T, "rs")
        ax.set_title(f"{title}\n({int(np.sum(values >= 0.96))} of {len(values)} >= 0.96, black rim)", fontsize=9)
        ax.set_xlabel("via point x (task units)")
        ax.set_ylabel("via point y (task units)")
        ax.set_aspect("equal")
        fig.colorbar(points, ax=ax, shrink=0.8, label="R^2 to minimum jerk")
    fig.tight_layout()
    return fig


def comment(vias, result, optima) -> list[str]:
    """The page's discussion, with the numbers of this run."""
    count = lambda values: int(np.sum(values >= 0.96))
    n = len(vias)
    text0, text = (result["text", "elm", EPOCHS, None][0][:, e] for e in (0, EPOCHS))
    gbf = result["text", "gbf", EPOCHS, None][0][:, EPOCHS]
    loop = {reading: result["expected", "elm", LONG, reading][0] for reading in READINGS}
    default = loop[DEFAULT]
    behind = vias[:, 0] < -1
    best = {k: optima[:, OPTIMA.index(k)] for k in OPTIMA}
    met = "met" if count(default[:, LONG]) >= 90 else "missed"
    earlier = loop[0.1, 0.3][:, LONG]
    low = loop[0.1, 0.1][:, LONG]
    gap = best[DEFAULT].mean() - default[:, LONG].mean()
    reached = ("the loop has reached it" if gap < 0.005 else
               "what the loop still lacks is convergence, not a better cost")
    behind_best = ", ".join(f"{count(best[0.1, noise][behind])} at sigma = {noise}" for noise in (0.3, 0.1, 0.01))
    return [
        "Beside the thesis: **not reproduced by the text's loop.** The thesis's ELM explains over 96 % of",
        f"the minimum-jerk trajectory at every via point after 100 epochs; the text's loop does at {count(text)} of",
        f"the {n} (mean R^2 {text0.mean():.3f} after the initial fit, {text.mean():.3f} after 100 epochs; the GBF",
        f"{count(gbf)} of {n}); see [fig6_6](fig6_6_learning_curves.md) for why the loop hardly moves the primitive.",
        "",
        f"**The extension: {count(default[:, LONG])} of {n} after {LONG} epochs (target 90 of 100, {met}).** With its "
        "defaults the expected-cost loop",
        f"rises from {count(default[:, 0])} via points >= 0.96 at the start to "
        + ", ".join(f"{count(default[:, e])} ({e} epochs)" for e in CHECKPOINTS)
        + f", median {np.median(default[:, LONG]):.3f},",
        f"lowest {default[:, LONG].min():.3f}; behind A (x < -1) {count(default[behind, LONG])} of "
        f"{int(behind.sum())}, elsewhere {count(default[~behind, LONG])} of {int((~behind).sum())}. The exact "
        f"optimum of the same cost passes at {count(best[DEFAULT])} of {n}",
        f"(mean {best[DEFAULT].mean():.3f}, the loop's {default[:, LONG].mean():.3f}): {reached}. "
        "As in the thesis, the via point's place",
        "has little effect once the loop has converged.",
        "",
        "**What made the via points behind A fail, and the default chosen.** With the earlier settle = 0.1 s",
        f"the loop passes at {count(earlier)} of {n} (2 trials; behind A {count(earlier[behind])} of "
        f"{int(behind.sum())}) and its cost's optimum at {count(best[0.1, 0.3])}",
        f"(behind A {count(best[0.1, 0.3][behind])}). The cost weighs three things: B at t = 0.5, C at the end, "
        "and C settle seconds",
        "later (the end velocity, weighted by settle^2). Under command noise every braking command adds",
        "variance, so the optimum trades some rest at C for less variance: it arrives at C still moving",
        "(measured while choosing, not in this script: end speed of the optimum behind A 0.26 task units/s",
        "with 0.1 s, 0.13 with 0.2 s, seed 0).",
        "Behind A that trade is largest, because the B -> C stroke is the longest and fastest of the grid",
        "while minimum jerk ends at rest, and R^2 there falls below 0.96. The optima at settle = 0.1 s",
        f"show that it is the noise that makes the trade: behind A {behind_best} (of",
        f"{int(behind.sum())}). Doubling settle quadruples the price of the end speed: the optimum then passes "
        f"at {count(best[DEFAULT])} of {n} at every",
        f"noise level (behind A {count(best[DEFAULT][behind])}), 0.3 s too (mean {best[0.3, 0.3].mean():.3f}). "
        "On the single via point of Sec. 6.3.2 the optimum is",
        "highest at 0.2 s and falls for longer settling ([fig6_9](fig6_9_expected_cost.md)), so 0.2 s is the",
        "default and 0.1 s an option (`--settle 0.1`). Lowering the noise instead (sigma = 0.1, settle 0.1 s,",
        f"1 trial) helps the optimum ({count(best[0.1, 0.1])} of {n}) more than the loop ({count(low)} of {n} after "
        f"{LONG} epochs): the cost is flatter where the",
        "task leaves it free and the search converges more slowly. Neither reading puts the minimum-jerk",
        "model into the loop; it is only the yardstick.",
    ]


if __name__ == "__main__":
    main()
