"""The versioned model format: JSON metadata plus named arrays in one ``.npz`` file.

A model file is a NumPy ``.npz`` archive whose entry ``__meta__`` is a JSON document
``{"format": "mplearn", "version": 1, "kind": ..., "params": {...}, ...}``; every other
entry is a real float or integer array. One file is easy to hand on and is written
atomically; nothing in it can run code when loaded.

The same document lives in memory as a dict of arrays (:func:`pack`, :func:`unpack`):
``{"__meta__": <JSON string>, name: array, ...}``, exactly the entries of the file.
Every model class derives from :class:`Persistent`, which gives it ``save(file)`` and
``load(file)`` for a path *or* a binary file-like object (``io.BytesIO``), and
``to_arrays()`` / ``from_arrays(arrays)``; a composite model (a bootstrapped library and
its DMPs) embeds its parts' documents without writing them anywhere.

A file may come from anyone, so reading trusts nothing in it (:func:`read_npz`): each
entry's size and dtype are read from its zip and ``.npy`` headers and checked against the
limits of :mod:`mplearn._limits` *before* it is decompressed (object, complex and
structured arrays are refused), decompression stops at the declared size, the metadata's
size and nesting depth are bounded, and every float array must be finite. The model
classes then check each array's shape and each metadata value's type and range with
:func:`array_entry`, :func:`meta_number` and :func:`check_params` before using them.
"""

from __future__ import annotations

import inspect
import io
import json
import math
import numbers
import struct
import zipfile
import zlib
from pathlib import Path

import numpy as np

from mplearn._atomic import atomic_write
from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._limits import check_limit, limit

__all__ = ["save_model", "load_model", "read_npz", "loads_json", "array_entry", "meta_number",
           "check_params", "pack", "unpack", "Persistent", "FORMAT_VERSION", "saved_params"]

FORMAT = "mplearn"
FORMAT_VERSION = 1
_META = "__meta__"
_KINDS = "biuf"  # bool, integer, unsigned, float


def pack(kind: str, meta: dict, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The document of a model of type ``kind`` as a dict of arrays (the file's entries)."""
    document = {"format": FORMAT, "version": FORMAT_VERSION, "kind": kind, **meta}
    payload = {name: np.array(value) for name, value in arrays.items()}   # copies: no sharing
    if _META in payload:
        raise MplearnValueError(f"array name {_META!r} is reserved")
    return {_META: np.array(json.dumps(document)), **payload}


def save_model(file, kind: str, meta: dict, arrays: dict[str, np.ndarray]) -> None:
    """Write a model of type ``kind`` with JSON-able ``meta`` and numeric ``arrays``.

    ``file`` is a path (written atomically) or a binary file-like object.
    """
    entries = pack(kind, meta, arrays)
    if hasattr(file, "write"):
        np.savez(file, **entries)
        return
    with atomic_write(Path(file), "wb") as stream:
        np.savez(stream, **entries)


def _read_entry(archive: zipfile.ZipFile, info: zipfile.ZipInfo, text: set) -> np.ndarray:
    name = info.filename[:-len(".npy")]
    with archive.open(info) as stream:
        version = np.lib.format.read_magic(stream)
        reader = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                  else np.lib.format.read_array_header_2_0)
        shape, fortran, dtype = reader(stream)
        if dtype.hasobject or dtype.fields is not None:
            raise MplearnValueError(f"entry {name!r} holds {dtype} objects; only numbers are read")
        if dtype.kind not in _KINDS and not (dtype.kind == "U" and name in text):
            what = "complex numbers" if dtype.kind == "c" else f"dtype {dtype}"
            raise MplearnValueError(f"entry {name!r} holds {what}; expected real numbers")
        count = math.prod(shape)
        if count * dtype.itemsize > info.file_size:
            raise MplearnValueError(f"entry {name!r} is truncated (shape {shape}, {info.file_size} bytes)")
        data = stream.read(count * dtype.itemsize)
    if len(data) != count * dtype.itemsize:
        raise MplearnValueError(f"entry {name!r} is truncated")
    array = np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")
    return array.astype(dtype.newbyteorder("="), copy=True)


#: The largest magnitude of a number in a model or array file: its squares and products
#: stay finite (a goal of 1e308 made every rollout NaN).
MAX_MAGNITUDE = 1e150


def _check_finite(arrays: dict) -> None:
    """Every float entry finite and within ±:data:`MAX_MAGNITUDE` (files and in-memory arrays alike)."""
    for name, array in arrays.items():
        if array.dtype.kind == "f" and array.size:
            if not np.all(np.isfinite(array)):
                raise MplearnValueError(f"entry {name!r} holds NaN or infinite values")
            if np.max(np.abs(array)) > MAX_MAGNITUDE:
                raise MplearnValueError(f"entry {name!r} holds {np.max(np.abs(array)):.3g}, beyond "
                                        f"±{MAX_MAGNITUDE:g}")


def read_npz(path, text=("__meta__", "format"), limits=None) -> dict[str, np.ndarray]:
    """Read every array of an ``.npz`` file, checking sizes and dtypes before decompressing.

    Parameters
    ----------
    path : str, Path or binary file-like
    text : collection of str
        Entries that may hold a unicode string (format tags, JSON metadata); every other
        entry must hold real numbers.
    limits : dict of str to str, optional
        ``{entry: limit name}``: entries with a limit of their own (``META_BYTES``).

    Returns
    -------
    dict of str to ndarray
        Float arrays are all finite.

    Raises
    ------
    ValueError
        Not a zip of ``.npy`` entries, an entry over the limits (the message says how to
        lift them), a non-numeric, complex, truncated or non-finite entry.
    """
    path = path if hasattr(path, "read") else Path(path)
    name = path.name if isinstance(path, Path) else _name(path)
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            if any(not info.filename.endswith(".npy") for info in infos):
                raise MplearnValueError("it holds entries that are not .npy arrays")
            check_limit("ARRAY_BYTES", sum(info.file_size for info in infos),
                        f"the decompressed size of {name}")
            for info in infos:
                if info.filename[:-4] in (limits or {}):
                    check_limit(limits[info.filename[:-4]], info.file_size, f"the size of {info.filename}")
            arrays = {info.filename[:-4]: _read_entry(archive, info, set(text)) for info in infos}
    except (zipfile.BadZipFile, zlib.error, struct.error, OSError, EOFError, NotImplementedError,
            RuntimeError, OverflowError) as error:
        raise MplearnValueError(f"damaged archive ({' '.join(str(error).split())})") from None
    _check_finite(arrays)
    return arrays


def _name(file) -> str:
    """How messages name ``file``: its path, or what a file-like object says it is."""
    if hasattr(file, "read") or hasattr(file, "write"):
        return str(getattr(file, "name", None) or "the given stream")
    return str(file)


def _depth(value) -> int:
    depth, level = 0, [value]
    while level:
        depth += 1
        level = [v for item in level if isinstance(item, (list, dict))
                 for v in (item.values() if isinstance(item, dict) else item)]
    return depth - 1


def loads_json(text: str):
    """``json.loads`` with the nesting depth bounded (limit ``JSON_DEPTH``); ValueError otherwise."""
    try:
        document = json.loads(text)
    except RecursionError:
        raise MplearnValueError(f"JSON nested deeper than {limit('JSON_DEPTH')} levels") from None
    check_limit("JSON_DEPTH", _depth(document), "the JSON nesting depth")
    return document


def _check_document(document, source: str, kind: str) -> dict:
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise MplearnValueError(f"{source} is not an mplearn model file")
    version = document.get("version")
    if type(version) is not int or version != FORMAT_VERSION:   # not True, not 1.0
        raise MplearnValueError(f"{source} has model format version {_short(version)}; "
                                f"this mplearn reads version {FORMAT_VERSION}")
    if document.get("kind") != kind:
        raise MplearnValueError(f"{source} holds a {document.get('kind')!r} model, expected {kind!r}")
    return document


def unpack(arrays: dict, kind: str, source: str = "the arrays") -> tuple[dict, dict[str, np.ndarray]]:
    """Split a dict of arrays made by :func:`pack` into ``(meta, arrays)``, trusting nothing.

    The same checks as a file gets: numeric, real, finite arrays; JSON metadata within
    the limits ``META_BYTES`` and ``JSON_DEPTH``; format, version and ``kind``.

    Raises
    ------
    ValueError
        Naming ``source``.
    """
    if not isinstance(arrays, dict):
        raise MplearnTypeError(f"arrays must be a dict of arrays, got {type(arrays).__name__}")
    try:
        entries = {str(name): np.array(value) for name, value in arrays.items()}   # copies
        for name, array in entries.items():
            if name != _META and (array.dtype.kind not in _KINDS or array.dtype.hasobject):
                raise MplearnValueError(f"entry {name!r} holds {array.dtype}; expected real numbers")
        _check_finite(entries)
        if _META not in entries or entries[_META].dtype.kind != "U" or entries[_META].ndim != 0:
            raise MplearnValueError("no metadata entry")
        text = str(entries.pop(_META))
        check_limit("META_BYTES", len(text.encode()), "the size of the metadata")
        document = loads_json(text)
    except ValueError as error:
        raise MplearnValueError(f"{source} is not an mplearn model file ({error})") from None
    return _check_document(document, source, kind), entries


def load_model(file, kind: str) -> tuple[dict, dict[str, np.ndarray]]:
    """Read a model file written by :func:`save_model`, checking format, version and kind.

    ``file`` is a path or a binary file-like object.

    Returns
    -------
    meta : dict
    arrays : dict of str to ndarray
        Real, finite where floating point (see :func:`read_npz`).

    Raises
    ------
    ValueError
        For a missing, corrupt or foreign file, another version, or another kind.
    """
    source = _name(file)
    if hasattr(file, "read"):
        file = io.BytesIO(file.read())
    else:
        file = Path(file)
        if not file.is_file():
            raise MplearnValueError(f"no such model file: {file}" if not file.exists()
                                    else f"{file} is not a regular file")
    if not zipfile.is_zipfile(file):
        raise MplearnValueError(f"{source} is not an mplearn model file (not an .npz archive)")
    try:
        arrays = read_npz(file, limits={_META: "META_BYTES"})
    except ValueError as error:
        raise MplearnValueError(f"{source} is not an mplearn model file ({error})") from None
    return unpack(arrays, kind, source)


class Persistent:
    """Saving and loading for a model class, to files and in memory.

    A subclass sets ``_KIND`` and implements ``_to_document() -> (meta, arrays)`` and
    the classmethod ``_from_document(meta, arrays)``, which checks everything it reads;
    any ``KeyError``, ``TypeError``, ``ValueError``, ``IndexError``, ``AttributeError``
    or ``LinAlgError`` it raises becomes one ``ValueError`` naming the source.
    ``_check_kind(meta, source)`` may refuse a document of the right kind but the wrong
    sort before that (a plain primitive library where a bootstrapped one is wanted).
    """

    _KIND = ""

    @classmethod
    def _check_kind(cls, meta: dict, source: str) -> None:
        """Refuse ``meta`` with a ValueError naming ``source`` (default: accept)."""

    @classmethod
    def _restore(cls, meta: dict, arrays: dict, source: str):
        cls._check_kind(meta, source)
        try:
            return cls._from_document(meta, arrays)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError,
                np.linalg.LinAlgError) as error:
            raise MplearnValueError(f"{source} is a damaged {cls._KIND} model file ({error})") from None

    def save(self, file) -> None:
        """Write the versioned model format (JSON metadata + arrays in one ``.npz``, no pickle).

        Parameters
        ----------
        file : str, Path or binary file-like
            A path is written atomically; a stream (``io.BytesIO``) is written as it is.
        """
        save_model(file, self._KIND, *self._to_document())

    @classmethod
    def load(cls, file):
        """Read a model written by :meth:`save` from a path or a binary file-like object.

        Every array's shape and every metadata value's type and range are checked
        before use; a corrupt, foreign or hostile file raises ``ValueError``.
        """
        meta, arrays = load_model(file, cls._KIND)
        return cls._restore(meta, arrays, _name(file))

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The model in memory: ``{"__meta__": JSON string, name: array, ...}`` (what :meth:`save` writes)."""
        return pack(self._KIND, *self._to_document())

    @classmethod
    def from_arrays(cls, arrays: dict):
        """The model from :meth:`to_arrays`'s dict, checked as a file would be."""
        meta, arrays = unpack(arrays, cls._KIND)
        return cls._restore(meta, arrays, "the arrays")


def array_entry(arrays: dict, name: str, shape: tuple, integer: bool = False) -> np.ndarray:
    """The entry ``name`` as a float (or integer) array of ``shape``; ``None`` in ``shape`` is any size.

    Raises ``ValueError`` naming the entry when it is missing or has another shape.
    """
    if name not in arrays:
        raise MplearnValueError(f"array {name!r} is missing")
    array = np.asarray(arrays[name])
    if array.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, array.shape)):
        expected = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise MplearnValueError(f"array {name!r} has shape {array.shape}, expected {expected}")
    if integer and array.dtype.kind not in "biu":
        raise MplearnValueError(f"array {name!r} must hold integers, got {array.dtype}")
    return array.astype(int if integer else float)


def _short(value) -> str:
    """``repr(value)``, cut to 40 characters (a hostile ``10**400`` stays one short line)."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def meta_number(mapping: dict, key: str, low=None, high=None, integer: bool = False,
                positive: bool = False):
    """``mapping[key]`` checked to be a finite real (or integer) in ``[low, high]``.

    ``positive`` requires ``> 0``. Raises ``ValueError`` naming ``key``.
    """
    if not isinstance(mapping, dict) or key not in mapping:
        raise MplearnValueError(f"metadata {key!r} is missing")
    value = mapping[key]
    kind = numbers.Integral if integer else numbers.Real
    if isinstance(value, bool) or not isinstance(value, kind) or not _number_fits(value):
        what = "an integer of 64 bits" if integer else f"a finite number within ±{MAX_MAGNITUDE:g}"
        raise MplearnValueError(f"metadata {key!r} must be {what}, got {_short(value)}")
    if positive and not value > 0:
        raise MplearnValueError(f"metadata {key!r} must be positive, got {_short(value)}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise MplearnValueError(f"metadata {key!r} must lie in [{low}, {high}], got {_short(value)}")
    return int(value) if integer else float(value)


def _finite(value) -> bool:
    """``value`` is a finite float (a JSON integer such as ``10**400`` that no float holds is not)."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _number_fits(value: int | float) -> bool:
    """A JSON number a model can hold: an integer of 64 bits, or a finite float within ±MAX_MAGNITUDE."""
    if isinstance(value, int):
        return abs(value) < 2 ** 63
    return _finite(value) and abs(value) <= MAX_MAGNITUDE


def _like(default, value) -> bool:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if default is None or default is inspect.Parameter.empty:
        return _number_fits(value) if number else value is None or isinstance(value, (bool, str, list))
    if isinstance(default, bool):
        return isinstance(value, bool)
    if isinstance(default, numbers.Integral):
        return isinstance(value, int) and number and _number_fits(value)
    if isinstance(default, numbers.Real):
        if isinstance(value, list):  # a per-dimension or per-neuron value (``slope``)
            return len(value) <= limit("N_HIDDEN") and all(_like(default, v) for v in value)
        return number and _number_fits(value)
    if isinstance(default, str):
        return isinstance(value, str) and len(value) < 200
    if isinstance(default, (tuple, list)):
        return (isinstance(value, list) and len(value) <= 16
                and all(_like(item, v) for item, v in zip(default, value)))
    return True


def saved_params(estimator) -> dict:
    """An estimator's hyperparameters as its file keeps them (:func:`check_params` reads them
    back): JSON scalars, tuples and arrays as lists, a seed that is not an integer as None."""
    out = {}
    for name, value in estimator.get_params(deep=False).items():
        if isinstance(value, (tuple, list, np.ndarray)):
            value = np.asarray(value, dtype=float).tolist()
        elif name == "random_state" and not isinstance(value, (int, np.integer)):
            value = None
        out[name] = value.item() if isinstance(value, np.generic) else value
    return out


def check_params(cls, params) -> dict:
    """Hyperparameters read from a file: known names, each of its default's type.

    A numeric default accepts numbers (finite), a string default strings, a tuple
    default a short list of numbers, a ``None`` default any JSON scalar. The
    estimator's own checks then run on first use. Raises ``ValueError`` naming the parameter.
    """
    if not isinstance(params, dict):
        raise MplearnValueError(f"params must be a JSON object, got {type(params).__name__}")
    defaults = {name: p.default for name, p in inspect.signature(cls).parameters.items()
                if p.kind is p.KEYWORD_ONLY or p.kind is p.POSITIONAL_OR_KEYWORD}
    for key, value in params.items():
        if key not in defaults:
            raise MplearnValueError(f"unknown parameter {key!r}")
        if key == "random_state" and not (value is None or (type(value) is int and 0 <= value < 2**64)):
            raise MplearnValueError(f"parameter 'random_state' must be a seed (an integer in [0, 2**64)) or null, "
                                    f"got {value!r}")
        if not _like(defaults[key], value):
            raise MplearnValueError(f"parameter {key!r} has the wrong type or value: {_short(value)}")
    return dict(params)
