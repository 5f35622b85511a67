"""``mplearn nivf``: learn a neurally imprinted stable vector field (Ch. 3) and draw it."""

from __future__ import annotations

import time
from enum import Enum
from pathlib import Path

import typer

from mplearn._errors import MplearnValueError
from mplearn._threads import single_threaded
from mplearn.cli._common import (
    PICTURE_SUFFIXES,
    JsonOption,
    QuietOption,
    bounded_int_option,
    default_of,
    emit,
    heartbeat,
    output_option,
    seed_option,
)
from mplearn.stable import ELMCandidate, NiVF

nivf_app = typer.Typer(no_args_is_help=True,
                       help="Neurally imprinted stable vector fields (NiVF, Ch. 3).")


class Candidate(str, Enum):  # noqa: UP042 - typer needs a str Enum for its choices
    quadratic = "quadratic"
    pquadratic = "pquadratic"
    elm = "elm"


@single_threaded
def fit_and_evaluate(uri: str, lyapunov: str | ELMCandidate, seed: int = 0, **params):
    """Fit an NiVF on the demos of ``uri`` and compute the CLI's measures.

    Returns ``(model, demos, document)``; ``document`` holds the fields of the CLI
    contract (``train_seconds``, ``n_constraints``, ``e_traj``, ``e_velo``,
    ``stability_ratio``, ``violation``) and more.
    """
    from mplearn.data import load
    from mplearn.stable import evaluate_field
    demos = load(uri)
    model = NiVF(lyapunov, random_state=seed, on_unstable="ignore", **params).fit(demos)
    started = time.perf_counter()
    measures = evaluate_field(model.predict, demos, model.workspace_.low, model.workspace_.high,
                              control=model.control, gradient=model.lyapunov_gradient,
                              target=model.target_, dt=model.sim_dt_, n_steps=model.sim_steps_,
                              radius=model.radius, random_state=seed)
    summary = model.summary()
    document = {"uri": uri, "lyapunov": summary["lyapunov"], "seed": seed,
                "train_seconds": summary["train_seconds"],
                "n_constraints": summary["n_constraints"],
                "n_lyapunov_constraints": int(model.n_constraints_["lyapunov"]),
                "n_border_constraints": int(model.n_constraints_["border"]),
                "e_traj": measures["e_traj"], "e_traj_reverse": measures["e_traj_reverse"],
                "e_velo": measures["e_velo"],
                "e_tr": measures["e_tr"], "stability_ratio": measures["stability_ratio"],
                "dist": measures["dist"], "end_distance": measures["end_distance"],
                "violation": summary["violation"], "stable": summary["stable"],
                "sampling": summary["sampling"], "verification": summary["verification"],
                "evaluate_seconds": time.perf_counter() - started}
    return model, demos, document


@nivf_app.command("fit")
def nivf_fit(context: typer.Context, data: str = typer.Option(..., "--data", help="Data URI, e.g. lasa:Sshape."),
             lyapunov: Candidate = typer.Option(Candidate(default_of(NiVF, "lyapunov")), "--lyapunov",
                                                help="Lyapunov candidate: L_q, L_P or L_ELM."),
             seed: int = seed_option("Seed of every random draw."),
             out: Path | None = output_option(None, "--out", "-o", help="Save the model (.npz).",
                                             suffixes=(".npz",)),
             epsilon: float | None = typer.Option(default_of(NiVF, "epsilon"), "--epsilon",
                                                  help="Ridge regularisation (Eq. 3.10); default 1e-8 "
                                                       "up to 3-D (1e-4 for demos on one line or "
                                                       "plane), 1e-5 beyond."),
             n_candidates: int = bounded_int_option(default_of(NiVF, "n_candidates"), "--n-candidates",
                                                    help="N_C of Alg. 3.1.",
                                                    limit="N_CANDIDATES"),
             n_hidden: int = bounded_int_option(default_of(NiVF, "n_hidden"), "--n-hidden",
                                                help="Hidden neurons R.", limit="N_HIDDEN"),
             members: int = bounded_int_option(default_of(ELMCandidate, "n_members"), "--candidate-members",
                                               help="L_ELM only: the candidate is the mean of this many "
                                                    "networks (1: Alg. 3.2 as printed).", limit="N_HIDDEN"),
             quiet: bool = QuietOption, as_json: bool = JsonOption):
    """Learn a stable vector field from the demonstrations of a data URI."""
    candidate: str | ELMCandidate = lyapunov.value
    source = context.get_parameter_source("members")  # an enum of the click that typer uses
    if source is not None and source.name == "COMMANDLINE":
        if lyapunov is not Candidate.elm:
            raise MplearnValueError("--candidate-members applies to --lyapunov elm only")
        candidate = ELMCandidate(n_members=members)
    with heartbeat("nivf fit", quiet):
        model, _, document = fit_and_evaluate(data, candidate, seed, epsilon=epsilon,
                                              n_candidates=n_candidates, n_hidden=n_hidden)
    if out is not None:
        model.save(out)
        document["out"] = str(out)
    if not document["stable"]:
        typer.echo(f"mplearn: warning: the model missed its stability target "
                   f"(convergence share {document['verification'].get('convergence_share')}, "
                   f"sampling: {document['sampling']['message']})", err=True)
    lines = [f"{data} with {lyapunov.value}: trained in {document['train_seconds']:.2f} s, "
             f"{document['n_constraints']} constraints "
             f"({document['n_lyapunov_constraints']} Lyapunov, {document['n_border_constraints']} border)",
             f"  violation M = {document['violation']:.4f}, E_traj = {document['e_traj']:.4f}, "
             f"E_velo = {document['e_velo']:.4f}, stability ratio = {document['stability_ratio']:.2f}"]
    if out is not None:
        lines.append(f"  saved to {out}")
    emit(document, as_json, lines)


@nivf_app.command("plot")
def nivf_plot(model_path: Path = typer.Option(..., "--model", "-m", help="A model saved by 'nivf fit --out'."),
              data: str | None = typer.Option(None, "--data", help="Demos to draw (data URI)."),
              out: Path = output_option(..., "--out", "-o", help="Picture file (.png, .pdf, .svg).",
                                        suffixes=PICTURE_SUFFIXES),
              as_json: bool = JsonOption):
    """Draw streamlines of a learned field with the demos and reproductions (Fig. 3.6 / 3.9)."""
    from mplearn.plot import _pyplot, plot_field, plot_trajectories, save_figure
    from mplearn.stable import reproduce
    model = NiVF.load(model_path)
    if model.n_dims_ != 2:
        raise MplearnValueError(f"nivf plot draws 2-D fields; this model is {model.n_dims_}-D")
    figure, ax = _pyplot().subplots(figsize=(5, 5))
    plot_field(model.control, model.workspace_.low, model.workspace_.high, ax, color="tab:blue")
    n_demos = 0
    if data is not None:
        from mplearn import Trajectory
        from mplearn.data import load
        demos = load(data)
        n_demos = len(demos)
        plot_trajectories(demos, ax, color="black", linewidth=1.2)
        paths = reproduce(model.control, demos)
        plot_trajectories([Trajectory.from_positions(p) for p in paths if len(p) > 1], ax,
                          color="tab:red", linewidth=1.0, mark_ends=False)
    ax.plot(*model.target_[:2], "k*", markersize=10)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(model.workspace_.low[0], model.workspace_.high[0])
    ax.set_ylim(model.workspace_.low[1], model.workspace_.high[1])
    ax.set_title(f"NiVF ({model.lyapunov}), stable: {model.stable_}", fontsize=9)
    save_figure(figure, out)
    emit({"model": str(model_path), "out": str(out), "n_demos": n_demos}, as_json, [f"wrote {out}"])
