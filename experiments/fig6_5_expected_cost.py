"""Fig. 6.5 on the expected-cost loop: paths and speed profiles as practice proceeds.

Single via-point task of Sec. 6.3.2, ``ExpectedCostRefinement`` at its defaults (command
noise sigma = 0.3, 20 candidates x 10 noisy roll-outs per epoch), ELM and GBF, seed 0;
snapshots after 1, 10, 100 and 1000 epochs: the noisy roll-outs of the epoch's best
candidate (blue), the noise-free primitive (black), the minimum-jerk trajectory through
B at t = 50 (red, the yardstick) and the initial strokes (dotted). Writes
``docs/results/fig6_5_expected_cost.{md,png}``. ``MPLEARN_QUICK=1``: up to 100 epochs.
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits

from _fig6 import TASK, quick, speed, write
from mplearn.coarticulation import ExpectedCostRefinement
from mplearn.plot import _pyplot

SNAPSHOTS = (1, 10, 100) if quick() else (1, 10, 100, 1000)


def snapshots(encoding):
    model = ExpectedCostRefinement(encoding, n_epochs=1, random_state=0).fit(TASK)
    shots = {}
    for epoch in SNAPSHOTS:
        if epoch > model.n_epochs_:
            model.refine(epoch - model.n_epochs_)
        shots[epoch] = (model.trajectory(), model.last_rollouts_.copy())
    return model, shots


def main():
    plt = _pyplot()
    with threadpool_limits(1, user_api="blas"):
        runs = {encoding: snapshots(encoding) for encoding in ("elm", "gbf")}
    figure, axes = plt.subplots(len(SNAPSHOTS), 4, figsize=(16, 3.4 * len(SNAPSHOTS)), squeeze=False)
    lines = ["# Fig. 6.5 on the expected-cost loop: co-articulation as practice proceeds", "",
             "Made by `experiments/fig6_5_expected_cost.py`: single via-point task, `ExpectedCostRefinement`",
             "defaults (command noise sigma = 0.3, settle 0.2 s, 20 candidates x 10 noisy roll-outs per epoch), seed 0.",
             "Blue: the noisy roll-outs of the epoch's best candidate (spread: their mean distance from their",
             "mean path); black: the noise-free primitive;",
             "red: minimum jerk through B at t = 50 (the",
             "yardstick, never used by the loop); dotted: the initial straight strokes.", "",
             "![paths and speed profiles](fig6_5_expected_cost.png)", "",
             "| encoding | " + " | ".join(f"epoch {e}: R^2 / peak speed / speed at B / spread" for e in SNAPSHOTS)
             + " |",
             "|---|" + "---|" * len(SNAPSHOTS)]
    middle = 50
    for column, encoding in enumerate(("elm", "gbf")):
        model, shots = runs[encoding]
        cells = []
        for row, epoch in enumerate(SNAPSHOTS):
            x, noisy = shots[epoch]
            path, profile = axes[row, 2 * column], axes[row, 2 * column + 1]
            for y in noisy:
                path.plot(*y.T, color="tab:blue", linewidth=0.5, alpha=0.6)
                profile.plot(model.t_ * 100, speed(y), color="tab:blue", linewidth=0.5, alpha=0.6)
            path.plot(*model.baseline_.T, color="tab:red", linewidth=1.5)
            path.plot(*model.initial_.T, ":", color="gray", linewidth=1)
            path.plot(*x.T, color="black", linewidth=1.2)
            path.plot(*TASK.T, "ko", markersize=4)
            path.set_aspect("equal")
            path.set_xlabel("x (task units)")
            path.set_ylabel("y (task units)")
            path.set_title(f"{encoding.upper()}, epoch {epoch}", fontsize=9)
            profile.plot(model.t_ * 100, speed(model.baseline_), color="tab:red", linewidth=1.5)
            profile.plot(model.t_ * 100, speed(model.initial_), ":", color="gray", linewidth=1)
            profile.plot(model.t_ * 100, speed(x), color="black", linewidth=1.2)
            profile.set_xlabel("time step")
            profile.set_ylabel("speed (task units / s)")
            profile.set_title("speed (red: minimum jerk, black: primitive)", fontsize=9)
            v = speed(x)
            record = model.history_[epoch]
            cells.append(f"{record['r2_min_jerk']:.4f} / {v.max():.2f} / {v[middle]:.2f} / {record['spread']:.4f}")
        lines.append(f"| {encoding.upper()} | " + " | ".join(cells) + " |")
    base = speed(runs["elm"][0].baseline_)
    initial = speed(runs["elm"][0].initial_)
    last = SNAPSHOTS[-1]
    elm, gbf = (speed(runs[encoding][1][last][0]) for encoding in ("elm", "gbf"))
    gbf_mid = speed(runs["gbf"][1][SNAPSHOTS[-2]][0])[middle]

    def spread(encoding, epoch):
        return runs[encoding][0].history_[epoch]["spread"]
    lines += ["", f"Minimum jerk: peak speed {base.max():.2f}, speed at B {base[middle]:.2f}; the initial strokes "
              f"stop at B (speed {initial[middle]:.2f}).", "",
              "Beside the thesis (Fig. 6.5): as there, the two strokes that stop at B become one motion",
              f"through B. After {last} epochs the speed at B has risen from {initial[middle]:.2f} (the strokes) to "
              f"{elm[middle]:.2f} for the",
              f"ELM (minimum jerk {base[middle]:.2f} task units/s), with a peak speed of {elm.max():.2f} (minimum jerk "
              f"{base.max():.2f}); the",
              f"GBF, slower at first ({gbf_mid:.2f} after {SNAPSHOTS[-2]} epochs), passes B at {gbf[middle]:.2f} "
              f"with a peak of {gbf.max():.2f}. The thesis",
              "reports that the variation of the roll-outs is reduced as learning proceeds; here their spread",
              f"goes from {spread('elm', SNAPSHOTS[0]):.4f} to {spread('elm', last):.4f} (ELM) and from "
              f"{spread('gbf', SNAPSHOTS[0]):.4f} to {spread('gbf', last):.4f} (GBF) task units"
              + (": it grows, under noise that scales with the command; the thesis's reduced variation"
                 " is not reproduced by this loop." if spread("elm", last) > spread("elm", 1)
                 else " (reproduced)."),
              "Learning curves and three via points: [fig6_9_expected_cost](fig6_9_expected_cost.md);",
              "the grid: [fig6_7](fig6_7_via_point_grid.md)."]
    figure.tight_layout()
    write("fig6_5_expected_cost", lines, figure)


if __name__ == "__main__":
    main()
