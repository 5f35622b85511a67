"""Benchmark runner, statistics, report and CLI: small seeded runs (linear baseline, 1-2 shapes)."""

import json

import numpy as np
import pandas as pd
import pytest

from mplearn.benchmark import (
    MEASURES,
    RESULT_COLUMNS,
    VectorFieldModule,
    anova,
    kruskal_wallis,
    load_results,
    overview_grid,
    register,
    run_benchmark,
    standardized_scores,
)


def _nan_field(demos, *, dt, random_state=None):
    """A participant whose field returns NaN left of x = -44.5 mm (Angle: demo 1's start)."""
    def field(x):
        v = -x.copy()
        v[x[:, 0] < -44.5] = np.nan
        return v
    return VectorFieldModule(field)


def _raising(demos, *, dt, random_state=None):
    raise RuntimeError("cannot train")


register("nan-field", f"{__name__}:_nan_field")
register("broken", f"{__name__}:_raising")


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "R"
    result = run_benchmark(out, models="linear,nan-field,broken", shapes=["Angle"],
                           scenarios=["push", "target"], draws=3, n_jobs=1)
    return out, result


def test_run_writes_a_tidy_long_table_and_records_failures(small_run):
    out, result = small_run
    table = pd.read_parquet(out / "results.parquet")
    assert list(table.columns) == RESULT_COLUMNS
    assert len(table) == 3 * 1 * 2 * 3 * len(MEASURES) == result["n_rows"]
    assert table["plan_hash"].nunique() == 1 and table["plan_hash"].iloc[0] == result["plan_hash"]
    linear = table[table["model"] == "linear"]
    assert (linear["status"] == "ok").all()
    assert linear.set_index(["scenario", "draw", "measure"])["value"].notna().sum() > 0
    broken = table[table["model"] == "broken"]
    assert (broken["status"] == "failed").all() and broken["error"].str.contains("cannot train").all()
    assert broken["value"].isna().all()
    # draw 1 (demo 1) starts where the field returns NaN: it fails alone, the others go on
    nan = table[table["model"] == "nan-field"].drop_duplicates(["scenario", "draw"])
    assert list(nan["status"]) == ["ok", "failed", "ok"] * 2
    assert nan["error"].iloc[1] == "non-finite velocity command"
    assert result["n_failed"] == 6 + 2


def test_interrupted_run_resumes_without_redoing_finished_parts(tmp_path):
    out = tmp_path / "R"
    seen = []

    def interrupt(model, shape, scenario, info):
        seen.append(scenario)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_benchmark(out, models="linear", shapes="Angle", scenarios="push,cont-push", draws=2,
                      n_jobs=1, on_part=interrupt)
    parts = sorted((out / "parts").rglob("*.parquet"))
    assert len(parts) == 1 and not (out / "results.parquet").exists()
    stamp = parts[0].stat().st_mtime_ns
    again = run_benchmark(out, models="linear", shapes="Angle", scenarios="push,cont-push", draws=2, n_jobs=1)
    assert again["n_skipped"] == 1 and again["n_parts"] == 1
    assert parts[0].stat().st_mtime_ns == stamp
    table = load_results(out)
    assert sorted(table["scenario"].unique()) == ["cont-push", "push"]
    with pytest.raises(ValueError, match="another plan"):
        run_benchmark(out, models="linear", shapes="Angle", scenarios="push", draws=3, n_jobs=1)


def _same_results(first, second):
    key = ["model", "shape", "scenario", "draw", "measure"]
    merged = first.merge(second, on=key, suffixes=("_a", "_b"))
    assert len(merged) == len(first) == len(second)
    timing = merged["measure"] == "processing_ms"
    assert np.array_equal(merged.loc[~timing, "value_a"], merged.loc[~timing, "value_b"], equal_nan=True)
    assert (merged["status_a"] == merged["status_b"]).all()


def test_local_process_pool_gives_the_in_process_results(tmp_path, small_run):
    result = run_benchmark(tmp_path / "P", models="linear,nan-field", shapes=["Angle"],
                           scenarios=["push", "target"], draws=3, n_jobs=2)
    assert result["n_parts"] == 4
    local = load_results(small_run[0])
    _same_results(local[local["model"].isin(["linear", "nan-field"])], load_results(tmp_path / "P"))


def test_dask_local_cluster_gives_the_local_results(tmp_path, small_run):
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        # the scheduler's address, as --scheduler ADDR gives it
        result = run_benchmark(tmp_path / "D", models="linear,nan-field", shapes=["Angle"],
                               scenarios=["push", "target"], draws=3, scheduler=cluster.scheduler_address)
    assert result["n_parts"] == 4
    local = load_results(small_run[0])
    _same_results(local[local["model"].isin(["linear", "nan-field"])], load_results(tmp_path / "D"))


def test_statistics_on_the_results(small_run):
    table = load_results(small_run[0])
    scored = standardized_scores(table)
    assert scored["score"].dropna().between(-3, 3).all()
    kw = kruskal_wallis(table, "goal_distance", "push")
    assert kw["n_models"] == 2 and 0 <= kw["p_value"] <= 1
    f = anova(table, "goal_distance")
    assert np.isfinite(f["statistic"])
    grid = overview_grid(table)
    assert set(grid["category"]) <= {"high", "common", "low"}
    broken = grid[grid["model"] == "broken"]
    assert (broken["category"] == "low").all() and (broken["failed"] == 3).all()


def test_cli_run_then_report(cli, tmp_path):
    out = tmp_path / "R"
    status, stdout, err = cli("bench", "run", "--out", str(out), "--models", "linear,elm",
                              "--shapes", "Angle,Sshape", "--scenarios", "generalization",
                              "--draws", "2", "--jobs", "1", "--json")
    assert status == 0, err
    document = json.loads(stdout)
    assert document["models"] == ["linear", "elm"] and document["n_rows"] == 2 * 2 * 2 * len(MEASURES)
    status, stdout, err = cli("bench", "report", str(out))
    assert status == 0, err
    report = (out / "report.html").read_text()
    for measure in MEASURES.values():
        if measure.table41:
            assert measure.label in report
    assert "Fig. 4.4" in report and "Kruskal-Wallis" in report and report.count("data:image/png;base64,") >= 11


def test_cli_unknown_model_is_one_line_listing_the_available_ones(cli, tmp_path):
    status, stdout, err = cli("bench", "run", "--out", str(tmp_path / "R"), "--models",
                              "linear,no-such", "--shapes", "Angle", "--draws", "1", "--json")
    assert status == 2 and stdout == ""
    assert err.count("\n") == 1 and "no-such" in err and "available:" in err and "linear" in err
    status, _, err = cli("bench", "report", str(tmp_path / "missing"))
    assert status == 2 and err.count("\n") == 1
