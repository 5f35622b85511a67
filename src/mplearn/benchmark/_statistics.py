"""Statistics of benchmark results (Sec. 4.6): standardised scores, tests, the overview grid.

All functions take the tidy results table (one row per model, shape, scenario, draw,
measure; columns ``model, shape, scenario, draw, measure, value, status``).

Standardised scores (Sec. 4.6.1) make measures comparable across shapes: within each
(shape, scenario, measure) the values of all models and draws are centred on their
median and divided by ``1.4826 MAD`` (the robust standard deviation), signed so that
higher is better, and clipped to ``[-3, 3]`` -- so that a few diverging reproductions
(or digitisation noise) do not dominate.

The overview grid (Fig. 4.4) classifies each (scenario, measure, model) as ``high``,
``common`` or ``low``: a model whose mean over shapes and draws attains the
measure's threshold (Tab. 4.1) is ``high``; otherwise its mean standardised score is
compared with the other models': more than 0.5 above their mean is ``high`` (for
measures without a threshold only), more than 0.5 below is ``low``, else ``common``.
Failed draws count as missing values; the failure rate is reported beside.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mplearn.benchmark._measures import MEASURES

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["standardized_scores", "kruskal_wallis", "anova", "overview_grid", "summary_table"]


def _ok(table):
    return table[table["status"] == "ok"]


def standardized_scores(table: pd.DataFrame) -> pd.DataFrame:
    """The table with a column ``score``: robust z-scores, higher is better, in [-3, 3]."""
    table = table.copy()
    values = table["value"].astype(float)
    group = table.groupby(["shape", "scenario", "measure"])["value"]
    median = group.transform("median")
    mad = group.transform(lambda v: np.nanmedian(np.abs(v - np.nanmedian(v))) if v.notna().any() else np.nan)
    spread = 1.4826 * mad
    spread = spread.where(spread > 0, group.transform("std")).where(lambda s: s > 0, np.nan)
    z = (values - median) / spread
    z = z.where(spread.notna(), 0.0).where(values.notna(), np.nan)
    sign = table["measure"].map(lambda m: 1.0 if MEASURES[m].higher_is_better else -1.0
                                if m in MEASURES else 1.0)
    table["score"] = np.clip(sign * z, -3.0, 3.0)
    return table


def _samples(table, measure, scenario=None):
    rows = _ok(table)
    rows = rows[(rows["measure"] == measure) & rows["value"].notna()]
    if scenario is not None:
        rows = rows[rows["scenario"] == scenario]
    return {model: group["value"].to_numpy(float) for model, group in rows.groupby("model")}


def _test(kind, table, measure, scenario):
    from scipy import stats
    samples = [v for v in _samples(table, measure, scenario).values() if len(v) > 0]
    if len(samples) < 2 or np.ptp(np.concatenate(samples)) == 0:
        return {"statistic": float("nan"), "p_value": float("nan"), "n_models": len(samples)}
    with np.errstate(all="ignore"):
        result = stats.kruskal(*samples) if kind == "kruskal" else stats.f_oneway(*samples)
    return {"statistic": float(result.statistic), "p_value": float(result.pvalue),
            "n_models": len(samples)}


def kruskal_wallis(table: pd.DataFrame, measure: str, scenario: str | None = None) -> dict:
    """Kruskal-Wallis H test: do the models' values of ``measure`` share one distribution?

    Returns ``{"statistic", "p_value", "n_models"}`` (NaN with fewer than two models).
    """
    return _test("kruskal", table, measure, scenario)


def anova(table: pd.DataFrame, measure: str, scenario: str | None = None) -> dict:
    """One-way ANOVA F test of the models' means of ``measure`` (the parametric counterpart)."""
    return _test("anova", table, measure, scenario)


def summary_table(table: pd.DataFrame) -> pd.DataFrame:
    """Per (scenario, measure, model): mean, median, share meeting the threshold, failures."""
    import pandas as pd
    scored = standardized_scores(table)
    rows = []
    for (scenario, measure, model), group in scored.groupby(["scenario", "measure", "model"]):
        ok = group[group["status"] == "ok"]
        values = ok["value"].to_numpy(float)
        finite = values[np.isfinite(values)]
        info = MEASURES.get(measure)
        rows.append({
            "scenario": scenario, "measure": measure, "model": model,
            "mean": float(np.mean(finite)) if len(finite) else np.nan,
            "median": float(np.median(finite)) if len(finite) else np.nan,
            "score": float(np.nanmean(ok["score"])) if ok["score"].notna().any() else np.nan,
            "meets": float(np.mean(info.meets(finite))) if info and info.threshold is not None and len(finite) else np.nan,
            "n": int(len(group)), "failed": int((group["status"] != "ok").sum()),
        })
    return pd.DataFrame(rows)


def overview_grid(table: pd.DataFrame) -> pd.DataFrame:
    """The Fig. 4.4 classification: a DataFrame (scenario, measure, model, mean, score, category)."""
    summary = summary_table(table)
    categories = []
    for _, row in summary.iterrows():
        peers = summary[(summary["scenario"] == row["scenario"]) & (summary["measure"] == row["measure"])]
        info = MEASURES.get(row["measure"])
        others = peers["score"].to_numpy(float)
        centre = np.nanmean(others) if np.isfinite(others).any() else np.nan
        relative = row["score"] - centre if np.isfinite(row["score"]) else np.nan
        attains = info is not None and info.threshold is not None and bool(info.meets(row["mean"]))
        if attains:
            category = "high"
        elif not np.isfinite(relative):
            category = "low" if not np.isfinite(row["mean"]) else "common"
        elif relative < -0.5:
            category = "low"
        elif relative > 0.5 and (info is None or info.threshold is None):
            category = "high"
        else:
            category = "common"
        categories.append(category)
    summary["category"] = categories
    return summary
