"""``mplearn robot``: the robotic application of Sec. 8.4 on a simulated arm."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mplearn.cli._common import JsonOption, emit, seed_option

robot_app = typer.Typer(no_args_is_help=True,
                        help="The robotic application of Sec. 8.4 on a simulated arm holding a fishing rod.")


@robot_app.command("fish")
def fish(
        iterations: int = typer.Option(4, "--iterations", "-n", help="Bootstrapping cycles (Sec. 8.4.2: 4)."),
        error_margin: float = typer.Option(0.075, "--error-margin", help="epsilon of Tab. 8.1 for Sec. 8.4."),
        seed: int = seed_option("Seed of the simulated teach-in and of the learning."),
        plot: Optional[Path] = typer.Option(None, "--plot", help="Write Fig. 8.8-8.9 as a picture (.png/.pdf/.svg)."),
        as_json: bool = JsonOption):
    """Teach the arm to fish by a simulated kinesthetic demonstration, learn the skill, run it.

    The marker path is projected on its PCA plane, a library is bootstrapped from the
    straight primitive, and the resulting primitive sequence is executed through the
    learned task expansion and inverse kinematics. Errors are in millimetres.
    """
    from mplearn.robot import FishingSkill, fishing_demonstration
    if iterations < 1:
        raise ValueError(f"--iterations must be >= 1, got {iterations}")
    skill = FishingSkill(iterations, error_margin=error_margin, random_state=seed)
    skill.fit(fishing_demonstration(seed))
    document = skill.evaluate()
    if plot is not None:
        from mplearn.plot import save_figure
        from mplearn.robot import plot_skill
        save_figure(plot_skill(skill), plot)
        document["plot"] = str(plot)
    lines = [f"segments: {document['n_segments_initial']} with the straight primitive, "
             f"{document['n_segments']} after {iterations} iterations (library of {document['n_library']})",
             f"hook RMSE {document['hook_rmse']:.1f} mm against the demonstration, "
             f"{document['intended_rmse']:.1f} mm against the intended path",
             f"task expansion + IK tracking {document['tracking_rmse']:.1f} mm, "
             f"PCA projection {document['projection_rmse']:.1f} mm"]
    if plot is not None:
        lines.append(f"wrote {plot}")
    emit(document, as_json, lines)
