"""For tests and benchmarks: ``mplearn serve`` as a child process on a free loopback port,
and a Playwright helper that draws on its pad."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["ServerProcess", "dispatch_strokes", "draw_strokes"]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class ServerProcess:
    """Start ``mplearn serve --db DB`` on 127.0.0.1 and wait until it answers.

    The server runs in its own session, so :meth:`kill` (``kill -9``) takes its worker
    processes down with it, as a crash of the machine's server would. ``pythonpath``
    (folders holding another version's ``mplearn`` package) serves that version instead
    (a benchmark's baseline); ``port`` restarts a server where a page expects it.
    """

    def __init__(self, db, *extra: str, timeout: float = 60.0, pythonpath: str | None = None,
                 port: int | None = None):
        import httpx
        self.db, self.port = Path(db), port or _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        env = {**os.environ, "PYTHONPATH": pythonpath} if pythonpath is not None else None
        self.process = subprocess.Popen(
            [sys.executable, "-c", "from mplearn.cli import main; main()", "serve",
             "--port", str(self.port), "--db", str(self.db), *extra],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True, env=env)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and self.process.poll() is None:
            try:
                if httpx.get(self.url + "/api/health", timeout=2).status_code == 200:
                    return
            except httpx.TransportError:
                time.sleep(0.2)
        self.stop()
        raise RuntimeError("the server did not start: " + self.process.stderr.read().decode()[-2000:])

    def kill(self) -> None:
        """``kill -9`` the server and its workers."""
        os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait()

    def kill_server_only(self) -> None:
        """``kill -9`` of the server's process id alone: its workers must then die by themselves."""
        self.process.kill()
        self.process.wait()

    def stop(self) -> None:
        """Stop the server as Ctrl-C would (SIGTERM), or kill it after 10 s."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.kill()

    def __enter__(self) -> ServerProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def _on_screen(page):
    """A function from pad units (the 900 x 420 canvas) to the page's CSS pixels, wherever the
    pad is drawn and at whatever size."""
    box = page.locator("#pad").bounding_box()
    border = page.evaluate("[document.getElementById('pad').clientLeft, document.getElementById('pad').width]")
    scale = (box["width"] - 2 * border[0]) / border[1]
    return lambda x, y: (box["x"] + border[0] + scale * x, box["y"] + border[0] + scale * y)


def draw_strokes(page, strokes, every: int = 1) -> None:
    """Draw ``strokes`` (pad units) on the pad of a Playwright ``page`` with its mouse.

    One pointer move per ``every``-th sample; the browser stamps the events itself.
    """
    at = _on_screen(page)
    for stroke in strokes:
        points = list(zip(stroke["x"], stroke["y"]))
        page.mouse.move(*at(*points[0]))
        page.mouse.down()
        for x, y in points[1::every]:
            page.mouse.move(*at(x, y))
        page.mouse.up()


_DISPATCH = """async ([strokes, pointer, speed]) => {
  const pad = document.getElementById("pad"), t0 = strokes[0].t[0], started = performance.now();
  for (const s of strokes) {
    for (let i = 0; i < s.x.length; i++) {
      const due = started + (s.t[i] - t0) / speed - performance.now();   // the recorded timing, sped up
      if (due > 0) await new Promise((done) => setTimeout(done, due));
      const type = i === 0 ? "pointerdown" : i === s.x.length - 1 ? "pointerup" : "pointermove";
      pad.dispatchEvent(new PointerEvent(type, { pointerType: pointer, pointerId: 7, isPrimary: true, bubbles: true,
        clientX: s.x[i], clientY: s.y[i], pressure: type === "pointerup" ? 0 : s.p[i], buttons: type === "pointerup" ? 0 : 1 }));
    }
  }
}"""


def dispatch_strokes(page, strokes, pointer: str = "pen", every: int = 1, speed: float = 4.0) -> None:
    """Draw ``strokes`` on the pad as pointer events of type ``pointer`` (``"pen"`` with its
    pressure, ``"touch"``) at ``speed`` times their recorded timing, pen lifts included: what
    a stylus or a finger sends, which Playwright's mouse cannot."""
    at = _on_screen(page)
    screen = []
    for stroke in strokes:
        keep = sorted(set(range(0, len(stroke["x"]), every)) | {len(stroke["x"]) - 1})
        xy = [at(stroke["x"][i], stroke["y"][i]) for i in keep]
        screen.append({"x": [x for x, _ in xy], "y": [y for _, y in xy], "p": [stroke["p"][i] for i in keep],
                       "t": [stroke["t"][i] for i in keep]})
    page.evaluate(_DISPATCH, [screen, pointer, speed])
