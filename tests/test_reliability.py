"""Reliability: the bad-input corpus, interrupts, orphans, locks, damaged parts, strict JSON."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from _bad_inputs import build_corpus, run_case

psutil = pytest.importorskip("psutil")
RUN = "import sys; from mplearn.cli import main; main(sys.argv[1:])"

TINY_BENCH = ["--models", "dmp", "--shapes", "Angle,Sshape", "--scenarios", "generalization,target",
              "--draws", "3"]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    return build_corpus(tmp_path_factory.mktemp("corpus"))


def test_the_bad_input_corpus_gives_no_traceback_no_bad_json_and_accepts_no_corrupt_model(corpus):
    problems = {case.name: run_case(case)["problem"] for case in corpus}
    problems = {name: problem for name, problem in problems.items() if problem}
    assert len(corpus) > 300
    assert problems == {}


# --------------------------------------------------------------- processes
def _mplearn(*argv, **kwargs):
    return subprocess.Popen([sys.executable, "-c", RUN, *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def _wait_for_workers(process, count=2, timeout=60.0):
    parent = psutil.Process(process.pid)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        children = parent.children(recursive=True)
        if len(children) >= count:
            return children
        assert process.poll() is None, process.communicate()
        time.sleep(0.05)
    raise AssertionError("the pool workers did not start")


def _gone(processes, timeout=10.0) -> list:
    deadline = time.monotonic() + timeout
    alive = list(processes)
    while alive and time.monotonic() < deadline:
        alive = [p for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
        time.sleep(0.05)
    return alive


def test_sigint_exits_130_with_one_line_kills_the_workers_and_the_run_resumes(tmp_path):
    out = tmp_path / "R"
    argv = ["bench", "run", "--out", str(out), *TINY_BENCH, "--jobs", "2"]
    process = _mplearn(*argv)
    workers = _wait_for_workers(process)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert err.strip().splitlines() == ["mplearn: interrupted; rerun the same command to resume"]
    assert _gone(workers) == []
    assert not list(out.rglob("*.tmp"))
    finished = subprocess.run([sys.executable, "-c", RUN, *argv, "--json"],
                              capture_output=True, text=True, timeout=300)
    assert finished.returncode == 0, finished.stderr
    from mplearn.benchmark._measures import MEASURES
    assert json.loads(finished.stdout)["n_rows"] == 1 * 2 * 2 * 3 * len(MEASURES)  # models shapes scenarios draws


def test_kill_9_of_bench_run_leaves_no_orphan_worker(tmp_path):
    process = _mplearn("bench", "run", "--out", str(tmp_path / "R"), *TINY_BENCH, "--jobs", "2")
    workers = _wait_for_workers(process)
    process.kill()
    process.communicate(timeout=30)
    assert _gone(workers) == []


# ------------------------------------------------------------- in process
def test_a_second_run_into_a_locked_folder_fails_at_once(cli, tmp_path):
    from mplearn.benchmark._runner import folder_lock
    out = tmp_path / "R"
    with folder_lock(out):
        status, stdout, err = cli("bench", "run", "--out", out, *TINY_BENCH, "--json")
    assert status == 2 and stdout == "" and "another 'mplearn bench run'" in err


def test_an_empty_part_file_is_named_by_report_and_recomputed_by_run(cli, tmp_path):
    out = tmp_path / "R"
    argv = ("bench", "run", "--out", out, "--models", "dmp", "--shapes", "Angle", "--scenarios", "generalization",
            "--draws", "2", "--jobs", "1", "--json")
    status, first, err = cli(*argv)
    assert status == 0, err
    part = next((out / "parts").rglob("generalization.parquet"))
    part.write_bytes(b"")
    (out / "results.parquet").unlink()
    status, _, err = cli("bench", "report", out)
    assert status == 2 and str(part) in err and "rerun" in err
    status, again, err = cli(*argv)
    assert status == 0, err
    assert json.loads(again)["n_parts"] == 1 and json.loads(again)["n_rows"] == json.loads(first)["n_rows"]


def test_an_unreachable_scheduler_fails_with_one_line(cli, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    import mplearn.benchmark._runner as runner
    monkeypatch.setattr(runner, "CONNECT_TIMEOUT", 0.5)
    status, out, err = cli("bench", "run", "--out", tmp_path / "R", "--models", "dmp", "--shapes", "Angle",
                           "--draws", "2", "--scheduler", "tcp://127.0.0.1:9", "--json")
    assert status == 2 and out == "" and "cannot reach the Dask scheduler" in err


def test_stale_temporaries_of_dead_processes_are_removed_and_live_ones_kept(tmp_path):
    from mplearn._atomic import atomic_write
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    stale = tmp_path / f".model.npz.{dead}.abc123.tmp"
    live = tmp_path / f".other.npz.{os.getpid()}.def456.tmp"
    stale.write_text("half")
    live.write_text("being written")
    with atomic_write(tmp_path / "model.npz") as stream:
        stream.write("done")
    assert not stale.exists() and live.exists()


def test_an_output_symlink_stays_a_link_and_its_target_is_replaced(tmp_path):
    from mplearn._atomic import atomic_write
    target = tmp_path / "runs" / "model.json"
    target.parent.mkdir()
    target.write_text("old")
    link = tmp_path / "latest.json"
    link.symlink_to(target)
    with atomic_write(link) as stream:
        stream.write("new")
    assert link.is_symlink() and target.read_text() == "new"


def test_an_interrupted_write_leaves_neither_a_file_nor_a_temporary(tmp_path):
    from mplearn._atomic import atomic_write
    with pytest.raises(KeyboardInterrupt):
        with atomic_write(tmp_path / "x.csv") as stream:
            stream.write("partial")
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_json_output_is_strict_with_non_finite_numbers_as_null(capsys):
    from mplearn.cli._common import emit
    emit({"e": float("inf"), "n": np.float64("nan"), "a": np.array([1.0, np.inf]), "i": np.int64(3),
          "nested": {"t": (float("-inf"),)}}, True, [])
    text = capsys.readouterr().out

    def refuse(constant):
        raise AssertionError(constant)
    assert json.loads(text, parse_constant=refuse) == {"e": None, "n": None, "a": [1.0, None], "i": 3,
                                                       "nested": {"t": [None]}}


def test_internal_errors_say_please_report_and_show_the_traceback_only_with_debug(cli, monkeypatch):
    import mplearn.cli._data as data
    monkeypatch.setattr(data, "_describe", lambda uri: 1 / 0)
    status, out, err = cli("data", "show", "lasa:Angle", "--json")
    assert status == 70 and out == "" and "Traceback" not in err
    assert err.startswith("mplearn: internal error, this is a bug, please report it: ZeroDivisionError")
    assert "rerun with --debug" in err and len(err.strip().splitlines()) == 1
    status, _, err = cli("data", "show", "lasa:Angle", "--debug")
    assert status == 70 and "Traceback" in err


@pytest.mark.parametrize("error, needle", [(MemoryError, "out of memory"), (RecursionError, "nested too deeply")])
def test_resource_errors_are_one_line_naming_the_input(cli, monkeypatch, error, needle):
    import mplearn.cli._data as data

    def exhaust(uri):
        raise error()
    monkeypatch.setattr(data, "_describe", exhaust)
    status, out, err = cli("data", "show", "file:huge.csv", "--json")
    assert status == 2 and out == "" and needle in err and "file:huge.csv" in err
    assert len(err.strip().splitlines()) == 1


def test_a_limit_names_its_variable_and_the_variable_lifts_it(cli, monkeypatch):
    status, _, err = cli("data", "show", "synthetic:stroke?n=2000000", "--json")
    assert status == 2 and "MPLEARN_LIMIT_STEPS=2000000" in err
    monkeypatch.setenv("MPLEARN_LIMIT_STEPS", "3000000")
    status, out, err = cli("data", "show", "synthetic:stroke?n=2000000", "--json")
    assert status == 0 and json.loads(out)["demos"][0]["n_steps"] == 2_000_000


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    from _hostile import build_hostile
    return build_hostile(tmp_path_factory.mktemp("hostile"))


def test_the_hostile_corpus_gives_no_bug_exit_no_traceback_and_no_unbounded_work(hostile):
    problems, slow = {}, {}
    for case in hostile:
        started = time.monotonic()
        problem = run_case(case)["problem"]
        if problem:
            problems[case.name] = problem
        if time.monotonic() - started > 20:
            slow[case.name] = round(time.monotonic() - started)
    assert len(hostile) > 150
    assert problems == {}
    assert slow == {}


@pytest.mark.parametrize("delay", [0.2, 0.4, 0.8])   # after the interpreter's own start (its site module)
def test_ctrl_c_during_start_up_gives_one_line_and_130_never_a_traceback(delay):
    process = subprocess.Popen([sys.executable, "-c", "from mplearn._entry import main; main()", "data", "show",
                                "lasa:Angle", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    if process.returncode == 0:       # the command was faster than the signal: a complete result
        json.loads(out)
        assert err == ""
    else:
        assert process.returncode == 130, err
        assert err.strip().splitlines() == ["mplearn: interrupted"]
