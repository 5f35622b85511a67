"""``mplearn serve``: the pad's API through httpx (FastAPI's TestClient) on a real store."""

import hashlib
import json
import math
import os
import time

import numpy as np
import pytest

pytest.importorskip("fastapi")
pytest.importorskip("httpx")

from fastapi.testclient import TestClient

from mplearn.serve import LIMITS, Store, create_app, recording_trajectory
from mplearn.serve._export import exported_strokes
from mplearn.serve._ink import word_strokes

BASE = "http://127.0.0.1"


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    db = tmp_path_factory.mktemp("pad") / "pad.sqlite"
    with TestClient(create_app(db, n_jobs=1, max_runs=2), base_url=BASE) as client:
        collection = client.post("/api/collections", json={"name": "my Hello"}).json()
        yield client, collection["id"], db


def post_recording(client, collection, strokes, label="Hello"):
    return client.post(f"/api/collections/{collection}/recordings", json={"label": label, "strokes": strokes})


def stroke(t, x, y, **extra):
    return {"t": t, "x": x, "y": y, **extra}


@pytest.mark.parametrize("strokes, message", [
    ([], "at least 1 item"),
    ([stroke([], [], [])], "a stroke needs at least 1 sample"),
    ([stroke([0, 5, 3], [0, 1, 2], [0, 1, 2])], "strictly increasing"),
    ([stroke([0, 5], [0, 1], [0])], "one length each"),
    ([stroke([0, 5], [0, 1], [0, 1]), stroke([4, 9], [5, 6], [5, 6])], "not after stroke 0"),
    ([stroke([0, 5], [0, 0], [1, 1])], "does not move"),
    ([stroke([0, 5], [0, 1], [0, 1], p=[0.5, 2.0])], "less than or equal to 1"),
    ([stroke([0, 5], [0, 1], [0, 1], pointer="laser")], "pointer"),
    ([stroke(list(range(LIMITS["points"] + 1)), [0] * (LIMITS["points"] + 1), list(range(LIMITS["points"] + 1)))],
     "this recording has 20001 samples, more than the 20000 one recording may hold"),
])
def test_bad_recordings_answer_422_naming_the_problem(served, strokes, message):
    client, collection, _ = served
    response = post_recording(client, collection, strokes)
    assert response.status_code == 422
    assert message in response.json()["error"] and response.json()["error"].count(message) == 1   # said once


def test_nan_and_unknown_fields_are_refused(served):
    client, collection, _ = served
    body = '{"strokes": [{"t": [0, NaN], "x": [0, 1], "y": [0, 1]}]}'
    response = client.post(f"/api/collections/{collection}/recordings", content=body,
                           headers={"content-type": "application/json"})
    assert response.status_code == 422 and "finite number" in response.json()["error"]
    response = post_recording(client, collection, [stroke([0, 1], [0, 1], [0, 1], path="/etc/passwd")])
    assert response.status_code == 422 and "path" in response.json()["error"]


def test_bounds_missing_ids_and_foreign_hosts(served):
    client, collection, _ = served
    big = client.post(f"/api/collections/{collection}/recordings", content=b"x",
                      headers={"content-type": "application/json",
                               "content-length": str(LIMITS["body_bytes"] + 1)})
    assert big.status_code == 413
    assert client.get("/api/recordings/999999").status_code == 404
    assert post_recording(client, 999999, word_strokes("a")).status_code == 404
    response = client.post("/api/recordings/1/decompose", json={"library": "../../x.npz"})
    assert response.status_code == 422 and "library" in response.json()["error"]
    assert client.get("/api/collections", headers={"host": "attacker.example"}).status_code == 400
    response = client.post(f"/api/collections/{collection}/runs", json={"kind": "bootstrap", "iterations": 10**6})
    assert response.status_code == 422 and "iterations" in response.json()["error"]


@pytest.mark.parametrize("path", ["/api/recordings/{id}", "/api/runs/{id}", "/api/runs/{id}/events",
                                  "/api/libraries/{id}/download", "/api/collections/{id}/recordings",
                                  "/api/collections/{id}/download", "/api/runs?collection={id}",
                                  "/api/runs/1/events?after={id}"])
@pytest.mark.parametrize("id", ["99999999999999999999", str(-(2 ** 63) - 1)])
def test_ids_beyond_sqlite_integers_are_refused_with_422_not_500(served, path, id):
    client, _, _ = served
    response = client.get(path.format(id=id))
    assert response.status_code == 422, (response.status_code, response.text[:200])


def _hostile_bodies():
    """Bodies a hostile client sends: numbers beyond any float or integer, wrong types, deep nesting."""
    huge, deep = 10 ** 400, {"a": 1}
    for _ in range(200):
        deep = {"a": deep}
    good = {"t": [0, 10, 20], "x": [0, 5, 10], "y": [0, 5, 0]}
    for value in (huge, -huge, 1e308, -1e308, 2 ** 63, "1e400", None, [], {}, True):
        yield {"label": "x", "strokes": [{**good, "x": [0, value, 10]}]}
        yield {"label": "x", "strokes": [{**good, "t": [0, value, 20]}]}
        yield {"kind": "bootstrap", "iterations": value}
        yield {"library": value}
        yield {"name": value}
        yield {"label": value, "strokes": [good]}
        yield {"kind": "dmp", "inputs": [value]}
    yield deep
    yield [deep]
    yield "x" * 1000


@pytest.mark.parametrize("endpoint", ["/api/collections", "/api/collections/{c}/recordings", "/api/collections/{c}/runs",
                                      "/api/recordings/1/decompose"])
def test_hostile_bodies_get_4xx_or_success_never_5xx(served, endpoint):
    client, collection, _ = served
    statuses = {client.post(endpoint.format(c=collection), content=json.dumps(body),
                            headers={"content-type": "application/json"}).status_code
                for body in _hostile_bodies()}
    assert statuses and max(statuses) < 500, statuses


def test_recording_is_joined_like_words_and_downloads_for_file_uris(served, tmp_path):
    from mplearn.data import load
    client, _, _ = served
    collection = client.post("/api/collections", json={"name": "downloads"}).json()["id"]
    strokes = [word_strokes("Hi"), word_strokes("ab", n_lifts=0)]
    for s in strokes:
        saved = post_recording(client, collection, s).json()
        # every pen lift becomes an explicit pen-up move of 24 bridge points
        assert saved["n_steps"] == saved["n_points"] + 24 * (len(s) - 1)
    row = client.get(f"/api/collections/{collection}/recordings", params={"strokes": True}).json()["recordings"][0]
    assert row["strokes"][1]["p"] == strokes[0][1]["p"]     # pressure and times kept as sent
    for kind in ("csv", "npz"):
        response = client.get(f"/api/collections/{collection}/download", params={"format": kind})
        assert response.status_code == 200
        path = tmp_path / f"pad.{kind}"
        path.write_bytes(response.content)
        demos = load(f"file:{path}")
        assert len(demos) == 2
        expected = recording_trajectory(strokes[0])
        np.testing.assert_array_equal(demos[0].x, expected.x)     # the page's numbers, to the last bit
        np.testing.assert_array_equal(demos[0].t, expected.t)
    assert client.get(f"/api/collections/{collection}/download", params={"format": "pickle"}).status_code == 400


def test_exports_keep_every_channel_and_read_back_as_the_pads_paths(own, tmp_path):
    import zipfile

    from mplearn.data import load
    client = own
    collection = client.post("/api/collections", json={"name": "channels"}).json()["id"]
    strokes = {"Hi": word_strokes("Hi", n_lifts=3), "ab": word_strokes("ab", n_lifts=1)}
    strokes["ab"][1]["pointer"] = "touch"
    ids = {w: post_recording(client, collection, s, label=w).json()["id"] for w, s in strokes.items()}
    gone = post_recording(client, collection, word_strokes("xy"), label="xy").json()["id"]
    client.delete(f"/api/recordings/{gone}")
    files = {}
    for kind in ("csv", "npz", "zip"):
        files[kind] = tmp_path / f"channels.{kind}"
        files[kind].write_bytes(client.get(f"/api/collections/{collection}/download", params={"format": kind}).content)
    # lossless: every recorded sample, time stamp, position, pressure and pointer type comes back as sent
    assert exported_strokes(files["csv"]) == list(strokes.values())
    for kind in ("csv", "npz"):
        demos = load(f"file:{files[kind]}")
        for demo, sent in zip(demos, strokes.values(), strict=True):
            np.testing.assert_array_equal(demo.x, recording_trajectory(sent).x)
        # each pen-down stroke alone, and one word by its label
        separate = load(f"file:{files[kind]}?strokes=separate")
        assert len(separate) == sum(len(s) for s in strokes.values())
        (ab,) = load(f"file:{files[kind]}?label=ab")
        np.testing.assert_array_equal(ab.t, recording_trajectory(strokes["ab"]).t)
        with pytest.raises(ValueError, match="no demo is labelled 'xy'"):
            load(f"file:{files[kind]}?label=xy")
    with zipfile.ZipFile(files["zip"]) as archive:
        manifest = json.loads(archive.read("manifest.json"))
        assert sorted(archive.namelist()) == ["README.md", "manifest.json", "recordings.csv", "recordings.npz"]
        for name, digest in manifest["files"].items():
            assert hashlib.sha256(archive.read(name)).hexdigest() == digest
        assert manifest["files"]["recordings.csv"] in archive.read("README.md").decode()    # cited by its digest
    assert [r["id"] for r in manifest["recordings"]] == list(ids.values())
    assert manifest["n_deleted_left_out"] == 1 and manifest["labels"] == {"Hi": 1, "ab": 1}
    assert manifest["recordings"][1]["pointers"] == ["pen", "touch"]
    stored = client.get(f"/api/collections/{collection}/recordings", params={"strokes": True}).json()["recordings"]
    assert [r["sha256"] for r in manifest["recordings"]] == [r["sha256"] for r in stored]


@pytest.fixture
def own(tmp_path):
    """A server of this test alone (its runs do not fill the shared server's queue)."""
    with TestClient(create_app(tmp_path / "own.sqlite", n_jobs=1, max_runs=2), base_url=BASE) as client:
        yield client


def test_a_deleted_recording_leaves_every_list_export_and_run_until_restored(own, tmp_path):
    from mplearn.data import load
    client = own
    collection = client.post("/api/collections", json={"name": "curated"}).json()["id"]
    kept, bad = (post_recording(client, collection, word_strokes(w), label=w).json()["id"] for w in ("ab", "xy"))

    def live():
        return [r["id"] for r in client.get(f"/api/collections/{collection}/recordings").json()["recordings"]]

    def exported():
        path = tmp_path / "curated.csv"
        path.write_bytes(client.get(f"/api/collections/{collection}/download", params={"format": "csv"}).content)
        return len(load(f"file:{path}"))

    assert live() == [kept, bad] and exported() == 2
    deleted = client.delete(f"/api/recordings/{bad}")
    assert deleted.status_code == 200 and deleted.json()["deleted"] is not None
    assert live() == [kept] and exported() == 1
    count = {c["id"]: c["n_recordings"] for c in client.get("/api/collections").json()["collections"]}[collection]
    assert count == 1
    listed = client.get(f"/api/collections/{collection}/recordings", params={"deleted": True}).json()["recordings"]
    assert [r["id"] for r in listed] == [bad]
    run = client.post(f"/api/collections/{collection}/runs", json={"kind": "dmp"}).json()
    assert run["inputs"] == [kept]
    assert client.post(f"/api/recordings/{bad}/restore").json()["deleted"] is None
    assert live() == [kept, bad] and exported() == 2
    assert client.delete("/api/recordings/999999").status_code == 404


def test_a_recording_is_relabelled_and_moved_with_its_strokes_untouched(served):
    client, _, _ = served
    first = client.post("/api/collections", json={"name": "first"}).json()["id"]
    second = client.post("/api/collections", json={"name": "second"}).json()["id"]
    rid = post_recording(client, first, word_strokes("ab"), label="ba").json()["id"]
    before = client.get(f"/api/recordings/{rid}").json()
    patched = client.patch(f"/api/recordings/{rid}", json={"label": "ab", "collection_id": second}).json()
    assert patched["label"] == "ab" and patched["collection_id"] == second
    assert patched["strokes"] == before["strokes"]
    assert [r["id"] for r in client.get(f"/api/collections/{second}/recordings").json()["recordings"]] == [rid]
    assert client.get(f"/api/collections/{first}/recordings").json()["recordings"] == []
    assert client.patch(f"/api/recordings/{rid}", json={}).status_code == 422
    assert client.patch(f"/api/recordings/{rid}", json={"collection_id": 999999}).status_code == 404
    assert client.patch(f"/api/recordings/{rid}", json={"label": "x" * 81}).status_code == 422


def test_a_version_1_store_is_migrated_and_keeps_its_recordings(tmp_path):
    import sqlite3
    path = tmp_path / "old.sqlite"
    with sqlite3.connect(path) as db:      # the schema of version 1, with one recording
        db.executescript("""
            CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
            INSERT INTO meta VALUES ('schema_version', '1');
            CREATE TABLE collections (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, created REAL NOT NULL);
            INSERT INTO collections VALUES (1, 'old', 0);
            CREATE TABLE recordings (id INTEGER PRIMARY KEY, collection_id INTEGER NOT NULL REFERENCES collections(id),
                label TEXT NOT NULL, created REAL NOT NULL, n_points INTEGER NOT NULL,
                strokes TEXT NOT NULL, sha256 TEXT NOT NULL);""")
        strokes = json.dumps(word_strokes("ab"), sort_keys=True, separators=(",", ":"))
        db.execute("INSERT INTO recordings VALUES (1, 1, 'ab', 0, 3, ?, ?)",
                   (strokes, hashlib.sha256(strokes.encode()).hexdigest()))
    store = Store(path)
    assert [r["id"] for r in store.recordings(1)] == [1]
    assert store.check()["corrupted"] == [] and store.recording(1)["deleted"] is None
    store.delete_recording(1)
    assert store.recordings(1) == [] and Store(path).recordings(1, deleted=True)[0]["id"] == 1


def test_decomposition_draws_points_and_is_stored(served):
    client, collection, _ = served
    recording = post_recording(client, collection, word_strokes("Hello")).json()["id"]
    first = client.post(f"/api/recordings/{recording}/decompose", json={"library": "mjm7"})
    assert first.status_code == 200
    result = first.json()
    assert not result["cached"] and result["n_segments"] >= 3
    assert len(result["points"]) == result["n_segments"] + 1
    points = np.array(result["points"])
    ink = np.array([[x, y] for s in word_strokes("Hello") for x, y in zip(s["x"], s["y"])])
    # segmentation points are in pad pixels: the first is the first touch
    np.testing.assert_allclose(points[0], ink[0], atol=1.0)
    again = client.post(f"/api/recordings/{recording}/decompose", json={"library": "mjm7"}).json()
    assert again["cached"] and again["segments"] == result["segments"]


def test_decomposition_takes_precision_and_stop_rule_names_its_primitives_and_warns_of_sparse_ink(served):
    from mplearn.decompose import Decomposer
    client, collection, _ = served
    strokes = word_strokes("Hello")
    recording = post_recording(client, collection, strokes).json()["id"]
    path = f"/api/recordings/{recording}/decompose"
    budget = client.post(path, json={"library": "mjm51", "precision": 30, "via_points": 8}).json()
    expected = Decomposer("mjm51", precision=30, via_points=8).fit(recording_trajectory(strokes)).result_
    assert budget["precision"] == 30 and budget["n_via_points"] <= 8 and budget["pmse"] == pytest.approx(expected.pmse)
    names = [row["primitive"] for row in budget["segments"]]
    assert [u["id"] for u in budget["used"]] == list(dict.fromkeys(names))
    assert sum(u["count"] for u in budget["used"]) == len(names) and len(budget["used"][0]["path"]) == 40
    assert budget["warnings"] == []
    dense = client.post(path, json={"precision": 100}).json()
    assert dense["warnings"] == []                         # 120 Hz handwriting is dense enough at p = 100
    both = client.post(path, json={"max_error": 0.05, "via_points": 8})
    assert both.status_code == 422 and "at most one stop rule" in both.json()["error"]
    assert client.post(path, json={"precision": 0}).status_code == 422
    # the same word sampled at 20 Hz: the pen turns between samples more than p = 100 resolves
    sparse = word_strokes("Hello", rate_hz=20.0, n_lifts=0)
    quick = post_recording(client, collection, sparse).json()["id"]
    warned = client.post(f"/api/recordings/{quick}/decompose", json={"precision": 100}).json()
    assert len(warned["warnings"]) == 1 and "Draw slower" in warned["warnings"][0]


def test_a_fit_over_several_labels_warns_and_a_label_fits_alone(own):
    client = own
    collection = client.post("/api/collections", json={"name": "mixed"}).json()["id"]
    for word in ("ab", "xy", "ab"):
        post_recording(client, collection, word_strokes(word), label=word)

    def fitted(body):
        run = client.post(f"/api/collections/{collection}/runs", json={"kind": "dmp", **body}).json()
        _wait(lambda: client.get(f"/api/runs/{run['id']}").json()["state"] not in ("queued", "running"))
        return run, client.get(f"/api/runs/{run['id']}").json()

    run, mixed = fitted({})
    assert "2 labels ('ab', 'xy')" in mixed["result"]["warnings"][0]
    run, alone = fitted({"label": "ab"})
    assert alone["result"]["warnings"] == [] and len(run["inputs"]) == 2
    none = client.post(f"/api/collections/{collection}/runs", json={"kind": "dmp", "label": "zz"})
    assert none.status_code == 400 and "labelled 'zz'" in none.json()["error"]


def test_a_full_queue_answers_busy_with_when_to_retry(served):
    client, collection, _ = served
    decompositions = client.app.state.decompositions
    recording = post_recording(client, collection, word_strokes("ab")).json()["id"]
    measured = decompositions.seconds
    decompositions.flights["held"] = None          # the one worker is busy
    try:
        decompositions.seconds = 3.0                # and each decomposition takes 3 s: one ahead is 6 s
        response = client.post(f"/api/recordings/{recording}/decompose", json={"library": "mjm7"})
        assert response.status_code == 503 and "ahead" in response.json()["error"]
        # 6 s predicted, 2 s answered within: come back when 4 s of the queue are done
        assert response.headers["retry-after"] == "4" and response.json()["retry_after"] == 4
        decompositions.seconds = 0.1                # one ahead and one's own: 0.2 s, within 2 s
        assert client.post(f"/api/recordings/{recording}/decompose", json={"library": "mjm7"}).status_code == 200
    finally:
        del decompositions.flights["held"]
        decompositions.seconds = measured
    stored = client.post(f"/api/recordings/{recording}/decompose", json={"library": "mjm7"})
    assert stored.json()["cached"] and stored.headers["server-timing"].startswith("app;dur=")


def test_work_runs_below_the_server_s_priority(served):
    from mplearn.serve._work import DECOMPOSE_NICE, RUN_NICE, niceness
    client, _, _ = served
    worker = client.app.state.decompositions.pool.submit(niceness).result(timeout=60)
    assert worker == min(19, os.nice(0) + DECOMPOSE_NICE) and RUN_NICE > DECOMPOSE_NICE


def test_bootstrap_streams_progress_and_its_library_loads_in_the_cli(served, tmp_path, capsys):
    from mplearn.bootstrap import BootstrapLibrary
    from mplearn.cli import main
    from mplearn.decompose import PrimitiveLibrary
    client, _, db = served
    collection = client.post("/api/collections", json={"name": "boot"}).json()["id"]
    recording = post_recording(client, collection, word_strokes("ab")).json()["id"]
    run = client.post(f"/api/collections/{collection}/runs", json={"kind": "bootstrap", "iterations": 2}).json()
    assert run["state"] == "queued" and run["inputs"] == [recording]
    progress, end = [], None
    with client.stream("GET", f"/api/runs/{run['id']}/events") as stream:
        event = None
        for line in stream.iter_lines():
            if line.startswith("event: "):
                event = line[7:]
            elif line.startswith("data: "):
                data = json.loads(line[6:])
                if event == "progress":
                    progress.append(data)
                else:
                    end = data
                    break
    assert end["state"] == "done", end
    assert [entry["iteration"] for entry in progress] == [1, 2]
    assert progress[-1]["snapshot"]["primitives"][0]["id"] == "line"
    library_id = end["result"]["library_id"]
    file = tmp_path / "learned.npz"
    file.write_bytes(client.get(f"/api/libraries/{library_id}/download").content)
    assert len(PrimitiveLibrary.load(file)) == end["result"]["n_library"]
    # the library's own file: it loads as a library to bootstrap further, with its DMPs
    assert BootstrapLibrary.load(file).ids == PrimitiveLibrary.load(file).ids
    data = tmp_path / "ab.csv"
    data.write_bytes(client.get(f"/api/collections/{collection}/download").content)
    capsys.readouterr()
    main(["decompose", "--data", f"file:{data}", "--library", str(file), "--json"])
    document = json.loads(capsys.readouterr().out)
    assert math.isfinite(document["pmse"]) and document["segments"]
    decomposed = client.post(f"/api/recordings/{recording}/decompose", json={"library": f"lib:{library_id}"})
    assert decomposed.status_code == 200 and decomposed.json()["library"] == "bootstrapped"


def test_run_queue_is_bounded(served):
    client, collection, _ = served
    # a recording of its own: the run is refused for the queue, not for an empty collection
    assert post_recording(client, collection, [stroke([0, 5, 9], [0, 1, 3], [0, 1, 0])]).status_code == 201
    store = client.app.state.store
    store.add_run("dmp", collection, {"seed": 0}, [1], max_active=2)
    store.add_run("dmp", collection, {"seed": 0}, [1], max_active=2)   # held, not submitted
    response = client.post(f"/api/collections/{collection}/runs", json={"kind": "dmp"})
    assert response.status_code == 429 and "queued or running" in response.json()["error"]


def test_store_marks_runs_of_a_dead_server_interrupted_and_keeps_inputs(tmp_path):
    first = Store(tmp_path / "pad.sqlite", owner="dead")
    collection = first.collection("c")
    recording = first.add_recording(collection, "w", word_strokes("a"))
    run = first.add_run("bootstrap", collection, {"iterations": 5, "seed": 0}, [recording], 8)
    waiting = first.add_run("dmp", collection, {"seed": 0}, [recording], 8)
    assert first.start_run(run)
    second = Store(tmp_path / "pad.sqlite", owner="alive")
    # the run that never started is this server's now (it runs it); the working one was interrupted
    assert second.take_over() == {"resumed": [waiting], "interrupted": 1}
    assert second.run(run)["state"] == "interrupted" and second.run(waiting)["owner"] == "alive"
    assert not first.report(run, {"iteration": 1})          # the orphan's writes are refused
    assert not first.finish_run(run, "done", {"x": 1})
    assert second.check() == {"n_recordings": 1, "integrity": "ok", "corrupted": []}
    assert second.recording(recording)["strokes"] == word_strokes("a")


def test_a_run_is_cancelled_and_queued_again_on_its_live_recordings(own):
    client = own
    collection = client.post("/api/collections", json={"name": "runs"}).json()["id"]
    ids = [post_recording(client, collection, word_strokes(w), label=w).json()["id"] for w in ("ab", "xy")]
    store = client.app.state.store
    held = store.add_run("bootstrap", collection, {"iterations": 5, "seed": 0, "lyapunov": "pquadratic",
                                                   "name": ""}, ids, 2)     # queued, never submitted
    cancelled = client.post(f"/api/runs/{held}/cancel")
    assert cancelled.status_code == 200 and cancelled.json()["state"] == "cancelled"
    again = client.post(f"/api/runs/{held}/cancel")
    assert again.status_code == 400 and "is cancelled" in again.json()["error"]
    assert client.post("/api/runs/999/cancel").status_code == 404
    client.delete(f"/api/recordings/{ids[1]}")
    rerun = client.post(f"/api/runs/{held}/rerun")
    assert rerun.status_code == 202
    new = rerun.json()
    assert new["id"] != held and new["kind"] == "bootstrap" and new["inputs"] == ids[:1]
    assert new["params"] == store.run(held)["params"]
    busy = client.post(f"/api/runs/{new['id']}/rerun")
    assert busy.status_code in (202, 400)      # 400 while it is queued or running
    listed = {r["id"]: r for r in client.get("/api/runs", params={"collection": collection}).json()["runs"]}
    assert listed[held]["state"] == "cancelled" and listed[held]["outcome"] == {}


def test_store_refuses_foreign_files_and_other_versions(tmp_path):
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"not a database" * 100)
    with pytest.raises(ValueError, match="not an mplearn pad database"):
        Store(junk)
    store = Store(tmp_path / "old.sqlite")
    with store.connect() as db:
        db.execute("UPDATE meta SET value='99' WHERE key='schema_version'")
    with pytest.raises(ValueError, match="schema version 99"):
        Store(tmp_path / "old.sqlite")


def test_cli_serve_is_registered_and_checks_its_port(capsys):
    from mplearn.cli import main
    main(["serve", "--help"])
    assert "--db" in capsys.readouterr().out
    with pytest.raises(SystemExit) as stop:
        main(["serve", "--port", "0"])
    assert stop.value.code == 2 and "--port" in capsys.readouterr().err


def _wait(condition, seconds=60.0):
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.1)


def test_a_restarted_server_runs_what_was_queued_and_a_cancel_stops_a_working_run(tmp_path):
    db = tmp_path / "restart.sqlite"
    dead = Store(db, owner="dead")
    collection = dead.collection("c")
    recording = dead.add_recording(collection, "ab", word_strokes("ab"))
    queued = dead.add_run("dmp", collection, {"seed": 0}, [recording], 8)     # never started
    with TestClient(create_app(db, n_jobs=1), base_url=BASE) as client:
        assert client.get("/api/health").json()["runs_at_start"] == {"resumed": [queued], "interrupted": 0}
        _wait(lambda: client.get(f"/api/runs/{queued}").json()["state"] == "done")
        run = client.post(f"/api/collections/{collection}/runs", json={"kind": "bootstrap", "iterations": 200}).json()
        _wait(lambda: client.get(f"/api/runs/{run['id']}").json()["progress"])
        assert client.post(f"/api/runs/{run['id']}/cancel").json()["state"] == "cancelled"
        runner = client.app.state.runner
        _wait(lambda: not runner.processes, 10.0)           # its worker is gone
        progress = len(client.get(f"/api/runs/{run['id']}").json()["progress"])
        time.sleep(1.0)
        after = client.get(f"/api/runs/{run['id']}").json()
        assert after["state"] == "cancelled" and len(after["progress"]) == progress and after["result"] is None
