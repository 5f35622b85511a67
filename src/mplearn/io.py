"""Read and write lists of trajectories as CSV, NPZ or JSON, with exact round trips.

Formats (chosen by the file's suffix):

``.csv``
    A header row, then one row per sample. Columns: an optional integer ``demo``
    column grouping rows into demonstrations (in order of first appearance), ``t``,
    the coordinates ``x,y[,z]`` (``x0,x1,...`` beyond three dimensions), and
    optionally the recorded velocity and acceleration as ``v``/``a`` + coordinate
    name (``vx,vy,ax,ay``). Numbers are written with 17 significant digits, which
    round-trips every double exactly.
``.npz``
    Arrays ``t_<i>``, ``x_<i>`` (and ``v_<i>``, ``a_<i>``) plus ``format`` and
    ``version``; a plain file with arrays ``t`` and ``x`` is read as one demo. A pen
    recording adds ``stroke_<i>`` (each sample's stroke, -1 where the pen is up) and
    ``labels`` (a JSON list of one string per demo).
    Read without unpickling: entry sizes and dtypes are checked from the headers before
    anything is decompressed (:func:`mplearn._persist.read_npz`).
``.json``
    ``{"format": "mplearn.trajectories", "version": 1, "demos": [{"t": [...],
    "x": [[...], ...], "v": ..., "a": ...}]}``; a single object with ``t`` and ``x``
    is read as one demo.

Reading trusts nothing in a file: its size, the number of samples and dimensions and
the JSON nesting depth are bounded (:mod:`mplearn._limits`, liftable), a UTF-8 byte order
mark (as spreadsheets write it) is accepted, and every failure is a ``ValueError`` that
names the file.
"""

from __future__ import annotations

import csv
import json
import stat
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mplearn._atomic import atomic_write
from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._limits import check_limit
from mplearn._persist import loads_json, read_npz
from mplearn._typing import PathLike
from mplearn.trajectory import Trajectory

__all__ = ["load_trajectories", "load_trajectory", "save_trajectories", "SUFFIXES"]

FORMAT = "mplearn.trajectories"
VERSION = 1
SUFFIXES = (".csv", ".npz", ".json")


def coordinate_names(n_dims: int) -> list[str]:
    """Column names of the coordinates: ``x,y,z`` up to 3-D, else ``x0..x{d-1}``."""
    return list("xyz"[:n_dims]) if n_dims <= 3 else [f"x{i}" for i in range(n_dims)]


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise MplearnValueError(f"unsupported file type {suffix or '(none)'!r} for {path}; "
                                f"expected one of {', '.join(SUFFIXES)}")
    return suffix


def save_trajectories(trajectories: Sequence[Trajectory], path: PathLike) -> None:
    """Write trajectories to ``path`` (``.csv``, ``.npz`` or ``.json``), atomically.

    Parameters
    ----------
    trajectories : sequence of Trajectory
        At least one; all of the same dimension.
    path : str or Path
    """
    trajectories = list(trajectories)
    if not trajectories or not all(isinstance(demo, Trajectory) for demo in trajectories):
        raise MplearnTypeError("trajectories must be a non-empty sequence of Trajectory")
    dims = {demo.n_dims for demo in trajectories}
    if len(dims) != 1:
        raise MplearnValueError(f"all trajectories must have the same dimension, got {sorted(dims)}")
    path = Path(path)
    {".csv": _write_csv, ".npz": _write_npz, ".json": _write_json}[_suffix(path)](trajectories, path)


def load_trajectories(path: PathLike, *, strokes: str = "joined", label: str | None = None) -> list[Trajectory]:
    """Read the trajectories stored in ``path``.

    Parameters
    ----------
    path : str or Path
    strokes : {"joined", "separate"}, default "joined"
        For a file that says where the pen is down (a pen recording, such as the
        pad's exports): each demo as one pen path with its pen lifts joined
        (:func:`mplearn.data.join_strokes`), or each pen-down stroke of at least two
        samples as a demo of its own.
    label : str, optional
        Only the demos of this label (a file with a ``label`` column or ``labels`` array).

    Raises
    ------
    ValueError
        When the file is missing, empty, malformed, or holds an invalid trajectory
        (NaN, a single sample, non-increasing times); the message names the file.
    """
    path = Path(path)
    suffix = _suffix(path)
    _check_file(path, text=suffix != ".npz")
    try:
        if suffix == ".json":
            _check_pen_options(strokes, label, pen=False, labels=False)
            demos = _read_json(path)
        else:
            demos = {".csv": _read_csv, ".npz": _read_npz}[suffix](path, strokes, label)
        if not demos:
            raise MplearnValueError("it holds no trajectory")
        for index, demo in enumerate(demos):
            check_limit("STEPS", demo.n_steps, f"the number of samples of demo {index}")
            check_limit("DIMS", demo.n_dims, f"the number of dimensions of demo {index}")
    except (ValueError, TypeError, KeyError, IndexError, OverflowError, csv.Error, UnicodeDecodeError) as error:
        raise MplearnValueError(f"{path}: {' '.join(str(error).split())}") from None
    return demos


def load_trajectory(path: PathLike) -> Trajectory:
    """Read a file that holds exactly one trajectory (as ``save_trajectories([demo], path)`` writes).

    Raises
    ------
    ValueError
        As :func:`load_trajectories`, and when the file holds more than one trajectory.
    """
    demos = load_trajectories(path)
    if len(demos) != 1:
        raise MplearnValueError(f"{Path(path)} holds {len(demos)} trajectories, expected 1; use load_trajectories")
    return demos[0]


def _check_file(path: Path, text: bool) -> None:
    """A readable regular file, not empty, and (for text) within the size limit."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise MplearnValueError(f"no such file: {path}") from None
    if stat.S_ISDIR(info.st_mode):
        raise MplearnValueError(f"{path} is a folder, expected a file")
    if not stat.S_ISREG(info.st_mode):
        raise MplearnValueError(f"{path} is not a regular file (a FIFO, socket or device)")
    if info.st_size == 0:
        raise MplearnValueError(f"{path} is empty")
    if text:
        check_limit("TEXT_BYTES", info.st_size, f"the size of {path}")


# ----------------------------------------------------------------------- CSV
def _write_csv(trajectories, path: Path) -> None:
    names = coordinate_names(trajectories[0].n_dims)
    with_v = all(demo.recorded_v is not None for demo in trajectories)
    with_a = all(demo.recorded_a is not None for demo in trajectories)
    header = ["demo", "t", *names]
    header += [f"v{name}" for name in names] * with_v + [f"a{name}" for name in names] * with_a
    with atomic_write(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        for index, demo in enumerate(trajectories):
            columns = [demo.t[:, None], demo.x]
            columns += [demo.recorded_v] * with_v + [demo.recorded_a] * with_a
            for row in np.hstack(columns):
                writer.writerow([index, *map(repr, row.tolist())])


def _read_csv(path: Path, strokes: str = "joined", label: str | None = None) -> list[Trajectory]:
    header, body = _csv_rows(path)
    column = {name: i for i, name in enumerate(header)}
    names = _coordinate_columns(header)
    _check_pen_options(strokes, label, pen="pen" in column, labels="label" in column)
    if "demo" in column:
        ids = _numbers(body, column["demo"], "demo")
        if np.any(ids != np.round(ids)):
            raise MplearnValueError("the 'demo' column must hold integers")
        order = list(dict.fromkeys(ids.tolist()))
        groups = [np.flatnonzero(ids == number) for number in order]
    else:
        order, groups = [0], [np.arange(len(body))]
    derivative_columns = {kind: [f"{kind}{name}" for name in names] for kind in "va"}
    present = {kind: all(key in column for key in keys) for kind, keys in derivative_columns.items()}
    demos = []
    for number, rows in zip(order, groups):
        if label is not None and body[rows[0]][column["label"]] != label:
            continue
        part = lambda keys: np.column_stack([_numbers(body, column[key], key, rows) for key in keys])
        try:
            if "pen" in column:
                demos += _pen_demos(_numbers(body, column["t"], "t", rows), part(names),
                                    _pen_strokes(body, column, rows), strokes)
                continue
            demos.append(Trajectory(
                _numbers(body, column["t"], "t", rows), part(names),
                part(derivative_columns["v"]) if present["v"] else None,
                part(derivative_columns["a"]) if present["a"] else None,
            ))
        except ValueError as error:
            raise MplearnValueError(f"demo {int(number)}: {error}") from None
    return _selected(demos, label)


def _csv_rows(path: Path) -> tuple[list[str], list[list[str]]]:
    """The header and the data rows (each as long as the header) of a CSV file."""
    with open(path, newline="", encoding="utf-8-sig") as stream:
        try:
            rows = list(csv.reader(stream))
        except csv.Error as error:  # e.g. a field over csv.field_size_limit() characters
            raise MplearnValueError(f"malformed CSV ({error})") from None
    rows = [row for row in rows if row and any(cell.strip() for cell in row)]
    if not rows:
        raise MplearnValueError("the file has no header row")
    header = [cell.strip() for cell in rows[0]]
    if "t" not in header:
        raise MplearnValueError(f"the header needs a 't' column, got {header}")
    body = rows[1:]
    if not body:
        raise MplearnValueError("the file has a header but no data rows")
    bad = next((i for i, row in enumerate(body, start=2) if len(row) != len(header)), None)
    if bad is not None:
        raise MplearnValueError(f"row {bad} has {len(body[bad - 2])} fields, the header {len(header)}")
    return header, body


def _coordinate_columns(header: list[str]) -> list[str]:
    dims = next((n for n in (3, 2, 1) if coordinate_names(n) == [c for c in header if c in "xyz"]), 0)
    if not dims:
        dims = sum(1 for c in header if c.startswith("x") and c[1:].isdigit())
    if not dims:
        raise MplearnValueError(f"the header needs coordinate columns x,y[,z], got {header}")
    names = coordinate_names(dims)
    missing = [name for name in names if name not in header]
    if missing:
        raise MplearnValueError(f"the header lacks coordinate columns {missing}")
    return names


def _numbers(body: list[list[str]], index: int, name: str, rows=None) -> np.ndarray:
    """Column ``index`` (named ``name``) of the data rows ``rows`` (default all) as finite floats."""
    cells = [body[i][index] for i in (range(len(body)) if rows is None else rows)]
    try:
        values = np.array([float(cell) for cell in cells])
    except ValueError as error:
        raise MplearnValueError(f"non-numeric value in column {name!r}: {error}") from None
    if not np.all(np.isfinite(values)):
        raise MplearnValueError(f"column {name!r} holds NaN or infinite values")
    return values


def _pen_strokes(body: list[list[str]], column: dict, rows) -> np.ndarray:
    """Each row's pen-down stroke (-1 where the pen is up) from the ``pen`` and ``stroke`` columns."""
    if "stroke" not in column:
        raise MplearnValueError("a file with a 'pen' column needs a 'stroke' column")
    pen = _numbers(body, column["pen"], "pen", rows)
    if not np.all(np.isin(pen, (0, 1))):
        raise MplearnValueError("the 'pen' column must hold 1 (pen down) or 0 (pen up)")
    ink = rows[pen == 1]
    stroke = np.full(len(rows), -1.0)
    stroke[pen == 1] = _numbers(body, column["stroke"], "stroke", ink)
    return stroke


def _pen_demos(t: np.ndarray, x: np.ndarray, stroke: np.ndarray, strokes: str) -> list[Trajectory]:
    """A recording's pen-down samples as one joined pen path, or (``separate``) one per stroke.

    The pen-up samples of the file (``stroke`` -1) are not read: the path between two
    strokes is made again by :func:`mplearn.data.join_strokes`, as the pad and the
    ``words:`` source make it, so a file gives the numbers of the recording it holds.
    """
    from mplearn.data import join_strokes
    if stroke.shape != t.shape or np.any(stroke != np.round(stroke)) or np.any(stroke < -1):
        raise MplearnValueError("the strokes must be one integer per sample, -1 where the pen is up")
    down = stroke >= 0
    ids = stroke[down]
    if not ids.size:
        raise MplearnValueError("it has no pen-down sample")
    if np.any(np.diff(ids) < 0):
        raise MplearnValueError("the 'stroke' column must number the strokes 0, 1, ... in the order drawn")
    cuts = np.flatnonzero(np.diff(ids)) + 1
    times, points = np.split(t[down], cuts), np.split(x[down], cuts)
    if strokes == "separate":
        return [Trajectory(ti, xi) for ti, xi in zip(times, points) if len(ti) > 1]
    path, clock = join_strokes(points, times)
    return [Trajectory(clock, path)]


def _check_pen_options(strokes: str, label: str | None, pen: bool, labels: bool) -> None:
    if strokes not in ("joined", "separate"):
        raise MplearnValueError(f"strokes must be 'joined' or 'separate', got {strokes!r}")
    if strokes == "separate" and not pen:
        raise MplearnValueError("strokes='separate' needs a file that says where the pen is down "
                                "(a 'pen' and a 'stroke' column, or 'stroke_<i>' arrays)")
    if label is not None and not labels:
        raise MplearnValueError("label= needs a file that labels its demos (a 'label' column or a 'labels' array)")


def _selected(demos: list[Trajectory], label: str | None) -> list[Trajectory]:
    if not demos and label is not None:
        raise MplearnValueError(f"no demo is labelled {label!r}")
    return demos


# ----------------------------------------------------------------------- NPZ
def npz_arrays(trajectories) -> dict[str, Any]:
    """The arrays of the ``.npz`` file of ``trajectories`` (format, version, ``t_<i>``, ``x_<i>``, ...)."""
    arrays: dict[str, Any] = {"format": np.array(FORMAT), "version": np.array(VERSION)}
    for index, demo in enumerate(trajectories):
        arrays[f"t_{index}"], arrays[f"x_{index}"] = demo.t, demo.x
        if demo.recorded_v is not None:
            arrays[f"v_{index}"] = demo.recorded_v
        if demo.recorded_a is not None:
            arrays[f"a_{index}"] = demo.recorded_a
    return arrays


def _write_npz(trajectories, path: Path) -> None:
    with atomic_write(path, "wb") as stream:
        np.savez(stream, **npz_arrays(trajectories))


def _read_npz(path: Path, strokes: str = "joined", label: str | None = None) -> list[Trajectory]:
    arrays = read_npz(path, text=("format", "labels", "manifest"))
    if "format" not in arrays:
        if "t" in arrays and "x" in arrays:
            _check_pen_options(strokes, label, pen=False, labels=False)
            return [Trajectory(arrays["t"], arrays["x"], arrays.get("v"), arrays.get("a"))]
        raise MplearnValueError("not an mplearn trajectory file (no 'format' array, nor 't' and 'x')")
    version = arrays.get("version")
    _check_header(str(arrays["format"]), int(version) if version is not None and version.size == 1 else version)
    count = sum(1 for key in arrays if key.startswith("t_"))
    labels = _labels(arrays, count)
    _check_pen_options(strokes, label, pen="stroke_0" in arrays, labels=labels is not None)
    demos = []
    for i in range(count):
        if label is not None and labels is not None and labels[i] != label:
            continue
        if strokes == "separate":
            demos += _pen_demos(arrays[f"t_{i}"], arrays[f"x_{i}"], arrays[f"stroke_{i}"], strokes)
        else:
            demos.append(Trajectory(arrays[f"t_{i}"], arrays[f"x_{i}"], arrays.get(f"v_{i}"),
                                    arrays.get(f"a_{i}")))
    return _selected(demos, label)


def _labels(arrays: dict, count: int) -> list[str] | None:
    """The ``labels`` entry of an ``.npz`` file (a JSON list of one string per demo), if any."""
    if "labels" not in arrays:
        return None
    labels = loads_json(str(arrays["labels"]))
    if not isinstance(labels, list) or len(labels) != count or not all(isinstance(x, str) for x in labels):
        raise MplearnValueError(f"'labels' must be a JSON list of {count} strings, one per demo")
    return labels


# ---------------------------------------------------------------------- JSON
def _write_json(trajectories, path: Path) -> None:
    demos = []
    for demo in trajectories:
        entry = {"t": demo.t.tolist(), "x": demo.x.tolist()}
        if demo.recorded_v is not None:
            entry["v"] = demo.recorded_v.tolist()
        if demo.recorded_a is not None:
            entry["a"] = demo.recorded_a.tolist()
        demos.append(entry)
    with atomic_write(path, "w") as stream:
        json.dump({"format": FORMAT, "version": VERSION, "demos": demos}, stream)


def _read_json(path: Path) -> list[Trajectory]:
    document = loads_json(path.read_text(encoding="utf-8-sig"))
    if not isinstance(document, dict):
        raise MplearnValueError("expected a JSON object")
    if "format" not in document and "t" in document and "x" in document:
        entries = [document]
    else:
        _check_header(document.get("format"), document.get("version"))
        demos = document.get("demos")
        if not isinstance(demos, list):
            raise MplearnValueError("'demos' must be a list")
        entries = demos
    if not all(isinstance(entry, dict) for entry in entries):
        raise MplearnValueError("each demo must be a JSON object with 't' and 'x'")
    return [Trajectory(entry["t"], entry["x"], entry.get("v"), entry.get("a")) for entry in entries]


def _check_header(file_format, version) -> None:
    if file_format != FORMAT:
        raise MplearnValueError(f"not an mplearn trajectory file (format {file_format!r})")
    if version != VERSION:
        raise MplearnValueError(f"unsupported trajectory file version {version!r}; "
                                f"this mplearn reads version {VERSION}")
