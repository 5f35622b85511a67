"""``mplearn bench``: run the benchmark of Ch. 4 and write its report."""

from __future__ import annotations

from pathlib import Path

import typer

from mplearn.benchmark import run_benchmark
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

bench_app = typer.Typer(no_args_is_help=True, help="Benchmark learned motion generators (Ch. 4).")


@bench_app.command("run")
def bench_run(out: Path = output_option(..., "--out", "-o", help="Run folder (created; an existing one is resumed).",
                                        folder=True),
              models: str | None = typer.Option(None, "--models",
                                                help="Comma-separated participants (default: all available)."),
              shapes: str | None = typer.Option(None, "--shapes",
                                                help="Comma-separated LASA shapes (default: all 30)."),
              scenarios: str | None = typer.Option(None, "--scenarios",
                                                   help="Comma-separated scenarios (default: all four)."),
              draws: int = bounded_int_option(default_of(run_benchmark, "draws"), "--draws",
                                              help="Draws per shape and scenario.", limit="DRAWS"),
              seed: int = seed_option("Seed of the perturbation plan and the models."),
              scheduler: str | None = typer.Option(None, "--scheduler",
                                                   help="Address of a Dask scheduler (tasks travel as pickles: "
                                                        "use a cluster you trust)."),
              jobs: int | None = bounded_int_option(None, "--jobs", "-j", limit="JOBS",
                                                    help="Local worker processes (default: CPUs)."),
              quiet: bool = QuietOption, as_json: bool = JsonOption):
    """Train, simulate and measure; writes OUT/results.parquet (resumes an interrupted run).

    One run at a time per folder; Ctrl-C stops the workers at once and keeps the finished parts.
    """
    from mplearn._extras import require_extra
    from mplearn.benchmark import SCENARIOS
    require_extra("bench", "mplearn bench run", *(() if scheduler else ("pandas", "pyarrow", "similaritymeasures")))
    from mplearn.benchmark._runner import _check_list
    from mplearn.data import LASA_SHAPES
    n_parts = None
    if models is not None:
        n_parts = (len(_check_list("models", models))
                   * len(_check_list("shapes", shapes, LASA_SHAPES) if shapes else LASA_SHAPES)
                   * len(_check_list("scenarios", scenarios, SCENARIOS) if scenarios else SCENARIOS))
    with progress(quiet or as_json) as bar:
        task = bar.add_task("benchmark", total=n_parts)
        result = run_benchmark(out, models=models, shapes=shapes, scenarios=scenarios, draws=draws,
                               seed=seed, scheduler=scheduler, n_jobs=jobs,
                               on_part=lambda *args: bar.advance(task))
    lines = [f"wrote {result['results']}: {result['n_rows']} rows, plan {result['plan_hash']}",
             f"{result['n_parts']} parts computed, {result['n_skipped']} already done, "
             f"{result['n_failed']} draws failed, {result['seconds']:.1f} s",
             f"next: mplearn bench report {out}"]
    emit(result, as_json, lines)


@bench_app.command("report")
def bench_report(out: Path = typer.Argument(..., help="A run folder written by 'mplearn bench run'."),
                 as_json: bool = JsonOption):
    """Write OUT/report.html: Fig. 4.4 grid, per-measure plots, tests, failures."""
    from mplearn._extras import require_extra
    from mplearn.benchmark import write_report
    require_extra("bench", "mplearn bench report", "pandas", "pyarrow")
    result = write_report(out)
    summary = {k: v for k, v in result.items() if k != "grid"}
    emit({**summary, "grid": result["grid"]}, as_json,
         [f"wrote {result['report']} ({result['n_rows']} rows, {len(result['models'])} models, "
          f"{len(result['measures'])} measures)"])


@bench_app.command("models")
def bench_models(as_json: bool = JsonOption):
    """List the participant names and whether their implementation is importable."""
    from mplearn.benchmark import BUILTIN_PARTICIPANTS, available_participants, participant_names
    available = available_participants()
    rows = [{"name": name, "available": name in available,
             "description": available.get(name) or getattr(BUILTIN_PARTICIPANTS.get(name), "description", "")}
            for name in participant_names()]
    emit({"models": rows}, as_json,
         [f"{r['name']:<10} {'yes' if r['available'] else 'no ':<4} {r['description']}" for r in rows])
