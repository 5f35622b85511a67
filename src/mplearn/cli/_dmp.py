"""``mplearn dmp``: fit dynamic movement primitives and draw their reproductions."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from mplearn._errors import MplearnValueError
from mplearn.cli._common import (
    PICTURE_SUFFIXES,
    JsonOption,
    QuietOption,
    bounded_int_option,
    default_of,
    emit,
    output_option,
    seed_option,
)
from mplearn.dmp import DMP

dmp_app = typer.Typer(no_args_is_help=True,
                      help="Dynamic movement primitives with GBF or ELM forcing terms (Ch. 5).")

DataOption = typer.Option(..., "--data", help="A data URI, e.g. lasa:Worm.")
SystemOption = typer.Option(default_of(DMP, "system"), "--system",
                            help="Transformation system: ijspeert (Eq. 2.3) or park (Eq. 5.1).")
ForcingOption = typer.Option(default_of(DMP, "forcing"), "--forcing",
                             help="Forcing term: gbf (Eq. 6.1) or elm (Eq. 6.2).")
BasisOption = bounded_int_option(default_of(DMP, "n_basis"), "--n-basis",
                                 help=f"Gaussians or hidden neurons (default {DMP()._n_basis()}, the DMP's).",
                                 minimum=None, limit="N_BASIS")
SeedOption = seed_option("Seed of the ELM hidden layer.")


def _fit(uri: str, system: str, forcing: str, n_basis, seed: int):
    from mplearn.data import load
    from mplearn.dmp import shape_extent
    demos = load(uri)
    model = DMP(system, forcing, n_basis=n_basis, random_state=seed)
    model.validate_params()  # bad options fail before any work
    start = time.perf_counter()
    model.fit(demos)
    seconds = time.perf_counter() - start
    rmse = model.rmse(demos)
    extent = shape_extent(demos)
    return demos, model, {
        "uri": uri, "system": system, "forcing": forcing, "n_basis": int(model.features_.n_features),
        "n_demos": len(demos), "n_dims": demos[0].n_dims, "train_seconds": seconds, "rmse": rmse,
        "extent": extent, "rmse_relative": rmse / extent if extent > 0 else None,
    }


@dmp_app.command("fit")
def dmp_fit(data: str = DataOption, system: str = SystemOption, forcing: str = ForcingOption,
            n_basis: int | None = BasisOption, seed: int = SeedOption,
            out: Path | None = output_option(None, "--out", "-o", help="Save the model (.npz).",
                                            suffixes=(".npz",)),
            as_json: bool = JsonOption, quiet: bool = QuietOption):
    """Learn one DMP from all demonstrations of a URI and report its reproduction RMSE.

    The RMSE (Sec. 5.4.2) is in the units of the data (LASA: mm); rmse_relative divides
    it by the extent, the largest side of the demonstrations' bounding box.
    """
    _, model, report = _fit(data, system, forcing, n_basis, seed)
    if out is not None:
        model.save(out)
        report["out"] = str(out)
    lines = [f"{data}: {system} DMP with {report['n_basis']} {forcing.upper()} features, "
             f"{report['n_demos']} demos",
             f"  trained in {report['train_seconds']:.3f} s; reproduction RMSE {report['rmse']:.4g} "
             f"({100 * (report['rmse_relative'] or 0):.2f} % of the extent {report['extent']:.4g})"]
    if out is not None:
        lines.append(f"  saved to {out}")
    emit(report, as_json, lines)


@dmp_app.command("plot")
def dmp_plot(data: str = DataOption, system: str = SystemOption, forcing: str = ForcingOption,
             n_basis: int | None = BasisOption, seed: int = SeedOption,
             model_file: Path | None = typer.Option(None, "--model", help="A saved DMP instead of fitting one."),
             out: Path = output_option(..., "--out", "-o", help="Picture file (.png, .pdf, .svg).",
                                       suffixes=PICTURE_SUFFIXES),
             as_json: bool = JsonOption):
    """Draw demonstrations and their DMP reproductions, and rollouts from new starts."""
    import numpy as np

    from mplearn.data import load
    from mplearn.dmp import shape_extent
    from mplearn.plot import _pyplot, plot_trajectories, save_figure
    if model_file is not None:
        demos, model = load(data), DMP.load(model_file)
        report = {"uri": data, "model": str(model_file), "rmse": model.rmse(demos)}
    else:
        demos, model, report = _fit(data, system, forcing, n_basis, seed)
    if demos[0].n_dims != model.n_dims_:
        raise MplearnValueError(f"the model has {model.n_dims_} dimensions, the data {demos[0].n_dims}")
    figure, (left, right) = _pyplot().subplots(1, 2, figsize=(10, 4.5))
    plot_trajectories(demos, left, color="tab:blue", label="demonstrations", linestyle="--")
    plot_trajectories(model.reproduce(demos), left, color="tab:red", label="reproduction",
                      mark_ends=False, linewidth=1)
    left.legend(fontsize=8)
    left.set_title(f"{data}: RMSE {report['rmse']:.3g}", fontsize=9)
    # generalisation: a ring of new starts around the mean start, same goal
    extent = shape_extent(demos)
    angles = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    ring = np.zeros((len(angles), model.n_dims_))
    ring[:, 0], ring[:, min(1, model.n_dims_ - 1)] = np.cos(angles), np.sin(angles)
    starts = model.start_ + 0.2 * extent * ring
    _, U = model.open_loop(starts, model.goal_)
    for x in U:
        right.plot(x[:, 0], x[:, 1] if model.n_dims_ > 1 else x[:, 0], color="tab:green", linewidth=0.8)
        right.plot(*x[0, :2], "o", color="tab:green", markersize=3)
    plot_trajectories(demos, right, color="tab:blue", linestyle="--", mark_ends=False)
    right.set_title("rollouts from new starts (batched)", fontsize=9)
    save_figure(figure, out)
    report["out"] = str(out)
    emit(report, as_json, [f"wrote {out}"])
