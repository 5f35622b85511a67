"""``mplearn serve``: a drawing pad in the browser that records handwriting and runs mplearn on it.

A FastAPI app (:func:`create_app`) over a SQLite store (:class:`Store`): the page
records pen, mouse and touch strokes through pointer events (with timestamps and
pressure), joins each recording's strokes into one pen path as the ``words:`` source
does (:func:`mplearn.data.join_strokes`), keeps recordings in collections, and runs
decompositions (Ch. 7), NiVF (Ch. 3) and DMP (Ch. 5) fits and bootstraps (Ch. 8) on
them, streaming a bootstrap's progress and its growing library to the page.
Collections download with every recorded channel as ``.csv``/``.npz`` files that
``file:`` URIs read back as the pad's pen paths, or as a ``.zip`` with a manifest
(:func:`collection_export`, :func:`exported_strokes`); learned libraries as files for
``mplearn decompose --library`` (:func:`export_library`). Runs are kept with their
outcome, can be cancelled and run again, and a restarted server runs what was queued.
"""

from typing import Any

from mplearn._typing import PathLike
from mplearn.serve._app import create_app
from mplearn.serve._export import CSV_COLUMNS, collection_export, exported_strokes
from mplearn.serve._ink import MM_PER_PX, recording_trajectory
from mplearn.serve._schemas import LIMITS
from mplearn.serve._store import SCHEMA_VERSION, Store
from mplearn.serve._work import export_library

__all__ = ["CSV_COLUMNS", "LIMITS", "MM_PER_PX", "SCHEMA_VERSION", "Store", "collection_export", "create_app",
           "export_library", "exported_strokes", "recording_trajectory", "serve"]


def serve(host: str = "127.0.0.1", port: int = 8000, db: PathLike = "mplearn-pad.sqlite", **options: Any) -> None:
    """Run the pad with uvicorn until interrupted (localhost only unless ``host`` says otherwise)."""
    import uvicorn
    loopback = host in ("127.0.0.1", "localhost", "::1")
    app = create_app(db, allowed_hosts=None if not loopback else ("127.0.0.1", "localhost", "::1"),
                     **options)
    uvicorn.run(app, host=host, port=port, log_level="warning", timeout_graceful_shutdown=5)
