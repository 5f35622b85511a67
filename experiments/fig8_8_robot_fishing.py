"""Fig. 8.8-8.9: the fishing skill of Sec. 8.4 on a simulated arm, 10 seeded teach-ins.

Each seed simulates one jerky kinesthetic demonstration (``mplearn.robot``), bootstraps
a library from its PCA-plane path for 4 iterations (epsilon = 0.075, Tab. 8.1) and
executes the primitive sequence through the learned task expansion and the IK. The
figure is seed 0. Run with ``OPENBLAS_NUM_THREADS=1``.
"""

import sys
import time

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _results import write  # noqa: E402

from mplearn.robot import FishingSkill, fishing_demonstration, plot_skill  # noqa: E402

SEEDS = range(10)
COLUMNS = ("n_segments_initial", "n_segments", "n_library", "decomposition_rmse", "projection_rmse",
           "tracking_rmse", "hook_rmse", "hook_rmse_initial", "intended_rmse", "intended_rmse_initial")


def main():
    started = time.perf_counter()
    rows, figure = [], None
    for seed in SEEDS:
        skill = FishingSkill(random_state=seed).fit(fishing_demonstration(seed))
        rows.append(skill.evaluate())
        if figure is None:
            figure = plot_skill(skill)
    values = {key: np.array([row[key] for row in rows], dtype=float) for key in COLUMNS}
    extent = 1000 * np.ptp(fishing_demonstration(0).intended, axis=0).max()
    lines = [
        "# Fig. 8.8-8.9: learning how to fish (Sec. 8.4), simulated",
        "",
        "Made by `experiments/fig8_8_robot_fishing.py` in "
        f"{time.perf_counter() - started:.0f} s: {len(rows)} seeded teach-ins of the simulated arm "
        "(`mplearn.robot`: five joints, a 0.35 m rod held at a constant orientation, the hook's "
        f"intended path {extent:.0f} mm across, a 6-9 Hz tremor of 2 mm RMS, a 6 mm out-of-plane wobble "
        "and 1 mm tracker noise), each bootstrapped for 4 iterations with epsilon = 0.075 and the other "
        "Tab. 8.1 values, then executed through the learned task expansion (ELM, 60 neurons) and "
        "damped least-squares IK. Errors in mm, point-wise at equal arc-length steps.",
        "",
        "![fishing](fig8_8_robot_fishing.png)",
        "",
        "| measure | mean ± std over seeds | min | max |",
        "|---|---|---|---|",
    ]
    names = {"n_segments_initial": "segments, straight primitive only (Fig. 8.8a)",
             "n_segments": "segments after 4 iterations (Fig. 8.8b)",
             "n_library": "library size after 4 iterations (Fig. 8.9)",
             "decomposition_rmse": "bootstrapped sequence vs projected demonstration (PCA plane)",
             "projection_rmse": "marker vs its PCA-plane reconstruction",
             "tracking_rmse": "executed hook vs the targets given to task expansion + IK",
             "hook_rmse": "executed hook vs the demonstrated marker",
             "hook_rmse_initial": "the same, executing the straight-primitive sequence (a)",
             "intended_rmse": "executed hook vs the path the teacher meant (no tremor/noise)",
             "intended_rmse_initial": "the same, executing the straight-primitive sequence (a)"}
    for key in COLUMNS:
        v = values[key]
        lines.append(f"| {names[key]} | {v.mean():.2f} ± {v.std():.2f} | {v.min():.2f} | {v.max():.2f} |")
    fewer = int(np.sum(values["n_segments"] < values["n_segments_initial"]))
    smoother = int(np.sum(values["intended_rmse"] < values["intended_rmse_initial"]))
    lines += [
        "",
        "## Beside the thesis",
        "",
        "The thesis shows this experiment on the iCub with one recorded demonstration and gives no "
        "numbers: Fig. 8.8(a) decomposes the demonstration with the straight primitive into many "
        "segments, and 'after 4 iterations of the bootstrapping cycle' Fig. 8.8(b) represents 'the "
        "jerky demonstration by smooth and well-formed movement primitives'; Fig. 8.9 shows the "
        "library. We reproduce both observations on the simulated arm: the bootstrapped sequence "
        f"needs fewer segments than the straight one for {fewer} of {len(rows)} seeds "
        f"({values['n_segments_initial'].mean():.1f} -> {values['n_segments'].mean():.1f} on average), "
        "and the primitives are smooth curves (Fig. 8.9) while the demonstration is jerky. That "
        "compactness is not free: executed, the bootstrapped sequence is closer to the path the "
        f"teacher meant (without tremor and noise) than the straight sequence for only {smoother} of "
        f"{len(rows)} seeds ({values['intended_rmse_initial'].mean():.1f} mm for the straight "
        f"sequence, {values['intended_rmse'].mean():.1f} mm for the bootstrapped one, on average), and "
        "both are held to the same error margin against the recorded marker (0.075 of the drawing "
        "size), so their errors there are alike. The thesis claims no accuracy gain here either.",
        "",
        "What is simulated and what is not: the robot (a five-joint arm with iCub-like link "
        "lengths, not the iCub's seven joints and torso), the teacher's guidance and the marker "
        "tracker. The architecture above them (PCA plane, bootstrapped primitive sequence, "
        "learned task expansion to the end-effector pose, inverse kinematics) is the one of "
        "Fig. 8.7, run as it would run on recorded data.",
    ]
    write("fig8_8_robot_fishing", lines, figure)


if __name__ == "__main__":
    main()
