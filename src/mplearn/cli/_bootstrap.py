"""``mplearn bootstrap``: learn a primitive library from complex trajectories (Ch. 8)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import typer

from mplearn._errors import MplearnValueError
from mplearn.bootstrap import Bootstrapper, margin_decomposer
from mplearn.cli._common import (
    JsonOption,
    QuietOption,
    bounded_int_option,
    default_of,
    emit,
    output_option,
    progress,
    seed_option,
)
from mplearn.decompose import MAX_PRECISION


def _demos(uri: str, demo: int | None):
    from mplearn.data import load
    demos = load(uri)
    if demo is None:
        return demos[:1]
    if not 0 <= demo < len(demos):
        raise MplearnValueError(f"--demo must be in [0, {len(demos) - 1}] for {uri}, got {demo}")
    return [demos[demo]]


def bootstrap(
        data: list[str] = typer.Option(..., "--data", "-d",
                                       help="Data URI(s) to learn from, e.g. words:Hello; repeat the option "
                                            "to learn from several words at once."),
        iterations: int = bounded_int_option(default_of(Bootstrapper, "iterations"), "--iterations", "-n",
                                             help="G: bootstrapping cycles.", limit="ITERATIONS"),
        seed: int = seed_option("Seed of the first trial (trial i uses seed + i)."),
        trials: int = bounded_int_option(1, "--trials", help="Independent trials (different seeds).", limit="TRIALS"),
        test: list[str] | None = typer.Option(None, "--test", help="Data URI(s) decomposed with the "
                                                                   "learned library (repeat the option)."),
        out: Path | None = output_option(None, "--out", "-o", help="Folder for library.npz and bootstrap.json.",
                                         folder=True),
        scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address "
                                                                       "(tcp://host:8786): one trial's "
                                                                       "decompositions, or several trials, "
                                                                       "run on its workers."),
        jobs: int | None = typer.Option(None, "--jobs", "-j", help="Worker processes (default: CPUs)."),
        demo: int | None = typer.Option(None, "--demo", help="Which demonstration of each URI (default: the first)."),
        cycle: str | None = typer.Option(None, "--cycle", help="A preset of the cycle: the default "
                                                               "'compact' (keeps what pays at a via-point "
                                                               "budget), 'payoff' (the grow cycle with a "
                                                               "final polish) or 'thesis' (Sec. 8.2 as "
                                                               "written); see Bootstrapper."),
        n_primitives: int | None = typer.Option(None, "--n-primitives", help="N: the compact cycle's library "
                                                                            "size at most (default "
                                                                            f"{default_of(Bootstrapper, 'n_primitives')})."),
        theta: float | None = typer.Option(None, "--theta", help="R^2 threshold of Eq. (8.1)."),
        life: int | None = typer.Option(None, "--life", help="gamma: initial life counter."),
        precision: float | None = typer.Option(None, "--precision", "-p",
                                               help="Precision p of the cycle's decompositions, as decompose's "
                                                    "(the thickness is the drawing size / p; Tab. 8.1's error "
                                                    "margin epsilon is 1/p; default "
                                                    f"{1 / default_of(margin_decomposer, 'error_margin'):g})."),
        chunks: str | None = typer.Option(None, "--chunks", help="Cut training chunks from the "
                                                                 "'demonstration' or, as Sec. 8.2.1 reads, the "
                                                                 "'reproduction'."),
        quiet: bool = QuietOption, as_json: bool = JsonOption):
    """Bootstrap a library from one straight primitive (Fig. 8.1); report the learning history.

    Every PMSE and via-point count is measured under the cycle's decomposition settings
    (reported as `precision` and `stop_rule`), and the static sets mjm7 and mjm51 and the
    one-pass library of the same size (no cycle: chunks cut once at mjm51's segmentation
    points, each encoded as the cycle encodes a primitive) are decomposed under the same
    settings beside the learned library, split into training data, unseen words and
    LASA recordings.
    """
    import time

    from mplearn.bootstrap import CYCLES, run_trials
    if scheduler is not None:
        from mplearn._extras import require_extra
        require_extra("bench", "mplearn bootstrap --scheduler", "dask")
    if cycle is not None and cycle not in CYCLES:
        raise MplearnValueError(f"--cycle must be one of {', '.join(CYCLES)}, got {cycle!r}")
    if jobs is not None and jobs < 1:
        raise MplearnValueError(f"--jobs must be >= 1, got {jobs}")
    if precision is not None and not 1 <= precision <= MAX_PRECISION:
        raise MplearnValueError(f"--precision must be a number from 1 to {MAX_PRECISION:g} (the thickness is the "
                                f"drawing size / p), got {precision:g}")
    X = [d for uri in data for d in _demos(uri, demo)]
    tests = {uri: _demos(uri, None) for uri in (test or [])}
    given = {"theta": theta, "life": life, "chunks": chunks, "n_primitives": n_primitives,
             "decomposer": None if precision is None else margin_decomposer(1.0 / precision)}
    params: dict[str, Any] = {**CYCLES[cycle or "compact"], **{k: v for k, v in given.items() if v is not None}}
    model = Bootstrapper(iterations, **params)
    model.validate_params()
    started = time.perf_counter()
    seeds = [seed + i for i in range(trials)]
    with progress(quiet) as bar:
        if trials == 1:
            task = bar.add_task("bootstrapping", total=iterations)
            results = [Bootstrapper(iterations, random_state=seeds[0], **params)
                       .fit(X, callback=lambda entry: bar.advance(task), scheduler=scheduler).result_]
            bar.advance(task, iterations - len(results[0].history))    # the cycle stopped early (patience)
        else:
            task = bar.add_task(f"{trials} trials", total=trials)
            results = run_trials(X, seeds, iterations, n_jobs=jobs, scheduler=scheduler,
                                 on_done=lambda result: bar.advance(task), **params)
    document = _document(model, results, X, tests, data, seeds, started)
    if out is not None:
        from mplearn._atomic import atomic_write
        out.mkdir(parents=True, exist_ok=True)
        results[0].library.save(out / "library.npz")
        document["library_file"] = str(out / "library.npz")
        with atomic_write(out / "bootstrap.json") as stream:
            json.dump(document, stream, indent=2)
    emit(document, as_json, _lines(document, data, out))


def _document(model, results, X, tests: dict, data: list[str], seeds: list[int], started: float) -> dict[str, Any]:
    """The command's JSON document: history, means (and std over trials), static sets and baselines beside, tests.

    ``seconds`` counts from ``started`` (``time.perf_counter``) to the end of the comparisons.
    """
    import time

    from mplearn.bootstrap import compare_with_static, group_totals, same_size_one_pass, trial_summary
    libraries = [r.library for r in results]
    baselines = {"one_pass": same_size_one_pass(X, libraries, model, seeds)}
    training = compare_with_static(model, libraries, X, baselines=baselines)
    test_rows = [{"uri": uri, **compare_with_static(model, libraries, demos, baselines=baselines)}
                 for uri, demos in tests.items()]
    lasa = [row["uri"] for row in test_rows if row["uri"].startswith("lasa:")]
    groups = group_totals({"training": training, **{row["uri"]: row for row in test_rows}},
                          {"training": ["training"], "unseen": [row["uri"] for row in test_rows
                                                                if row["uri"] not in lasa], "lasa": lasa})
    settings = results[0].decompositions[0].settings
    return {"uri": data[0] if len(data) == 1 else data, "iterations": model.iterations, "trials": len(results),
            "seeds": seeds, **trial_summary(results),
            "precision": settings["precision"], "stop_rule": settings["stop_rule"],
            "settings": settings, "static": training["static"], "baselines": training["baselines"],
            "pmse_ratio_mjm51": training["pmse_ratio_mjm51"],
            "equal_via_points": training["equal_via_points"], "groups": groups,
            "seconds": time.perf_counter() - started, "test": test_rows,
            "params": {**results[0].params, "random_state": None}}


def _lines(document: dict[str, Any], data: list[str], out: Path | None) -> list[str]:
    """The human-readable report of ``document``."""
    settings, mjm51 = document["settings"], document["static"]["mjm51"]
    lines = [f"{' + '.join(data)}: {document['iterations']} iterations x {document['trials']} trial(s) in "
             f"{document['seconds']:.1f} s",
             f"decomposed at p = {settings['precision']:g}, stop rule '{settings['stop_rule']}' "
             "(PMSE in squared units of the data; lower is better)",
             f"learned library ({document['n_library']:g} primitives): PMSE {document['pmse']:.4g} with "
             f"{document['n_via_points']:g} via points",
             f"static mjm51 (51 primitives):  PMSE {mjm51['pmse']:.4g} with {mjm51['n_via_points']:g} via points"
             f"  -> learned / mjm51 = {document['pmse_ratio_mjm51']:.2f}"]
    lines += [f"{label}: PMSE {row['pmse']:.4g} with {row['n_via_points']:g} via points "
              f"(mjm51 {row['static']['mjm51']['pmse']:.4g} with {row['static']['mjm51']['n_via_points']:g}; "
              f"ratio {row['pmse_ratio_mjm51']:.2f}); at equal via points ({equal['via_points']:g}): PMSE "
              f"{equal['pmse']:.4g} against mjm51's {equal['static']['mjm51']['pmse']:.4g} "
              f"(ratio {equal['pmse_ratio_mjm51']:.2f})"
              for label, row in [("training", document), *((f"test {r['uri']}", r) for r in document["test"])]
              for equal in [row["equal_via_points"]]]
    lines += [f"{name} ({group['n']}): at equal via points learned / mjm51 = "
              f"{group['equal_via_points']['pmse_ratio_mjm51']:.2f}, learned / one-pass library of the same size "
              f"(no cycle) = {group['equal_via_points']['pmse_ratio_one_pass']:.2f} (geometric means); under the "
              f"cycle's rule learned / mjm51 = {group['pmse_ratio_mjm51']:.2f}, wins on PMSE and via points "
              f"{group['n_wins']} of {group['n']}"
              for name, group in document["groups"].items()]
    if out is not None:
        lines.append(f"wrote {out}/library.npz and {out}/bootstrap.json")
    return lines
