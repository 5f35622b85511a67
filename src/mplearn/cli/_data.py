"""``mplearn data``: list, inspect, export and plot demonstration data."""

from __future__ import annotations

from pathlib import Path

import typer

from mplearn.cli._common import PICTURE_SUFFIXES, JsonOption, emit, output_option

data_app = typer.Typer(no_args_is_help=True, help="List, inspect, export and plot demonstration data.")


def _describe(uri: str) -> dict:
    from mplearn.data import load
    demos = load(uri)
    return {"uri": uri, "n_demos": len(demos), "n_dims": demos[0].n_dims,
            "demos": [{"n_steps": demo.n_steps, "duration": demo.duration,
                       "path_length": demo.path_length()} for demo in demos]}


@data_app.command("list")
def data_list(as_json: bool = JsonOption):
    """List the data sources that ship with mplearn."""
    from mplearn.data import list_sources
    sources = list_sources()
    emit({"sources": sources}, as_json,
         [f"{s['uri']:<28} {s['n_demos']} demos, {s['n_dims']}-D" for s in sources])


@data_app.command("show")
def data_show(uri: str = typer.Argument(..., help="A data URI, e.g. lasa:Angle or file:demos.csv."),
              as_json: bool = JsonOption):
    """Describe the demonstrations behind a data URI."""
    info = _describe(uri)
    lines = [f"{uri}: {info['n_demos']} demos, {info['n_dims']}-D"]
    lines += [f"  demo {i}: {d['n_steps']} steps, {d['duration']:.3f} s, path length {d['path_length']:.2f}"
              for i, d in enumerate(info["demos"])]
    emit(info, as_json, lines)


@data_app.command("export")
def data_export(uri: str = typer.Argument(..., help="A data URI."),
                out: Path = output_option(..., "--out", "-o", help="Destination .csv, .npz or .json.",
                                          suffixes=(".csv", ".npz", ".json")),
                as_json: bool = JsonOption):
    """Write the demonstrations of a URI to a file (exact round trip)."""
    from mplearn.data import load
    from mplearn.io import save_trajectories
    demos = load(uri)
    save_trajectories(demos, out)
    emit({"uri": uri, "out": str(out), "n_demos": len(demos)}, as_json,
         [f"wrote {len(demos)} demos to {out}"])


@data_app.command("plot")
def data_plot(uri: str = typer.Argument(..., help="A data URI."),
              out: Path = output_option(..., "--out", "-o", help="Picture file (.png, .pdf, .svg).",
                                        suffixes=PICTURE_SUFFIXES),
              as_json: bool = JsonOption):
    """Draw the paths and speed profiles of the demonstrations of a URI."""
    from mplearn.data import load
    from mplearn.plot import _pyplot, plot_speed, plot_trajectories, save_figure
    demos = load(uri)
    figure, (left, right) = _pyplot().subplots(1, 2, figsize=(9, 4))
    plot_trajectories(demos, left, title=uri)
    plot_speed(demos, right, title="speed")
    save_figure(figure, out)
    emit({"uri": uri, "out": str(out)}, as_json, [f"wrote {out}"])
