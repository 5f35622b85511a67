"""Matplotlib helpers: each takes ``ax=None`` and returns the axes it drew on.

Conventions of every plotting function in mplearn (here and in the ``*_plot`` modules of
the packages): a function that draws one panel takes ``ax`` (a matplotlib Axes, default
a new figure) and returns the Axes; one that necessarily draws several panels takes
``fig`` (a matplotlib Figure, default a new one) and returns the Figure. New figures come
from :mod:`matplotlib.pyplot`, so they show in a notebook as any other; the backend is
left as the user chose it (the ``mplearn`` command selects Agg for itself, since it
only writes files). matplotlib is imported lazily, so that importing mplearn stays fast.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike, PathLike, VectorField

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from mplearn.trajectory import Trajectory

__all__ = ["plot_trajectories", "plot_speed", "save_figure"]


def _pyplot():
    """matplotlib.pyplot, imported on first use; the backend is never changed here."""
    import matplotlib.pyplot as plt
    return plt


def _axes(ax: Any, figsize: tuple[float, float] = (4, 4), **subplot_kw: Any) -> Any:
    """``ax``, or the axes of a new figure of ``figsize`` inches (``subplot_kw``: e.g. ``projection``)."""
    if ax is not None:
        return ax
    return _pyplot().figure(figsize=figsize).add_subplot(**subplot_kw)


def _figure(fig: Figure | None, figsize: tuple[float, float]) -> Figure:
    """``fig``, or a new figure of ``figsize`` inches."""
    return fig if fig is not None else _pyplot().figure(figsize=figsize)


def plot_trajectories(trajectories: Sequence[Trajectory], ax: Axes | None = None, *, color: Any = "tab:blue",
                      label: str | None = None, mark_ends: bool = True, title: str | None = None,
                      **line_kwargs: Any) -> Axes:
    """Draw the paths of 2-D trajectories (3-D ones are projected on x-y).

    Parameters
    ----------
    trajectories : sequence of Trajectory
    ax : matplotlib Axes, optional
    color, label : line colour and legend label (the label is given to the first line)
    mark_ends : bool
        Start as a circle, goal as a cross.
    """
    ax = _axes(ax)
    for index, demo in enumerate(trajectories):
        x = demo.x if demo.n_dims >= 2 else np.c_[demo.t, demo.x[:, 0]]
        ax.plot(x[:, 0], x[:, 1], color=color, label=label if index == 0 else None, **line_kwargs)
        if mark_ends:
            ax.plot(*x[0, :2], "o", color=color, markersize=3)
            ax.plot(*x[-1, :2], "x", color="black", markersize=5)
    ax.set_aspect("equal", adjustable="datalim")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def plot_speed(trajectories: Sequence[Trajectory], ax: Axes | None = None, *, color: Any = "tab:blue",
               title: str | None = None) -> Axes:
    """Draw the speed ``||v(t)||`` of each trajectory over time."""
    ax = _axes(ax)
    for demo in trajectories:
        ax.plot(demo.t - demo.t[0], np.linalg.norm(demo.v, axis=1), color=color, linewidth=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("speed")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def save_figure(figure: Figure, path: PathLike) -> Path:
    """Save a figure atomically (format from the suffix) and close it; returns the path."""
    from mplearn._atomic import atomic_write
    path = Path(path)
    suffix = path.suffix.lower().lstrip(".") or "png"
    with atomic_write(path, "wb") as stream:
        figure.savefig(stream, format=suffix, dpi=120, bbox_inches="tight")
    _pyplot().close(figure)
    return path


def plot_field(field: VectorField, low: ArrayLike, high: ArrayLike, ax: Axes | None = None, *, n_grid: int = 80,
               density: float = 1.2, color: Any = "tab:blue", linewidth: float = 0.6, arrowsize: float = 0.8,
               title: str | None = None, **stream_kwargs: Any) -> Axes:
    """Draw streamlines of a 2-D vector field over the box ``[low, high]`` (Fig. 3.6, 3.9).

    Parameters
    ----------
    field : callable, (n, 2) -> (n, 2)
        E.g. ``NiVF.predict`` or ``SEDS.predict``; evaluated once on an
        ``n_grid x n_grid`` grid.
    low, high : array-like, shape (2,)
        Corners of the drawn region (the first two coordinates are used).
    ax : matplotlib Axes, optional
    n_grid, density, color, linewidth, arrowsize
        Passed to ``Axes.streamplot`` (``density`` and the others as in matplotlib).

    Axes without labels get ``x_1``, ``x_2`` in the units of the data.
    """
    ax = _axes(ax)
    low, high = np.asarray(low, dtype=float)[:2], np.asarray(high, dtype=float)[:2]
    if np.any(low >= high):
        raise MplearnValueError(f"low must be below high in both coordinates, got {low} and {high}")
    xs, ys = np.linspace(low[0], high[0], int(n_grid)), np.linspace(low[1], high[1], int(n_grid))
    gx, gy = np.meshgrid(xs, ys)
    v = np.asarray(field(np.c_[gx.ravel(), gy.ravel()]), dtype=float)
    u, w = v[:, 0].reshape(gx.shape), v[:, 1].reshape(gx.shape)
    ax.streamplot(xs, ys, u, w, density=density, color=color, linewidth=linewidth,
                  arrowsize=arrowsize, **stream_kwargs)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal", adjustable="box")
    for axis, name in ((ax.xaxis, "x_1"), (ax.yaxis, "x_2")):  # labels a caller set stay
        if not axis.get_label_text():
            axis.set_label_text(f"{name} [units of the data; mm for LASA]")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


__all__ += ["plot_field"]
