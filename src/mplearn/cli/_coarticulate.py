"""``mplearn coarticulate``: create a primitive by co-articulation of strokes (Ch. 6)."""

from __future__ import annotations

import math
from typing import Any

import typer

from mplearn._errors import MplearnValueError
from mplearn.cli._common import JsonOption, QuietOption, bounded_int_option, default_of, emit, progress, seed_option
from mplearn.coarticulation import Coarticulation, ExpectedCostRefinement
from mplearn.trajectory import MAX_MAGNITUDE


def _point(option: str, text: str) -> list[float]:
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 2 or not all(math.isfinite(v) and abs(v) <= MAX_MAGNITUDE for v in values):
        raise MplearnValueError(f"{option} must be two finite numbers X,Y within ±{MAX_MAGNITUDE:g}, got {text!r}")
    return values


def coarticulate(
        via: list[str] = typer.Option(..., "--via", help="A via point X,Y (repeat for several)."),
        start: str = typer.Option("-1,0", "--start", help="Start point A as X,Y."),
        goal: str = typer.Option("0,0", "--goal", help="Goal point as X,Y (the task's C)."),
        encoding: str = typer.Option(default_of(Coarticulation, "encoding"), "--encoding",
                                     help="Forcing term: elm (global, Eq. 6.2) "
                                          "or gbf (local, Eq. 6.1)."),
        epochs: int = bounded_int_option(default_of(Coarticulation, "n_epochs"), "--epochs",
                                         help="Epochs of exploration and refinement.",
                                         limit="ITERATIONS"),
        noise: float | None = typer.Option(
            None, "--noise", help=f"sigma of the signal-dependent noise (default "
                                  f"{default_of(ExpectedCostRefinement, 'noise'):g} for expected, on the command; "
                                  f"{default_of(Coarticulation, 'noise'):g} for text, Eq. 6.4)."),
        rollouts: int | None = bounded_int_option(
            None, "--rollouts", limit="ROLLOUTS",
            help=f"M roll-outs (text, default {default_of(Coarticulation, 'n_rollouts')}) or candidate "
                 f"read-outs (expected, default {default_of(ExpectedCostRefinement, 'n_rollouts')}) per epoch."),
        loop: str = typer.Option("expected", "--loop", help="expected: candidate read-outs scored by the mean "
                                                            "task error of their noisy roll-outs (extension, "
                                                            "signal-dependent command noise); text: the loop "
                                                            "of Fig. 6.2 as specified."),
        samples: int = bounded_int_option(default_of(ExpectedCostRefinement, "n_samples"), "--samples",
                                          help="Noisy roll-outs per candidate (--loop expected).", limit="ROLLOUTS"),
        settle: float = typer.Option(default_of(ExpectedCostRefinement, "settle"), "--settle",
                                     help="Seconds after the end at which the goal must still be held: "
                                          "the weight of arriving at rest (--loop expected; 0.1 is the "
                                          "earlier reading)."),
        seed: int = seed_option("Seed of the ELM draw and the noise."),
        as_json: bool = JsonOption, quiet: bool = QuietOption):
    """Refine a DMP learned from straight strokes and compare it with minimum jerk (Ch. 6).

    The initial data are straight minimum-jerk strokes start -> via points -> goal that
    stop at every via point, passed at evenly spaced times. ``--loop expected`` (the
    default) moves the read-out towards the candidates whose noisy roll-outs pass the
    via points and reach the goal best on average; ``--loop text`` refines the DMP on
    its own noisy roll-outs as Fig. 6.2 specifies. Reports R^2 of the noise-free
    primitive to the minimum-jerk trajectory through the same points (Eq. 6.5), its
    distance to the goal and when it passes each via point (fraction of the duration),
    after every epoch in ``history``.
    """
    import numpy as np

    from mplearn.coarticulation import LOOPS
    if loop not in LOOPS:
        raise MplearnValueError(f"--loop must be one of {LOOPS}, got {loop!r}")
    defaults = Coarticulation if loop == "text" else ExpectedCostRefinement
    if noise is None:
        noise = default_of(defaults, "noise")
    if rollouts is None:
        rollouts = default_of(defaults, "n_rollouts")
    points = np.array([_point("--start", start)] + [_point("--via", v) for v in via] + [_point("--goal", goal)])
    if loop == "text":
        model = Coarticulation(encoding, n_epochs=epochs, n_rollouts=rollouts, noise=noise, random_state=seed)
    else:
        model = ExpectedCostRefinement(encoding, n_epochs=epochs, n_rollouts=rollouts, n_samples=samples,
                                       noise=noise, settle=settle, random_state=seed)
    model.validate_params()  # bad options fail before any work
    _run(model, points, epochs, quiet)
    last = model.history_[-1]
    document = {"r2_min_jerk": last["r2_min_jerk"], "target_distance": last["target_distance"],
                "via_timing": last["via_timing"], "seconds": model.seconds_,
                "loop": loop, "samples": samples if loop == "expected" else None,
                "settle": settle if loop == "expected" else None,
                "encoding": encoding, "epochs": epochs, "noise": noise, "rollouts": rollouts,
                "seed": seed, "points": points.tolist(),
                "history": model.history_}
    emit(document, as_json, _lines(document))


def _run(model: Any, points: Any, epochs: int, quiet: bool) -> None:
    """Fit ``model`` on ``points`` for one epoch, then refine it epoch by epoch under a progress bar."""
    with progress(quiet) as bar:
        task = bar.add_task("co-articulation", total=epochs)
        model.n_epochs = 1
        model.fit(points)
        bar.advance(task)
        for _ in range(epochs - 1):
            model.refine(1)
            bar.advance(task)
    model.n_epochs = epochs


def _lines(document: dict[str, Any]) -> list[str]:
    """The human-readable report of the command's ``document``."""
    last, first = document["history"][-1], document["history"][0]
    rollouts, samples = document["rollouts"], document["samples"]
    timing = ", ".join(f"{v:.2f}" for v in last["via_timing"])
    loop = document["loop"]
    per_epoch = f"{rollouts} roll-outs" if loop == "text" else f"{rollouts} candidates x {samples} roll-outs"
    return [f"{document['encoding'].upper()} DMP, {loop} loop, {document['epochs']} epochs x {per_epoch}, "
            f"sigma = {document['noise']:g} ({document['seconds']:.2f} s)",
            f"  R^2 to minimum jerk {first['r2_min_jerk']:.4f} -> {last['r2_min_jerk']:.4f}",
            f"  distance to the goal {last['target_distance']:.4f}; via point(s) passed at {timing} "
            f"of the duration"]
