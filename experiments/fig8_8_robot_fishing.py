"""Fig. 8.8-8.9: the fishing skill of Sec. 8.4 on the iCub model, 10 seeded teach-ins.

Each seed simulates one jerky kinesthetic demonstration on ``iCubGazeboV2_5``
(``mplearn.robot``: torso and right arm, 10 joints, the rod's hook as the tool
point), bootstraps a library from its PCA-plane path for 4 iterations
(epsilon = 0.075, Tab. 8.1) and executes the primitive sequence through the learned
task expansion and the IK on the iCub. The figures are seed 0. Writes
``docs/results/fig8_8_robot_fishing.md``, ``.png`` and ``fig8_8_icub_postures.png``.
Run with ``nice -n 10 python experiments/fig8_8_robot_fishing.py`` in a plain shell.
"""

import os
import sys
import time

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _results import RESULTS, write
from mplearn.plot import save_figure
from mplearn.robot import ICUB_ROD, TASK_ROTATION, FishingSkill, Robot, fishing_demonstration, plot_postures, plot_skill

SEEDS = range(10)
NAMES = {"n_segments_initial": "segments, straight primitive only (Fig. 8.8a)",
         "n_segments": "segments after 4 iterations (Fig. 8.8b)",
         "n_library": "library size after 4 iterations (Fig. 8.9)",
         "projection_rmse_mm": "1. marker vs its PCA-plane reconstruction [mm]",
         "decomposition_rmse_mm": "2. bootstrapped sequence vs projected demonstration (PCA plane) [mm]",
         "expansion_rmse_mm": "3. hook of the expanded hand pose vs the 3-D target [mm]",
         "ik_rmse_mm": "4. executed hook vs the hook commanded to the IK, RMS [mm]",
         "ik_max_mm": "4. the same, largest [mm]",
         "hook_rmse_mm": "all: executed hook vs the demonstrated marker [mm]",
         "hook_rmse_initial_mm": "all: the same, executing the straight-primitive sequence (a) [mm]",
         "intended_rmse_mm": "all: executed hook vs the path the teacher meant (no tremor/noise) [mm]",
         "intended_rmse_initial_mm": "all: the same, executing the straight-primitive sequence (a) [mm]",
         "joint_limit_margin_rad": "smallest joint-limit margin [rad]",
         "joint_range_used": "largest share of a joint's half-range used",
         "joint_speed_used": "largest share of a joint's speed limit used",
         "seconds": "pipeline: teach-in, learning, execution [s]"}


def main():
    started = time.perf_counter()
    robot = Robot(tool=ICUB_ROD)
    rows = []
    for seed in SEEDS:
        began = time.perf_counter()
        skill = FishingSkill(robot=robot, random_state=seed).fit(fishing_demonstration(seed, robot=robot))
        row = skill.evaluate()
        row["seconds"] = time.perf_counter() - began
        rows.append(row)
        print(seed, {k: round(row[k], 3) for k in NAMES}, flush=True)
        if seed == 0:
            run = skill.execute()
            figure = plot_skill(skill, run)
            q = run["ik"]["q"]
            ax = plot_postures(robot, q[np.linspace(0, len(q) - 1, 5).astype(int)], path=run["hook"],
                               frame=TASK_ROTATION, title="iCubGazeboV2_5 fishing: 5 postures of the executed "
                                                          "skill, the rod to the hook (task frame)")
            ax.view_init(elev=18, azim=35)
            save_figure(ax.figure, RESULTS / "fig8_8_icub_postures.png")
    values = {key: np.array([row[key] for row in rows], dtype=float) for key in NAMES}
    demo = fishing_demonstration(0, robot=robot)
    extent = 1000 * np.ptp(demo.intended, axis=0).max()
    lines = [
        "# Fig. 8.8-8.9: learning how to fish (Sec. 8.4) on the iCub model",
        "",
        "Made by `python experiments/fig8_8_robot_fishing.py` "
        f"(OPENBLAS_NUM_THREADS {os.environ.get('OPENBLAS_NUM_THREADS', 'not set')}) in "
        f"{time.perf_counter() - started:.0f} s on a shared 2-core machine: {len(rows)} seeded teach-ins "
        f"simulated on `{robot.name}` (chain `{robot.chain}`, {robot.n_joints} joints: torso and right arm; a "
        "0.35 m rod in the hand, its hook the tool point, held at a constant orientation; joint speed limit "
        f"100°/s), the hook's intended path {extent:.0f} mm across, a 6-9 Hz tremor of 2 mm RMS, a 6 mm "
        f"out-of-plane wobble, 1 mm tracker noise, recorded at {demo.rate:.0f} Hz (the cameras' rate; "
        f"{len(demo.t)} samples). Each is bootstrapped for 4 iterations with epsilon = 0.075 and the other "
        "Tab. 8.1 values (given explicitly: `FISHING_BOOTSTRAP`), then executed through the learned task "
        "expansion (ELM, 60 neurons: marker -> hand position and orientation) and damped least-squares IK "
        "on the iCub's 10 joints (position and orientation of the hand). Errors of the hook path in mm at "
        "every stage of Fig. 8.7; 'all' errors point-wise at equal arc-length steps.",
        "",
        "![fishing](fig8_8_robot_fishing.png)",
        "",
        "![the iCub fishing](fig8_8_icub_postures.png)",
        "",
        "| measure | mean ± std over seeds | min | max |",
        "|---|---|---|---|",
    ]
    for key, name in NAMES.items():
        v = values[key]
        lines.append(f"| {name} | {v.mean():.3f} ± {v.std():.3f} | {v.min():.3f} | {v.max():.3f} |")
    fewer = int(np.sum(values["n_segments"] < values["n_segments_initial"]))
    smoother = int(np.sum(values["intended_rmse_mm"] < values["intended_rmse_initial_mm"]))
    lines += [
        "",
        "## Beside the thesis",
        "",
        "| | thesis (iCub, one recorded demonstration) | ours (iCub model, 10 simulated teach-ins) |",
        "|---|---|---|",
        "| Fig. 8.8(a): straight primitive only | many segments | "
        f"{values['n_segments_initial'].mean():.1f} ± {values['n_segments_initial'].std():.1f} segments |",
        "| Fig. 8.8(b): after 4 iterations | 'smooth and well-formed' primitives, compact | "
        f"{values['n_segments'].mean():.1f} ± {values['n_segments'].std():.1f} segments, fewer for {fewer} of "
        f"{len(rows)} seeds |",
        "| Fig. 8.9: library | a few primitives | "
        f"{values['n_library'].mean():.1f} ± {values['n_library'].std():.1f} primitives |",
        "| IK on the iCub | the iCub's Cartesian controller, no numbers | "
        f"{values['ik_rmse_mm'].mean():.4f} mm RMS (largest {values['ik_max_mm'].max():.3f} mm), joint limits "
        f"kept (smallest margin {values['joint_limit_margin_rad'].min():.3f} rad), at most "
        f"{values['joint_speed_used'].max():.0%} of the speed limit |",
        "| hook-path errors per stage | not given | see the table above |",
        "",
        "The thesis gives no numbers for this experiment. We reproduce both observations: the "
        "bootstrapped sequence is more compact than the straight one, and the primitives are smooth curves "
        "(Fig. 8.9) while the demonstration is jerky. That compactness is not free: executed, the "
        "bootstrapped sequence is closer to the path the teacher meant than the straight sequence for "
        f"{smoother} of {len(rows)} seeds ({values['intended_rmse_initial_mm'].mean():.1f} mm for the straight "
        f"sequence, {values['intended_rmse_mm'].mean():.1f} mm for the bootstrapped one, on average); both "
        "are held to the same error margin against the recorded marker (0.075 of the drawing size). The "
        "thesis claims no accuracy gain here either. The largest error of the architecture is the "
        "decomposition's (stage 2, bounded by the error margin), then the PCA plane's (stage 1: the "
        "teacher's out-of-plane wobble) and the task expansion's (stage 3); the IK adds almost nothing.",
        "",
        "What is simulated and what is not: the teacher's guidance and the marker tracker (the recording is "
        "not public), and the robot is the iCub's URDF, not the real iCub. A real teach-in loads with "
        "`mplearn.robot.load_recording` (CSV: `t`, the 10 joint angles in rad and/or the marker `x, y, z` in "
        "m) or `mplearn robot fish --recording FILE`; another robot with `--urdf FILE --chain BASE:TIP "
        "--tool X,Y,Z`. The architecture above them (PCA plane, bootstrapped primitive sequence, learned "
        "task expansion to the hand's pose, inverse kinematics) is the one of Fig. 8.7.",
    ]
    write("fig8_8_robot_fishing", lines, figure)


if __name__ == "__main__":
    main()
