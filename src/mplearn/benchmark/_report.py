"""``report.html`` of a benchmark run: the Fig. 4.4 grid, per-measure plots, tests, failures.

Everything is in one file: pictures are embedded PNGs (base64), so the report can be
mailed or archived as it is.
"""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mplearn._atomic import atomic_write
from mplearn._errors import MplearnValueError
from mplearn._typing import PathLike
from mplearn.benchmark._measures import MEASURES
from mplearn.benchmark._scenarios import SCENARIOS
from mplearn.benchmark._statistics import anova, kruskal_wallis, overview_grid

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["write_report", "plot_overview", "plot_measure", "plot_examples"]

_COLOURS = {"high": "#ffffff", "common": "#9a9a9a", "low": "#000000"}


def _png(figure) -> str:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90, bbox_inches="tight")
    from mplearn.plot import _pyplot
    _pyplot().close(figure)
    return base64.b64encode(buffer.getvalue()).decode()


def _order(values, reference):
    return [v for v in reference if v in set(values)] + sorted(set(values) - set(reference))


def plot_overview(grid, models, scenarios):
    """Fig. 4.4: one panel per scenario, models x measures, high/common/low as white/grey/black."""
    from matplotlib.patches import Patch

    from mplearn.plot import _pyplot
    plt = _pyplot()
    measures = [m for m in MEASURES if m in set(grid["measure"])]
    figure, axes = plt.subplots(1, len(scenarios), figsize=(2.2 + 0.45 * len(models) * len(scenarios),
                                                            0.35 * len(measures) + 1.6), squeeze=False)
    lookup = {(r.scenario, r.measure, r.model): r.category for r in grid.itertuples()}
    for ax, scenario in zip(axes[0], scenarios):
        for i, measure in enumerate(measures):
            for j, model in enumerate(models):
                category = lookup.get((scenario, measure, model), "low")
                ax.add_patch(plt.Rectangle((j, i), 1, 1, facecolor=_COLOURS[category], edgecolor="0.4"))
        ax.set_xlim(0, len(models)), ax.set_ylim(len(measures), 0)
        ax.set_xticks(np.arange(len(models)) + 0.5, models, rotation=60, fontsize=8)
        ax.set_yticks(np.arange(len(measures)) + 0.5,
                      [MEASURES[m].label for m in measures] if ax is axes[0][0] else [], fontsize=8)
        ax.set_title(scenario, fontsize=9)
        ax.tick_params(length=0)
    figure.legend(handles=[Patch(facecolor=c, edgecolor="0.4", label=k) for k, c in _COLOURS.items()],
                  loc="lower center", ncol=3, fontsize=8, frameon=False, bbox_to_anchor=(0.5, -0.02))
    return figure


def plot_measure(table, measure, models, scenarios):
    """Box plots of one measure per model, one panel per scenario (as Fig. 4.5-4.9)."""
    from mplearn.plot import _pyplot
    plt = _pyplot()
    info = MEASURES[measure]
    rows = table[(table["measure"] == measure) & (table["status"] == "ok")]
    figure, axes = plt.subplots(1, len(scenarios), figsize=(1.2 + 0.5 * len(models) * len(scenarios), 3.0),
                                squeeze=False, sharey=True)
    finite = rows["value"].to_numpy(float)
    finite = finite[np.isfinite(finite)]
    wide = len(finite) and np.nanmax(np.abs(finite)) > 1e3 * max(np.nanmedian(np.abs(finite)), 1e-12)
    for ax, scenario in zip(axes[0], scenarios):
        data = []
        for model in models:
            values = rows[(rows["scenario"] == scenario) & (rows["model"] == model)]["value"].to_numpy(float)
            data.append(values[np.isfinite(values)] if np.isfinite(values).any() else np.array([np.nan]))
        ax.boxplot(data, showfliers=False)
        ax.set_xticks(np.arange(1, len(models) + 1), models, rotation=60, fontsize=8)
        ax.set_title(scenario, fontsize=9)
        if info.threshold is not None:
            ax.axhline(info.threshold, color="tab:green", linewidth=0.8, linestyle="--")
        if wide:
            ax.set_yscale("symlog", linthresh=max(float(np.nanmedian(np.abs(finite))), 1e-6))
    axes[0][0].set_ylabel(f"{info.label} [{info.unit}]", fontsize=8)
    return figure


def plot_examples(examples, shape, models, scenarios):
    """Fig. 4.3 style: the shape's demonstrations (blue) and the first draws' reproductions (red)."""
    from mplearn.data import load
    from mplearn.plot import _pyplot
    plt = _pyplot()
    demos = load(f"lasa:{shape}")
    figure, axes = plt.subplots(len(models), len(scenarios), figsize=(2.0 * len(scenarios), 2.0 * len(models)),
                                squeeze=False, sharex=True, sharey=True)
    rows = examples[examples["shape"] == shape]
    for i, model in enumerate(models):
        for j, scenario in enumerate(scenarios):
            ax = axes[i][j]
            for demo in demos:
                ax.plot(demo.x[:, 0], demo.x[:, 1], color="tab:blue", linewidth=0.6, alpha=0.6)
            chosen = rows[(rows["model"] == model) & (rows["scenario"] == scenario)]
            for _, path in chosen.groupby("draw"):
                ax.plot(path["x"], path["y"], color="tab:red", linewidth=0.8)
                ax.plot(path["x"].iloc[0], path["y"].iloc[0], "o", color="tab:red", markersize=2)
            ax.plot(0, 0, "x", color="black", markersize=4)
            ax.tick_params(labelsize=6)
            if i == 0:
                ax.set_title(scenario, fontsize=8)
            if j == 0:
                ax.set_ylabel(model, fontsize=8)
    low = np.min([demo.x.min(axis=0) for demo in demos], axis=0)
    high = np.max([demo.x.max(axis=0) for demo in demos], axis=0)
    margin = 0.4 * (high - low)
    axes[0][0].set_xlim(low[0] - margin[0], high[0] + margin[0])
    axes[0][0].set_ylim(low[1] - margin[1], high[1] + margin[1])
    return figure


def _table(frame, floatfmt="{:.4g}") -> str:
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in frame.columns)
    body = []
    for row in frame.itertuples(index=False):
        cells = []
        for value in row:
            if isinstance(value, (float, np.floating)):
                text = "" if not np.isfinite(value) else floatfmt.format(value)
            else:
                text = str(value)
            cells.append(f"<td>{html.escape(text)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _tests(table: pd.DataFrame, scenarios: list, measures: list) -> pd.DataFrame:
    """Kruskal-Wallis and one-way ANOVA across models for every scenario and measure (Sec. 4.6.1)."""
    import pandas as pd
    tests = []
    for scenario in scenarios:
        for measure in measures:
            kw, f = kruskal_wallis(table, measure, scenario), anova(table, measure, scenario)
            tests.append({"scenario": scenario, "measure": measure, "kruskal_H": kw["statistic"],
                          "kruskal_p": kw["p_value"], "anova_F": f["statistic"], "anova_p": f["p_value"]})
    return pd.DataFrame(tests)


def _figures(out: Path, table: pd.DataFrame, shapes: list, models: list, scenarios: list,
             measures: list) -> list[str]:
    """The report's sections of pictures: example reproductions (Fig. 4.3), then one per measure."""
    from mplearn.benchmark._runner import load_examples
    sections = []
    examples = load_examples(out)
    if examples is not None and len(examples):
        sections.append("<h2>Example reproductions (as Fig. 4.3)</h2><p>Blue: demonstrations; red: "
                        "the first three draws of each scenario (axes: demonstrations' box + 40 %).</p>")
        for shape in [s for s in shapes if s in set(examples["shape"])][:3]:
            figure = plot_examples(examples, shape, models, scenarios)
            sections.append(f"<h3>{html.escape(shape)}</h3>"
                            f'<img alt="examples {shape}" src="data:image/png;base64,{_png(figure)}">')
    sections.append("<h2>Per measure (as Fig. 4.5-4.9)</h2>")
    for measure in measures:
        info = MEASURES[measure]
        sections.append(f"<h3 id='{measure}'>{html.escape(info.label)} ({html.escape(measure)}, "
                        f"{html.escape(info.unit)}; threshold {html.escape(info.threshold_text())})</h3>")
        sections.append(f'<img alt="{measure}" src="data:image/png;base64,'
                        f'{_png(plot_measure(table, measure, models, scenarios))}">')
    return sections


def write_report(out: PathLike, table: pd.DataFrame | None = None) -> dict:
    """Write ``out/report.html`` for the results in the run folder ``out``.

    Returns
    -------
    dict
        ``report`` (path), ``n_rows``, ``models``, ``shapes``, ``scenarios``, ``measures``,
        ``plan_hash``, ``n_failed`` and the overview grid as records.
    """
    import pandas as pd

    from mplearn.benchmark._runner import load_results
    out = Path(out)
    table = load_results(out) if table is None else table
    if table.empty:
        raise MplearnValueError(f"{out} holds an empty results table")
    manifest = {}
    if (out / "manifest.json").exists():
        manifest = json.loads((out / "manifest.json").read_text())
    models = _order(table["model"].unique(), manifest.get("models", []))
    scenarios = _order(table["scenario"].unique(), SCENARIOS)
    shapes = sorted(table["shape"].unique())
    measures = [m for m in MEASURES if m in set(table["measure"])]
    hashes = sorted(table["plan_hash"].unique())
    grid = overview_grid(table)

    tests = _tests(table, scenarios, measures)
    draws = table.drop_duplicates(["model", "shape", "scenario", "draw"])
    failures = draws[draws["status"] != "ok"]
    failure_table = (failures.groupby(["model", "shape", "scenario"])
                     .agg(failed=("draw", "size"), first_error=("error", "first")).reset_index())
    n_draws = draws.groupby("model").size()

    sections = [
        "<h1>mplearn benchmark report (Ch. 4)</h1>",
        f"<p>Plan hash <code>{html.escape(', '.join(hashes))}</code> (version "
        f"{html.escape(str(manifest.get('plan', {}).get('version', '?')))}, seed "
        f"{html.escape(str(manifest.get('plan', {}).get('seed', '?')))}, "
        f"{html.escape(str(manifest.get('plan', {}).get('draws', '?')))} draws per shape and scenario); "
        f"{len(models)} models, {len(shapes)} shapes ({html.escape(', '.join(shapes))}), "
        f"scenarios {html.escape(', '.join(scenarios))}; {len(table)} rows; "
        f"{len(failures)} of {len(draws)} draws failed.</p>",
        "<h2>Measures (Tab. 4.1)</h2>",
        _table(pd.DataFrame([{"measure": m.name, "label": m.label, "category": m.category, "unit": m.unit,
                              "threshold": m.threshold_text(), "scope": m.scope,
                              "Tab. 4.1": "yes" if m.table41 else "extra", "definition": m.description}
                             for m in MEASURES.values() if m.name in measures])),
        "<h2>Overview (Fig. 4.4)</h2>",
        "<p>White: high, grey: common, black: low performance. A model is high where its mean "
        "over shapes and draws attains the measure's threshold; otherwise its mean standardised "
        "score (robust z-score within shape, scenario and measure, higher is better) is compared "
        "with the other models': more than 0.5 below their mean is low, more than 0.5 above is "
        "high (measures without threshold only), else common.</p>",
        f'<img alt="overview grid" src="data:image/png;base64,{_png(plot_overview(grid, models, scenarios))}">',
        *_figures(out, table, shapes, models, scenarios, measures),
    ]
    summary = grid[["scenario", "measure", "model", "mean", "median", "score", "meets", "failed", "category"]]
    sections += [
        "<h2>Summary per scenario, measure and model</h2>",
        "<p><em>meets</em>: share of draws attaining the threshold; <em>score</em>: mean standardised score.</p>",
        _table(summary),
        "<h2>Tests (Sec. 4.6.1): Kruskal-Wallis and one-way ANOVA across models</h2>",
        _table(tests),
        "<h2>Failures</h2>",
        _table(failure_table) if len(failure_table) else "<p>No draw failed.</p>",
        "<p>Draws per model: " + html.escape(", ".join(f"{m}: {n}" for m, n in n_draws.items())) + "</p>",
    ]
    style = ("body{font-family:sans-serif;max-width:1200px;margin:auto;font-size:14px}"
             "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:2px 6px}"
             "img{max-width:100%}")
    document = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>mplearn benchmark</title>"
                f"<style>{style}</style></head><body>{''.join(sections)}</body></html>")
    path = out / "report.html"
    with atomic_write(path) as stream:
        stream.write(document)
    return {"report": str(path), "n_rows": int(len(table)), "models": models, "shapes": shapes,
            "scenarios": scenarios, "measures": measures, "plan_hash": hashes[0] if len(hashes) == 1 else hashes,
            "n_failed": int(len(failures)),
            "grid": grid[["scenario", "measure", "model", "mean", "category"]].to_dict("records")}
