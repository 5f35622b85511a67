"""Sec. 3.6 / Fig. 3.12 on the iCub: a 3-D reaching motion around an obstacle, L_q vs L_P vs L_ELM.

The thesis records three kinesthetic demonstrations on the iCub (542-644 samples,
metres): from the right of a small tower, over its top, to its left. The recordings
are not public, so the teach-ins are simulated on the iCub model (``iCubGazeboV2_5``
from ``icub-models``, torso and right arm, 10 joints; ``mplearn.robot``): the hand
guided along minimum-jerk paths around the tower with a slight tremor, the joint
angles recorded at 100 Hz, the hand positions taken from them by forward kinematics.
Each candidate's NiVF (R = 100, eps_RR = 1e-5 for the field and L_ELM, the thesis's
Omega) is learned from them; its reproductions from the demonstrations' starts and
from 75 random starts are executed by the iCub through IK. ``--seeds N`` seeds (default
10; teach-ins, networks and starts together), mean ± std. Writes ``docs/results/sec3_6_three_dimensions.md``,
``.png`` (Fig. 3.12) and ``sec3_6_icub_postures.png``. Run with
``nice -n 10 python experiments/sec3_6_three_dimensions.py`` (a plain shell).
"""

from __future__ import annotations

import time

import numpy as np

from _nivf_common import RESULTS, header
from _results import write
from mplearn.plot import save_figure
from mplearn.robot import (
    REACHABLE_OMEGA,
    TASK_ROTATION,
    ReachingSkill,
    Robot,
    obstacle_demonstrations,
    plot_postures,
    plot_reaching,
)
from mplearn.stable import reproduce, trajectory_error

CANDIDATES = (("L_q", "quadratic"), ("L_P", "pquadratic"), ("L_ELM", "elm"))
COLUMNS = (("e_traj_whole", "E_traj", 4), ("e_rev_whole", "E_rev", 4), ("e_traj", "E_traj stop rule", 4), ("violation", "M", 3), ("stability_ratio", "converged, 75 executed starts", 2),
           ("stability_ratio_omega", "converged, 75 starts in all of Omega", 2), ("ik_rmse_mm", "IK RMS [mm]", 4),
           ("ik_max_mm", "IK max [mm]", 3), ("ik_share_over_1mm", "samples > 1 mm", 4), ("joint_limit_margin_rad", "joint-limit margin [rad]", 4),
           ("joint_speed_used", "speed used", 2), ("time_scaling", "time scaling", 3),
           ("seconds", "seconds", 1), ("cpu_seconds", "CPU seconds", 1))


def mean_std(values, digits):
    values = np.asarray(values, dtype=float)
    return f"{values.mean():.{digits}f} ± {values.std():.{digits}f}"


def whole_horizon(skill) -> tuple[float, float]:
    """E_traj (Eq. 3.22) both ways of the field's reproductions from the demos' starts, run
    over the whole horizon (5 times the longest demo, as ``evaluate_field``), not executed."""
    with np.errstate(all="ignore"):
        paths = reproduce(skill.model_.control, skill.demos_, tolerance=0.0)
    return trajectory_error(paths, skill.demos_), trajectory_error(paths, skill.demos_, reverse=True)


def worst_execution(skill, runs) -> dict:
    """What the Departures line says of a fitted skill's execution farthest from its reproduced path."""
    paths, executions = runs["demo"] + runs["random"], runs["executions"]
    worst = max(range(len(executions)), key=lambda i: executions[i]["position_error"].max())
    errors, n_demo = executions[worst]["position_error"], len(runs["demo"])
    return {"demo": worst + 1 if worst < n_demo else None, "n_random": len(runs["random"]),
            "start": (paths[worst][0] - skill.model_.target_).tolist(),
            "converged": None if worst < n_demo else bool(runs["converged"][worst - n_demo]),
            "max_mm": 1000 * float(errors.max()), "share_over_1mm": float(np.mean(errors > 0.001)),
            "others": int(sum(e["position_error"].max() <= 0.001 for i, e in enumerate(executions) if i != worst)),
            "n_others": len(executions) - 1}


def worst_run_note(facts: dict, label: str, seed: int) -> str:
    """The Departures line on the worst execution of the table (:func:`worst_execution`)."""
    start = facts["start"]
    which = (f"its reproduction of demonstration {facts['demo']}" if facts["demo"] else
             f"one of its {facts['n_random']} random starts, at (x, y, z) = "
             f"({start[0]:.3f}, {start[1]:.3f}, {start[2]:.3f}) m relative to the target")
    field = ("" if facts["demo"] else
             ", while the field's run itself " + ("converges" if facts["converged"] else "does NOT converge"))
    others_text = (f"All {facts['others']} other runs" if facts["others"] == facts["n_others"] else
                   f"{facts['others']} of the other {facts['n_others']} runs")
    low, high = REACHABLE_OMEGA
    return (f"- Where the executed hand leaves the reproduced path, it is the IK, not the field: {label} seed "
            f"{seed} has {which} (`REACHABLE_OMEGA` spans [{low[0]}, {high[0]}] × [{low[1]}, {high[1]}] × "
            f"[{low[2]}, {high[2]}] m); the IK's hand stays up to {facts['max_mm']:.0f} mm from the field's "
            f"path, beyond 1 mm for {facts['share_over_1mm']:.1%} of that run's samples (a posture damped least "
            f"squares does not leave){field}. {others_text} of that model follow within 1 mm. (The robot "
            "module's IK owns the fix.)")


def main(n_seeds: int = 10):
    seeds = range(n_seeds)
    started = time.perf_counter()
    robot = Robot()
    rows = {name: [] for _, name in CANDIDATES}
    pipeline = []
    figure_skills, figure_results = [], []
    for seed in seeds:
        began, cpu_began = time.perf_counter(), time.process_time()
        demos = obstacle_demonstrations(seed, robot=robot)
        for label, name in CANDIDATES:
            cpu = time.process_time()
            skill = ReachingSkill(name, robot=robot, random_state=seed).fit(demos)
            result = skill.evaluate(return_runs=True)
            result["worst_execution"] = worst_execution(skill, result["runs"])
            if seed != 0:  # the figures show seed 0's runs
                del result["runs"]
            result["cpu_seconds"] = time.process_time() - cpu
            result["e_traj_whole"], result["e_rev_whole"] = whole_horizon(skill)
            rows[name].append(result)
            if seed == 0:
                figure_skills.append(skill)
                figure_results.append(result)
            print(seed, label, {k: round(result[k], 4) for k, _, _ in COLUMNS}, flush=True)
        pipeline.append((time.perf_counter() - began, time.process_time() - cpu_began))
    save_figure(plot_reaching(figure_skills, figure_results), RESULTS / "sec3_6_three_dimensions.png")
    execution = figure_results[-1]["runs"]["executions"][0]
    q = execution["q"]
    ax = plot_postures(robot, q[np.linspace(0, len(q) - 1, 5).astype(int)], path=execution["reached"],
                       frame=TASK_ROTATION, title="iCubGazeboV2_5 executing L_ELM's reproduction of "
                                                  "demonstration 1 (5 postures, task frame)")
    ax.view_init(elev=18, azim=35)
    save_figure(ax.figure, RESULTS / "sec3_6_icub_postures.png")
    n_samples = ", ".join(str(len(d.t)) for d in obstacle_demonstrations(0, robot=robot))
    low, high = REACHABLE_OMEGA
    lines = ["# Sec. 3.6: a 3-D motion around an obstacle, learned and executed on the iCub model", "",
             header("sec3_6_three_dimensions.py"), "",
             f"Made in {time.perf_counter() - started:.0f} s on a shared 2-core machine: {n_seeds} seeds, "
             f"each three teach-ins simulated on `{robot.name}` (chain `{robot.chain}`, {robot.n_joints} joints: "
             "torso and right arm; joint speed limit 100°/s), seed 0 with "
             f"{n_samples} samples at 100 Hz (the thesis's: 542-644). The field learns the hand positions that "
             "the recorded joint angles give (forward kinematics), in the task frame relative to the target "
             "(x forwards, y left, z up). R = 100, ε_RR = 1e-5 for the field and for L_ELM, Omega = "
             "[-0.05, 0.1] × [-0.5, 0.25] × [-0.05, 0.2] m as in the thesis. 'converged': share of the random "
             "starts ending within 1 mm of the target. E_traj: Eq. (3.22), the field's reproductions from the "
             "demos' starts over the whole horizon (5 times the longest demo; the reading of nivf_speed.md), "
             "E_rev the same demonstration -> reproduction; 'stop rule': the executed reproductions, stopped "
             "below 1 mm/s (Alg. 4.3), the reading of this page before. "
             "Every reproduction, from the three demonstrations' starts and from the 75 random starts, is "
             "executed by the iCub through IK (damped least squares, joint limits clamped, the speed limits "
             "kept by slowing down: 'time scaling' is the slowest execution's duration over the field's); "
             "'IK' is the distance of the executed hand to the reproduced path over every executed sample.",
             "", "![fig 3.12](sec3_6_three_dimensions.png)", "", "![the iCub](sec3_6_icub_postures.png)", "",
             "| candidate | " + " | ".join(title for _, title, _ in COLUMNS) + " |",
             "|---|" + "---|" * len(COLUMNS)]
    for label, name in CANDIDATES:
        cells = [mean_std([r[key] for r in rows[name]], digits) for key, _, digits in COLUMNS]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    all_rows = [r for name in rows for r in rows[name]]
    worst_ik = max(r["ik_rmse_mm"] for r in all_rows)
    worst_max = max(r["ik_max_mm"] for r in all_rows)
    worst_share = max(r["ik_share_over_1mm"] for r in all_rows)
    worst_label, worst_seed = max(((label, seed) for label, name in CANDIDATES for seed in seeds),
                                  key=lambda k: rows[dict(CANDIDATES)[k[0]]][k[1]]["ik_max_mm"])
    wall, cpu = np.array(pipeline).T
    margin = min(r["joint_limit_margin_rad"] for r in all_rows)
    converged = all(r["stability_ratio"] == 1.0 for r in all_rows)
    e_traj = {name: np.mean([r["e_traj_whole"] for r in rows[name]]) for _, name in CANDIDATES}
    lowest = min(e_traj, key=e_traj.get)
    lines += [
        "", "## Beside the thesis", "",
        "| | thesis (Fig. 3.12, iCub recordings) | ours (iCub model, simulated teach-ins) |",
        "|---|---|---|",
        "| L_q | 'not able to capture the complex shape' | E_traj "
        f"{e_traj['quadratic']:.4f}: cuts the corner to the target |",
        f"| L_P | 'a better performance' | E_traj {e_traj['pquadratic']:.4f} |",
        f"| L_ELM | 'a good estimate' | E_traj {e_traj['elm']:.4f}"
        f"{', the lowest' if lowest == 'elm' else ''} |",
        "| 75 random starts (Fig. 3.12(b), L_ELM) | all converge | "
        f"{'all converge for every candidate and seed' if converged else 'NOT all converge'} |",
        f"| executed by the robot | yes (no numbers) | IK RMS at most {worst_ik:.4f} mm per candidate and seed "
        f"(target 1 mm); the largest single deviation {worst_max:.1f} mm, at most {worst_share:.2%} of the "
        f"samples beyond 1 mm (the worst: {worst_label}, seed {worst_seed}; see Departures); joint limits "
        f"never left (smallest margin {margin:.4f} rad) |",
        f"| pipeline (teach-ins, 3 candidates, 78 executions each) | - | {wall.mean():.0f} ± {wall.std():.0f} s "
        f"wall-clock per seed on the shared machine, {cpu.mean():.0f} ± {cpu.std():.0f} s of CPU (one thread) |",
        "", "## Departures", "",
        "- The demonstrations are simulated on the iCub model, not recorded: the thesis's recordings are not "
        "public. Load a real recording with `mplearn.robot.load_recording` (CSV: `t`, `demo`, the 10 joint "
        "angles in rad and/or the marker `x, y, z` in m) or `mplearn robot kinesthetic --recording FILE`.",
        f"- The iCub's right hand does not reach all of the thesis's Omega (0.75 m wide; the hand reaches about "
        "0.57 m across at the table, with the torso). The fields are stabilised on the thesis's Omega "
        "('converged, 75 starts in all of Omega', not executed), and the executed random starts are drawn in "
        f"the part the hand reaches, [{low[0]}, {high[0]}] × [{low[1]}, {high[1]}] × [{low[2]}, {high[2]}] m "
        "relative to the target (`REACHABLE_OMEGA`).",
        "- The iCub's Cartesian controller (Pattacini et al. 2010) is replaced by damped least-squares IK on "
        "the URDF's kinematics (pinocchio); a joint that reaches its limit is held there, so the "
        "smallest margin can be 0 (at the limit, never beyond it).",
        worst_run_note(rows[dict(CANDIDATES)[worst_label]][worst_seed]["worst_execution"], worst_label, worst_seed),
    ]
    write("sec3_6_three_dimensions", lines)


if __name__ == "__main__":
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds: teach-ins, networks and starts (thesis: 10)")
    main(parser.parse_args().seeds)
