"""``mplearn seds``: fit the SEDS baseline (Khansari-Zadeh & Billard 2011) and measure it.

``mplearn seds fit --data URI [--seed N] [--objective {mse,likelihood}] [--out FILE]
[--plot FILE] --json`` prints ``{"train_seconds", "n_constraints", "e_traj", "e_velo",
"stability_ratio", "violation", ...}``:

* ``train_seconds``: wall time of ``SEDS.fit`` (EM initialisation + optimisation);
* ``n_constraints``: ``K d``, the number of stability conditions (eigenvalues of
  ``A_k + A_k^T`` that must be negative; the original passes them to ``fmincon``). Here
  they hold by construction of the parametrisation, none is handed to the optimiser;
* ``e_traj`` (Eq. 3.22), ``e_velo`` (Eq. 3.21), ``stability_ratio`` (100 seeded starts in
  the workspace Omega, the data box 40 % larger, ending within 1 mm): the shared protocol
  of :func:`mplearn.stable.evaluate_field`, the one ``mplearn nivf fit`` uses, with Omega
  from :func:`mplearn.stable.workspace_box`;
* ``violation``: M of Eq. 3.17 for SEDS's Lyapunov function ``L(x) = |x - x*|^2``, the
  share of training samples whose velocity points away from the target.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer

from mplearn._errors import MplearnValueError
from mplearn.baselines import SEDS
from mplearn.cli._common import (
    PICTURE_SUFFIXES,
    JsonOption,
    bounded_int_option,
    default_of,
    emit,
    heartbeat,
    output_option,
    seed_option,
)

seds_app = typer.Typer(no_args_is_help=True,
                       help="SEDS baseline (Khansari-Zadeh & Billard 2011): fit and measure.")


def plot_seds(model, demos, reproductions, low, high, path, title: str = "") -> None:
    """Streamlines of the learned field over Omega, the demos and the reproductions.

    3-D models are drawn in the x-y plane through the target (velocities projected)."""
    from mplearn.plot import _pyplot, plot_field, plot_trajectories, save_figure
    figure, ax = _pyplot().subplots(figsize=(5, 5))
    rest = model.target_[2:]

    def planar(points):  # (n, 2) -> (n, 2): the field on the plane through the target
        full = np.hstack([points, np.broadcast_to(rest, (len(points), len(rest)))])
        return model.predict(full)[:, :2]

    plot_field(planar, low[:2], high[:2], ax, color="0.7", density=1.3)
    plot_trajectories(demos, ax, color="tab:blue", label="demonstrations", mark_ends=False,
                      linewidth=1.2)
    for index, run in enumerate(reproductions):
        ax.plot(run[:, 0], run[:, 1], color="tab:red", linewidth=1.2,
                label="SEDS reproductions" if index == 0 else None)
    ax.plot(*model.target_[:2], "kx", markersize=7)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal", adjustable="box")
    ax.legend(loc="best", fontsize=7)
    ax.set_title(title, fontsize=9)
    save_figure(figure, path)


@seds_app.command("fit")
def seds_fit(data: str = typer.Option(..., "--data", help="Data URI, e.g. lasa:Angle."),
             seed: int = seed_option("Seed of the EM initialisation and of the random starts."),
             objective: str = typer.Option(default_of(SEDS, "objective"), "--objective", help="mse or likelihood."),
             components: int = bounded_int_option(default_of(SEDS, "n_components"), "--components", "-k",
                                                  help="Number of Gaussians K.",
                                                 limit="COMPONENTS"),
             max_iter: int = bounded_int_option(default_of(SEDS, "max_iter"), "--max-iter",
                                                help="Maximum optimiser iterations.",
                                                limit="ITERATIONS"),
             restarts: int = bounded_int_option(default_of(SEDS, "n_restarts"), "--restarts",
                                                help="Fits from fresh initialisations; 1 is the published "
                                                     "single fit.", limit="ITERATIONS"),
             select: str = typer.Option(default_of(SEDS, "select"), "--select",
                                        help="Which restart to keep: reproduction (closest to the demos) "
                                             "or objective (lowest mse/likelihood)."),
             out: Path | None = output_option(None, "--out", "-o", help="Save the model (.npz).",
                                             suffixes=(".npz",)),
             plot: Path | None = output_option(None, "--plot", help="Draw field, demos and reproductions.",
                                              suffixes=PICTURE_SUFFIXES),
             as_json: bool = JsonOption):
    """Fit SEDS to the demonstrations of a URI and report accuracy and stability."""
    from mplearn.data import load
    from mplearn.stable import evaluate_field, workspace_box
    if objective not in ("mse", "likelihood"):
        raise MplearnValueError(f"--objective must be mse or likelihood, got {objective!r}")
    demos = load(data)
    with heartbeat("seds fit"):
        model = SEDS(n_components=components, objective=objective, max_iter=max_iter,
                     n_restarts=restarts, select=select, random_state=seed).fit(demos)
        box = workspace_box(np.vstack([demo.x for demo in demos]), include=model.target_)
        report = evaluate_field(model.predict, demos, box.low, box.high,
                                gradient=model.lyapunov_gradient, target=model.target_,
                                random_state=seed)
    document = {
        "uri": data, "train_seconds": model.fit_seconds_, "n_constraints": model.n_constraints_,
        "e_traj": report["e_traj"], "e_traj_reverse": report["e_traj_reverse"],
        "e_velo": report["e_velo"],
        "stability_ratio": report["stability_ratio"], "violation": report["violation"],
        "objective": objective, "n_components": components, "n_restarts": restarts, "select": select,
        "n_iter": model.n_iter_,
        "objective_value": model.objective_value_, "stability_margin": model.stability_margin(),
        "max_end_distance": float(np.max(report["distances"])), "n_samples": model.n_samples_,
    }
    if out is not None:
        model.save(out)
        document["out"] = str(out)
    if plot is not None:
        if model.n_dims_ < 2:
            raise MplearnValueError("--plot needs data with at least 2 dimensions")
        from mplearn.stable import reproduce
        plot_seds(model, demos, reproduce(model.predict, demos), box.low, box.high, plot,
                  title=f"SEDS, {data} (K={components}, {objective})")
        document["plot"] = str(plot)
    lines = [f"SEDS on {data}: trained in {document['train_seconds']:.2f} s "
             f"({model.n_iter_} iterations, K = {components}, {objective})",
             f"  E_traj {document['e_traj']:.4f}   E_velo {document['e_velo']:.4f}   "
             f"stability ratio {document['stability_ratio']:.2f}   violation M {document['violation']:.3f}"]
    lines += [f"  wrote {document[key]}" for key in ("out", "plot") if key in document]
    emit(document, as_json, lines)
