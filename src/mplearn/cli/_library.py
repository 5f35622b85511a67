"""``mplearn library show``: what a primitive library holds (built-in, saved or learned)."""

from __future__ import annotations

from pathlib import Path

import typer

from mplearn._errors import MplearnValueError
from mplearn.cli._common import PICTURE_SUFFIXES, JsonOption, default_of, emit, output_option
from mplearn.decompose import COUNTERS, plot_library_cells

library_app = typer.Typer(no_args_is_help=True, help="Inspect primitive libraries.")


@library_app.command("show")
def show(library: str = typer.Argument(..., help="mjm7, mjm51, elm or a library file "
                                                 "(e.g. the library.npz of 'mplearn bootstrap --out')."),
         plot: Path | None = output_option(None, "--plot", help="Draw every primitive in a cell of its own.",
                                           suffixes=PICTURE_SUFFIXES),
         columns: int = typer.Option(default_of(plot_library_cells, "columns"), "--columns",
                                     help="Cells per row of the picture."),
         as_json: bool = JsonOption):
    """List a library's primitives (count, usage, age, life) and optionally draw them."""
    from mplearn.decompose import load_library
    if columns < 1:
        raise MplearnValueError(f"--columns must be >= 1, got {columns}")
    lib = load_library(library)
    rows = [{"id": p.id, **{key: p.metadata[key] for key in COUNTERS if key in p.metadata}} for p in lib]
    document = {"library": library, "name": lib.name, "n_primitives": len(lib),
                "precision": lib.precision, "primitives": rows}
    if plot is not None:
        from mplearn.plot import save_figure
        counters = "; u/a/l: usage, age, life" if any("usage" in row for row in rows) else ""
        figure = plot_library_cells(lib, columns=columns,
                                    title=f"{lib.name}: {len(lib)} primitives, each normalised to "
                                          f"chord 1 (dot: start{counters})")
        document["plot"] = str(save_figure(figure, plot))
    header = [f"{library}: {len(lib)} primitives ({lib.name}, precision p = {lib.precision:g})"]
    shown = [key for key in COUNTERS if any(key in row for row in rows)]
    lines = header + [f"{'id':<20}" + "".join(f"{key:>9}" for key in shown)]
    lines += [f"{row['id']:<20}" + "".join(f"{row.get(key, ''):>9}" for key in shown) for row in rows]
    if plot is not None:
        lines.append(f"wrote {plot}")
    emit(document, as_json, lines)
