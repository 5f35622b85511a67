"""Pictures of the bootstrapping cycle (matplotlib imported lazily)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn.bootstrap._trials import held_histories

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_learning_curves"]


def plot_learning_curves(histories: Sequence[Sequence[dict[str, Any]]], axes: Sequence[Axes] | None = None, *,
                         title: str | None = None) -> Sequence[Axes]:
    """Fig. 8.3(c)/8.4(c): used primitives, library size and RMSE per iteration.

    Mean over trials as lines, one standard deviation shaded; for the compact cycle also
    the RMSE of its training objective (``sqrt(budget_pmse)``).

    Parameters
    ----------
    histories : list of list of dict
        One history per trial (``BootstrapResult.history``); one that stopped early holds
        its last values.
    axes : two or three matplotlib Axes, optional
        Counts on the first, RMSE on the second, and with a third the via points of the
        decompositions (summed over the demonstrations).

    Returns
    -------
    the axes (a new figure's two when none are given)
    """
    if axes is None:
        from mplearn.plot import _pyplot
        axes = _pyplot().subplots(1, 2, figsize=(9, 3))[1]
    counts, errors = axes[:2]
    curves = [("n_library", "primitives in the library", "tab:blue", counts),
              ("n_used", "used primitives (segments)", "tab:orange", counts),
              ("rmse", "RMSE, cycle's stop rule", "tab:green", errors)]
    histories = held_histories(histories)
    if all("budget_pmse" in e for history in histories for e in history):      # the compact cycle's objective
        curves.append(("budget_pmse", "RMSE at the via-point budget (what the cycle lowers)", "tab:red", errors))
    if len(axes) > 2:
        curves.append(("n_via_points", "via points", "tab:purple", axes[2]))
        axes[2].set_xlabel("iteration")
        axes[2].set_ylabel("via points")
    g = np.array([e["iteration"] for e in histories[0]])
    for key, label, color, ax in curves:
        values = np.array([[e[key] for e in history] for history in histories], dtype=float)
        values = np.sqrt(values) if key == "budget_pmse" else values
        mean, std = values.mean(axis=0), values.std(axis=0)
        ax.plot(g, mean, color=color, label=label)
        ax.fill_between(g, mean - std, mean + std, color=color, alpha=0.25, linewidth=0)
    counts.set_xlabel("iteration")
    counts.set_ylabel("primitives")
    counts.legend(fontsize=7)
    errors.set_xlabel("iteration")
    errors.set_ylabel("RMSE")
    errors.legend(fontsize=7)
    if title:
        counts.set_title(title, fontsize=9)
    return axes
