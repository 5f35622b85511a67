"""``mplearn serve`` end to end: a real server process, Debian's headless Chromium, kill -9, load.

The browser test draws a word on the pad with pointer events, decomposes it, checks
that the segmentation appears over the ink and that the recording is still there
after a reload. With ``MPLEARN_SCREENSHOTS=DIR`` it saves the README's screenshots
there. Only loopback traffic.
"""

import asyncio
import contextlib
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("fastapi")
httpx = pytest.importorskip("httpx")

from mplearn.serve import Store  # noqa: E402
from mplearn.serve._ink import word_strokes  # noqa: E402
from mplearn.serve._process import ServerProcess, draw_strokes  # noqa: E402

CHROMIUM = "/usr/bin/chromium"


needs_chromium = pytest.mark.skipif(not Path(CHROMIUM).is_file(),
                                    reason=f"Debian's chromium is not installed at {CHROMIUM} (apt-get install chromium)")


@contextlib.contextmanager
def pad_page():
    """A Chromium page (Playwright, Debian's browser), closed on leaving."""
    playwright = pytest.importorskip("playwright.sync_api")
    with playwright.sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1240, "height": 900})
            yield page
        finally:
            browser.close()


@pytest.fixture
def server(tmp_path):
    running = ServerProcess(tmp_path / "pad.sqlite")
    yield running
    running.stop()


def arc_stroke(k: int, n: int = 120) -> dict:
    """A J-shaped movement towards a common target (for fitting a vector field), variant k."""
    u = np.linspace(0.0, 1.0, n)
    x = 150 + 40 * k + (550 - 40 * k) * u
    y = 90 + 30 * k + (260 - 30 * k) * np.sin(0.5 * np.pi * u) ** 2 - 120 * np.sin(np.pi * u) * (1 + 0.3 * k)
    return {"t": (1000 * 1.5 * u).tolist(), "x": x.tolist(), "y": (y + 60).tolist()}


@needs_chromium
def test_a_word_drawn_in_chromium_is_decomposed_and_persists(server, tmp_path, capsys):
    from mplearn.cli import main
    shots = os.environ.get("MPLEARN_SCREENSHOTS")
    with pad_page() as page:
        page.goto(server.url)
        page.wait_for_selector("#status:has-text('ready')")
        draw_strokes(page, word_strokes("Hello"), every=1 if shots else 3)   # smooth ink for pictures
        page.fill("#label", "Hello")
        page.click("#save")
        page.wait_for_selector("#recordings li.selected")
        state = page.evaluate("({n: padState.strokes.length, samples: padState.stats.samples})")
        assert state["n"] == 3 and state["samples"] > 100
        page.click("#decompose")
        page.wait_for_selector("#overlay circle.segpoint")
        n_points = page.locator("#overlay circle.segpoint").count()
        assert n_points >= 4
        assert "primitives of mjm51" in page.inner_text("#result-info")
        if shots:
            page.screenshot(path=str(Path(shots) / "pad_decomposed.png"))
        page.reload()
        page.wait_for_selector("#recordings li")
        assert page.locator("#recordings li").count() == 1
        assert "Hello" in page.inner_text("#recordings li")
        if shots:   # the library growing: a short bootstrap on the recording
            page.click("#recordings li")
            page.fill("#iterations", "15")
            page.click("#bootstrap")
            page.wait_for_selector("#status:has-text('done')", timeout=120_000)
            page.screenshot(path=str(Path(shots) / "pad_bootstrapped.png"))
            page.fill("#collection-name", "my arc x 3")
            page.click("#new-collection button")
            page.wait_for_selector("#collection option:has-text('my arc x 3')", state="attached")
            for k in range(3):
                draw_strokes(page, [arc_stroke(k)], every=2)
                page.click("#save")
                page.wait_for_selector(f"#recordings li >> nth={k}")
            page.click("#fit-nivf")
            page.wait_for_selector("#status:has-text('done')", timeout=120_000)
            page.screenshot(path=str(Path(shots) / "pad_nivf.png"))
    csv = tmp_path / "hello.csv"
    csv.write_bytes(httpx.get(server.url + "/api/collections/1/download?format=csv").content)
    capsys.readouterr()
    main(["decompose", "--data", f"file:{csv}", "--json"])
    assert json.loads(capsys.readouterr().out)["n_via_points"] >= 3


def test_load_then_kill_9_during_a_bootstrap_loses_no_recording(server):
    async def load(seconds=2.0, clients=10):
        async with httpx.AsyncClient(base_url=server.url, timeout=60) as client:
            collection = (await client.post("/api/collections", json={"name": "load"})).json()["id"]
            posted = {}

            async def record(text):
                strokes = word_strokes(text)
                response = await client.post(f"/api/collections/{collection}/recordings",
                                             json={"label": text, "strokes": strokes})
                statuses.append(response.status_code)
                posted[response.json()["id"]] = strokes
                return response.json()["id"]

            statuses = []
            stored = [await record(text) for text in ("Hello", "ab")]
            run = (await client.post(f"/api/collections/{collection}/runs",
                                     json={"kind": "bootstrap", "iterations": 200})).json()

            async def decompose(k):
                end = time.monotonic() + seconds
                while time.monotonic() < end:
                    # half decompose stored recordings again, half record a new one first
                    recording = stored[k % 2] if k % 2 else await record(["a", "b", "ab"][k % 3])
                    response = await client.post(f"/api/recordings/{recording}/decompose",
                                                 json={"library": ["mjm7", "mjm51"][k % 2]})
                    statuses.append(response.status_code)

            await asyncio.gather(*(decompose(k) for k in range(clients)))
            return statuses, run, posted

    statuses, run, posted = asyncio.run(load())
    # a decomposition the queue cannot answer in time is refused (503, retry later), never lost
    assert 200 in statuses and set(statuses) <= {200, 201, 503}
    client = httpx.Client(base_url=server.url, timeout=30)
    deadline = time.monotonic() + 60
    while client.get(f"/api/runs/{run['id']}").json()["progress"] == [] and time.monotonic() < deadline:
        time.sleep(0.2)
    server.kill()                                   # kill -9 in the middle of the bootstrap
    store = Store(server.db, owner="after")
    assert store.take_over() == {"resumed": [], "interrupted": 1}
    assert store.check() == {"n_recordings": len(posted), "integrity": "ok", "corrupted": []}
    assert all(store.recording(id)["strokes"] == strokes for id, strokes in posted.items())
    interrupted = store.run(run["id"])
    assert interrupted["state"] == "interrupted" and interrupted["inputs"] == sorted(posted)[:2]
    assert interrupted["progress"][0]["iteration"] == 1


@needs_chromium
def test_curating_in_the_page_undo_stroke_enter_saves_delete_undo_relabel_move(server):
    shots = os.environ.get("MPLEARN_SCREENSHOTS")
    with pad_page() as page:
        missing = []
        page.on("response", lambda r: missing.append(r.url) if r.status == 404 else None)
        page.goto(server.url)
        page.wait_for_selector("#status:has-text('ready')")
        draw_strokes(page, word_strokes("ab"), every=3)
        n = page.evaluate("padState.strokes.length")
        page.keyboard.press("Control+z")            # the last stroke goes, the others stay
        assert page.evaluate("padState.strokes.length") == n - 1
        page.fill("#label", "ab")
        page.press("#label", "Enter")               # Enter in the label saves
        page.wait_for_selector("#recordings li >> nth=0")
        page.click("#clear")
        draw_strokes(page, word_strokes("xy"), every=3)
        page.fill("#label", "yx")
        page.click("#save")
        page.wait_for_selector("#recordings li >> nth=1")
        page.locator("#recordings li >> nth=1").locator("button:has-text('delete')").click()
        page.wait_for_selector("#status:has-text('deleted recording')")
        assert page.locator("#recordings li").count() == 1 and page.is_visible("#undo-delete")
        page.click("#undo-delete")
        page.wait_for_selector("#recordings li >> nth=1")
        page.once("dialog", lambda dialog: dialog.accept("xy"))
        page.locator("#recordings li >> nth=1").locator("button:has-text('relabel')").click()
        page.wait_for_selector("#recordings li >> nth=1 >> text=xy")
        page.locator("#recordings li >> nth=1").click()
        page.click("#decompose")
        page.wait_for_selector("#result-info:has-text('primitives of mjm51')")
        assert "via points" in page.get_attribute("#result-info", "title")   # each number explained
        page.locator("#recordings li >> nth=0").focus()  # keyboard: focus and Enter shows a recording
        page.keyboard.press("Enter")
        assert page.locator("#recordings li.selected").count() == 1
        assert page.inner_text("#result-info") == ""      # no number of the other recording stays
        if shots:
            page.screenshot(path=str(Path(shots) / "pad_curation.png"))
        page.fill("#collection-name", "second")
        page.click("#new-collection button")
        page.wait_for_selector("#collection option:has-text('second')", state="attached")
        page.select_option("#collection", label="my recordings (2)")
        page.wait_for_selector("#recordings li >> nth=1")
        page.locator("#recordings li >> nth=0").locator("select").select_option(label="second")
        page.wait_for_selector("#status:has-text('moved recording')")
        assert page.locator("#recordings li").count() == 1
        assert missing == []                        # no 404, the favicon included
    recordings = httpx.get(server.url + "/api/collections/1/recordings").json()["recordings"]
    assert [r["label"] for r in recordings] == ["xy"]
    second = httpx.get(server.url + "/api/collections/2/recordings").json()["recordings"]
    assert [r["label"] for r in second] == ["ab"] and sum(len(s["t"]) for s in
                                                          httpx.get(server.url + f"/api/recordings/{second[0]['id']}")
                                                          .json()["strokes"]) == second[0]["n_points"]


@needs_chromium
def test_a_lost_server_is_shown_and_found_again(tmp_path):
    server = ServerProcess(tmp_path / "pad.sqlite")
    try:
        with pad_page() as page:
            page.goto(server.url)
            page.wait_for_selector("#status:has-text('ready')")
            server.stop()
            draw_strokes(page, word_strokes("ab"), every=3)
            page.click("#save")                  # the save cannot reach the server: said at once
            page.wait_for_selector("#status:has-text('connection lost')", timeout=10_000)
            assert page.evaluate("padState.strokes.length") > 0    # the ink is kept for a retry
            server = ServerProcess(server.db, port=server.port)
            page.wait_for_selector("#status:has-text('connection restored')", timeout=20_000)
            page.click("#save")
            page.wait_for_selector("#recordings li")
    finally:
        server.stop()
