"""``mplearn demo``: the main job — bootstrap a primitive library and show what it buys.

A library that starts with one straight primitive is bootstrapped (Ch. 8, Fig. 8.1,
:class:`mplearn.bootstrap.Bootstrapper` defaults) on the training words
(:data:`TRAIN_WORDS`, Hershey renderings shipped with the package), in several trials.
Every learned library and the static hand-made sets ``mjm51`` and ``mjm7`` (Ch. 7) then
decompose the training words and words the library never saw (:data:`TEST_WORDS`)
under *identical* decomposition settings, so the comparison shows what bootstrapping
bought: the point-wise mean squared error (PMSE) of the reproduction and the number of
via points it needs. Written to the output folder: ``report.html`` and its pictures,
``library.npz`` (the first trial's library, loadable by ``mplearn decompose
--library``) and ``summary.json`` with the ratios.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from mplearn._atomic import atomic_write

__all__ = ["run_demo", "TRAIN_WORDS", "TEST_WORDS", "THESIS"]

#: The words the library is bootstrapped from (Tab. 8.2's word).
TRAIN_WORDS = ("Hello",)
#: Words the library never saw: other words and another font.
TEST_WORDS = ("world", "minimum", "lemma", "Amarsi", "Hello@scriptc")
#: The reference the demo reproduces.
THESIS = ("A. Lemme, <i>Bootstrapping Movement Primitives from Complex Trajectories</i>, "
          "doctoral thesis, Bielefeld University")


def run_demo(out, quick: bool = False, progress=None, n_jobs: int | None = None) -> dict:
    """Bootstrap a library from the training words and write the report into ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created when missing).
    quick : bool
        One trial of 10 iterations (seconds) instead of four trials of 100.
    progress : rich.progress.Progress or mplearn.cli._common.PlainProgress, optional
        Advanced once per finished trial and once for the report.
    n_jobs : int, optional
        Processes for the trials (default: the CPU count).

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    from mplearn.bootstrap import BootstrapLibrary, Bootstrapper, run_trials
    from mplearn.data import load

    started = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    words = TRAIN_WORDS
    iterations, seeds = (10, [0]) if quick else (100, [0, 1, 2, 3])
    train = [load(f"words:{word}")[0] for word in words]
    tests = {word: load(f"words:{word}")[0] for word in TEST_WORDS}
    model = Bootstrapper(iterations)
    task = (progress.add_task(f"{len(seeds)} bootstrapping trial(s), then the report", total=len(seeds) + 1)
            if progress is not None else None)
    results = run_trials(train, seeds, iterations, n_jobs=n_jobs,
                         on_done=(lambda r: progress.advance(task)) if task is not None else None)
    rows = [_compare(model, results, word, [demo], word in words)
            for word, demo in [*zip(words, train), *tests.items()]]
    summary = {"out": str(out), "train": list(words), "test": list(TEST_WORDS), "iterations": iterations,
               "trials": len(results), "seeds": seeds, "quick": quick,
               "settings": results[0].decompositions[0].settings, "words": rows,
               "training": _totals([r for r in rows if r["trained"]]),
               "unseen": _totals([r for r in rows if not r["trained"]]),
               "n_library": float(np.mean([len(r.library) for r in results])),
               "history": _history(results), "library_file": "library.npz", "report": "report.html"}
    before = model.decompose(train[0], BootstrapLibrary(precision=model.precision))[0]
    summary["before"] = {"pmse": before.pmse, "n_via_points": before.n_via_points}
    results[0].library.save(out / "library.npz")
    summary["pictures"] = _figures(out, model, results, summary, train[0], tests)
    if task is not None:
        progress.advance(task)
    summary["seconds"] = time.perf_counter() - started
    _write_report(out / "report.html", summary)
    with atomic_write(out / "summary.json") as stream:
        json.dump(summary, stream, indent=2)
    return summary


def _compare(model, results, word: str, demos, trained: bool) -> dict:
    """One word: every trial's library and the static sets under the cycle's settings."""
    from mplearn.bootstrap import compare_with_static
    return {"word": word, "trained": trained, **compare_with_static(model, [r.library for r in results], demos)}


def _totals(rows: list[dict]) -> dict:
    """Means over words of the ratio and the via points, and how many words the library wins."""
    if not rows:
        return {}
    return {"n_words": len(rows), "pmse_ratio_mjm51": float(np.mean([r["pmse_ratio_mjm51"] for r in rows])),
            "n_via_points": float(np.mean([r["n_via_points"] for r in rows])),
            "n_via_points_mjm51": float(np.mean([r["static"]["mjm51"]["n_via_points"] for r in rows])),
            "n_wins": int(sum(r["wins"] for r in rows))}


def _history(results) -> list[dict]:
    keys = ("n_library", "n_used", "rmse", "pmse", "n_via_points")
    return [{"iteration": g + 1, **{key: float(np.mean([r.history[g][key] for r in results])) for key in keys},
             **{f"{key}_std": float(np.std([r.history[g][key] for r in results])) for key in keys}}
            for g in range(len(results[0].history))]


def _figures(out: Path, model, results, summary: dict, first, tests: dict) -> dict:
    """The report's pictures; returns their file names by key."""
    from mplearn.bootstrap import plot_learning_curves
    from mplearn.decompose import plot_decomposition, plot_library_cells
    from mplearn.plot import _pyplot, save_figure
    plt = _pyplot()
    pictures = {}
    rows = summary["words"]
    figure, axes = plt.subplots(1, 2, figsize=(11, 3.6), constrained_layout=True)
    names = [r["word"] + ("" if r["trained"] else "*") for r in rows]
    x = np.arange(len(rows))
    for ax, key, label in ((axes[0], "pmse", "PMSE [mm²] (lower is better)"),
                           (axes[1], "n_via_points", "via points (fewer is more compact)")):
        ax.bar(x - 0.27, [r[key] for r in rows], 0.27, yerr=[r[f"{key}_std"] for r in rows], capsize=2,
               label=f"learned (mean ± std of {len(results)} trials)", color="tab:green")
        ax.bar(x, [r["static"]["mjm51"][key] for r in rows], 0.27, label="static mjm51", color="tab:gray")
        ax.bar(x + 0.27, [r["static"]["mjm7"][key] for r in rows], 0.27, label="static mjm7", color="0.8")
        ax.set_xticks(x, names, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.set_xlabel("word (* = never seen in training)")
    axes[0].set_yscale("log")
    axes[0].legend(fontsize=7)
    pictures["payoff"] = save_figure(figure, out / "payoff.png").name
    unseen = [(name, demo) for name, demo in tests.items()][:2]
    panels = [(summary["train"][0], first)] + unseen
    figure, axes = plt.subplots(len(panels), 2, figsize=(11, 2.9 * len(panels)), constrained_layout=True)
    for (name, demo), pair in zip(panels, axes):
        for ax, library, label in ((pair[0], results[0].library, "learned library (trial seed 0)"),
                                   (pair[1], "mjm51", "static mjm51")):
            result = model.decomposer(library).fit(demo).result_
            plot_decomposition(result, demo.x, ax, title=f"{name}{'' if name in summary['train'] else ' (unseen)'}"
                               f" with the {label}: PMSE {result.pmse:.3g} mm², {result.n_via_points} via points")
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("y [mm]")
            ax.legend(fontsize=6, loc="lower right")
    pictures["decompositions"] = save_figure(figure, out / "decompositions.png").name
    figure = plot_library_cells(results[0].library, columns=10,
                                title=f"learned library of trial seed 0: {len(results[0].library)} primitives, "
                                      "each normalised to chord 1 (dot: start; u/a/l: usage, age, life)")
    pictures["library"] = save_figure(figure, out / "library.png").name
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.2), constrained_layout=True)
    plot_learning_curves([r.history for r in results], axes,
                         title=f"all training words, {len(results)} trial(s): mean ± std")
    axes[1].set_ylabel("RMSE of the reproduction [mm]")
    pictures["learning_curves"] = save_figure(figure, out / "learning_curves.png").name
    return pictures


def _write_report(path: Path, s: dict) -> None:
    from mplearn._demo_report import render_demo_report
    with atomic_write(path) as stream:
        stream.write(render_demo_report(s, THESIS))
