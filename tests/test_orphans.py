"""No process outlives its parent: ``kill -9`` of the PID of every command that starts processes.

``bench run`` is covered in ``test_reliability.py``. ``demo`` starts its processes through
:func:`mplearn.bootstrap.compare_words` (and one trial in-process), tested here directly.
The parent is killed by its process id only, never by its process group, so that a
worker survives unless it dies with its parent by itself (:mod:`mplearn._processes`).
"""

import signal
import subprocess
import sys
import time

import pytest

psutil = pytest.importorskip("psutil")
RUN = "import sys; from mplearn.cli import main; main(sys.argv[1:])"
COMPARE = """
from mplearn.bootstrap import Bootstrapper, compare_words
from mplearn.data import load
if __name__ == "__main__":
    words = {w: [load("words:" + w)[0]] for w in ("minimum", "kitchen", "Amarsi", "quiet")}
    compare_words(Bootstrapper(), ["mjm51"] * 40, words, n_jobs=2)
"""


def _start(*argv) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _children(pid: int, count: int, timeout: float = 90.0) -> list:
    """The descendants of ``pid`` once there are at least ``count`` of them."""
    parent = psutil.Process(pid)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        children = parent.children(recursive=True)
        if len(children) >= count:
            time.sleep(0.5)          # let the pool finish starting what it starts
            return parent.children(recursive=True)
        time.sleep(0.1)
    raise AssertionError(f"fewer than {count} child processes of {pid} after {timeout} s")


def _alive(processes, timeout: float = 10.0) -> list:
    deadline = time.monotonic() + timeout
    alive = list(processes)
    while alive and time.monotonic() < deadline:
        alive = [p for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
        time.sleep(0.1)
    return [f"{p.pid}: {' '.join(p.cmdline())[:120]}" for p in alive]


def test_kill_9_of_bootstrap_jobs_leaves_no_trial_worker(tmp_path):
    process = _start("-c", RUN, "bootstrap", "--data", "words:Hello", "--iterations", "200", "--trials", "2",
                     "--jobs", "2", "--out", str(tmp_path / "B"), "-q")
    workers = _children(process.pid, 2)
    process.kill()
    process.wait(timeout=10)
    assert _alive(workers) == []


def test_sigint_of_bootstrap_jobs_cancels_the_trials_at_once(tmp_path):
    process = _start("-c", RUN, "bootstrap", "--data", "words:Hello", "--iterations", "200", "--trials", "2",
                     "--jobs", "2", "--out", str(tmp_path / "B"), "-q")
    workers = _children(process.pid, 2)
    time.sleep(2.0)                  # the trials are running
    started = time.monotonic()
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert time.monotonic() - started < 10.0     # not after the trials (tens of seconds)
    assert err.strip().splitlines() == ["mplearn: interrupted"]
    assert _alive(workers) == []


def test_kill_9_of_a_process_running_compare_words_leaves_no_worker(tmp_path):
    process = _start("-c", COMPARE)
    workers = _children(process.pid, 2)
    process.kill()
    process.wait(timeout=10)
    assert _alive(workers) == []


def test_kill_9_of_the_server_pid_mid_bootstrap_leaves_no_worker(tmp_path):
    pytest.importorskip("fastapi")
    httpx = pytest.importorskip("httpx")
    from mplearn.serve._ink import word_strokes
    from mplearn.serve._process import ServerProcess
    server = ServerProcess(tmp_path / "pad.sqlite")
    try:
        collection = httpx.post(server.url + "/api/collections", json={"name": "orphans"}).json()["id"]
        httpx.post(f"{server.url}/api/collections/{collection}/recordings",
                   json={"label": "Hello", "strokes": word_strokes("Hello")}, timeout=30)
        httpx.post(f"{server.url}/api/collections/{collection}/runs", json={"kind": "bootstrap", "iterations": 200},
                   timeout=30)
        workers = _children(server.process.pid, 4)    # 2 decomposition workers, the run, the resource tracker
        server.kill_server_only()
        assert _alive(workers) == []
    finally:
        server.stop()
