"""Fig. 6.5 and 6.6: co-articulation on the single via-point task, ELM against GBF.

A = (-1, 0), B = (0.6510, -0.4276), C = (0, 0); the initial data are M = 10 copies of
straight minimum-jerk strokes A -> B -> C that stop at B (t = 50 of 100 steps). A Park
DMP (K = 7, D = 2 sqrt(K)) with a 15-neuron ELM (global) or 15 Gaussians (local)
forcing term is refined by OS-ELM on M = 10 roll-outs per epoch with signal-dependent
noise (Eq. 6.4) for 10 000 epochs, at the four noise levels sigma of Fig. 6.6. Per
epoch: R^2 of the noise-free primitive to the minimum-jerk trajectory through B at
t = 50 (Eq. 6.5) and its distance to C. A second table runs 1000 epochs with each of
the three state-harvest readings (``harvest``). Writes
``docs/results/fig6_5_coarticulation.{md,png}`` and ``fig6_6_learning_curves.{md,png}``.
``MPLEARN_QUICK=1`` runs 300 epochs instead of 10 000. Runs on two processes, each
run cached (``_fig6.run_jobs``).
"""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from _fig6 import NOISE_LEVELS, TASK, quick, run_jobs, speed, write
from mplearn.coarticulation import HARVESTS, Coarticulation
from mplearn.plot import _pyplot

EPOCHS = 300 if quick() else 10_000
SNAPSHOTS = tuple(e for e in (10, 500, EPOCHS) if e <= EPOCHS)
SNAPSHOT_NOISE = 0.005
CHECKPOINTS = tuple(e for e in (0, 1, 10, 100, 1000, 10_000) if e <= EPOCHS)


def long_run(encoding, sigma, seed=0):
    model = Coarticulation(encoding, noise=sigma, n_epochs=1, random_state=seed).fit(TASK)
    snapshots = {}
    done = 1
    for target in SNAPSHOTS:
        model.refine(target - done)
        done = target
        snapshots[target] = (model.trajectory(), model.last_rollouts_.copy())
    if done < EPOCHS:
        model.refine(EPOCHS - done)
    return model, snapshots


def job(task):
    """One run: ``("long", encoding, sigma)`` (``long_run``) or ``(harvest, encoding, sigma)``."""
    kind, encoding, sigma = task
    with threadpool_limits(1, user_api="blas"):
        if kind == "long":
            return long_run(encoding, sigma)
        return Coarticulation(encoding, noise=sigma, n_epochs=min(1000, EPOCHS), harvest=kind,
                              random_state=0).fit(TASK).history_


def main():
    plt = _pyplot()
    tasks = [("long", encoding, sigma) for encoding in ("elm", "gbf") for sigma in NOISE_LEVELS]
    tasks += [(harvest, encoding, sigma) for harvest in HARVESTS for encoding in ("elm", "gbf")
              for sigma in NOISE_LEVELS]
    results, _ = run_jobs(job, tasks, chunksize=1)
    runs = {task[1:]: result for task, result in zip(tasks, results) if task[0] == "long"}
    ablation = {task: result for task, result in zip(tasks, results) if task[0] != "long"}

    # ---- Fig. 6.5: paths and speed profiles after 10, 500 and EPOCHS epochs
    figure, axes = plt.subplots(len(SNAPSHOTS), 4, figsize=(16, 3.6 * len(SNAPSHOTS)), squeeze=False)
    for column, encoding in enumerate(("elm", "gbf")):
        model, snapshots = runs[encoding, SNAPSHOT_NOISE]
        for row, epoch in enumerate(SNAPSHOTS):
            x, rollouts = snapshots[epoch]
            path, profile = axes[row, 2 * column], axes[row, 2 * column + 1]
            for y in rollouts:
                path.plot(*y.T, color="tab:blue", linewidth=0.6)
                profile.plot(model.t_ * 100, speed(y), color="tab:blue", linewidth=0.6)
            path.plot(*model.baseline_.T, color="tab:red", linewidth=1.5)
            profile.plot(model.t_ * 100, speed(model.baseline_), color="tab:red", linewidth=1.5)
            path.plot(*model.initial_.T, ":", color="gray", linewidth=1)
            path.plot(*TASK.T, "ko", markersize=4)
            path.set_aspect("equal")
            path.set_title(f"{encoding.upper()}, sigma = {SNAPSHOT_NOISE}, epoch {epoch}", fontsize=9)
            path.set_xlabel("x (task units)")
            path.set_ylabel("y (task units)")
            profile.set_title("speed (blue: roll-outs, red: minimum jerk)", fontsize=9)
            profile.set_xlabel("time step")
            profile.set_ylabel("speed (task units / s)")
    figure.tight_layout()
    lines = ["# Fig. 6.5: co-articulation on the single via-point task", "",
             "Made by `experiments/fig6_5_6_single_via_point.py`: A = (-1, 0), B = (0.6510, -0.4276),",
             "C = (0, 0); Park DMP K = 7, D = 2 sqrt(K), 100 steps, fixed duration; R = 15 ELM",
             "(weights, biases U[-1, 1]) or GBF (centres linspace(1, 0), variance 0.1); epsilon = 1e-10;",
             f"M = 10 noisy roll-outs per epoch (blue), sigma = {SNAPSHOT_NOISE}; minimum-jerk trajectory",
             "through B at t = 50 in red, the initial straight strokes dotted. Seed 0, harvest = 'rollout'.",
             "", "![paths and speed profiles](fig6_5_coarticulation.png)", ""]
    # spread of the roll-outs per snapshot (the thesis: "the variation ... is reduced")
    lines += ["| encoding | " + " | ".join(f"epoch {e}: R^2 / roll-out spread" for e in SNAPSHOTS) + " |",
              "|---|" + "---|" * len(SNAPSHOTS)]
    for encoding in ("elm", "gbf"):
        model, snapshots = runs[encoding, SNAPSHOT_NOISE]
        cells = []
        for epoch in SNAPSHOTS:
            record = model.history_[epoch]
            cells.append(f"{record['r2_min_jerk']:.4f} / {record['spread']:.4f}")
        lines.append(f"| {encoding.upper()} | " + " | ".join(cells) + " |")
    write("fig6_5_coarticulation", lines + ["", *COMMENT_65], figure)

    # ---- Fig. 6.6: R^2 and target distance per epoch
    figure, axes = plt.subplots(4, 1, figsize=(8, 13))
    for column, encoding in enumerate(("elm", "gbf")):
        for sigma in NOISE_LEVELS:
            history = runs[encoding, sigma][0].history_
            epochs = np.array([h["epoch"] for h in history]) + 1
            axes[2 * column].semilogx(epochs, [h["r2_min_jerk"] for h in history], label=f"sigma = {sigma}")
            axes[2 * column + 1].semilogx(epochs, [h["target_distance"] for h in history], label=f"sigma = {sigma}")
        axes[2 * column].set_ylabel(f"{encoding.upper()}: R^2 to min. jerk")
        axes[2 * column + 1].set_ylabel(f"{encoding.upper()}: distance to C (task units)")
    for ax in axes:
        ax.legend(fontsize=7)
        ax.set_xlabel("epoch + 1")
    figure.tight_layout()
    lines = ["# Fig. 6.6: learning curves, ELM against GBF", "",
             "Made by `experiments/fig6_5_6_single_via_point.py` (settings as in",
             f"[fig6_5](fig6_5_coarticulation.md)); {EPOCHS} epochs x 10 roll-outs, seed 0, harvest = 'rollout'.",
             "R^2 of the noise-free primitive to the minimum-jerk trajectory; distance of its end to C.", "",
             "![learning curves](fig6_6_learning_curves.png)", "",
             "| encoding | sigma | " + " | ".join(f"R^2 @ {e}" for e in CHECKPOINTS)
             + " | max R^2 (epoch) | distance to C @ 0 / end | via timing @ end | seconds |",
             "|---|---|" + "---|" * (len(CHECKPOINTS) + 4)]
    for encoding in ("elm", "gbf"):
        for sigma in NOISE_LEVELS:
            model = runs[encoding, sigma][0]
            h = model.history_
            r2 = np.array([r["r2_min_jerk"] for r in h])
            best = int(r2.argmax())
            lines.append(f"| {encoding.upper()} | {sigma} | " + " | ".join(f"{r2[e]:.4f}" for e in CHECKPOINTS)
                         + f" | {r2[best]:.4f} ({best}) | {h[0]['target_distance']:.4f} / "
                         f"{h[-1]['target_distance']:.4f} | {h[-1]['via_timing'][0]:.3f} | {model.seconds_:.1f} |")
    lines += ["", f"Harvest readings, {min(1000, EPOCHS)} epochs, seed 0: R^2 at epoch 0 -> 100 -> end", "",
              "| harvest | encoding | " + " | ".join(f"sigma = {s}" for s in NOISE_LEVELS) + " |",
              "|---|---|" + "---|" * len(NOISE_LEVELS)]
    for harvest in HARVESTS:
        for encoding in ("elm", "gbf"):
            cells = []
            for sigma in NOISE_LEVELS:
                h = ablation[harvest, encoding, sigma]
                cells.append(f"{h[0]['r2_min_jerk']:.3f} -> {h[min(100, len(h) - 1)]['r2_min_jerk']:.3f} "
                             f"-> {h[-1]['r2_min_jerk']:.3f}")
            lines.append(f"| {harvest} | {encoding.upper()} | " + " | ".join(cells) + " |")
    write("fig6_6_learning_curves", lines + ["", *COMMENT_66], figure)


COMMENT_65 = [
    'Beside the thesis (Fig. 6.5): as there, the variation of the roll-outs shrinks with learning',
    '(spread 0.012 -> 0.004 for the ELM); unlike there, the primitive does not become the',
    'minimum-jerk motion: the ELM cuts the corner inside B from the first fit on and its speed',
    'profile keeps a deep minimum near B. Discussion in [fig6_6](fig6_6_learning_curves.md); the',
    'extension on the same task: [fig6_5_expected_cost](fig6_5_expected_cost.md).',
]
COMMENT_66 = [
    "Beside the thesis (Fig. 6.6): the thesis's ELM rises to R^2 = 0.98 and its GBF diverges; the",
    'distance to C shrinks as learning proceeds. **We reproduce the shrinking distance to C (all but',
    'GBF at sigma = 0.001) and the shrinking spread of the roll-outs, not the co-articulation**: the ELM stays at',
    'or slowly falls below its initial fit (0.961 after 10 000 epochs at sigma = 0.001, 0.84 at',
    '0.05), the GBF stays within 0.937-0.961. The loop is linear in the read-out: zero-mean noise on',
    'the states gives roll-outs whose mean is the noise-free primitive, and OS-ELM (every batch',
    'weighted alike, batch k moves W by about 1/k) regresses their Eq. (5.3) targets back onto it,',
    "plus (a) a goal correction (1 - s)(C - end), because a recorded roll-out's end is its goal (this",
    'is what improves the distance to C), and (b) with noisy harvested states, a per-neuron Tikhonov',
    'shrinkage sum_j theta_j^2 W_j^2 towards f = 0, the straight line A -> C, which erodes the via',
    'point the faster the larger sigma. Nothing in the loop knows B, so the primitive cannot move',
    'towards the minimum-jerk path, which passes B at speed and overshoots it to x = 0.72; the best',
    'ELM value (0.964) is the initial noise-regularised fit. Of the three readings of the state',
    "harvest only 'clean' (noisy roll-outs, noise-free states harvested) moves in the thesis's",
    'direction, by thousandths (sigma = 0.001: ELM 0.964 -> 0.966, GBF 0.944 -> 0.935).',
    'Speed: 100 epochs x 10 roll-outs take 0.16-0.6 s (`benchmarks/coarticulation_speed.py`, one',
    'BLAS thread, shared 2-core machine; 3.5-4.9x faster than one roll-out at a time).',
    '',
    'Noise-free initial fit (`noisy_initial=False`, 1000 epochs, seeds 0 and 1, R^2 at epoch 0 -> 1 -> 1000):',
    'the first noisy batch weighs as much as the initial data and moves the primitive by chance,',
    "e.g. harvest 'rollout', ELM, sigma = 0.0002: 0.950 -> 0.986 -> 0.977 (seed 0) but",
    '0.951 -> 0.969 -> 0.967 (seed 1); at sigma = 0.001: 0.950 -> 0.813 -> 0.751 and 0.951 -> 0.977 -> 0.955.',
    "With harvest 'clean' the GBF diverges at sigma = 0.001 (R^2 -24 and -4600 after 1000 epochs), as",
    'the thesis reports, but the ELM is erratic too (0.93 and 0.68). No setting we tried',
    'makes the ELM converge towards the minimum-jerk path; its best values are early chance jumps.',
    'The ceiling of the noisy-harvest reading: [fig6_6_ceiling](fig6_6_ceiling.md). The extension',
    'that does co-articulate (expected-cost loop, both encodings, the same task):',
    '[fig6_9_expected_cost](fig6_9_expected_cost.md).',
]

if __name__ == "__main__":
    main()
