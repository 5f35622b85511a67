"""Fig. 6.8: co-articulation through three via points B, C, D and back to A.

The thesis does not give the points; we take a diamond A = (0, 0), B = (0.5, 0.6),
C = (1, 0), D = (0.5, -0.6), back to A, passed at 0, 1/4, 1/2, 3/4 and 1 of the
duration. Initial data: straight minimum-jerk strokes AB, BC, CD, DA stopping at each
corner; Park DMP K = 7, D = 2 sqrt(K) = 5.2915; ELM R = 15; 1000 epochs x 10 roll-outs
at sigma = 0.01, 0.001, 0.0001 (GBF beside it). Reports R^2 to the minimum-jerk
trajectory through the corners, the mean distance of the path to the via points and
its end to A. Writes ``docs/results/fig6_8_multi_via_points.{md,png}``.
``MPLEARN_QUICK=1``: 100 epochs.
"""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from _fig6 import quick, speed, write
from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement
from mplearn.plot import _pyplot

POINTS = np.array([[0.0, 0.0], [0.5, 0.6], [1.0, 0.0], [0.5, -0.6], [0.0, 0.0]])
NOISE = (0.0001, 0.001, 0.01)  # top to bottom, as in the thesis's figure
EPOCHS = 100 if quick() else 1000


def via_error(x):
    """Mean over B, C, D of the distance of the closest sample of the path."""
    return float(np.mean([np.linalg.norm(x - via, axis=1).min() for via in POINTS[1:-1]]))


def main():
    plt = _pyplot()
    figure, axes = plt.subplots(len(NOISE), 2, figsize=(12, 4 * len(NOISE)))
    lines = ["# Fig. 6.8: three via points B, C, D and back to A", "",
             "Made by `experiments/fig6_8_multi_via_points.py`: A = (0, 0), B = (0.5, 0.6), C = (1, 0),",
             "D = (0.5, -0.6), back to A (our choice: the thesis does not give the points), passed at",
             f"0, 1/4, 1/2, 3/4, 1 of the duration; K = 7, D = 5.2915, R = 15, {EPOCHS} epochs x 10",
             "roll-outs, seed 0, harvest = 'rollout'. Blue: the noise-free primitive, grey: the last",
             "epoch's noisy roll-outs, red: minimum jerk through the corners, dotted: initial strokes;",
             "orange, in every row: the expected-cost loop (extension, defaults, command noise 0.3), the",
             "same 1000 epochs.", "",
             "![three via points](fig6_8_multi_via_points.png)", "",
             "| encoding | sigma | R^2 @ 0 | R^2 @ end | mean distance to B, C, D @ 0 / end | distance of the end to A | via timings @ end |",
             "|---|---|---|---|---|---|---|"]
    with threadpool_limits(1, user_api="blas"):
        expected = ExpectedCostRefinement("elm", n_epochs=EPOCHS, random_state=0).fit(POINTS)
        for row, sigma in enumerate(NOISE):
            for encoding in ("elm", "gbf"):
                model = Coarticulation(encoding, noise=sigma, n_epochs=1, random_state=0).fit(POINTS)
                first = model.trajectory()
                model.refine(EPOCHS - 1)
                x, h = model.trajectory(), model.history_
                lines.append(f"| {encoding.upper()} | {sigma:g} | {h[0]['r2_min_jerk']:.4f} | "
                             f"{h[-1]['r2_min_jerk']:.4f} | {via_error(first):.4f} / {via_error(x):.4f} | "
                             f"{h[-1]['target_distance']:.4f} | "
                             + ", ".join(f"{v:.2f}" for v in h[-1]["via_timing"]) + " |")
                if encoding != "elm":
                    continue
                path, profile = axes[row]
                for y in model.last_rollouts_:
                    path.plot(*y.T, color="0.7", linewidth=0.5)
                path.plot(*model.baseline_.T, color="tab:red")
                path.plot(*model.initial_.T, ":", color="gray")
                path.plot(*x.T, color="tab:blue", label=f"text's loop, sigma = {sigma:g} (Eq. 6.4)")
                path.plot(*expected.trajectory().T, color="tab:orange", label="expected-cost loop")
                path.plot(*POINTS.T, "ko", markersize=4)
                path.set_aspect("equal")
                path.set_title(f"ELM, sigma = {sigma:g}, epoch {EPOCHS}", fontsize=9)
                path.set_xlabel("x (task units)")
                path.set_ylabel("y (task units)")
                profile.plot(model.t_ * 100, speed(model.baseline_), color="tab:red", label="minimum jerk")
                profile.plot(model.t_ * 100, speed(model.initial_), ":", color="gray", label="initial strokes")
                profile.plot(model.t_ * 100, speed(x), color="tab:blue", label="text's loop")
                profile.plot(model.t_ * 100, speed(expected.trajectory()), color="tab:orange",
                             label="expected-cost loop")
                profile.set_title("speed", fontsize=9)
                profile.set_xlabel("time step")
                profile.set_ylabel("speed (task units / s)")
                profile.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
                print(sigma, h[-1], flush=True)
    h = expected.history_
    lines += ["", f"Expected-cost loop (extension, defaults), ELM, seed 0: R^2 {h[0]['r2_min_jerk']:.4f} -> "
              f"{h[-1]['r2_min_jerk']:.4f}, mean distance to B, C, D {via_error(expected.trajectory()):.4f}, "
              f"end to A {h[-1]['target_distance']:.4f}, via timings "
              + ", ".join(f"{v:.2f}" for v in h[-1]["via_timing"]) + "."]
    figure.tight_layout()
    write("fig6_8_multi_via_points", lines + ["", *COMMENT], figure)


COMMENT = [
    'Beside the thesis: as there, more noise makes the primitive less accurate at the via points',
    '(ELM mean distance 0.115, 0.161, 0.416 for sigma = 1e-4, 1e-3, 1e-2); at sigma = 0.01 the',
    'ELM shape collapses (R^2 0.52), since its noise-regularised fit of four strokes with 15',
    'nearly linear neurons is too coarse. The GBF keeps the shape better (R^2 0.93-0.95) but also',
    'drifts away from the corners over the epochs. The expected-cost loop (the extension, the line',
    'below the table, orange in the picture) has the smallest mean distance to the corners (0.082',
    'against 0.092 and more) but cuts B, with R^2 0.934 between the GBF rows: the diamond is harder',
    'for it than one via point (more in [fig6_9](fig6_9_expected_cost.md)).',
]

if __name__ == "__main__":
    main()
