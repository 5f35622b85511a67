"""Run the benchmark: train, simulate, measure; a tidy long Parquet table that resumes.

Work is split into units ``(model, shape)``: a unit trains its model once, then
simulates and measures every requested scenario as one batch of draws each. Each
finished (model, shape, scenario) is written at once (atomically) to
``OUT/parts/<model>/<shape>/<scenario>.parquet``; a run that is interrupted and started
again skips the parts that exist, so no finished row is computed twice. At the end all
parts are gathered into ``OUT/results.parquet``, one row per model, shape, scenario,
draw and measure:

``model, shape, scenario, draw, demo, measure, value, status, error, plan_hash, plan_version``

The first three draws' paths of each part are kept for the report's pictures in
``OUT/examples/parts/...`` (written before the part itself).

``status`` is ``"ok"`` or ``"failed"`` (the participant raised, returned a non-finite
command, or could not be trained; ``error`` says which); failed draws have NaN values.
Units run in local processes by default, or on a Dask cluster (``scheduler``: the
address of a ``dask.distributed`` scheduler, or a ``Client``). Model seeds derive from
``(seed, model, shape)``, so every executor produces the same numbers (except the
measured processing time). Dask ships tasks and results as pickles, which run code when
loaded: use only a cluster whose machines and network you trust.

Reliability: one run at a time writes into a folder (a lock file ``OUT/.lock``; a second
run fails at once and names the first one's process id); local worker processes ignore
SIGINT (the parent handles it, kills them and leaves the finished parts) and die with
their parent even when it is killed with SIGKILL (``PR_SET_PDEATHSIG`` on Linux and a
watchdog thread that sees the parent's process id change); a damaged or empty part file
(from a crash of another program or a full disk) is recomputed; temporary files left by a
killed run are removed by the next one.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import threading
import time
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn._atomic import atomic_write, remove_stale_temporaries
from mplearn._errors import MplearnValueError
from mplearn._processes import DEFERRED_SIGNALS, kill_workers, new_pool
from mplearn._threads import single_thread
from mplearn._typing import PathLike
from mplearn.benchmark._measures import MEASURES, ShapeReference, measure_rollouts
from mplearn.benchmark._participants import resolve
from mplearn.benchmark._scenarios import SCENARIOS, make_plan
from mplearn.benchmark._simulation import simulate

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["run_benchmark", "load_results", "load_examples", "RESULT_COLUMNS", "run_unit"]

RESULT_COLUMNS = ["model", "shape", "scenario", "draw", "demo", "measure", "value", "status",
                  "error", "plan_hash", "plan_version"]
MANIFEST_FORMAT, MANIFEST_VERSION = "mplearn-bench", 1
#: Maximum execution time of a draw, as a multiple of the shape's longest demonstration.
MAX_DURATION_FACTOR = 2.5
#: Seconds to wait for a Dask scheduler before giving up.
CONNECT_TIMEOUT = 5.0


def _slug(name: str) -> str:
    clean = re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
    return clean if clean == name else f"{clean}-{zlib.crc32(name.encode()):08x}"


def _part_path(out: Path, model: str, shape: str, scenario: str) -> Path:
    return out / "parts" / _slug(model) / shape / f"{scenario}.parquet"


def _model_seed(seed: int, model: str, shape: str) -> int:
    return zlib.crc32(f"{seed}:{model}:{shape}".encode()) & 0x7FFFFFFF


def _frame(model, shape, scenario, selection, per_draw, failed, errors, plan_hash, plan_version):
    import pandas as pd
    names = list(MEASURES)
    n = len(selection["demo"])
    values = np.array([[row[m] for m in names] for row in per_draw], dtype=float).reshape(n, len(names))
    return pd.DataFrame({
        "model": model, "shape": shape, "scenario": scenario,
        "draw": np.repeat(np.arange(n), len(names)),
        "demo": np.repeat(np.asarray(selection["demo"], dtype=int), len(names)),
        "measure": np.tile(names, n),
        "value": values.ravel(),
        "status": np.repeat(np.where(failed, "failed", "ok"), len(names)),
        "error": np.repeat(np.asarray(errors, dtype=object), len(names)),
        "plan_hash": plan_hash, "plan_version": int(plan_version),
    })[RESULT_COLUMNS]


def _example_paths(model, shape, scenario, rollouts, n_draws: int = 3, n_points: int = 150):
    """The first draws' positions (at most ``n_points`` each) for the report's pictures."""
    import pandas as pd
    rows = []
    if rollouts is not None:
        for i in range(min(n_draws, rollouts.n_draws)):
            if rollouts.failed[i]:
                continue
            x = rollouts.positions(i)
            pick = np.unique(np.linspace(0, len(x) - 1, min(n_points, len(x))).round().astype(int))
            rows.append(pd.DataFrame({"model": model, "shape": shape, "scenario": scenario, "draw": i,
                                      "x": x[pick, 0], "y": x[pick, 1] if x.shape[1] > 1 else 0.0}))
    if not rows:
        return pd.DataFrame({"model": [], "shape": [], "scenario": [], "draw": [], "x": [], "y": []})
    return pd.concat(rows, ignore_index=True)


def run_unit(model: str, shape: str, selections: dict, plan_hash: str, plan_version: int,
             seed: int = 0) -> list:
    """Train ``model`` on ``shape`` once and run the given scenarios.

    Parameters
    ----------
    selections : dict
        ``{scenario: plan.select(shape, scenario)}``.

    Returns
    -------
    list of (scenario, DataFrame, info dict)
    """
    from mplearn.data import load
    from mplearn.data._lasa import lasa_dt
    with single_thread():
        demos = load(f"lasa:{shape}")
        dt = lasa_dt(shape)
        reference = ShapeReference(demos)
        max_duration = MAX_DURATION_FACTOR * max(demo.duration for demo in demos)
        began = time.perf_counter()
        try:
            module = resolve(model)(demos, dt=dt, random_state=_model_seed(seed, model, shape))
            fit_error = ""
        except Exception as error:
            module, fit_error = None, f"fit: {type(error).__name__}: {' '.join(str(error).split())}"[:300]
        train_seconds = time.perf_counter() - began
        results = []
        for scenario, selection in selections.items():
            n = len(selection["demo"])
            began = time.perf_counter()
            rollouts = None
            if module is None:
                per_draw = [dict.fromkeys(MEASURES, np.nan)] * n
                failed, errors = np.ones(n, dtype=bool), [fit_error] * n
            else:
                starts = np.array([demos[i].start for i in selection["demo"]])
                goals = np.array([demos[i].goal for i in selection["demo"]])
                try:
                    rollouts = simulate(module, starts, goals, scenario=scenario, offset=selection["offset"],
                                        onset=selection["onset"], length=selection["length"], dt=dt,
                                        max_duration=max_duration)
                    per_draw = measure_rollouts(rollouts, reference, selection["demo"], scenario)
                    failed, errors = rollouts.failed, rollouts.errors
                except Exception as error:
                    per_draw = [dict.fromkeys(MEASURES, np.nan)] * n
                    message = f"{type(error).__name__}: {' '.join(str(error).split())}"[:300]
                    failed, errors = np.ones(n, dtype=bool), [message] * n
            frame = _frame(model, shape, scenario, selection, per_draw, failed, errors, plan_hash, plan_version)
            paths = _example_paths(model, shape, scenario, None if np.all(failed) else rollouts)
            results.append((scenario, frame, {"train_seconds": train_seconds,
                                              "seconds": time.perf_counter() - began,
                                              "failed": int(np.sum(failed)), "paths": paths}))
        return results



def _check_list(name, values, known=None):
    if isinstance(values, str):
        values = [v for v in values.split(",")]
    values = [str(v).strip() for v in values]
    if not values or any(not v for v in values):
        raise MplearnValueError(f"{name} must be a non-empty comma-separated list, got {values!r}")
    if known is not None:
        lookup = {k.lower(): k for k in known}
        unknown = [v for v in values if v.lower() not in lookup]
        if unknown:
            raise MplearnValueError(f"unknown {name} {', '.join(unknown)}; known: {', '.join(known)}")
        values = [lookup[v.lower()] for v in values]
    return list(dict.fromkeys(values))


def _manifest(out: Path, plan, settings: dict) -> dict:
    path = out / "manifest.json"
    document = {"format": MANIFEST_FORMAT, "version": MANIFEST_VERSION, "plan": plan.to_json(),
                "settings": settings, "models": [], "shapes": [], "scenarios": []}
    if path.exists():
        try:
            old = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as error:
            raise MplearnValueError(f"{path} is not a readable benchmark manifest: {error}") from error
        if old.get("format") != MANIFEST_FORMAT or old.get("version") != MANIFEST_VERSION:
            raise MplearnValueError(f"{path} is not an mplearn benchmark manifest of version {MANIFEST_VERSION}")
        if old.get("plan", {}).get("hash") != plan.hash or old.get("settings") != settings:
            raise MplearnValueError(f"{out} holds results of another plan or settings (hash "
                                    f"{old.get('plan', {}).get('hash')}, this run {plan.hash}); use another --out")
        document.update({k: old.get(k, []) for k in ("models", "shapes", "scenarios")})
    return document


def _write_parquet(frame, path: Path) -> None:
    with atomic_write(path, "wb") as stream:
        frame.to_parquet(stream, index=False)


def _readable(path: Path) -> bool:
    """Whether ``path`` is a complete Parquet file (its footer reads)."""
    import pyarrow
    import pyarrow.parquet as pq
    try:
        pq.read_metadata(path)
    except (OSError, pyarrow.ArrowException):
        return False
    return True


def _part_done(path: Path) -> bool:
    """A part that exists and reads; a damaged one (0 bytes, truncated) is removed to be recomputed."""
    if not path.exists():
        return False
    if _readable(path):
        return True
    path.unlink()
    return False


def _read_parquet(path: Path):
    import pandas as pd
    if not _readable(path):
        raise MplearnValueError(f"{path} is damaged (empty or truncated); rerun 'mplearn bench run' with the "
                                "same options to recompute it")
    return pd.read_parquet(path)


def load_results(out: PathLike) -> pd.DataFrame:
    """The results table of a run folder (``results.parquet``, or its parts if it was interrupted)."""
    import pandas as pd
    out = Path(out)
    if not out.is_dir():
        raise MplearnValueError(f"{out} is not a benchmark run folder")
    parts = sorted((out / "parts").glob("*/*/*.parquet"))
    if not parts:
        if (out / "results.parquet").exists():
            return _read_parquet(out / "results.parquet")
        raise MplearnValueError(f"{out} holds no benchmark results (run 'mplearn bench run --out {out}' first)")
    return pd.concat([_read_parquet(p) for p in parts], ignore_index=True)


def load_examples(out: PathLike) -> pd.DataFrame | None:
    """Example reproduced paths (first draws) of a run folder, or None when there are none."""
    import pandas as pd
    parts = [p for p in sorted((Path(out) / "examples" / "parts").glob("*/*/*.parquet")) if _readable(p)]
    return pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True) if parts else None


@contextlib.contextmanager
def folder_lock(out: Path):
    """Hold ``out/.lock`` (``flock``, freed by the kernel when the process dies) or fail at once."""
    import fcntl
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "a+") as stream:
        try:
            fcntl.flock(stream, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            stream.seek(0)
            holder = stream.read().strip() or "unknown"
            raise MplearnValueError(f"another 'mplearn bench run' (process {holder}) is writing into {out}; "
                                    "wait for it to finish or use another --out") from None
        stream.seek(0)
        stream.truncate()
        stream.write(str(os.getpid()))
        stream.flush()
        try:
            yield
        finally:
            stream.truncate(0)
            fcntl.flock(stream, fcntl.LOCK_UN)


@contextlib.contextmanager
def _signals_deferred():
    """Hold SIGINT/SIGTERM while workers are forked; they arrive right after.

    A KeyboardInterrupt raised inside ``os.fork``'s at-fork hooks is swallowed by
    Python ("Exception ignored"), so an interrupt in that moment would be lost.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, DEFERRED_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, DEFERRED_SIGNALS)


def _dask_client(scheduler):
    from distributed import Client
    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as error:
        raise MplearnValueError(f"cannot reach the Dask scheduler at {scheduler} within {CONNECT_TIMEOUT:g} s "
                                f"({' '.join(str(error).split())[:200]})") from None


def _executor(scheduler, n_jobs, n_units):
    """``submit(fn, *args) -> future``, an iterator over finished futures, ``close(interrupted)``."""
    if scheduler is not None:
        from distributed import Client, as_completed
        client = scheduler if isinstance(scheduler, Client) else _dask_client(scheduler)
        own = not isinstance(scheduler, Client)
        return ((lambda fn, *a: client.submit(fn, *a, pure=False)), as_completed,
                (lambda interrupted: client.close()) if own else None)
    n_jobs = n_jobs or min(os.cpu_count() or 1, max(n_units, 1))
    if n_jobs <= 1:  # in this process, one unit at a time, as the results are consumed
        class _Lazy:
            def __init__(self, fn, *args):
                self.fn, self.args = fn, args

            def result(self):
                return self.fn(*self.args)
        return _Lazy, iter, None
    from concurrent.futures import as_completed
    pool = new_pool(n_jobs)

    def close(interrupted: bool) -> None:
        if interrupted:  # do not wait for the running units: kill the workers now
            kill_workers(pool)
        else:
            pool.shutdown(wait=True, cancel_futures=True)
    return pool.submit, as_completed, close


def run_benchmark(out: PathLike, models: str | Sequence[str] | None = None, shapes: Sequence[str] | None = None,
                  scenarios: Sequence[str] | None = None, draws: int = 100, seed: int = 0,
                  scheduler: Any = None, n_jobs: int | None = None, on_part: Callable[..., object] | None = None) -> dict:
    """Run (or resume) the benchmark into the folder ``out``.

    Parameters
    ----------
    out : path
        Run folder: ``manifest.json``, ``parts/``, ``results.parquet``.
    models : list of str or comma-separated str, optional
        Participant names or ``package.module:factory`` paths; default all available.
    shapes : list of str, optional
        LASA shapes (default all 30).
    scenarios : list of str, optional
        Default all four.
    draws, seed : int
        The perturbation plan (:func:`~mplearn.benchmark.make_plan`).
    scheduler : str or distributed.Client, optional
        Run on a Dask cluster instead of local processes.
    n_jobs : int, optional
        Local worker processes (default: the number of CPUs; 1 runs in this process).
    on_part : callable, optional
        Called as ``on_part(model, shape, scenario, info)`` after each part is written.

    Returns
    -------
    dict
        ``out, results, plan_hash, n_rows, n_parts, n_skipped, n_failed, seconds`` and the
        selections.
    """
    from mplearn.benchmark._participants import available_participants
    from mplearn.data import LASA_SHAPES
    began = time.perf_counter()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise MplearnValueError(f"--out {out} is a file, expected a run folder")
    models = _check_list("models", models) if models is not None else list(available_participants())
    for model in models:
        resolve(model)  # clear error, listing the available ones, before any work
    shapes = _check_list("shapes", shapes if shapes is not None else list(LASA_SHAPES), LASA_SHAPES)
    scenarios = _check_list("scenarios", scenarios if scenarios is not None else list(SCENARIOS), SCENARIOS)
    plan = make_plan(draws=draws, seed=seed)
    with folder_lock(out):
        remove_stale_temporaries(out, recursive=True)
        return _run_locked(out, models, shapes, scenarios, plan, draws, seed, scheduler, n_jobs,
                           on_part, began)


def _run_locked(out, models, shapes, scenarios, plan, draws, seed, scheduler, n_jobs, on_part, began):
    settings = {"max_duration_factor": MAX_DURATION_FACTOR, "n_points": 200, "n_similarity": 50}
    manifest = _manifest(out, plan, settings)
    for key, values in (("models", models), ("shapes", shapes), ("scenarios", scenarios)):
        manifest[key] = list(dict.fromkeys([*manifest[key], *values]))
    with atomic_write(out / "manifest.json") as stream:
        json.dump(manifest, stream, indent=2)

    units, skipped = [], 0
    for model in models:
        for shape in shapes:
            todo = [s for s in scenarios if not _part_done(_part_path(out, model, shape, s))]
            skipped += len(scenarios) - len(todo)
            if todo:
                units.append((model, shape, {s: plan.select(shape, s) for s in todo}))
    submit, completed, close = _executor(scheduler, n_jobs, len(units))
    written, failed, train = 0, 0, {}
    interrupted = True
    try:
        with _signals_deferred():
            futures = [submit(run_unit, model, shape, sel, plan.hash, plan.version, seed)
                       for model, shape, sel in units]
        for future in completed(futures):
            for scenario, frame, info in future.result():
                model, shape = frame["model"].iloc[0], frame["shape"].iloc[0]
                _write_parquet(info.pop("paths"), _part_path(out / "examples", model, shape, scenario))
                _write_parquet(frame, _part_path(out, model, shape, scenario))
                written += 1
                failed += info["failed"]
                train.setdefault(model, {})[shape] = info["train_seconds"]
                if on_part is not None:
                    on_part(model, shape, scenario, info)
        interrupted = False
    finally:
        if close is not None:
            close(interrupted)
    table = load_results(out)
    _write_parquet(table, out / "results.parquet")
    selected = table[table["model"].isin(models) & table["shape"].isin(shapes) & table["scenario"].isin(scenarios)]
    draws_failed = selected[selected["status"] != "ok"].drop_duplicates(["model", "shape", "scenario", "draw"])
    return {"out": str(out), "results": str(out / "results.parquet"), "plan_hash": plan.hash,
            "plan_version": plan.version, "models": models, "shapes": shapes, "scenarios": scenarios,
            "draws": int(draws), "seed": int(seed), "n_rows": int(len(table)),
            "n_parts": written, "n_skipped": skipped, "n_failed": int(len(draws_failed)),
            "train_seconds": {m: float(np.mean(list(v.values()))) for m, v in train.items()},
            "seconds": time.perf_counter() - began}
