"""A collection of the pad as files a researcher keeps: every recorded channel, and a manifest.

Three downloads (``GET /api/collections/{id}/download?format=...``):

``csv``
    One row per recorded sample and per sample of a pen-up bridge, in time order, with
    the columns of :data:`CSV_COLUMNS`: what mplearn reads (``demo,t,x,y``: the pen path
    in seconds and millimetres, y up), the pen state (``pen``, ``stroke``), and every
    channel as the browser recorded it (``t_ms``, ``x_px``, ``y_px``, ``pressure``,
    ``pointer``), with the recording's id and label. ``file:`` URIs read it back as the
    pad's pen paths, bridges made again (:mod:`mplearn.io`), so the CLI gets the page's
    numbers; ``?strokes=separate`` gives each stroke, ``?label=`` one word.
``npz``
    The pen paths as :func:`mplearn.io.save_trajectories` writes them (``t_<i>``,
    ``x_<i>``) with ``stroke_<i>``, ``pressure_<i>`` (-1 where the pen is up or the
    device gives none), ``labels`` and ``manifest`` (JSON).
``zip``
    The data set to keep and cite: ``recordings.csv``, ``recordings.npz``,
    ``manifest.json`` (the collection, each recording with its SHA-256 as stored,
    units, columns, and the files' SHA-256) and a ``README.md`` that says how to read
    and cite it.

Deleted recordings are left out (the manifest counts them).
"""

from __future__ import annotations

import csv
import datetime
import hashlib
import io
import json
import time
import zipfile
from collections import Counter

import numpy as np

from mplearn._typing import PathLike
from mplearn.serve._ink import MM_PER_PX, ink_arrays, join_ink
from mplearn.trajectory import Trajectory

__all__ = ["CSV_COLUMNS", "EXPORT_TYPES", "collection_export", "exported_strokes"]

EXPORT_TYPES = {"csv": "text/csv", "npz": "application/octet-stream", "zip": "application/zip"}

CSV_COLUMNS = {
    "demo": "the recording's place in the file, 0, 1, ...",
    "t": "s from the recording's first sample",
    "x": "mm to the right (pad millimetres: 96 px per inch of the pad, not the size on the glass)",
    "y": "mm up",
    "pen": "1 for a recorded sample (pen down), 0 for a sample of the pen-up bridge mplearn draws "
           "between two strokes (mplearn.data.join_strokes)",
    "stroke": "the pen-down stroke, 0, 1, ... in the order drawn (empty where the pen is up)",
    "pressure": "as the device reports it, 0 to 1 (0.5 from a mouse; empty where the pen is up "
                "or the device gives none)",
    "pointer": "mouse, pen or touch (empty where the pen is up)",
    "recording": "the recording's id in the pad's store",
    "label": "the recording's label",
    "t_ms": "the browser's event time stamp, ms, as recorded (empty where the pen is up)",
    "x_px": "CSS px from the pad's left edge, as recorded",
    "y_px": "CSS px from the pad's top edge (y down), as recorded",
}


def _iso(seconds: float) -> str:
    return datetime.datetime.fromtimestamp(seconds, datetime.UTC).isoformat(timespec="seconds")


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _ink(recording: dict) -> tuple[list[np.ndarray], list[np.ndarray], Trajectory]:
    """A recording's strokes in mm and s (:func:`ink_arrays`) and their joined pen path, made once."""
    positions, times = ink_arrays(recording["strokes"])
    return positions, times, join_ink(positions, times)


def _rows(demo: int, recording: dict, ink: tuple) -> list[list]:
    """The CSV rows of one recording: its samples and its bridges' samples, in time order."""
    strokes = recording["strokes"]
    positions, times, path = ink
    base = [recording["id"], recording["label"]]
    rows = []
    for k, (stroke, x, t) in enumerate(zip(strokes, positions, times)):
        pressure = stroke.get("p") or [""] * len(t)
        rows += [[demo, repr(ti), repr(xi), repr(yi), 1, k, p, stroke["pointer"], *base, repr(t_ms), repr(x_px), repr(y_px)]
                 for ti, (xi, yi), p, t_ms, x_px, y_px in zip(t.tolist(), x.tolist(), pressure, stroke["t"],
                                                              stroke["x"], stroke["y"])]
    recorded = set(np.concatenate(times).tolist())
    rows += [[demo, repr(t), repr(x), repr(y), 0, "", "", "", *base, "", "", ""]
             for t, (x, y) in zip(path.t.tolist(), path.x.tolist()) if t not in recorded]
    return sorted(rows, key=lambda row: float(row[1]))


def _csv(recordings: list[dict], inks: list[tuple]) -> bytes:
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for demo, (recording, ink) in enumerate(zip(recordings, inks)):
        writer.writerows(_rows(demo, recording, ink))
    return stream.getvalue().encode()


def _npz(recordings: list[dict], inks: list[tuple], manifest: dict) -> bytes:
    from mplearn.io import npz_arrays
    paths = [path for _, _, path in inks]
    arrays = npz_arrays(paths)
    for i, (recording, (_, times, path)) in enumerate(zip(recordings, inks)):
        stroke, pressure = {}, {}
        for k, (s, t) in enumerate(zip(recording["strokes"], times)):
            stroke.update(dict.fromkeys(t.tolist(), k))
            pressure.update(zip(t.tolist(), s.get("p") or [-1.0] * len(t)))
        arrays[f"stroke_{i}"] = np.array([stroke.get(t, -1) for t in path.t.tolist()])
        arrays[f"pressure_{i}"] = np.array([pressure.get(t, -1.0) for t in path.t.tolist()])
    arrays["labels"] = np.array(json.dumps([r["label"] for r in recordings]))
    arrays["manifest"] = np.array(json.dumps(manifest))
    stream = io.BytesIO()
    np.savez(stream, **arrays)
    return stream.getvalue()


def _manifest(collection: dict, recordings: list[dict], n_deleted: int) -> dict:
    import mplearn
    return {
        "format": "mplearn.pad-collection", "version": 1,
        "title": f"{collection['name']}: handwriting recorded with the mplearn pad",
        "collection": {"id": collection["id"], "name": collection["name"], "created": _iso(collection["created"])},
        "exported": _iso(time.time()),
        "mplearn": mplearn.__version__,
        "mm_per_px": MM_PER_PX,
        "labels": dict(Counter(r["label"] for r in recordings)),
        "n_recordings": len(recordings), "n_deleted_left_out": n_deleted,
        "recordings": [{"demo": i, "id": r["id"], "label": r["label"], "created": _iso(r["created"]),
                        "n_samples": r["n_points"], "n_strokes": len(r["strokes"]),
                        "pointers": sorted({s["pointer"] for s in r["strokes"]}),
                        "duration_s": (r["strokes"][-1]["t"][-1] - r["strokes"][0]["t"][0]) / 1000.0,
                        "sha256": r["sha256"]} for i, r in enumerate(recordings)],
        "columns": CSV_COLUMNS,
    }


_README = """# {title}

{n_recordings} recordings ({label_counts}), exported {exported} by mplearn {mplearn}.

- `recordings.csv`: every recorded sample with every channel, and the pen-up bridges
  (column `pen` = 0); the columns are described in `manifest.json` ("columns").
- `recordings.npz`: the pen paths for numpy (`t_<i>`, `x_<i>`, `stroke_<i>`, `pressure_<i>`).
- `manifest.json`: the collection, each recording with the SHA-256 of its strokes as stored,
  and the SHA-256 of these files.

Read it with mplearn (the pen lifts are bridged as on the pad, so the numbers are the pad's):

    mplearn data show file:recordings.csv
    mplearn decompose --data "file:recordings.csv?label=<label>"
    mplearn dmp fit --data "file:recordings.csv?strokes=separate"

Cite it as: {title}, {n_recordings} recordings, exported {exported},
recordings.csv SHA-256 {csv_sha256}.
"""


def collection_export(collection: dict, recordings: list[dict], kind: str, n_deleted: int = 0) -> bytes:
    """The bytes of a collection's ``csv``, ``npz`` or ``zip`` download.

    Parameters
    ----------
    collection : dict
        ``{"id", "name", "created"}`` (:meth:`Store.collection_info`).
    recordings : list of dict
        The live recordings with their strokes and ``sha256`` (:meth:`Store.recordings`).
    kind : {"csv", "npz", "zip"}
    n_deleted : int
        Deleted recordings left out, for the manifest.
    """
    inks = [_ink(recording) for recording in recordings]      # joined once, for every file
    if kind == "csv":
        return _csv(recordings, inks)
    manifest = _manifest(collection, recordings, n_deleted)
    if kind == "npz":
        return _npz(recordings, inks, manifest)
    files = {"recordings.csv": _csv(recordings, inks), "recordings.npz": _npz(recordings, inks, manifest)}
    manifest["files"] = {name: _digest(data) for name, data in files.items()}
    labels = ", ".join(f"{count} x {label or '(no label)'}" for label, count in manifest["labels"].items())
    files["manifest.json"] = json.dumps(manifest, indent=1).encode()
    files["README.md"] = _README.format(**manifest, label_counts=labels,
                                        csv_sha256=manifest["files"]["recordings.csv"]).encode()
    stream = io.BytesIO()
    with zipfile.ZipFile(stream, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in files.items():
            archive.writestr(name, data)
    return stream.getvalue()


def exported_strokes(path: PathLike) -> list[list[dict]]:
    """The recordings of a pad CSV export as the pad sent them: each one's strokes with
    their times (ms), positions (px), pressures and pointer type, read from the raw
    columns (what ``POST /api/collections/{id}/recordings`` takes back).

    Parameters
    ----------
    path : str or Path
        A ``csv`` download of :func:`collection_export`.

    Returns
    -------
    list of list of dict
        Per recording, in the file's order, ``{"t", "x", "y", "p", "pointer"}`` per stroke
        (``p`` None where the device gave no pressure).
    """
    from mplearn._errors import MplearnValueError
    recordings: dict[int, dict[int, dict]] = {}
    with open(path, newline="", encoding="utf-8-sig") as stream:
        reader = csv.DictReader(stream)
        if reader.fieldnames is None or set(CSV_COLUMNS) - set(reader.fieldnames):
            raise MplearnValueError(f"{path} is not a pad export: it lacks the columns "
                                    f"{sorted(set(CSV_COLUMNS) - set(reader.fieldnames or ()))}")
        for row in reader:
            if row["pen"] != "1":
                continue
            stroke = recordings.setdefault(int(row["demo"]), {}).setdefault(
                int(row["stroke"]), {"t": [], "x": [], "y": [], "p": [], "pointer": row["pointer"]})
            for key, column in (("t", "t_ms"), ("x", "x_px"), ("y", "y_px")):
                stroke[key].append(float(row[column]))
            stroke["p"].append(float(row["pressure"]) if row["pressure"] else None)
    for strokes in recordings.values():
        for stroke in strokes.values():
            if None in stroke["p"]:
                stroke["p"] = None
    return [list(strokes.values()) for _, strokes in sorted(recordings.items())]
