"""Parse data URIs (``scheme:spec``) and dispatch them to their sources."""

from __future__ import annotations

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn.trajectory import Trajectory

__all__ = ["load", "list_sources", "SCHEMES"]

SCHEMES = ("lasa", "words", "synthetic", "file")


def _loader(scheme: str):
    if scheme == "lasa":
        from mplearn.data._lasa import load_lasa
        return load_lasa
    if scheme == "words":
        from mplearn.data._words import load_words
        return load_words
    if scheme == "synthetic":
        from mplearn.data._synthetic import load_synthetic
        return load_synthetic
    return _load_file


def _load_file(spec: str) -> list[Trajectory]:
    """``<path>[?strokes=joined|separate&label=<label>]`` (see :func:`mplearn.io.load_trajectories`)."""
    from pathlib import Path
    from urllib.parse import unquote

    from mplearn.io import load_trajectories
    path, _, query = spec.rpartition("?") if "?" in spec and not Path(spec).exists() else (spec, "", "")
    options: dict[str, str] = {}
    for pair in filter(None, query.split("&")):
        key, _, value = pair.partition("=")
        if key not in ("strokes", "label"):
            raise MplearnValueError(f"unknown file option {key!r}; known: strokes, label")
        if key in options:
            raise MplearnValueError(f"file option {key!r} is given twice")
        options[key] = unquote(value)
    return load_trajectories(path, **options)


def load(uri: str) -> list[Trajectory]:
    """Load the demonstrations named by a data URI.

    Parameters
    ----------
    uri : str
        ``lasa:<Shape>``, ``words:<text>[@font]``, ``synthetic:<name>[?key=value&...]``
        or ``file:<path>[?strokes=separate&label=<label>]``; a bare path to an existing ``.csv/.npz/.json`` file is
        read as ``file:``.

    Returns
    -------
    list of Trajectory
        One or more demonstrations of the same dimension.
    """
    if not isinstance(uri, str):
        raise MplearnTypeError(f"a data URI must be a string, got {type(uri).__name__}")
    if "\x00" in uri:
        raise MplearnValueError(f"data URI {uri!r} contains a NUL byte, which no file name or source holds")
    scheme, separator, spec = uri.partition(":")
    if scheme.lower() in ("http", "https", "ftp") and spec.startswith("//"):
        raise MplearnValueError(f"data URI {uri!r}: mplearn reads no network addresses; download the "
                                "file and give file:<path>")
    if not separator or scheme not in SCHEMES:
        if uri.lower().endswith((".csv", ".npz", ".json")):
            scheme, spec = "file", uri
        else:
            raise MplearnValueError(f"unknown data source {uri!r}; expected one of "
                                    + ", ".join(f"{s}:..." for s in SCHEMES))
    if not spec:
        raise MplearnValueError(f"data URI {uri!r} names nothing after '{scheme}:'")
    return _loader(scheme)(spec)


def list_sources() -> list[dict]:
    """The data sources that ship with mplearn, with their numbers of demos and dims."""
    from mplearn.data._lasa import LASA_SHAPES, load_lasa
    sources = []
    for shape in LASA_SHAPES:
        demos = load_lasa(shape)
        sources.append({"uri": f"lasa:{shape}", "n_demos": len(demos), "n_dims": demos[0].n_dims})
    from mplearn.data._synthetic import SYNTHETIC_NAMES
    from mplearn.data._words import DEFAULT_WORDS
    for word in DEFAULT_WORDS:
        sources.append({"uri": f"words:{word}", "n_demos": 1, "n_dims": 2})
    for name in SYNTHETIC_NAMES:
        demos = load(f"synthetic:{name}")
        sources.append({"uri": f"synthetic:{name}", "n_demos": len(demos), "n_dims": demos[0].n_dims})
    return sources
