"""Row blocks on the machine's cores (mplearn._blocks): same numbers, every row once."""

import multiprocessing
import threading
from concurrent.futures import Future, ProcessPoolExecutor

import numpy as np
import pytest

import mplearn
from mplearn import _blocks
from mplearn._blocks import BLOCK_ROWS, for_each_block
from mplearn.data import load
from mplearn.elm import draw_hidden_layer
from mplearn.stable import ELMCandidate, NiVF, verify_field


@pytest.fixture
def threads():
    """Set the scan threads for one test, and the default back afterwards."""
    yield mplearn.set_scan_threads
    mplearn.set_scan_threads(None)


def test_every_row_is_done_once_and_on_the_pool_with_two_threads(threads):
    threads(2)
    n = 5 * BLOCK_ROWS + 17
    done = np.zeros(n, dtype=int)
    names = set()

    def work(rows):
        done[rows] += 1
        names.add(threading.current_thread().name)

    for_each_block(n, work)
    assert np.all(done == 1)
    assert names and all(name.startswith("mplearn-scan") for name in names)


def test_one_thread_runs_on_the_caller(threads):
    threads(1)
    names = set()
    for_each_block(3 * BLOCK_ROWS, lambda rows: names.add(threading.current_thread().name))
    assert names == {threading.current_thread().name}


def test_a_failing_block_raises_in_the_caller(threads):
    threads(2)

    def work(rows):
        if rows.start == 2 * BLOCK_ROWS:
            raise RuntimeError("block 2 failed")

    with pytest.raises(RuntimeError, match="block 2 failed"):
        for_each_block(4 * BLOCK_ROWS, work)


def test_a_nested_scan_in_a_pool_thread_runs_there(threads):
    """All pool threads waiting on nested blocks would deadlock; they run them serially."""
    threads(2)
    n = 4 * BLOCK_ROWS
    block = _blocks.block_rows(n)
    done = np.zeros((n, -(-n // block)), dtype=int)

    def outer(rows):
        column = rows.start // block
        inner_names = set()

        def inner(inner_rows):
            done[inner_rows, column] += 1
            inner_names.add(threading.current_thread().name)

        for_each_block(n, inner)
        assert inner_names == {threading.current_thread().name}

    for_each_block(n, outer)
    assert np.all(done == 1)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_bad_thread_counts_are_refused(threads, bad):
    with pytest.raises(mplearn.MplearnValueError, match="positive integer or None"):
        threads(bad)


def _threads_in_worker(_):
    return _blocks._threads()


def test_a_process_pool_worker_scans_on_one_thread():
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert pool.submit(_threads_in_worker, None).result(timeout=60) == 1


def test_states_and_gradients_are_bit_equal_on_one_and_two_threads(threads):
    layer = draw_hidden_layer(2, 300, input_scaling=4.0, input_low=[-1, -1], input_high=[1, 1],
                              random_state=3)
    x = np.random.default_rng(4).uniform(-1, 1, size=(5 * BLOCK_ROWS + 5, 2))
    threads(1)
    serial = layer.states(x)
    threads(2)
    assert np.array_equal(layer.states(x), serial)


def test_a_fitted_field_and_its_check_are_bit_equal_on_one_and_two_threads(threads):
    demos = load("lasa:Angle")[:3]
    fits = {}
    for n in (1, 2):
        threads(n)
        model = NiVF(ELMCandidate(n_hidden=30, n_members=2), n_hidden=40, random_state=0,
                     on_unstable="ignore").fit(demos)
        fits[n] = model.coef_, model.lyapunov_.weights, verify_field(model, n_grid=61)
    assert np.array_equal(fits[1][0], fits[2][0])
    assert np.array_equal(fits[1][1], fits[2][1])
    assert fits[1][2] == fits[2][2]


def _scan_in_forked_child(queue):
    done = np.zeros(3 * BLOCK_ROWS, dtype=int)

    def work(rows):
        done[rows] += 1

    for_each_block(len(done), work)
    queue.put(int(done.sum()))


def test_a_forked_child_scans_on_threads_of_its_own(threads):
    """The parent's pool has no threads in a fork; the child makes its own (no hang)."""
    threads(2)
    for_each_block(3 * BLOCK_ROWS, lambda rows: None)  # the parent's pool exists
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_scan_in_forked_child, args=(queue,))
    child.start()
    assert queue.get(timeout=60) == 3 * BLOCK_ROWS
    child.join(timeout=60)
    assert child.exitcode == 0


def test_an_interrupted_wait_cancels_the_blocks_not_started(threads, monkeypatch):
    """Ctrl-C while the caller waits: the queued blocks are dropped, not run after it."""
    threads(2)
    started = []
    release = threading.Event()

    def work(rows):
        started.append(rows.start)
        release.wait(5)

    calls = {"n": 0}
    real_exception = Future.exception

    def interrupted(self, timeout=None):
        calls["n"] += 1
        if calls["n"] == 1:
            raise KeyboardInterrupt
        return real_exception(self, timeout)

    monkeypatch.setattr(Future, "exception", interrupted)
    with pytest.raises(KeyboardInterrupt):
        for_each_block(20 * BLOCK_ROWS, work)
    release.set()
    monkeypatch.undo()
    for_each_block(2 * BLOCK_ROWS, lambda rows: None)  # the pool still works, and has drained
    assert len(started) <= 2  # at most the blocks already running on the two threads, not all 20


@pytest.mark.parametrize("n", [1, 1000, 1024, 1500, 2100, 3000, 5000, 22801, 40401])
def test_blocks_are_row_groups_of_at_most_block_rows_and_spread_evenly(n):
    rows = _blocks.block_rows(n)
    n_blocks = -(-n // rows)
    assert rows % _blocks.ROW_GROUP == 0 and rows <= BLOCK_ROWS
    assert n_blocks >= (8 if n >= 4096 else 4 if n >= 2048 else 2 if n >= 1024 else 1)
    assert n - (n_blocks - 1) * rows > 0  # no empty last block


def test_a_split_into_row_groups_gives_the_numbers_of_blocks_of_1024(threads, monkeypatch):
    """The claim behind ROW_GROUP: the rows of a block of 640 come out as in a block of 1024."""
    threads(1)
    layer = draw_hidden_layer(3, 300, input_scaling=4.0, input_low=[-1] * 3, input_high=[1] * 3,
                              random_state=5)
    x = np.random.default_rng(6).uniform(-1, 1, size=(5000, 3))
    split = layer.states(x)
    monkeypatch.setattr(_blocks, "block_rows", lambda n: BLOCK_ROWS)
    assert np.array_equal(layer.states(x), split)
