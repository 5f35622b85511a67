"""The FastAPI app of ``mplearn serve``: the pad's page and its JSON API.

Routes (all JSON unless said otherwise)::

    GET  /                                   the pad (static HTML/JS, no build step)
    GET  /api/collections                    collections with their number of recordings
    POST /api/collections                    {"name"} -> the collection (created when new)
    GET  /api/collections/{id}/recordings    ?strokes=true adds the raw strokes; ?deleted=true the deleted ones
    POST /api/collections/{id}/recordings    {"label", "strokes": [{"t", "x", "y", "p", "pointer"}]}
    GET  /api/collections/{id}/download      ?format=csv|npz|zip: every channel, for `file:` URIs (zip: + manifest)
    POST /api/collections/{id}/runs          {"kind": "bootstrap"|"nivf"|"dmp", ...}: queue a run
    GET  /api/recordings/{id}                one recording with its strokes (and when it was deleted)
    DELETE /api/recordings/{id}              soft delete: out of every fit, run and export; undone by
    POST /api/recordings/{id}/restore        ... this
    PATCH /api/recordings/{id}               {"label"} and/or {"collection_id"}: relabel, move
    POST /api/recordings/{id}/decompose      {"library": "mjm7"|"mjm51"|"lib:<id>", "criterion", "precision",
                                             "max_error" | "via_points"}: + the primitives used, warnings
    GET  /api/runs, /api/runs/{id}           runs (?collection=id) with their outcome; one run with progress and result
    POST /api/runs/{id}/cancel               stop a queued or running run
    POST /api/runs/{id}/rerun                queue a finished run again (after a restart: an interrupted one)
    GET  /api/runs/{id}/events               server-sent events: "progress" per iteration, "end"
    GET  /api/libraries                      learned libraries
    GET  /api/libraries/{id}/download        the library file (`mplearn decompose --library`)
    GET  /api/health                         store check: recordings verified against their hashes

Bad input answers 4xx with ``{"error": "<one line>"}``; a full server 503 (decompositions)
or 429 (runs). No client-supplied string ever names a file: files are addressed by ids.
"""

from __future__ import annotations

import asyncio
import functools
import json
import os
import time
import uuid
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Annotated

from fastapi import FastAPI, Query, Request
from fastapi import Path as PathParameter
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from starlette.middleware.trustedhost import TrustedHostMiddleware

from mplearn._errors import MplearnValueError
from mplearn._typing import PathLike
from mplearn.serve._export import EXPORT_TYPES, collection_export
from mplearn.serve._ink import recording_trajectory
from mplearn.serve._runs import Busy, Decompositions, Runner
from mplearn.serve._schemas import (
    LIMITS,
    SQLITE_INTEGERS,
    CollectionIn,
    DecomposeIn,
    RecordingIn,
    RecordingPatch,
    RunIn,
)
from mplearn.serve._store import SCHEMA_VERSION, Store, canonical_json

__all__ = ["create_app"]

RowId = Annotated[int, PathParameter(**SQLITE_INTEGERS)]

_STATIC = Path(__file__).parent / "static"
_LOOPBACK = ("127.0.0.1", "localhost", "::1", "[::1]")
_POLL_SECONDS = 0.2        # how often an event stream looks at its run in the store
_KEEPALIVE_SECONDS = 15.0
_READ_THREADS = 4           # store reads (and files made from them)
_WRITE_THREADS = 1          # store writes: SQLite takes one at a time, each waits for the disk


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


def _validation_message(error: RequestValidationError) -> str:
    parts = []
    for item in error.errors():
        where = ".".join(str(part) for part in item.get("loc", ()) if part != "body")
        message = item.get("msg", "invalid").removeprefix("Value error, ")
        parts.append(f"{where}: {message}" if where else message)
    return "; ".join(parts[:5]) + (f" (and {len(parts) - 5} more)" if len(parts) > 5 else "")


class _BoundedBody:
    """ASGI middleware: refuse (413) a request whose body is, or says it is, over ``limit`` bytes."""

    def __init__(self, app, limit: int):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        length = dict(scope["headers"]).get(b"content-length", b"0")
        if not length.isdigit() or int(length) > self.limit:
            return await self._refuse(scope, receive, send)
        received = 0

        async def bounded():
            nonlocal received
            message = await receive()
            received += len(message.get("body", b""))
            if received > self.limit:
                raise MplearnValueError(f"the request body may hold at most {self.limit} bytes")
            return message

        return await self.app(scope, bounded, send)

    async def _refuse(self, scope, receive, send):
        response = _error(413, f"the request body may hold at most {self.limit} bytes")
        await response(scope, receive, send)


class _ServerTiming:
    """ASGI middleware: a ``Server-Timing: app;dur=<ms>`` header on every answer, the time
    from the request reaching the app to its answer starting (what a client's latency
    beyond it spends in the network, in uvicorn and in the event loop's queue)."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        started = time.perf_counter()

        async def timed(message):
            if message["type"] == "http.response.start":
                duration = f"app;dur={1000 * (time.perf_counter() - started):.1f}".encode()
                message = {**message, "headers": [*message.get("headers", []), (b"server-timing", duration)]}
            await send(message)

        return await self.app(scope, receive, timed)


def _join_and_add(store: Store, collection_id: int, label: str, strokes: list[dict]):
    """The recording's pen path (checks that it joins), then its id in the store."""
    trajectory = recording_trajectory(strokes)
    return trajectory, store.add_recording(collection_id, label, strokes)


def _call(function, *args):
    """``function(*args)`` in a reading thread (asyncio's default executor)."""
    return asyncio.to_thread(function, *args)


def _write(app: FastAPI, function, *args):
    """``function(*args)`` in the app's one writing thread."""
    return asyncio.get_running_loop().run_in_executor(app.state.writes, functools.partial(function, *args))


def create_app(db: PathLike, *, n_jobs: int | None = None, run_slots: int = 1, max_runs: int = 8,
               allowed_hosts: Sequence[str] | None = _LOOPBACK, run_seconds: float = 900.0,
               answer_within: float | None = 2.0) -> FastAPI:
    """The pad's app on the store ``db``.

    Parameters
    ----------
    db : str or Path
        The SQLite file (created when missing).
    n_jobs : int, optional
        Decomposition worker processes (default: the CPUs, at most 4).
    run_slots : int, default 1
        Runs (bootstraps, fits) that work at the same time.
    max_runs : int, default 8
        Runs queued or running at once; more are refused with 429.
    allowed_hosts : sequence of str or None
        ``Host`` headers accepted (a DNS-rebinding guard); None accepts any.
    run_seconds : float, default 900
        Wall-time bound of one run.
    answer_within : float or None, default 2
        A new decomposition predicted to be answered later than this (seconds, its
        queue included) is refused with 503 and ``Retry-After``; None queues up to 64.
        Refusing sooner keeps the answered ones faster, but a client that waits and asks
        again waits longer than in the queue (``docs/results/serve_load.md``).

    Notes
    -----
    The event loop does no CPU work of its own beyond parsing requests: recordings are
    joined and written in a thread, decompositions run in worker processes that read
    the recording themselves and hand back the result's JSON text (stored after it is
    answered), bootstraps and fits in processes of still lower priority
    (:mod:`mplearn.serve._work`). One thread writes the store (SQLite takes one writer
    at a time, each waiting for the disk); reads have threads of their own (WAL lets
    them read beside the writer), so that they never queue behind the writes.
    """
    store = Store(db, owner=uuid.uuid4().hex)
    n_jobs = n_jobs or min(os.cpu_count() or 1, 4)

    @asynccontextmanager
    async def lifespan(app):
        reads = ThreadPoolExecutor(_READ_THREADS, thread_name_prefix="mplearn-read")
        asyncio.get_running_loop().set_default_executor(reads)     # asyncio.to_thread reads
        app.state.writes = ThreadPoolExecutor(_WRITE_THREADS, thread_name_prefix="mplearn-write")
        app.state.taken_over = store.take_over()
        app.state.runner = Runner(store, run_slots, run_seconds)
        for run_id in app.state.taken_over["resumed"]:     # queued before a restart: run now
            app.state.runner.submit(run_id)
        app.state.decompositions = Decompositions(store, app.state.writes, n_jobs, within=answer_within)
        app.state.decompositions.warm()
        try:
            yield
        finally:
            app.state.runner.close()
            app.state.decompositions.close()
            app.state.writes.shutdown(wait=True)     # the results answered are stored

    app = FastAPI(title="mplearn pad", lifespan=lifespan, docs_url="/api/docs", redoc_url=None)
    app.state.store = store
    if allowed_hosts is not None:
        app.add_middleware(TrustedHostMiddleware, allowed_hosts=[h.strip("[]") for h in allowed_hosts])

    app.add_middleware(_BoundedBody, limit=LIMITS["body_bytes"])
    app.add_middleware(_ServerTiming)

    _error_handlers(app)
    for routes in (_page_routes, _collection_routes, _recording_routes, _library_routes):
        routes(app, store)
    _run_routes(app, store, max_runs)
    return app


def _page_routes(app: FastAPI, store: Store) -> None:
    """The page, its static files and the health check."""
    @app.get("/", include_in_schema=False)
    async def index():
        return FileResponse(_STATIC / "index.html", headers={"Cache-Control": "no-cache"})

    app.mount("/static", StaticFiles(directory=_STATIC), name="static")

    @app.get("/api/health")
    async def health():
        return {"ok": True, "schema_version": SCHEMA_VERSION, "limits": LIMITS,
                "runs_at_start": app.state.taken_over, **await _call(store.check)}


def _collection_routes(app: FastAPI, store: Store) -> None:
    """Collections: list, create, their recordings (read, add) and their download."""
    @app.get("/api/collections")
    async def collections():
        return {"collections": await _call(store.collections)}

    @app.post("/api/collections", status_code=201)
    async def add_collection(body: CollectionIn):
        return await _call(store.collection_info, await _write(app, store.collection, body.name.strip()))

    @app.get("/api/collections/{collection_id}/recordings")
    async def recordings(collection_id: RowId, strokes: bool = False, deleted: bool = False):
        await _call(store.collection_info, collection_id)
        return {"recordings": await _call(store.recordings, collection_id, strokes, deleted)}

    @app.post("/api/collections/{collection_id}/recordings", status_code=201)
    async def add_recording(collection_id: RowId, body: RecordingIn):
        strokes = [stroke.model_dump() for stroke in body.strokes]
        # joined (a ValueError is a 400) and written in one thread: no CPU work on the loop
        trajectory, recording_id = await _write(app, _join_and_add, store, collection_id, body.label, strokes)
        return {"id": recording_id, "collection_id": collection_id, "label": body.label,
                "n_points": sum(len(s["t"]) for s in strokes), "n_steps": trajectory.n_steps,
                "duration": trajectory.duration}

    @app.get("/api/collections/{collection_id}/download")
    async def download(collection_id: RowId, format: str = "csv"):
        if format not in EXPORT_TYPES:
            return _error(400, f"format must be one of {', '.join(EXPORT_TYPES)}, got {format!r}")
        info = await _call(store.collection_info, collection_id)
        rows = await _call(store.recordings, collection_id, True)
        if not rows:
            return _error(404, f"collection {info['name']!r} holds no recording yet")
        deleted = await _call(store.recordings, collection_id, False, True)
        data = await _call(collection_export, info, rows, format, len(deleted))
        return Response(data, media_type=EXPORT_TYPES[format], headers={
            "Content-Disposition": f'attachment; filename="collection-{collection_id}.{format}"'})


def _recording_routes(app: FastAPI, store: Store) -> None:
    """A recording, and its decomposition by a primitive library."""
    learned = functools.lru_cache(maxsize=8)(store.library)    # a stored library never changes

    @app.delete("/api/recordings/{recording_id}")
    async def delete_recording(recording_id: RowId):
        """Soft delete: left out of every fit, run and export until restored."""
        return await _write(app, store.delete_recording, recording_id)

    @app.post("/api/recordings/{recording_id}/restore")
    async def restore_recording(recording_id: RowId):
        return await _write(app, store.delete_recording, recording_id, True)

    @app.patch("/api/recordings/{recording_id}")
    async def update_recording(recording_id: RowId, body: RecordingPatch):
        """Relabel and/or move to another collection."""
        return await _write(app, store.update_recording, recording_id, body.label, body.collection_id)

    @app.get("/api/recordings/{recording_id}")
    async def recording(recording_id: RowId):
        return await _call(store.recording, recording_id)

    @app.post("/api/recordings/{recording_id}/decompose")
    async def decompose(recording_id: RowId, body: DecomposeIn):
        data, key = None, body.library
        if body.library.startswith("lib:"):
            library = await _call(learned, int(body.library[4:]))
            data, key = library["data"], f"lib:{library['sha256']}"
        settings = body.settings()
        text, cached = await app.state.decompositions.decompose(
            f"{recording_id}:{key}:{canonical_json(settings)}", recording_id, body.library, settings, data)
        # the stored JSON text goes out as it is, with the recording's id added
        return Response(f'{{"recording_id":{recording_id},"cached":{json.dumps(cached)},{text[1:]}',
                        media_type="application/json")


def _run_routes(app: FastAPI, store: Store, max_runs: int) -> None:
    """Runs (bootstraps, fits): start one, list them, read one, stream its progress."""
    @app.post("/api/collections/{collection_id}/runs", status_code=202)
    async def add_run(collection_id: RowId, body: RunIn):
        rows = await _call(store.recordings, collection_id)
        if body.label is not None:
            rows = [row for row in rows if row["label"] == body.label]
        if not rows:
            return _error(400, "the collection holds no recording yet" if body.label is None else
                          f"the collection holds no recording labelled {body.label!r}")
        inputs = [row["id"] for row in rows][-LIMITS["recordings_per_run"]:]
        params = {**body.model_dump(exclude={"kind"}),
                  "labels": sorted({row["label"] for row in rows[-LIMITS["recordings_per_run"]:]})}
        try:
            run_id = await _write(app, store.add_run, body.kind, collection_id, params, inputs, max_runs)
        except OverflowError as error:
            return _error(429, str(error))
        app.state.runner.submit(run_id)
        return await _call(store.run, run_id, False)

    @app.post("/api/runs/{run_id}/cancel")
    async def cancel(run_id: RowId):
        """A queued run never starts; a running one's worker is stopped."""
        run = await _write(app, store.cancel_run, run_id)
        app.state.runner.stop(run_id)
        return run

    @app.post("/api/runs/{run_id}/rerun", status_code=202)
    async def rerun(run_id: RowId):
        """Queue a finished (interrupted, failed, cancelled, done) run again, on its live recordings."""
        try:
            new_id = await _write(app, store.rerun, run_id, max_runs)
        except OverflowError as error:
            return _error(429, str(error))
        app.state.runner.submit(new_id)
        return await _call(store.run, new_id, False)

    @app.get("/api/runs")
    async def runs(collection: Annotated[int | None, Query(**SQLITE_INTEGERS)] = None):
        return {"runs": await _call(store.runs, collection)}

    @app.get("/api/runs/{run_id}")
    async def run(run_id: RowId):
        return await _call(store.run, run_id)

    @app.get("/api/runs/{run_id}/events")
    async def events(run_id: RowId, request: Request, after: Annotated[int, Query(**SQLITE_INTEGERS)] = 0):
        await _call(store.run, run_id, False)
        last = request.headers.get("last-event-id", "")
        sent = max(after, int(last) if last.isdigit() else 0)

        async def stream():
            nonlocal sent
            quiet = 0.0
            yield "retry: 2000\n\n"
            while not await request.is_disconnected():
                current = await _call(store.run, run_id)
                for index, entry in enumerate(current["progress"][sent:], start=sent + 1):
                    snapshot = current["snapshot"] if index == len(current["progress"]) else None
                    yield f"id: {index}\nevent: progress\ndata: {json.dumps({**entry, 'snapshot': snapshot})}\n\n"
                    sent, quiet = index, 0.0
                if current["state"] not in ("queued", "running"):
                    end = {key: current[key] for key in ("id", "kind", "state", "error", "result")}
                    yield f"event: end\ndata: {json.dumps(end)}\n\n"
                    return
                await asyncio.sleep(_POLL_SECONDS)
                quiet += _POLL_SECONDS
                if quiet >= _KEEPALIVE_SECONDS:
                    yield ": keep-alive\n\n"
                    quiet = 0.0

        return StreamingResponse(stream(), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"})


def _library_routes(app: FastAPI, store: Store) -> None:
    """Learned libraries: list them and download one."""
    @app.get("/api/libraries")
    async def libraries():
        return {"libraries": await _call(store.libraries)}

    @app.get("/api/libraries/{library_id}/download")
    async def download_library(library_id: RowId):
        library = await _call(store.library, library_id)
        return Response(library["data"], media_type="application/octet-stream", headers={
            "Content-Disposition": f'attachment; filename="library-{library_id}.npz"'})


def _error_handlers(app: FastAPI) -> None:
    """Bad input as 4xx with one message: validation 422, unknown ids 404, bad values 400, busy 503."""
    @app.exception_handler(RequestValidationError)
    async def invalid(request, error: RequestValidationError):
        return _error(422, _validation_message(error))

    @app.exception_handler(KeyError)
    async def missing(request, error: KeyError):
        return _error(404, str(error.args[0]) if error.args else "not found")

    @app.exception_handler(ValueError)
    async def bad_value(request, error: ValueError):
        return _error(400, " ".join(str(error).split()) or "bad input")

    @app.exception_handler(Busy)
    async def busy(request, error: Busy):
        return JSONResponse({"error": str(error), "retry_after": error.retry_after}, status_code=503,
                            headers={"Retry-After": str(error.retry_after)})
