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
def pad_page(width: int = 1240, height: int = 900, **options):
    """A Chromium page (Playwright, Debian's browser) of a new context, closed on leaving."""
    playwright = pytest.importorskip("playwright.sync_api")
    with playwright.sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_context(viewport={"width": width, "height": height}, **options).new_page()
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


def _contrast(page, selector: str) -> float:
    """WCAG contrast ratio of an element's text against the background it is drawn on."""
    return page.evaluate("""(selector) => {
      const rgb = (c) => c.match(/[\\d.]+/g).slice(0, 4).map(Number);
      const node = document.querySelector(selector);
      let back = node, colour = rgb(getComputedStyle(node).color);
      while (back && rgb(getComputedStyle(back).backgroundColor)[3] === 0) back = back.parentElement;
      const bg = back ? rgb(getComputedStyle(back).backgroundColor) : [255, 255, 255];
      const lum = ([r, g, b]) => [r, g, b].map((v) => { v /= 255; return v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4; })
        .reduce((sum, v, i) => sum + v * [0.2126, 0.7152, 0.0722][i], 0);
      const [a, b] = [lum(colour), lum(bg)].sort((x, y) => y - x);
      return (a + 0.05) / (b + 0.05);
    }""", selector)


@needs_chromium
@pytest.mark.parametrize("width, height, pointer", [(390, 844, "touch"), (820, 1180, "pen")])
def test_the_pad_fits_a_phone_and_a_tablet_and_records_touch_and_pen(server, width, height, pointer):
    from mplearn.serve._process import dispatch_strokes
    shots = os.environ.get("MPLEARN_SCREENSHOTS")
    with pad_page(width, height, has_touch=True, is_mobile=width < 600, device_scale_factor=2) as page:
        page.goto(server.url)
        page.wait_for_selector("#status:has-text('ready')")
        # nothing wider than the screen, every control within reach, the status legible
        assert page.evaluate("document.documentElement.scrollWidth") <= width
        for control in page.locator("button:visible, select:visible, input:visible, a:visible").all():
            box = control.bounding_box()
            assert box["x"] >= 0 and box["x"] + box["width"] <= width + 0.5, control.evaluate("e => e.outerHTML")
        assert _contrast(page, "#status") >= 4.5
        dispatch_strokes(page, word_strokes("ab"), pointer=pointer)
        page.fill("#label", pointer)
        page.click("#save")
        page.wait_for_selector("#recordings li.selected")
        page.click("#decompose")
        page.wait_for_selector("#used figure")
        assert _contrast(page, "#status") >= 4.5 and _contrast(page, "#result-info") >= 4.5
        if shots and width < 600:
            page.screenshot(path=str(Path(shots) / "pad_phone.png"), full_page=True)
    (recording,) = httpx.get(server.url + "/api/collections/1/recordings?strokes=true").json()["recordings"]
    strokes = recording["strokes"]
    assert {s["pointer"] for s in strokes} == {pointer} and len(strokes) == len(word_strokes("ab"))
    # positions are pad units whatever the screen: the word lies where it was drawn on the 900-unit pad
    sent = np.concatenate([s["x"] for s in word_strokes("ab")])
    got = np.concatenate([s["x"] for s in strokes])
    assert abs(got.min() - sent.min()) < 1.5 and abs(got.max() - sent.max()) < 1.5
    if pointer == "pen":
        assert len({p for s in strokes for p in s["p"]}) > 3      # the pen's pressure is kept


@needs_chromium
def test_a_data_set_recorded_in_the_page_reads_back_in_the_cli_with_the_pages_numbers(server, tmp_path, capsys):
    """The issue's scripted session: 3 words x 3 repetitions with a pen and a finger, one deleted,
    one relabelled, a second tab kept in step, a decomposition with the user's precision and
    budget, a DMP fitted on one label and shown again after a reload, the CSV downloaded: the
    CLI reads it with the page's numbers, and every recorded channel comes back."""
    import re

    from mplearn.cli import main
    from mplearn.serve._export import exported_strokes
    from mplearn.serve._process import dispatch_strokes
    shots = os.environ.get("MPLEARN_SCREENSHOTS")
    words = ("ab", "on", "xy")
    with pad_page(accept_downloads=True, has_touch=True) as page:
        other = page.context.new_page()                 # a second tab on the same pad
        for tab in (page, other):
            tab.goto(server.url)
            tab.wait_for_selector("#status:has-text('ready')")
        for repetition in range(3):
            for k, word in enumerate(words):
                dispatch_strokes(page, word_strokes(word), pointer=("pen", "touch")[(repetition + k) % 2], every=2)
                page.fill("#label", word)
                page.click("#save")
                page.wait_for_selector(f"#recordings li >> nth={3 * repetition + k}")
        other.wait_for_function("document.querySelectorAll('#recordings li').length === 9")
        page.locator("#recordings li >> nth=3").locator("button:has-text('delete')").click()     # the 2nd ab
        page.wait_for_selector("#status:has-text('deleted recording 4')")
        page.once("dialog", lambda dialog: dialog.accept("yx"))
        page.locator("#recordings li >> nth=7").locator("button:has-text('relabel')").click()    # the 3rd xy
        page.wait_for_selector("#recordings li >> text=yx")
        other.wait_for_selector("#recordings li >> text=yx")
        assert other.locator("#recordings li").count() == 8
        page.locator("#recordings li >> nth=1").click()                                          # the 1st on
        page.fill("#precision", "40")
        page.select_option("#stop-rule", "via_points")
        page.fill("#stop-value", "10")
        with page.expect_response(lambda response: response.url.endswith("/decompose")) as answer:
            page.click("#decompose")
        shown = answer.value.json()
        page.wait_for_selector("#used figure")
        assert f"{shown['n_segments']} primitives of mjm51" in page.inner_text("#result-info")
        page.select_option("#fit-label", "on")
        page.click("#fit-dmp")
        page.wait_for_selector("#runs li.done", timeout=60_000)
        page.reload()                                   # the run outlives the page
        page.wait_for_selector("#status:has-text('ready')")
        page.locator("#runs li.done").locator("button:has-text('show')").click()
        page.wait_for_selector("#result-info:has-text('DMP: RMSE')")
        page_rmse = float(re.search(r"RMSE ([0-9.]+) mm", page.inner_text("#result-info")).group(1))
        if shots:
            page.screenshot(path=str(Path(shots) / "pad_dataset.png"))
        with page.expect_download() as download:
            page.click("#csv")
        csv = tmp_path / "recordings.csv"
        download.value.save_as(csv)
    main(["decompose", "--data", f"file:{csv}?label=on", "--precision", "40", "--via-points", "10", "--json"])
    decomposed = json.loads(capsys.readouterr().out)
    assert decomposed["pmse"] == shown["pmse"] and decomposed["segments"] == shown["segments"]
    main(["dmp", "fit", "--data", f"file:{csv}?label=on", "--json"])
    fitted = json.loads(capsys.readouterr().out)
    (run,) = httpx.get(server.url + "/api/runs").json()["runs"]
    assert fitted["rmse"] == run["outcome"]["rmse"] and round(fitted["rmse"], 3) == page_rmse
    assert fitted["n_demos"] == 3 and len(run["inputs"]) == 3
    live = httpx.get(server.url + "/api/collections/1/recordings?strokes=true").json()["recordings"]
    assert [r["label"] for r in live] == ["ab", "on", "xy", "on", "xy", "ab", "on", "yx"]
    assert exported_strokes(csv) == [r["strokes"] for r in live]     # lossless, every channel


@needs_chromium
def test_a_full_recording_keeps_its_ink_and_says_so(server):
    with pad_page() as page:
        page.goto(server.url)
        page.wait_for_selector("#status:has-text('ready')")
        assert "save the ink first" in page.get_attribute("#decompose", "title")    # why it is disabled
        page.evaluate("padState.limits.points = 60")     # the server's 20 000, made small to reach it
        draw_strokes(page, word_strokes("ab"))
        info = page.inner_text("#ink-info")
        assert "the recording is full (60 samples" in info and page.evaluate(
            "padState.strokes.reduce((n, s) => n + s.t.length, 0)") == 60
        page.click("#save")                               # what was drawn up to the limit is kept
        page.wait_for_selector("#recordings li.selected")
    (recording,) = httpx.get(server.url + "/api/collections/1/recordings").json()["recordings"]
    assert recording["n_points"] == 60
