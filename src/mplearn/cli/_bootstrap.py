"""``mplearn bootstrap``: learn a primitive library from complex trajectories (Ch. 8)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import List, Optional

import typer

from mplearn.cli._common import JsonOption, QuietOption, emit, progress, seed_option


def _demos(uri: str, demo: Optional[int]):
    from mplearn.data import load
    demos = load(uri)
    if demo is None:
        return demos[:1]
    if not 0 <= demo < len(demos):
        raise ValueError(f"--demo must be in [0, {len(demos) - 1}] for {uri}, got {demo}")
    return [demos[demo]]


def bootstrap(
        data: str = typer.Option(..., "--data", "-d", help="A data URI, e.g. words:Hello."),
        iterations: int = typer.Option(100, "--iterations", "-n", help="G: bootstrapping cycles."),
        seed: int = seed_option("Seed of the first trial (trial i uses seed + i)."),
        trials: int = typer.Option(1, "--trials", help="Independent trials (different seeds)."),
        test: Optional[List[str]] = typer.Option(None, "--test", help="Data URI(s) decomposed with the "
                                                 "learned library (repeat the option)."),
        out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for library.npz and bootstrap.json."),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address for the trials."),
        jobs: Optional[int] = typer.Option(None, "--jobs", "-j", help="Worker processes (default: CPUs)."),
        demo: Optional[int] = typer.Option(None, "--demo", help="Which demonstration of the URI (default: the first)."),
        theta: float = typer.Option(0.98, "--theta", help="R^2 threshold of Eq. (8.1) (Tab. 8.1)."),
        life: int = typer.Option(1, "--life", help="gamma: initial life counter (Tab. 8.1)."),
        error_margin: float = typer.Option(0.025, "--error-margin", help="epsilon (Tab. 8.1): primitive "
                                           "thickness as a fraction of the drawing size."),
        chunks: str = typer.Option("reproduction", "--chunks", help="Cut training chunks from the "
                                   "'reproduction' (Sec. 8.2.1) or, for comparison, the 'demonstration'."),
        quiet: bool = QuietOption, as_json: bool = JsonOption):
    """Bootstrap a library from one straight primitive (Fig. 8.1); report the learning history."""
    import time

    import numpy as np

    from mplearn.bootstrap import Bootstrapper, run_trials
    if iterations < 1:
        raise ValueError(f"--iterations must be >= 1, got {iterations}")
    if trials < 1:
        raise ValueError(f"--trials must be >= 1, got {trials}")
    if jobs is not None and jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {jobs}")
    X = _demos(data, demo)
    tests = {uri: _demos(uri, None) for uri in (test or [])}
    params = {"theta": theta, "life": life, "error_margin": error_margin, "chunks": chunks}
    Bootstrapper(iterations, **params)._check_params()
    started = time.perf_counter()
    seeds = [seed + i for i in range(trials)]
    with progress(quiet or as_json) as bar:
        if trials == 1 and scheduler is None:
            task = bar.add_task("bootstrapping", total=iterations)
            results = [Bootstrapper(iterations, random_state=seeds[0], **params)
                       .fit(X, callback=lambda entry: bar.advance(task)).result_]
        else:
            task = bar.add_task(f"{trials} trials", total=trials)
            results = run_trials(X, seeds, iterations, n_jobs=jobs, scheduler=scheduler,
                                 on_done=lambda result: bar.advance(task), **params)
    keys = ("n_library", "n_used", "rmse", "pmse", "n_via_points", "n_distinct")
    history = []
    for g in range(iterations):
        rows = [r.history[g] for r in results]
        entry = {"iteration": g + 1}
        for key in keys:
            values = [row[key] for row in rows]
            entry[key] = values[0] if trials == 1 else float(np.mean(values))
            if trials > 1:
                entry[f"{key}_std"] = float(np.std(values))
        history.append(entry)
    test_rows = []
    for uri, demos in tests.items():
        rmses = [float(np.mean([np.sqrt(d.pmse) for d in Bootstrapper(iterations, **params)
                                .decompose(demos, r.library)])) for r in results]
        test_rows.append({"uri": uri, "rmse": float(np.mean(rmses)), "rmse_std": float(np.std(rmses))})

    def stat(name):
        values = [float(getattr(r, name)) for r in results]
        return float(np.mean(values)), float(np.std(values))

    document = {"uri": data, "iterations": iterations, "trials": trials, "seeds": seeds,
                "history": history, "pmse": stat("pmse")[0], "pmse_std": stat("pmse")[1],
                "rmse": stat("rmse")[0],
                "n_via_points": results[0].n_via_points if trials == 1 else stat("n_via_points")[0],
                "n_via_points_std": stat("n_via_points")[1],
                "decomposition_iterations": stat("iterations")[0],
                "n_library": float(np.mean([len(r.library) for r in results])) if trials > 1 else len(results[0].library),
                "n_library_std": float(np.std([len(r.library) for r in results])),
                "seconds": time.perf_counter() - started, "test": test_rows,
                "params": {**results[0].params, "random_state": None},
                "trial_results": [{"seed": r.seed, "pmse": r.pmse, "n_via_points": r.n_via_points,
                                   "n_library": len(r.library), "seconds": r.seconds} for r in results]}
    if out is not None:
        from mplearn._atomic import atomic_write
        out.mkdir(parents=True, exist_ok=True)
        results[0].library.save(out / "library.npz")
        document["library_file"] = str(out / "library.npz")
        with atomic_write(out / "bootstrap.json") as stream:
            json.dump(document, stream, indent=2)
    lines = [f"{data}: {iterations} iterations x {trials} trial(s) in {document['seconds']:.1f} s",
             f"final: PMSE {document['pmse']:.4g}, {document['n_via_points']:g} via points, "
             f"{document['n_library']:g} primitives in the library"]
    lines += [f"test {row['uri']}: RMSE {row['rmse']:.4g}" for row in test_rows]
    if out is not None:
        lines.append(f"wrote {out}/library.npz and {out}/bootstrap.json")
    emit(document, as_json, lines)
