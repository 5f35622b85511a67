"""``mplearn demo``: the main job — bootstrap a primitive library and show what it buys.

A library that starts with one straight primitive is bootstrapped (Ch. 8, Fig. 8.1,
:class:`mplearn.bootstrap.Bootstrapper` defaults) on the training words
(:data:`TRAIN_WORDS`, Hershey renderings shipped with the package), in one trial (seed 0).
Every learned library and the static hand-made sets ``mjm51`` and ``mjm7`` (Ch. 7) then
decompose the training words and words the library never saw (:data:`TEST_WORDS`)
and the first LASA recording of a few shapes (human handwriting on a tablet,
:data:`TEST_LASA`) under *identical* decomposition settings, in two ways: under the
cycle's stop rule (each library finds its own number of via points; the thesis's
comparison, Tab. 8.2) and at equal via points (each word gets the number mjm51 needs,
every library the least point-wise mean squared error, PMSE, within it). Beside them
stands the library *without a cycle* of the same size (:func:`mplearn.bootstrap.
one_pass_library`: the chunks of one decomposition by mjm51, each encoded once), so the
report shows what the cycle bought over not running it. Written to the output folder:
``report.html`` and its pictures,
``library.npz`` (the first trial's library, loadable by ``mplearn decompose
--library``) and ``summary.json`` with the ratios.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from mplearn._atomic import atomic_write
from mplearn._typing import PathLike

__all__ = ["run_demo", "TRAIN_WORDS", "TEST_WORDS", "TEST_LASA", "THESIS"]

#: The words the library is bootstrapped from (Tab. 8.2's word and seven more: 24 letters).
TRAIN_WORDS = ("Hello", "world", "quick", "brown", "fox", "jumps", "over", "lazy")
#: Words the library never saw: other words and another font.
TEST_WORDS = ("minimum", "lemma", "Amarsi", "dog", "Hello@scriptc")
#: Human handwriting the library never saw: the first LASA recording of these shapes.
TEST_LASA = ("Sshape", "Leaf_1", "Snake", "Khamesh")
#: Iterations (at most: the cycle stops once it stalls) and trial seeds of the full demo and of ``quick``.
FULL, QUICK = (100, (0,)), (3, (0,))
#: The reference the demo reproduces.
THESIS = ("A. Lemme, <i>Bootstrapping Movement Primitives from Complex Trajectories</i>, "
          "doctoral thesis, Bielefeld University")


def run_demo(out: PathLike, quick: bool = False, progress: Any | None = None, n_jobs: int | None = None) -> dict:
    """Bootstrap a library from the training words and write the report into ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created when missing).
    quick : bool
        One trial of 3 iterations on two training words, two test words and one LASA
        recording (seconds) instead of one full trial on all of them.
    progress : rich.progress.Progress or mplearn.cli._common.PlainProgress, optional
        Advanced once per finished trial and once for the report.
    n_jobs : int, optional
        Processes for the trials (default: the CPU count).

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    from mplearn.bootstrap import (
        BootstrapLibrary,
        Bootstrapper,
        compare_words,
        group_totals,
        run_trials,
        same_size_one_pass,
        trial_history,
    )
    from mplearn.data import load

    started = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    words, test_words, shapes = ((TRAIN_WORDS[:2], TEST_WORDS[:2], TEST_LASA[:1]) if quick
                                 else (TRAIN_WORDS, TEST_WORDS, TEST_LASA))
    iterations, trial_seeds = QUICK if quick else FULL
    seeds = list(trial_seeds)
    train = [load(f"words:{word}")[0] for word in words]
    tests = {word: load(f"words:{word}")[0] for word in test_words}
    recordings = {f"LASA {shape}": load(f"lasa:{shape}")[0] for shape in shapes}
    model = Bootstrapper(iterations)
    task = (progress.add_task(f"{len(seeds)} bootstrapping trial(s), then the report", total=len(seeds) + 1)
            if progress is not None else None)
    results = run_trials(train, seeds, iterations, n_jobs=n_jobs,
                         on_done=(lambda r: progress.advance(task)) if progress is not None else None)
    libraries = [r.library for r in results]
    baselines = {"one_pass": same_size_one_pass(train, libraries, model, seeds)}
    data = {word: [demo] for word, demo in [*zip(words, train), *tests.items(), *recordings.items()]}
    compared = compare_words(model, libraries, data, n_jobs=n_jobs, baselines=baselines)
    rows = [{"word": word, "trained": word in words, **row} for word, row in compared.items()]
    groups = group_totals(compared, {"training": list(words), "unseen": list(tests), "lasa": list(recordings)})
    summary = {"out": str(out), "train": list(words), "test": list(test_words), "test_lasa": list(recordings),
               "iterations": iterations, "trials": len(results), "seeds": seeds, "quick": quick,
               "settings": results[0].decompositions[0].settings, "words": rows, **groups,
               "n_library": float(np.mean([len(r.library) for r in results])),
               "n_baseline": float(np.mean([len(b) for b in baselines["one_pass"]])),
               "n_iterations": float(np.mean([len(r.history) for r in results])),
               "history": trial_history(results), "library_file": "library.npz", "report": "report.html"}
    before = model.decompose(train, BootstrapLibrary(precision=model.precision))   # the straight primitive alone
    summary["before"] = {"pmse": float(np.mean([d.pmse for d in before])),
                         "n_via_points": int(sum(d.n_via_points for d in before))}
    results[0].library.save(out / "library.npz")
    shown = {**dict(list(tests.items())[:1]), **dict(list(recordings.items())[:1])}
    summary["pictures"] = _figures(out, model, results, summary, train[0], shown)
    if progress is not None:
        progress.advance(task)
    summary["seconds"] = time.perf_counter() - started
    _write_report(out / "report.html", summary)
    with atomic_write(out / "summary.json") as stream:
        json.dump(summary, stream, indent=2)
    return summary


def _figures(out: Path, model, results, summary: dict, first, tests: dict) -> dict:
    """The report's pictures; returns their file names by key."""
    from mplearn.bootstrap import plot_learning_curves
    from mplearn.decompose import plot_decomposition, plot_library_cells
    from mplearn.plot import _pyplot, save_figure
    plt = _pyplot()
    pictures = {}
    rows = summary["words"]
    figure, axes = plt.subplots(1, 3, figsize=(14, 3.8), constrained_layout=True)
    names = [r["word"] + ("" if r["trained"] else "*") for r in rows]
    x = np.arange(len(rows))
    panels = ((axes[0], lambda r: r, "pmse", "PMSE [mm²], cycle's stop rule"),
              (axes[1], lambda r: r, "n_via_points", "via points, cycle's stop rule"),
              (axes[2], lambda r: r["equal_via_points"], "pmse", "PMSE [mm²] at equal via points"))
    for ax, part, key, label in panels:
        ax.bar(x - 0.3, [part(r)[key] for r in rows], 0.2, yerr=[part(r)[f"{key}_std"] for r in rows],
               capsize=2, label=f"learned (mean ± std of {len(results)} trials)", color="tab:green")
        ax.bar(x - 0.1, [part(r)["baselines"]["one_pass"][key] for r in rows], 0.2,
               yerr=[part(r)["baselines"]["one_pass"][f"{key}_std"] for r in rows], capsize=2,
               label="one pass, no cycle, same size", color="tab:blue")
        ax.bar(x + 0.1, [part(r)["static"]["mjm51"][key] for r in rows], 0.2, label="static mjm51", color="tab:gray")
        ax.bar(x + 0.3, [part(r)["static"]["mjm7"][key] for r in rows], 0.2, label="static mjm7", color="0.8")
        ax.set_xticks(x, names, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel(label + (" (lower is better)" if key == "pmse" else " (fewer is more compact)"),
                      fontsize=8)
        ax.set_xlabel("word or LASA recording (* = never seen in training)")
        if key == "pmse":
            ax.set_yscale("log")
    axes[0].legend(fontsize=7)
    pictures["payoff"] = save_figure(figure, out / "payoff.png").name
    unseen = [(name, demo) for name, demo in tests.items()][:2]
    words = [(summary["train"][0], first, None)] + [
        (name, demo, int(next(r for r in rows if r["word"] == name)["equal_via_points"]["via_points"]))
        for name, demo in unseen]
    figure, axes = plt.subplots(len(words), 2, figsize=(11, 2.9 * len(words)), constrained_layout=True)
    for (name, demo, budget), pair in zip(words, axes):
        for ax, library, label in ((pair[0], results[0].library, "learned library (trial seed 0)"),
                                   (pair[1], "mjm51", "static mjm51")):
            decomposer = model.decomposer_for(library)
            decomposer.via_points = budget
            result = decomposer.fit(demo).result_
            rule = "cycle's rule" if budget is None else f"at most {budget} via points"
            plot_decomposition(result, demo.x, ax, title=f"{name}{' (unseen)' if budget else ''}, {rule}, {label}\n"
                               f"PMSE {result.pmse:.3g} mm², {result.n_via_points} via points")
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("y [mm]")
            ax.legend(fontsize=6, loc="lower right")
    pictures["decompositions"] = save_figure(figure, out / "decompositions.png").name
    columns = int(np.clip(np.ceil(np.sqrt(len(results[0].library))), 10, 16))
    figure = plot_library_cells(results[0].library, columns=columns,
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
