"""``mplearn robot``: the robot applications of Sec. 3.6 and 8.4 on a robot from its URDF (default the iCub)."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from mplearn._errors import MplearnValueError
from mplearn._extras import require_extra
from mplearn.cli._common import JsonOption, bounded_int_option, default_of, emit, seed_option
from mplearn.robot import FishingSkill, ReachingSkill, obstacle_demonstrations
from mplearn.stable import LYAPUNOV_CANDIDATES

robot_app = typer.Typer(no_args_is_help=True,
                        help="The robot applications of the thesis (Sec. 3.6 and 8.4) on the iCub model or "
                             "on a robot from its URDF.")

UrdfOption = typer.Option(None, "--urdf", help="A URDF file or an icub-models robot name (default iCubGazeboV2_5).")
ChainOption = typer.Option(None, "--chain", help="BASE:TIP links of the chain (iCub default: root_link:r_hand, "
                                                 "torso and right arm).")


def _recording_option(what: str):
    return typer.Option(None, "--recording", help=f"A real recording of {what} as CSV (t, an optional demo, the "
                                                  "chain's joint angles in rad and/or x,y,z in m) instead of the "
                                                  "simulated teach-in.")


def _plot_option(figures: str, motion: str):
    return typer.Option(None, "--plot", help=f"Write {figures} (and FILE_robot: the robot at postures of {motion}).")


def _robot_fields(robot) -> dict:
    return {"robot": robot.name, "chain": robot.chain, "n_joints": robot.n_joints, "joints": robot.joint_names}


def _plot_path(plot: Path, suffix: str) -> Path:
    return plot.with_name(f"{plot.stem}_{suffix}{plot.suffix}")


def _parse_tool(tool: str | None):
    if tool is None:
        return None
    try:
        values = [float(v) for v in tool.split(",")]
    except ValueError:
        values = []
    if len(values) != 3:
        raise MplearnValueError(f"--tool must be three numbers X,Y,Z in metres, got {tool!r}")
    return values


@robot_app.command("fish")
def fish(
        iterations: int = bounded_int_option(default_of(FishingSkill, "iterations"), "--iterations", "-n",
                                             help="Bootstrapping cycles (Sec. 8.4.2: 4).", limit="ITERATIONS"),
        error_margin: float = typer.Option(default_of(FishingSkill, "error_margin"), "--error-margin",
                                           help="epsilon of Tab. 8.1 for Sec. 8.4."),
        urdf: str | None = UrdfOption,
        chain: str | None = ChainOption,
        tool: str | None = typer.Option(None, "--tool", help="The hook in the tip link's frame, X,Y,Z in metres "
                                                             "(iCub default: the rod of ICUB_ROD; else the tip)."),
        recording: Path | None = _recording_option("the fishing teach-in"),
        seed: int = seed_option("Seed of the simulated teach-in and of the learning."),
        plot: Path | None = _plot_option("Fig. 8.8-8.9", "the executed skill"),
        as_json: bool = JsonOption):
    """Teach the robot to fish by a kinesthetic demonstration, learn the skill, run it (Sec. 8.4).

    The marker path is projected on its PCA plane, a library is bootstrapped from the
    straight primitive, and the resulting primitive sequence is executed through the
    learned task expansion and inverse kinematics. Errors are in millimetres.
    """
    from mplearn.robot import ICUB_ROD, Robot, fishing_demonstration, load_recording
    from mplearn.robot._icub import is_icub_arm
    require_extra("robot", "mplearn robot fish")
    if not error_margin > 0:
        raise MplearnValueError(f"--error-margin must be a positive number, got {error_margin}")
    started = time.perf_counter()
    offset = _parse_tool(tool)
    robot = Robot(urdf, chain)
    if offset is None and is_icub_arm(robot):
        offset = ICUB_ROD
    robot = Robot(urdf, chain, tool=offset)
    demo = load_recording(recording, robot)[0] if recording is not None else fishing_demonstration(seed, robot=robot)
    skill = FishingSkill(iterations, error_margin=error_margin, robot=robot, random_state=seed).fit(demo)
    document = {**_robot_fields(robot), "tool": [float(v) for v in robot.tool], **skill.evaluate()}
    if plot is not None:
        _plot_fishing(skill, plot)
        document["plot"] = [str(plot), str(_plot_path(plot, "robot"))]
    document["seconds"] = time.perf_counter() - started
    lines = [f"{robot.name}, chain {robot.chain} ({robot.n_joints} joints)",
             f"segments: {document['n_segments_initial']} with the straight primitive, "
             f"{document['n_segments']} after {iterations} iterations (library of {document['n_library']})",
             f"hook RMSE {document['hook_rmse_mm']:.1f} mm against the demonstration"
             + (f", {document['intended_rmse_mm']:.1f} mm against the intended path" if "intended_rmse_mm" in document
                else ""),
             f"stages: PCA {document['projection_rmse_mm']:.1f} mm, decomposition "
             f"{document['decomposition_rmse_mm']:.1f} mm, task expansion {document['expansion_rmse_mm']:.1f} mm, "
             f"IK {document['ik_rmse_mm']:.3f} mm RMS",
             f"joint-limit margin {document['joint_limit_margin_rad']:.3f} rad, speed used "
             f"{document['joint_speed_used']:.0%}; {document['seconds']:.1f} s"]
    if plot is not None:
        lines.append(f"wrote {', '.join(document['plot'])}")
    emit(document, as_json, lines)


def _plot_fishing(skill, plot: Path) -> None:
    import numpy as np

    from mplearn.plot import save_figure
    from mplearn.robot import TASK_ROTATION, plot_postures, plot_skill
    from mplearn.robot._icub import is_icub_arm
    run = skill.execute()
    save_figure(plot_skill(skill, run), plot)
    q = run["ik"]["q"]
    ax = plot_postures(skill.robot_, q[np.linspace(0, len(q) - 1, 4).astype(int)], path=run["hook"],
                       frame=TASK_ROTATION if is_icub_arm(skill.robot_) else None)
    ax.view_init(elev=18, azim=35)
    save_figure(ax.figure, _plot_path(plot, "robot"))


@robot_app.command("kinesthetic")
def kinesthetic(
        lyapunov: list[str] = typer.Option(list(LYAPUNOV_CANDIDATES), "--lyapunov",
                                           help="Candidates to learn (repeat the option)."),
        starts: int = typer.Option(default_of(ReachingSkill, "n_starts"), "--starts",
                                   help="Random starts in Omega (Fig. 3.12(b): 75)."),
        rate: float = typer.Option(default_of(obstacle_demonstrations, "rate"), "--rate",
                                   help="Samples per second of the simulated teach-ins (the "
                                        "thesis's 542-644 samples: 100)."),
        recording: Path | None = _recording_option("the three teach-ins around the obstacle"),
        seed: int = seed_option("Seed of the simulated teach-ins, the networks and the random starts."),
        plot: Path | None = _plot_option("Fig. 3.12", "an executed reproduction"),
        as_json: bool = JsonOption):
    """Learn the 3-D reaching motion around an obstacle of Sec. 3.6 on the iCub and execute it.

    Three kinesthetic teach-ins (simulated on the iCub, or a recording) are learned by
    an NiVF with each Lyapunov candidate; every reproduction, from the demonstrations'
    starts and from random starts in Omega, is executed by the iCub's torso and right
    arm through inverse kinematics.
    """
    from mplearn.robot import Robot, load_recording
    require_extra("robot", "mplearn robot kinesthetic")
    for name in lyapunov:
        if name not in LYAPUNOV_CANDIDATES:
            raise MplearnValueError(f"--lyapunov must be one of {list(LYAPUNOV_CANDIDATES)}, got {name!r}")
    if starts < 1:
        raise MplearnValueError(f"--starts must be >= 1, got {starts}")
    started = time.perf_counter()
    robot = Robot()
    demos = (load_recording(recording, robot) if recording is not None
             else obstacle_demonstrations(seed, robot=robot, rate=rate))
    skills, results = [], []
    for name in lyapunov:
        skill = ReachingSkill(name, n_starts=starts, robot=robot, random_state=seed).fit(demos)
        skills.append(skill)
        results.append(skill.evaluate(return_runs=plot is not None))
    candidates = [{k: v for k, v in r.items() if k != "runs"} for r in results]
    document = {**_robot_fields(robot), "n_demos": len(demos), "n_samples": [len(d.t) for d in demos],
                "candidates": candidates,
                "stability_ratio": min(c["stability_ratio"] for c in candidates),
                "ik_rmse_mm": max(c["ik_rmse_mm"] for c in candidates),
                "ik_max_mm": max(c["ik_max_mm"] for c in candidates),
                "joint_limit_margin_rad": min(c["joint_limit_margin_rad"] for c in candidates)}
    if plot is not None:
        _plot_reaching(skills, results, plot)
        document["plot"] = [str(plot), str(_plot_path(plot, "robot"))]
    document["seconds"] = time.perf_counter() - started
    lines = [f"{robot.name}, chain {robot.chain} ({robot.n_joints} joints), {len(demos)} demonstrations"]
    lines += [f"{c['lyapunov']:>10}: E_traj {c['e_traj']:.4f}, {c['stability_ratio']:.0%} of {starts} starts "
              f"converge, IK {c['ik_rmse_mm']:.3f} mm RMS (max {c['ik_max_mm']:.3f}), joint-limit margin "
              f"{c['joint_limit_margin_rad']:.3f} rad, {c['seconds']:.1f} s" for c in candidates]
    if plot is not None:
        lines.append(f"wrote {', '.join(document['plot'])}")
    emit(document, as_json, lines)


def _plot_reaching(skills, results, plot: Path) -> None:
    import numpy as np

    from mplearn.plot import save_figure
    from mplearn.robot import TASK_ROTATION, plot_postures, plot_reaching
    save_figure(plot_reaching(skills, results), plot)
    execution = results[-1]["runs"]["executions"][0]
    q = execution["q"]
    ax = plot_postures(skills[-1].robot_, q[np.linspace(0, len(q) - 1, 4).astype(int)], path=execution["reached"],
                       frame=TASK_ROTATION)
    ax.view_init(elev=18, azim=35)
    save_figure(ax.figure, _plot_path(plot, "robot"))
