"""The pad's store: one SQLite file (stdlib ``sqlite3``, WAL) of collections, recordings,
libraries, runs and cached decompositions.

Every write is one transaction with ``synchronous=FULL``, so a recording that the
server acknowledged survives a ``kill -9`` of the server and a power cut alike. Each
recording is stored with the SHA-256 of its canonical JSON, which :meth:`Store.check`
verifies. A run belongs to the server process that queued it (its ``owner`` token);
when a server starts, it takes over the runs of earlier servers still ``queued`` (and
runs them) and marks those still ``running`` ``interrupted`` (a user may queue them
again); their inputs (the recordings) are never touched by a run.

Schema versions: ``meta.schema_version``; a file of another version is refused with a
clear message, never altered.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import sqlite3
import threading
import time
from collections.abc import Iterator
from pathlib import Path

from mplearn._errors import MplearnValueError
from mplearn._typing import PathLike

__all__ = ["SCHEMA_VERSION", "RUN_STATES", "Store"]

SCHEMA_VERSION = 2      # 2: recordings.deleted (soft delete); a version-1 file is migrated on open
RUN_STATES = ("queued", "running", "done", "failed", "interrupted", "cancelled")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS collections (
    id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS recordings (
    id INTEGER PRIMARY KEY,
    collection_id INTEGER NOT NULL REFERENCES collections(id),
    label TEXT NOT NULL, created REAL NOT NULL, n_points INTEGER NOT NULL,
    strokes TEXT NOT NULL, sha256 TEXT NOT NULL, deleted REAL);
CREATE INDEX IF NOT EXISTS recordings_by_collection ON recordings(collection_id);
CREATE TABLE IF NOT EXISTS libraries (
    id INTEGER PRIMARY KEY, name TEXT NOT NULL, created REAL NOT NULL,
    run_id INTEGER REFERENCES runs(id), n_primitives INTEGER NOT NULL,
    data BLOB NOT NULL, sha256 TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY, kind TEXT NOT NULL, state TEXT NOT NULL,
    collection_id INTEGER REFERENCES collections(id),
    params TEXT NOT NULL, inputs TEXT NOT NULL,
    progress TEXT NOT NULL DEFAULT '[]', snapshot TEXT, result TEXT, error TEXT,
    owner TEXT NOT NULL, created REAL NOT NULL, started REAL, finished REAL);
CREATE TABLE IF NOT EXISTS decompositions (
    key TEXT PRIMARY KEY, recording_id INTEGER NOT NULL REFERENCES recordings(id),
    result TEXT NOT NULL, created REAL NOT NULL);
"""


_OUTCOME = ("library_id", "n_library", "rmse", "stable", "violation", "lyapunov", "warnings")   # a run's list entry


def _digest(text: str | bytes) -> str:
    return hashlib.sha256(text.encode() if isinstance(text, str) else text).hexdigest()


def canonical_json(value) -> str:
    """The JSON text that is stored and hashed: compact, keys sorted, no NaN."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)


class Store:
    """The SQLite file behind ``mplearn serve``.

    Parameters
    ----------
    path : str or Path
        The database file, created (with its folder) when missing.
    owner : str
        A token naming the server process; runs it queues carry it.

    Raises
    ------
    ValueError
        When the file is not a database of this schema version.
    """

    def __init__(self, path: PathLike, owner: str = "local"):
        self.path = Path(path)
        self.owner = owner
        self._local = threading.local()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            setup = sqlite3.connect(self.path, timeout=30.0)
            try:
                setup.execute("PRAGMA journal_mode=WAL")   # persistent: a property of the file
                setup.executescript(_SCHEMA)
            finally:
                setup.close()
            with self.connect() as db:
                row = db.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
                if row is None:
                    db.execute("INSERT INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
                elif row[0] == "1":          # the recordings keep every column; they gain 'deleted'
                    db.execute("ALTER TABLE recordings ADD COLUMN deleted REAL")
                    db.execute("UPDATE meta SET value=? WHERE key='schema_version'", (str(SCHEMA_VERSION),))
                elif row[0] != str(SCHEMA_VERSION):
                    raise MplearnValueError(f"{self.path} has schema version {row[0]}; this mplearn "
                                            f"reads version {SCHEMA_VERSION}")
        except sqlite3.DatabaseError as error:
            raise MplearnValueError(f"{self.path} is not an mplearn pad database ({error})") from None

    @contextlib.contextmanager
    def connect(self, write: bool = True) -> Iterator[sqlite3.Connection]:
        """A connection in one transaction: committed on success, rolled back on error.

        A writing transaction takes the write lock at once (``BEGIN IMMEDIATE``), so
        that it never fails half-way on a busy database; readers do not take it (WAL
        lets them read beside one writer).
        """
        db = getattr(self._local, "db", None)
        if db is None:      # one connection per thread, opened on first use
            db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None, check_same_thread=False)
            db.row_factory = sqlite3.Row
            db.execute("PRAGMA synchronous=FULL")
            db.execute("PRAGMA foreign_keys=ON")
            self._local.db = db
        db.execute("BEGIN IMMEDIATE" if write else "BEGIN")
        try:
            yield db
        except BaseException:
            db.execute("ROLLBACK")
            raise
        db.execute("COMMIT")

    # ------------------------------------------------------------ collections
    def collection(self, name: str) -> int:
        """The id of collection ``name``, created when new."""
        with self.connect() as db:
            db.execute("INSERT OR IGNORE INTO collections (name, created) VALUES (?, ?)",
                       (name, time.time()))
            return db.execute("SELECT id FROM collections WHERE name=?", (name,)).fetchone()[0]

    def collections(self) -> list[dict]:
        with self.connect(write=False) as db:
            rows = db.execute("SELECT c.id, c.name, c.created, COUNT(r.id) AS n_recordings "
                              "FROM collections c LEFT JOIN recordings r ON r.collection_id=c.id "
                              "AND r.deleted IS NULL GROUP BY c.id ORDER BY c.id").fetchall()
        return [dict(row) for row in rows]

    def collection_info(self, collection_id: int) -> dict:
        with self.connect(write=False) as db:
            row = db.execute("SELECT id, name, created FROM collections WHERE id=?",
                             (collection_id,)).fetchone()
        if row is None:
            raise KeyError(f"no collection {collection_id}")
        return dict(row)

    # ------------------------------------------------------------ recordings
    def add_recording(self, collection_id: int, label: str, strokes: list[dict]) -> int:
        """Store one recording (its raw strokes) and return its id."""
        text = canonical_json(strokes)
        n_points = sum(len(stroke["t"]) for stroke in strokes)
        with self.connect() as db:
            if db.execute("SELECT 1 FROM collections WHERE id=?", (collection_id,)).fetchone() is None:
                raise KeyError(f"no collection {collection_id}")
            cursor = db.execute("INSERT INTO recordings (collection_id, label, created, n_points, "
                                "strokes, sha256) VALUES (?, ?, ?, ?, ?, ?)",
                                (collection_id, label, time.time(), n_points, text, _digest(text)))
            return cursor.lastrowid

    def recordings(self, collection_id: int, with_strokes: bool = False, deleted: bool = False) -> list[dict]:
        """The recordings of a collection in the order recorded: the live ones, or (``deleted``)
        the deleted ones, which every fit, run and export leaves out until they are restored."""
        columns = "id, collection_id, label, created, n_points, deleted" + (", strokes, sha256" if with_strokes else "")
        alive = "IS NOT NULL" if deleted else "IS NULL"
        with self.connect(write=False) as db:
            rows = db.execute(f"SELECT {columns} FROM recordings WHERE collection_id=? AND deleted {alive} "
                              "ORDER BY id", (collection_id,)).fetchall()
        return [self._recording(row) for row in rows]

    def recording(self, recording_id: int) -> dict:
        """One recording, deleted or not (``deleted``: when it was deleted, or None)."""
        with self.connect(write=False) as db:
            row = db.execute("SELECT id, collection_id, label, created, n_points, deleted, strokes "
                             "FROM recordings WHERE id=?", (recording_id,)).fetchone()
        if row is None:
            raise KeyError(f"no recording {recording_id}")
        return self._recording(row)

    def delete_recording(self, recording_id: int, restore: bool = False) -> dict:
        """Mark a recording deleted (or, with ``restore``, live again); nothing is erased."""
        with self.connect() as db:
            cursor = db.execute("UPDATE recordings SET deleted=? WHERE id=?",
                                (None if restore else time.time(), recording_id))
            if cursor.rowcount == 0:
                raise KeyError(f"no recording {recording_id}")
        return self.recording(recording_id)

    def update_recording(self, recording_id: int, label: str | None = None,
                         collection_id: int | None = None) -> dict:
        """Relabel a recording and/or move it to another collection (its strokes stay as recorded)."""
        with self.connect() as db:
            if db.execute("SELECT 1 FROM recordings WHERE id=?", (recording_id,)).fetchone() is None:
                raise KeyError(f"no recording {recording_id}")
            if collection_id is not None:
                if db.execute("SELECT 1 FROM collections WHERE id=?", (collection_id,)).fetchone() is None:
                    raise KeyError(f"no collection {collection_id}")
                db.execute("UPDATE recordings SET collection_id=? WHERE id=?", (collection_id, recording_id))
            if label is not None:
                db.execute("UPDATE recordings SET label=? WHERE id=?", (label, recording_id))
        return self.recording(recording_id)

    @staticmethod
    def _recording(row) -> dict:
        out = dict(row)
        if "strokes" in out:
            out["strokes"] = json.loads(out["strokes"])
        return out

    def check(self) -> dict:
        """Verify every recording against its SHA-256: ``{"n_recordings", "corrupted": [ids]}``."""
        with self.connect(write=False) as db:
            rows = db.execute("SELECT id, strokes, sha256 FROM recordings").fetchall()
            integrity = db.execute("PRAGMA integrity_check").fetchone()[0]
        return {"n_recordings": len(rows), "integrity": integrity,
                "corrupted": [row["id"] for row in rows if _digest(row["strokes"]) != row["sha256"]]}

    # ------------------------------------------------------------ decompositions
    def cached(self, key: str) -> str | None:
        """The stored result of decomposition ``key`` as its JSON text, or None."""
        with self.connect(write=False) as db:
            row = db.execute("SELECT result FROM decompositions WHERE key=?", (key,)).fetchone()
        return None if row is None else row[0]

    def cache(self, key: str, recording_id: int, text: str) -> None:
        """Store the result of decomposition ``key``, its JSON text (:func:`canonical_json`)."""
        with self.connect() as db:
            db.execute("INSERT OR REPLACE INTO decompositions VALUES (?, ?, ?, ?)",
                       (key, recording_id, text, time.time()))

    # ------------------------------------------------------------ libraries
    def add_library(self, name: str, data: bytes, n_primitives: int, run_id: int | None = None) -> int:
        with self.connect() as db:
            cursor = db.execute("INSERT INTO libraries (name, created, run_id, n_primitives, data, "
                                "sha256) VALUES (?, ?, ?, ?, ?, ?)",
                                (name, time.time(), run_id, n_primitives, data, _digest(data)))
            return cursor.lastrowid

    def libraries(self) -> list[dict]:
        with self.connect(write=False) as db:
            rows = db.execute("SELECT id, name, created, run_id, n_primitives, sha256 FROM libraries "
                              "ORDER BY id").fetchall()
        return [dict(row) for row in rows]

    def library(self, library_id: int) -> dict:
        with self.connect(write=False) as db:
            row = db.execute("SELECT * FROM libraries WHERE id=?", (library_id,)).fetchone()
        if row is None:
            raise KeyError(f"no library {library_id}")
        return dict(row)

    # ------------------------------------------------------------ runs
    def add_run(self, kind: str, collection_id: int, params: dict, inputs: list[int],
                max_active: int) -> int:
        """Queue a run, unless ``max_active`` runs of this server are queued or running.

        Raises
        ------
        OverflowError
            When the queue is full.
        """
        with self.connect() as db:
            active = db.execute("SELECT COUNT(*) FROM runs WHERE owner=? AND state IN "
                                "('queued', 'running')", (self.owner,)).fetchone()[0]
            if active >= max_active:
                raise OverflowError(f"{active} runs are queued or running, the most this server "
                                    f"takes; wait for one to finish")
            cursor = db.execute("INSERT INTO runs (kind, state, collection_id, params, inputs, owner, "
                                "created) VALUES (?, 'queued', ?, ?, ?, ?, ?)",
                                (kind, collection_id, canonical_json(params), canonical_json(inputs),
                                 self.owner, time.time()))
            return cursor.lastrowid

    def run(self, run_id: int, with_snapshot: bool = True) -> dict:
        with self.connect(write=False) as db:
            row = db.execute("SELECT * FROM runs WHERE id=?", (run_id,)).fetchone()
        if row is None:
            raise KeyError(f"no run {run_id}")
        return self._run(row, with_snapshot)

    def runs(self, collection_id: int | None = None) -> list[dict]:
        query = "SELECT * FROM runs" + (" WHERE collection_id=?" if collection_id is not None else "")
        with self.connect(write=False) as db:
            rows = db.execute(query + " ORDER BY id", () if collection_id is None else (collection_id,))
            return [self._run(row, False) for row in rows.fetchall()]

    @staticmethod
    def _run(row, with_snapshot: bool) -> dict:
        out = dict(row)
        for key in ("params", "inputs", "progress", "snapshot", "result"):
            if out[key] is not None:
                out[key] = json.loads(out[key])
        if not with_snapshot:
            out.pop("snapshot")
            out["n_progress"] = len(out.pop("progress"))
            result = out.pop("result") or {}
            out["outcome"] = {key: result[key] for key in _OUTCOME if key in result}
        return out

    def start_run(self, run_id: int) -> bool:
        """Mark a queued run of this server as running; False when it is no longer queued."""
        with self.connect() as db:
            cursor = db.execute("UPDATE runs SET state='running', started=? WHERE id=? AND owner=? "
                                "AND state='queued'", (time.time(), run_id, self.owner))
            return cursor.rowcount == 1

    def report(self, run_id: int, entry: dict, snapshot: dict | None = None) -> bool:
        """Append a progress entry (and replace the snapshot) of a running run of this server.

        Returns False when the run is no longer this server's running run (so an
        orphaned worker stops).
        """
        with self.connect() as db:
            row = db.execute("SELECT progress FROM runs WHERE id=? AND owner=? AND state='running'",
                             (run_id, self.owner)).fetchone()
            if row is None:
                return False
            progress = json.loads(row[0]) + [entry]
            db.execute("UPDATE runs SET progress=?, snapshot=COALESCE(?, snapshot) WHERE id=?",
                       (canonical_json(progress),
                        None if snapshot is None else canonical_json(snapshot), run_id))
            return True

    def finish_run(self, run_id: int, state: str, result: dict | None = None, error: str | None = None,
                   library: tuple[str, bytes, int] | None = None) -> bool:
        """End a run of this server (``done`` or ``failed``), with its learned library if any."""
        if state not in ("done", "failed"):
            raise MplearnValueError(f"state must be 'done' or 'failed', got {state!r}")
        with self.connect() as db:
            row = db.execute("SELECT 1 FROM runs WHERE id=? AND owner=? AND state IN "
                             "('queued', 'running')", (run_id, self.owner)).fetchone()
            if row is None:
                return False
            if library is not None:
                name, data, n_primitives = library
                cursor = db.execute("INSERT INTO libraries (name, created, run_id, n_primitives, data, "
                                    "sha256) VALUES (?, ?, ?, ?, ?, ?)",
                                    (name, time.time(), run_id, n_primitives, data, _digest(data)))
                result = {**(result or {}), "library_id": cursor.lastrowid}
            db.execute("UPDATE runs SET state=?, result=?, error=?, finished=? WHERE id=?",
                       (state, None if result is None else canonical_json(result), error,
                        time.time(), run_id))
            return True

    def take_over(self) -> dict:
        """Take over the runs of other (dead) servers: the queued ones this server runs
        (``resumed``: their ids, in the order queued), the running ones are marked
        ``interrupted`` (``interrupted``: how many; :meth:`rerun` queues one again)."""
        with self.connect() as db:
            resumed = [row[0] for row in db.execute(
                "UPDATE runs SET owner=? WHERE owner<>? AND state='queued' RETURNING id", (self.owner, self.owner))]
            cursor = db.execute("UPDATE runs SET state='interrupted', finished=?, error=? WHERE "
                                "owner<>? AND state='running'",
                                (time.time(), "the server stopped while the run was working", self.owner))
            return {"resumed": sorted(resumed), "interrupted": cursor.rowcount}

    def cancel_run(self, run_id: int) -> dict:
        """Cancel a queued or running run of this server (its worker stops at its next report)."""
        with self.connect() as db:
            cursor = db.execute("UPDATE runs SET state='cancelled', finished=?, error=? WHERE id=? AND owner=? "
                                "AND state IN ('queued', 'running')",
                                (time.time(), "cancelled before it finished", run_id, self.owner))
        run = self.run(run_id, False)      # KeyError (404) for an unknown run
        if cursor.rowcount == 0:
            raise MplearnValueError(f"run {run_id} is {run['state']}; only a queued or running run can be cancelled")
        return run

    def rerun(self, run_id: int, max_active: int) -> int:
        """Queue a finished run again: its kind and parameters on its recordings that are still
        live (a recording deleted since is left out, as from every run)."""
        run = self.run(run_id, False)
        if run["state"] in ("queued", "running"):
            raise MplearnValueError(f"run {run_id} is {run['state']}; cancel it first or wait for it")
        with self.connect(write=False) as db:
            live = {row[0] for row in db.execute(f"SELECT id FROM recordings WHERE deleted IS NULL AND id IN "
                                                 f"({','.join('?' * len(run['inputs']))})", run["inputs"])}
        inputs = [i for i in run["inputs"] if i in live]
        if not inputs:
            raise MplearnValueError(f"every recording of run {run_id} was deleted since")
        return self.add_run(run["kind"], run["collection_id"], run["params"], inputs, max_active)
