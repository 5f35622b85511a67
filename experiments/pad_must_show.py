"""Issue 18's "must show": `mplearn serve`, a word drawn in Chromium and decomposed, its CSV
downloaded from the page and accepted by `mplearn decompose --data file:that.csv --json`.

Starts `mplearn serve` on a fresh store, draws `Amarsi` (the thesis's word, rendered from
the Hershey font and timed like handwriting, sampled at 120 Hz and written with two
pen lifts) on the pad with Chromium's mouse, decomposes it with mjm51 on the page,
downloads the collection's CSV through the page's link and decomposes that file with
the CLI. Needs Debian's chromium at /usr/bin/chromium.

    python experiments/pad_must_show.py        # writes docs/results/pad_must_show.md
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import httpx
from playwright.sync_api import sync_playwright

from _results import write
from mplearn.serve._ink import word_strokes
from mplearn.serve._process import ServerProcess, draw_strokes

WORD = "Amarsi"


def main():
    work = Path(tempfile.mkdtemp())
    with ServerProcess(work / "pad.sqlite") as server, sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1240, "height": 900}, accept_downloads=True)
        page.goto(server.url)
        page.wait_for_selector("#status:has-text('ready')")
        draw_strokes(page, word_strokes(WORD, origin=(40, 300), px_per_mm=6), every=2)
        page.fill("#label", WORD)
        page.click("#save")
        page.wait_for_selector("#recordings li.selected")
        page.click("#decompose")
        page.wait_for_selector("#overlay circle.segpoint")
        on_page = page.inner_text("#result-info")
        n_points = page.locator("#overlay circle.segpoint").count()
        with page.expect_download() as download:
            page.click("#csv")
        csv = work / "that.csv"
        download.value.save_as(csv)
        browser.close()
        recording = httpx.get(server.url + "/api/recordings/1").json()
    cli = subprocess.run([sys.executable, "-c", "from mplearn.cli import main; main()", "decompose",
                          "--data", f"file:{csv}", "--json"], capture_output=True, text=True, check=True)
    document = json.loads(cli.stdout)
    lines = [f"# Must show: {WORD} drawn on the pad in Chromium, decomposed, its CSV read by the CLI",
             "",
             "`python experiments/pad_must_show.py` (a fresh store; Debian's headless chromium through Playwright).",
             "",
             "| step | result |", "| --- | --- |",
             f"| drawn and stored | {len(recording['strokes'])} strokes, {recording['n_points']} pointer samples |",
             f"| decomposed on the page (mjm51) | {on_page}; {n_points} segmentation points drawn |",
             f"| `mplearn decompose --data file:that.csv --json` | exit 0: {len(document['segments'])} segments, "
             f"{document['n_via_points']} via points, PMSE {document['pmse']:.4f} mm² |",
             "",
             "The word is drawn by Playwright's mouse from the Hershey rendering (no hand here), so "
             "the browser's own sampling and the bridged pen lifts are what is new. The thesis "
             "decomposes its tablet recording of Amarsi into 18 segments with mjm51 (Tab. 7.1); "
             "`words:Amarsi` itself gives 43 with our decomposition (README)."]
    write("pad_must_show", lines)


if __name__ == "__main__":
    main()
