"""Loopback load test of ``mplearn serve`` (issue targets: p95 < 0.5 s, zero lost records).

For each repeat and each of two loads, a fresh server (its own SQLite file) gets, for
``--seconds``, ``--clients`` concurrent clients (default 50): half of them decompose
*stored* recordings again (the same few recordings: answered from the store, the pad's
"decompose" on a recording it has seen), half *fresh* ones (each cycle first records a
new word, then decomposes it with mjm51: a real decomposition every time); and
``--bootstraps`` concurrent bootstraps (default 5, 30 iterations each) queued at the
start, working in the background. The two loads:

* *people drawing* (the offered load): before each cycle a client pauses as long as a
  person takes to draw the word it sends next, the recording's own duration (1.6 to
  4.8 s, times a seeded random factor between 0.5 and 1.5; the clients start at random
  offsets within one pause). 50 such clients offer about 7 fresh decompositions per
  second, the latencies a person at the pad sees when 49 others draw at the same time
  (each client keeps its connection open while it draws; one the server closed after
  its keep-alive time is opened again, as a browser does);
* *saturation* (closed loop): no pause, each client asks again as soon as it is
  answered. The fresh decompositions answered per second are the server's throughput;
  the latencies are those of a queue that is never empty (Little's law: clients /
  throughput), not of the server.

A client told "busy" (503) waits the ``Retry-After`` seconds, as the pad does, and asks
again; latencies are of answered requests, and also from the first try to the answer.
With ``--baseline REV`` each repeat also serves the ``mplearn`` of git revision ``REV``
under the same loads (the servers in alternating order), for before/after in one run.

It reports p50/p95/p99 latencies, refusals and errors per kind, the CPU seconds of the
server, its workers and the load generator, the machine's load average, then kills the
server with ``kill -9`` during a bootstrap, restarts on the same file, and counts
recordings lost (posted and acknowledged, but missing) or corrupted (hash mismatch).
With Chromium installed it also drives the pad at 120 Hz pointer input and reports how
many samples the page recorded and how long its handler took.

    python benchmarks/serve_load.py [--seconds 30] [--clients 50] [--repeats 3] [--baseline REV]

Writes docs/results/serve_load.md.
"""

import argparse
import asyncio
import json
import os
import random
import subprocess
import sys
import tarfile
import tempfile
import time
from functools import cache
from io import BytesIO
from pathlib import Path

import httpx
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
from _results import write
from mplearn.serve import Store
from mplearn.serve._ink import word_strokes
from mplearn.serve._process import ServerProcess

ROOT = Path(__file__).resolve().parents[1]
WORDS = ("Hello", "Amarsi", "ab", "move", "pad")
KINDS = ("stored", "fresh", "record", "compute", "fresh, first try to answer")
LOADS = {"drawing": "people drawing", "saturation": "saturation (no pause)"}


@cache
def _strokes(text: str) -> tuple:
    return tuple(word_strokes(text))


@cache
def drawing_seconds(text: str) -> float:
    """How long a person takes to draw ``text``: the recording's own duration."""
    strokes = _strokes(text)
    return (strokes[-1]["t"][-1] - strokes[0]["t"][0]) / 1000.0


def jittered(text: str, k: int) -> list[dict]:
    """A new recording of ``text``: shifted by a fraction of a pixel so it is never the same.

    The word is rendered once; the load generator's own CPU stays small beside the server's.
    """
    shift = 0.01 * (k % 97)
    return [{**stroke, "x": [round(x + shift, 2) for x in stroke["x"]]} for stroke in _strokes(text)]


class Connection:
    """One client's keep-alive HTTP/1.1 connection, as lean as a client can be.

    The clients share one process with the load generator: an HTTP library there
    (httpx took 3.8 times the server's CPU seconds) saturates its core share first and
    measures itself. A request here is one write and the reads of the answer.
    """

    def __init__(self, url: str):
        self.host, self.port = url.removeprefix("http://").rsplit(":", 1)
        self.reader = self.writer = None

    async def post(self, path: str, body: bytes) -> tuple[int, dict, bytes]:
        """``(status, headers with lower-case names, body)`` of POST ``path``."""
        if self.writer is not None and self.reader.at_eof():
            self.close()    # the server closed it while the client drew: a browser opens a new one
        if self.writer is None:
            self.reader, self.writer = await asyncio.open_connection(self.host, int(self.port))
        self.writer.write(f"POST {path} HTTP/1.1\r\nHost: {self.host}\r\nContent-Type: application/json\r\n"
                          f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
        await self.writer.drain()
        status = int((await self.reader.readline()).split()[1])
        headers = {}
        while (line := await self.reader.readline()) not in (b"\r\n", b""):
            name, _, value = line.decode("latin-1").partition(":")
            headers[name.strip().lower()] = value.strip()
        text = await self.reader.readexactly(int(headers.get("content-length", "0")))
        if headers.get("connection", "").lower() == "close":
            self.close()
        return status, headers, text

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.reader = self.writer = None


async def load(url: str, seconds: float, clients: int, bootstraps: int, pause: bool = False):
    """One load on the server at ``url``; with ``pause``, each client draws before each cycle."""
    latencies = {kind: [] for kind in (*KINDS, *(f"{kind} in the app" for kind in KINDS[:3]))}
    errors = {"stored": 0, "fresh": 0, "record": 0, "bootstrap": 0}
    refused = {"stored": 0, "fresh": 0, "record": 0}
    posted = []
    async with httpx.AsyncClient(base_url=url, timeout=60) as client:
        collection = (await client.post("/api/collections", json={"name": "load"})).json()["id"]
        stored = []
        warm = await client.post(f"/api/collections/{collection}/recordings", json={"strokes": word_strokes("a")})
        await client.post(f"/api/recordings/{warm.json()['id']}/decompose", json={"library": "mjm7"})
        posted.append(warm.json()["id"])   # the worker processes are up before the clock starts
        for text in WORDS[:3]:
            response = await client.post(f"/api/collections/{collection}/recordings",
                                         json={"label": text, "strokes": word_strokes(text)})
            stored.append(response.json()["id"])
            posted.append(stored[-1])
            for library in ("mjm7", "mjm51"):    # stored: decomposed once before the clock starts
                await client.post(f"/api/recordings/{stored[-1]}/decompose", json={"library": library})
        runs = []
        for seed in range(bootstraps):
            response = await client.post(f"/api/collections/{collection}/runs",
                                         json={"kind": "bootstrap", "iterations": 30, "seed": seed})
            if response.status_code == 202:
                runs.append(response.json()["id"])
            else:
                errors["bootstrap"] += 1
        end = time.monotonic() + seconds

        async def timed(connection, kind, path, body):
            """The answer, after as many tries as the server's Retry-After allows before the end."""
            first, payload = time.perf_counter(), json.dumps(body).encode()
            while True:
                started = time.perf_counter()
                try:
                    status, headers, text = await connection.post(path, payload)
                except (OSError, EOFError, IndexError, ValueError):    # dropped or garbled: an error
                    connection.close()
                    status, headers, text = 0, {}, b""
                if status == 503:
                    refused[kind] += 1
                    wait = float(headers.get("retry-after", "1"))
                    if time.monotonic() + wait < end:
                        await asyncio.sleep(wait)
                        continue
                    return None
                if status not in (200, 201):
                    errors[kind] += 1
                    return None
                latencies[kind].append(time.perf_counter() - started)
                timing = headers.get("server-timing", "")
                if timing.startswith("app;dur="):
                    latencies[f"{kind} in the app"].append(float(timing[8:]) / 1000)
                if kind == "fresh":
                    latencies["fresh, first try to answer"].append(time.perf_counter() - first)
                return json.loads(text)

        async def worker(k):
            n, connection, draws = 0, Connection(url), random.Random(k)
            if pause:       # the clients start at random offsets within one pause
                await asyncio.sleep(draws.uniform(0.0, drawing_seconds(WORDS[k % len(WORDS)])))
            try:
                while time.monotonic() < end:
                    n += 1
                    if pause:
                        await asyncio.sleep(drawing_seconds(WORDS[(k + n) % len(WORDS)]) * draws.uniform(0.5, 1.5))
                        if time.monotonic() >= end:
                            break
                    if k % 2 == 0:
                        await timed(connection, "stored", f"/api/recordings/{stored[n % 3]}/decompose",
                                    {"library": ["mjm7", "mjm51"][n % 2]})
                        continue
                    text = WORDS[(k + n) % len(WORDS)]
                    answer = await timed(connection, "record", f"/api/collections/{collection}/recordings",
                                         {"label": text, "strokes": jittered(text, 1000 * k + n)})
                    if answer is not None:
                        posted.append(answer["id"])
                        answer = await timed(connection, "fresh", f"/api/recordings/{posted[-1]}/decompose",
                                             {"library": "mjm51"})
                        if answer is not None:
                            latencies["compute"].append(answer["seconds"])
            finally:
                connection.close()

        await asyncio.gather(*(worker(k) for k in range(clients)))
    return latencies, errors, refused, posted, runs


def cpu_seconds(server: ServerProcess) -> dict:
    """CPU seconds so far of the server process and of its live children, by what they do.

    Children are told apart by niceness: runs (bootstraps, fits) are niced 10 or more
    below the server, in this version and in earlier ones; decomposition workers less.
    """
    tick, rows = os.sysconf("SC_CLK_TCK"), []
    for entry in Path("/proc").iterdir():
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue        # not a process, or one that just ended
        if entry.name.isdigit() and int(fields[2]) == server.process.pid:    # its process group
            rows.append((int(entry.name), int(fields[16]), (int(fields[11]) + int(fields[12])) / tick))
    base = next(ni for pid, ni, _ in rows if pid == server.process.pid)
    totals = {"server": 0.0, "decompositions": 0.0, "runs": 0.0}
    for pid, ni, seconds in rows:
        kind = "server" if pid == server.process.pid else "runs" if ni - base >= 10 else "decompositions"
        totals[kind] += seconds
    return totals


def baseline_source(rev: str, folder: Path, hidden=()) -> str:
    """A ``PYTHONPATH`` that serves git revision ``rev``'s ``mplearn`` (unpacked under
    ``folder``) without the modules ``hidden`` (packages that a later serve extra added),
    as it was installed then."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "src"], capture_output=True, check=True)
    with tarfile.open(fileobj=BytesIO(archive.stdout)) as tar:
        tar.extractall(folder / "baseline", filter="data")
    for name in hidden:
        (folder / "hide" / name).mkdir(parents=True, exist_ok=True)
        (folder / "hide" / name / "__init__.py").write_text(f"raise ImportError('{name} hidden for the baseline')\n")
    return os.pathsep.join([str(folder / "hide"), str(folder / "baseline" / "src")])


def measure(db: Path, args, pythonpath=None, extra=(), pad=False, pause=False) -> dict:
    """One repeat on a fresh server: the quiet latencies, the load, the checks after it."""
    with ServerProcess(db, *extra, pythonpath=pythonpath) as server:
        quiet, *_, quiet_posted, _ = asyncio.run(load(server.url, 5.0, 2, 0))
        before, client_before, wall = cpu_seconds(server), os.times(), time.monotonic()
        load_before = os.getloadavg()[0]
        latencies, errors, refused, posted, runs = asyncio.run(
            load(server.url, args.seconds, args.clients, args.bootstraps, pause))
        load_after = os.getloadavg()[0]
        after, client_after = cpu_seconds(server), os.times()
        cpu = {kind: after[kind] - before[kind] for kind in after}
        cpu["load generator"] = (client_after.user + client_after.system
                                 - client_before.user - client_before.system)
        cpu["wall"] = time.monotonic() - wall
        posted += quiet_posted
        states = run_states(server.url, runs, 5.0)
        health = httpx.get(server.url + "/api/health").json()
        inputs = pad_input(server.url) if pad else None
    latencies.update({f"{kind} (1 client)": quiet[kind] for kind in ("stored", "fresh", "compute")})
    return {"latencies": latencies, "errors": errors, "refused": refused, "posted": len(posted),
            "stored": health["n_recordings"], "corrupted": len(health["corrupted"]),
            "states": states, "cpu": cpu, "pad": inputs, "load": (load_before + load_after) / 2}


def run_states(url, runs, wait: float) -> dict:
    client = httpx.Client(base_url=url, timeout=30)
    deadline = time.monotonic() + wait
    while True:
        states = [client.get(f"/api/runs/{run}").json()["state"] for run in runs]
        if time.monotonic() > deadline or not {"queued", "running"} & set(states):
            return {state: states.count(state) for state in set(states)}
        time.sleep(1.0)


def kill_during_bootstrap(db: Path) -> dict:
    """Post recordings, start a bootstrap, kill -9 during it; count what survived."""
    server = ServerProcess(db)
    client = httpx.Client(base_url=server.url, timeout=30)
    collection = client.post("/api/collections", json={"name": "kill"}).json()["id"]
    acknowledged = {}
    for k, text in enumerate(WORDS):
        strokes = jittered(text, k)
        acknowledged[client.post(f"/api/collections/{collection}/recordings",
                                 json={"strokes": strokes}).json()["id"]] = strokes
    run = client.post(f"/api/collections/{collection}/runs", json={"kind": "bootstrap", "iterations": 200}).json()
    while not client.get(f"/api/runs/{run['id']}").json()["progress"]:
        time.sleep(0.2)
    server.kill()
    with ServerProcess(db) as restarted:
        after = httpx.get(restarted.url + f"/api/runs/{run['id']}").json()
        health = httpx.get(restarted.url + "/api/health").json()
    store = Store(db, owner="check")
    lost = 0
    for id, strokes in acknowledged.items():
        try:
            lost += store.recording(id)["strokes"] != strokes
        except KeyError:
            lost += 1
    return {"lost": lost, "corrupted": len(health["corrupted"]), "n_recordings": health["n_recordings"],
            "run_state": after["state"], "iterations_kept": len(after["progress"])}


_PEN = """([rate, seconds]) => new Promise((done) => {
  // pen samples dispatched in the page at a steady rate, as a 120 Hz tablet delivers them
  const pad = document.getElementById("pad"), box = pad.getBoundingClientRect();
  const n = Math.round(rate * seconds), start = performance.now(), late = [];
  const event = (type, k) => new PointerEvent(type, { pointerId: 7, pointerType: "pen", pressure: 0.5,
    clientX: box.left + 450 + 350 * Math.sin(k / n * 2 * Math.PI), clientY: box.top + 210 + 150 * Math.sin(k / n * 6 * Math.PI),
    bubbles: true });
  pad.dispatchEvent(event("pointerdown", 0));
  let k = 1;
  const tick = () => {
    const due = start + (1000 * k) / rate, now = performance.now();
    if (now >= due) { late.push(now - due); pad.dispatchEvent(event("pointermove", k)); k++; }
    if (k < n) setTimeout(tick, Math.max(0, start + (1000 * k) / rate - performance.now() - 1));
    else { pad.dispatchEvent(event("pointerup", n)); done({ sent: n, seconds: (performance.now() - start) / 1000,
           late: late.sort((a, b) => a - b)[Math.floor(0.95 * late.length)], stats: padState.stats,
           recorded: padState.strokes[0].t.length }); }
  };
  tick();
})"""


def pad_input(url: str, rates=(120.0,), seconds: float = 3.0) -> list | None:
    """Pen samples at each rate in ``rates``: how many the pad recorded, how long its handler took."""
    if not Path("/usr/bin/chromium").is_file():
        return None
    from playwright.sync_api import sync_playwright
    out = []
    with sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox"])
        for rate in rates:
            page = browser.new_page()
            page.goto(url)
            page.wait_for_selector("#status:has-text('ready')")
            result = page.evaluate(_PEN, [rate, seconds])
            stats = result["stats"]
            out.append({"rate": rate, "sent": result["sent"], "sent_hz": (result["sent"] - 1) / result["seconds"],
                        "recorded": result["recorded"], "late_p95_ms": result["late"],
                        "mean_handler_ms": stats["handlerMs"] / max(stats["events"], 1),
                        "max_handler_ms": stats["maxHandlerMs"]})
            page.close()
        browser.close()
    return out


PARTS = ("read and join", "decompose", "answer")


def worker_costs(library_file: str, repeats: int = 7) -> dict:
    """CPU milliseconds of one fresh decomposition in a worker (one BLAS thread), by part.

    For each library (mjm7, mjm51, a learned one read from ``library_file``) and each of
    :data:`WORDS` as the pad records it, the least of ``repeats`` runs of what
    :func:`mplearn.serve._work.decompose_recording` does: join the strokes into a
    trajectory, decompose, make the answer's JSON text; the mean over the words.
    """
    from mplearn._threads import single_thread
    from mplearn.decompose import Decomposer, PrimitiveLibrary, builtin_library
    from mplearn.serve._ink import recording_trajectory, to_pixels
    from mplearn.serve._store import canonical_json
    single_thread()
    libraries = {"mjm7": builtin_library("mjm7"), "mjm51": builtin_library("mjm51"),
                 "learned": PrimitiveLibrary.load(library_file)}
    out = {}
    for name, library in libraries.items():
        totals = dict.fromkeys(PARTS, 0.0)
        for text in WORDS:
            best = dict.fromkeys(PARTS, np.inf)
            for _ in range(repeats):
                ticks = [time.thread_time()]
                trajectory = recording_trajectory(list(_strokes(text)))
                ticks.append(time.thread_time())
                result = Decomposer(library).fit(trajectory).result_
                ticks.append(time.thread_time())
                canonical_json({**result.to_dict(), "points": to_pixels(result.segmentation_points),
                                "reproduction": to_pixels(result.reproduce(30))})
                ticks.append(time.thread_time())
                for part, a, b in zip(PARTS, ticks, ticks[1:]):
                    best[part] = min(best[part], b - a)
            for part in PARTS:
                totals[part] += 1000.0 * best[part] / len(WORDS)
        out[name] = totals
    return out


def learned_library(path: Path) -> str:
    """A library bootstrapped from two recorded words (8 iterations, seed 0), saved to ``path``."""
    from mplearn.bootstrap import Bootstrapper
    from mplearn.serve._ink import recording_trajectory
    model = Bootstrapper(8, random_state=0).fit([recording_trajectory(list(_strokes(w))) for w in ("Hello", "ab")])
    model.result_.library.save(path)
    return str(path)


def measure_worker_costs(variants: dict, folder: Path, rounds: int) -> dict:
    """:func:`worker_costs` of each server's ``mplearn``, in alternating order, ``rounds`` times."""
    library = learned_library(folder / "learned.npz")
    costs: dict = {}
    for round in range(rounds):
        order = list(variants.items())
        for name, (pythonpath, _) in order if round % 2 == 0 else order[::-1]:
            env = {**os.environ, **({"PYTHONPATH": pythonpath} if pythonpath else {})}
            answer = subprocess.run([sys.executable, __file__, "--worker-costs", library], env=env,
                                    capture_output=True, text=True, check=True)
            costs.setdefault(name, []).append(json.loads(answer.stdout))
    return costs


def worker_cost_lines(costs: dict) -> list[str]:
    lines = ["", "One fresh decomposition in a worker, without load (CPU milliseconds, one BLAS thread: the least "
             "of 7 runs, mean over the 5 words, then mean ± std over the rounds; each version in its own "
             "process, in alternating order; the learned library: 8 bootstrap iterations on two recorded "
             "words):", "",
             "| server | library | " + " | ".join(PARTS) + " | total |", "| --- | --- |" + " --- |" * (len(PARTS) + 1)]
    for name, per in costs.items():
        for library in per[0]:
            cells = [stat([c[library][part] for c in per], 2) for part in PARTS]
            total = stat([sum(c[library].values()) for c in per], 2)
            lines.append(f"| {name} | {library} | {' | '.join(cells)} | {total} |")
    return lines


def where_the_time_went(rows: dict, costs: dict, clients: int, seconds: float) -> list[str]:
    """What the measurements above say about where a fresh decomposition's time goes."""
    current = rows[("this version", "saturation")]
    rate = np.mean([len(r["latencies"]["fresh"]) / seconds for r in current])
    cycle = np.mean([np.mean(r["latencies"]["fresh"]) + np.mean(r["latencies"]["record"]) for r in current])
    share = np.mean([c["mjm51"]["decompose"] / sum(c["mjm51"].values()) for c in costs["this version"]])
    return [
        "Where the time goes. In a worker, the decomposition itself is "
        f"{100 * share:.0f} % of a fresh decomposition's CPU time (mjm51, the table above; reading the "
        "recording, joining its strokes and writing the answer are the rest); the server process's own "
        "CPU is small beside the workers' (the CPU table). So the decomposition was made faster at its "
        "root, at equal results (tests/test_decompose_fast.py: the same segmentation points, iterations "
        "and history as the plain formulation, PMSE to 1e-12): the matcher of Fig. 7.4 computes the "
        "offsets across each primitive once per match instead of twice, every per-segment value in one "
        "array pass instead of one call per segment, both coordinates in one complex interpolation, "
        "the primitives' terms of the PMSE product once per decomposition; perception reuses the "
        "vectorised step lengths; a library's stacked paths and reach envelope are computed once and "
        "shared by the copy each decomposition makes (the workers decompose the same libraries for "
        "every request). What remains is spread over many small array operations of 5 candidate "
        "segments times the library's primitives.",
        "",
        f"Under saturation, {clients // 2} fresh clients that ask again at once see Little's law: a "
        f"cycle (record, then decompose) of {clients // 2} / {rate:.1f} per second = "
        f"{clients / 2 / rate:.2f} s, measured {cycle:.2f} s: the latency there is the queue's length "
        "divided by the throughput, whatever the server does, and the throughput is the number to "
        "compare. People drawing offer a fraction of that throughput, and their latency is the "
        "server's. Admission control bounds the queue under overload: a decomposition predicted to be "
        "answered later than `--answer-within` seconds (default 2) is refused with 503 and "
        "`Retry-After` (an earlier run refused from 0.4 s: the answered ones were faster, but a client "
        "that waits and asks again, as the pad does, waited longer from its first try than in the "
        "queue). Earlier changes found with py-spy under this load: a bare keep-alive HTTP client in "
        "the load generator (httpx used 3.8 times the server's CPU), one writer thread for the store "
        "with reads on threads of their own, workers that read the recording themselves and hand back "
        "JSON text, httptools and uvloop; bootstraps and fits run 15 below the server's priority, "
        "decomposition workers at its own.",
    ]




def stat(values, digits: int = 3) -> str:
    values = np.asarray(values, dtype=float)
    return f"{values.mean():.{digits}f} ± {values.std():.{digits}f}"


# (latencies, row label, target, the kind whose errors and refusals the row counts)
ROWS = (("stored (1 client)", "decompose, stored, no load", "", None),
        ("fresh (1 client)", "decompose, fresh, no load", "", None),
        ("stored", "decompose, stored, under load", "p95 < 0.5 s", "stored"),
        ("fresh", "decompose, fresh, under load", "p95 < 0.5 s", "fresh"),
        ("fresh, first try to answer", "decompose, fresh, under load, from the first try "
         "(waits after 503 included)", "", None),
        ("record", "record a word, under load", "", "record"),
        ("stored in the app", "of which in the app (stored), under load", "", None),
        ("fresh in the app", "of which in the app (fresh), under load", "", None),
        ("record in the app", "of which in the app (record), under load", "", None),
        ("compute (1 client)", "of which the decomposition itself (worker), no load", "", None),
        ("compute", "of which the decomposition itself (worker), under load", "", None))


def latency_rows(name: str, phase: str, rows: list[dict], target: bool) -> list[str]:
    lines = []
    for kind, label, goal, counted in ROWS:
        per = [r["latencies"][kind] for r in rows]
        if not any(per):
            continue        # what this server does not report (an earlier one: no Server-Timing)
        quantile = lambda q: stat([np.quantile(v, q) if v else np.nan for v in per])
        refused = stat([r["refused"][counted] for r in rows], 1) if counted else ""
        errors = sum(r["errors"][counted] for r in rows) if counted else ""
        lines.append(f"| {name} | {phase} | {label} | {stat([len(v) for v in per], 1)} | {quantile(0.5)} | "
                     f"{quantile(0.95)} | {quantile(0.99)} | {refused} | {errors} | {goal if target else ''} |")
    return lines


def ratio_lines(rows: dict, seconds: float) -> list[str]:
    """This version against the baseline, load by load, from the same run."""
    names = {name for name, _ in rows}
    before = next(name for name in names if name.startswith("before"))
    lines = ["", f"This version against {before}, measured in the same run (ratio of the means):", "",
             "| load | fresh: p50 | fresh: p95 | fresh: p99 | fresh decompositions answered per second "
             "| the decomposition itself (worker), p50 |", "| --- | --- | --- | --- | --- | --- |"]
    for phase, label in LOADS.items():
        new, old = rows.get(("this version", phase)), rows.get((before, phase))
        if not new or not old:
            continue
        mean = lambda per, kind, q: np.mean([np.quantile(r["latencies"][kind], q) for r in per])
        rate = lambda per: np.mean([len(r["latencies"]["fresh"]) / seconds for r in per])
        cells = [f"{mean(new, 'fresh', q) / mean(old, 'fresh', q):.2f}" for q in (0.5, 0.95, 0.99)]
        lines.append(f"| {label} | {' | '.join(cells)} | {rate(new) / rate(old):.2f} | "
                     f"{mean(new, 'compute', 0.5) / mean(old, 'compute', 0.5):.2f} |")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--bootstraps", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline", help="git revision whose server is measured beside this one")
    parser.add_argument("--also-within", type=float, default=0.0,
                        help="also measure this version with --answer-within this (0: not)")
    parser.add_argument("--hide", default="",
                        help="modules the baseline runs without, comma-separated (what the serve extra "
                             "added since; httptools,uvloop before b0a859a)")
    parser.add_argument("--worker-costs", metavar="LIBRARY", help=argparse.SUPPRESS)   # one version's part
    args = parser.parse_args()
    if args.worker_costs:
        print(json.dumps(worker_costs(args.worker_costs)))
        return
    variants = {"this version": (None, ())}
    if args.also_within:
        variants[f"this version, --answer-within {args.also_within:g}"] = (
            None, ("--answer-within", str(args.also_within)))
    rows, kills = {}, []
    hidden = [name for name in args.hide.split(",") if name]
    with tempfile.TemporaryDirectory() as folder:
        if args.baseline:
            revision = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", args.baseline],
                                      capture_output=True, text=True, check=True).stdout.strip()
            variants = {f"before ({revision})": (baseline_source(args.baseline, Path(folder), hidden), ()),
                        **variants}
        costs = measure_worker_costs(variants, Path(folder), args.repeats)
        for repeat in range(args.repeats):
            order = [(name, server, phase) for name, server in variants.items() for phase in LOADS]
            for k, (name, (pythonpath, extra), phase) in enumerate(order if repeat % 2 == 0 else order[::-1]):
                db = Path(folder) / f"load{repeat}-{k}.sqlite"
                rows.setdefault((name, phase), []).append(
                    measure(db, args, pythonpath, extra, pad=repeat == 0 and name == "this version"
                            and phase == "drawing", pause=phase == "drawing"))
            kills.append(kill_during_bootstrap(Path(folder) / f"kill{repeat}.sqlite"))

    every = [r for per in rows.values() for r in per]
    offered = stat([len(r["latencies"]["fresh"]) / args.seconds for r in rows[("this version", "drawing")]], 1)
    lines = ["# `mplearn serve` under loopback load",
             "",
             f"Per repeat and load: a fresh server; {args.clients} concurrent clients for {args.seconds:g} s "
             f"(half decompose *stored* recordings again, half record a *fresh* word and decompose it "
             f"with mjm51), while {args.bootstraps} bootstraps (30 iterations) are queued. Two loads: "
             f"*people drawing*, the offered load: before each cycle a client pauses as long as a person "
             f"takes to draw the word it sends next (the recording's own duration, 1.6 to 4.8 s, times a "
             f"seeded random factor in [0.5, 1.5]), the latencies someone at the pad sees while "
             f"{args.clients - 1} others draw (they offered {offered} fresh decompositions per second: "
             f"the CPU table); *saturation*: no pause (a closed loop), which measures the "
             f"throughput, with latencies that are the queue's (clients / throughput), not the server's. "
             f"Before each load, 2 clients (one of each kind) for 5 s give the latencies without load. "
             f"A client told \"busy\" (503) waits the Retry-After seconds and asks again, as the pad does. "
             f"Mean ± std over {args.repeats} repeats; latencies in seconds; the load generator runs "
             f"on the same cores as the server. "
             + ("Every server and load in each repeat, in alternating order"
                + (f"; the earlier version without {', '.join(f'`{name}`' for name in hidden)}"
                   f" (as its serve extra installed it)" if hidden else "") + ". " if args.baseline else "")
             + f"Machine load average (1 min, mean of the start and end of each load): "
             f"{stat([r['load'] for r in every], 1)} (from {min(r['load'] for r in every):.1f} to "
             f"{max(r['load'] for r in every):.1f}) on {os.cpu_count()} cores; above the core count "
             "the numbers are noisy, compare the servers within this run. Rerun with "
             "`python benchmarks/serve_load.py --baseline REV`, at the priority of the machine's other work: "
             "under `nice` the server gets a fraction of a core and measures the neighbours, not itself.",
             "",
             "| server | load | request | n per repeat | p50 | p95 | p99 | refused (503) per repeat | errors "
             "| target |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for (name, phase), per in rows.items():
        lines += latency_rows(name, LOADS[phase], per, target=phase == "drawing")
    lines += ["",
              f"CPU seconds per repeat during the {args.seconds:g} s load (wall seconds include the "
              "load's setup), and decompositions answered:",
              "",
              "| server | load | wall | server process | decomposition workers | runs (bootstraps) "
              "| load generator | fresh decompositions answered per second |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for (name, phase), per in rows.items():
        cpu = lambda kind: stat([r["cpu"][kind] for r in per], 1)
        rate = stat([len(r["latencies"]["fresh"]) / args.seconds for r in per], 2)
        lines.append(f"| {name} | {LOADS[phase]} | {cpu('wall')} | {cpu('server')} | {cpu('decompositions')} "
                     f"| {cpu('runs')} | {cpu('load generator')} | {rate} |")
    lines += ratio_lines(rows, args.seconds) if args.baseline else []
    lines += worker_cost_lines(costs)
    current = [r for (name, _), per in rows.items() if name == "this version" for r in per]
    lines += ["",
              "| check (this version, both loads) | value | target |", "| --- | --- | --- |",
              f"| recordings acknowledged / stored after the load | "
              f"{sum(r['posted'] for r in current)} / {sum(r['stored'] for r in current)} | equal |",
              f"| corrupted recordings after the load | {sum(r['corrupted'] for r in current)} | 0 |",
              f"| bootstraps refused (queue full) | {sum(r['errors']['bootstrap'] for r in current)} | 0 |",
              f"| bootstrap states 5 s after the load | {', '.join(str(r['states']) for r in current)} | |",
              f"| kill -9 during a bootstrap: recordings lost | {sum(k['lost'] for k in kills)} of "
              f"{sum(k['n_recordings'] for k in kills)} | 0 |",
              f"| kill -9 during a bootstrap: recordings corrupted | {sum(k['corrupted'] for k in kills)} | 0 |",
              f"| kill -9: the run after restart | {', '.join(k['run_state'] for k in kills)} "
              f"(iterations kept: {', '.join(str(k['iterations_kept']) for k in kills)}) | interrupted |"]
    for pad in next((r["pad"] for r in current if r["pad"]), None) or []:
        lines += [f"| pad at {pad['sent_hz']:.0f} Hz pen input (headless Chromium, 3 s, during the load's "
                  f"server) | {pad['recorded']} of {pad['sent']} samples recorded; handler "
                  f"{pad['mean_handler_ms']:.3f} ms mean, {pad['max_handler_ms']:.2f} ms max; events late by "
                  f"{pad['late_p95_ms']:.1f} ms (p95) | all samples, handler < {1000 / pad['rate']:.1f} ms |"]
    lines += ["", *where_the_time_went(rows, costs, args.clients, args.seconds), "",
              "The thesis has no web interface; these targets are the issue's, not the text's."]
    write("serve_load", lines)


if __name__ == "__main__":
    main()
