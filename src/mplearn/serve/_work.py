"""The work behind the pad's buttons, run in worker processes.

Every CPU-bound piece of work runs in a worker process, never on the server's event
loop. Decompositions (Ch. 7) answer a request: a pool worker reads the recording
from the store, decomposes it and hands back the result's JSON text, which the
server's event loop only forwards (and stores). They run at the server's priority
(:data:`DECOMPOSE_NICE`): someone waits for each, and the server's own work is small
(niced by 2 on a shared machine they lost CPU to the neighbours and answered fewer;
``docs/results/serve_load.md``). Fits of an NiVF (Ch. 3) or a DMP (Ch. 5) and
bootstraps (Ch. 8) are *runs*: each in its own process at a much lower priority
(``os.nice``, :data:`RUN_NICE`), so that however many are working, the request
handlers and the decompositions get the cores first; a run reads its inputs from the
store, appends its progress there after every iteration (the library as it grows
included) and writes its result, so that nothing the browser sees lives only in
memory. A worker whose server died (its parent changed) or whose run was marked
interrupted stops.

Libraries travel as the bytes of the library's own file
(:meth:`~mplearn.bootstrap.BootstrapLibrary.save`: a regular decomposition library
that ``mplearn decompose --library FILE`` loads, with the DMPs that let
:meth:`~mplearn.bootstrap.BootstrapLibrary.load` bootstrap it further).
"""

from __future__ import annotations

import functools
import io
import os
import signal
import time
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from mplearn._typing import PathLike
from mplearn.serve._ink import recording_trajectory, to_pixels
from mplearn.serve._store import Store, canonical_json

if TYPE_CHECKING:
    from mplearn.bootstrap import BootstrapLibrary

__all__ = ["BUILTIN", "DECOMPOSE_NICE", "RUN_KINDS", "RUN_NICE", "decompose_recording", "export_library",
           "label_warnings", "library_bytes", "init_worker", "load_library_bytes", "niceness", "run_job",
           "sampling_warnings"]

BUILTIN = ("mjm7", "mjm51")
RUN_KINDS = ("bootstrap", "nivf", "dmp")
DECOMPOSE_NICE = 0          # niceness a decomposition worker adds to the server's (see above)
RUN_NICE = 15               # and a run's worker (bootstraps and fits: nobody waits on a click)
_THUMB_POINTS = 40          # points of each primitive's path in a progress snapshot
_FIELD_GRID = 21            # arrows per side of a drawn vector field
_REPRODUCTION_POINTS = 400  # at most this many points of a drawn reproduction


def export_library(library: BootstrapLibrary, path: PathLike | BinaryIO) -> None:
    """Write a learned library to ``path`` as a file that ``mplearn decompose --library`` loads.

    The library's own file (:meth:`~mplearn.bootstrap.BootstrapLibrary.save`): its
    paths, precision and per-primitive state, and its DMPs, so that
    :meth:`~mplearn.bootstrap.BootstrapLibrary.load` restores it for further bootstrapping.

    Parameters
    ----------
    library : mplearn.bootstrap.BootstrapLibrary
        A bootstrapped library.
    path : str, Path or binary file-like
        The ``.npz`` file to write (a path atomically).
    """
    library.save(path)


def library_bytes(library) -> bytes:
    """The bytes of the file :func:`export_library` writes."""
    stream = io.BytesIO()
    export_library(library, stream)
    return stream.getvalue()


def load_library_bytes(data: bytes):
    """A :class:`~mplearn.decompose.PrimitiveLibrary` from the bytes of a library file."""
    from mplearn.decompose import PrimitiveLibrary
    return PrimitiveLibrary.load(io.BytesIO(data))


@functools.lru_cache(maxsize=8)
def _library(spec: str, data: bytes | None):
    from mplearn.decompose import builtin_library
    return builtin_library(spec) if data is None else load_library_bytes(data)


@functools.lru_cache(maxsize=4)
def _store(db_path: str) -> Store:
    return Store(db_path, owner="decompositions")


def decompose_recording(db_path: str, recording_id: int, library: str, settings: dict,
                        data: bytes | None = None) -> str:
    """Decompose one stored recording (Sec. 7.2) and return its result as JSON text.

    The worker reads the recording itself; the server stores the result (one writer:
    no wait for the store's write lock here).

    Parameters
    ----------
    db_path : str
        The server's store.
    recording_id : int
        The recording to decompose.
    library : str
        ``"mjm7"``, ``"mjm51"`` or a learned library's key (then ``data`` holds its file).
    settings : dict
        Keywords of :class:`~mplearn.decompose.Decomposer`: ``criterion`` (Eq. 7.1-7.4),
        ``precision``, ``max_error``, ``via_points``.

    Returns
    -------
    str
        The canonical JSON document: the ``decompose --json`` document plus ``points``
        (segmentation points, both ends included) and ``reproduction`` (the
        primitives joined), in pad pixels; ``used`` (each primitive used, in the order
        first used, with its count and normalised path) and ``warnings``.
    """
    from mplearn.decompose import Decomposer
    store = _store(db_path)
    trajectory = recording_trajectory(store.recording(recording_id)["strokes"])
    primitives = _library(library, data)         # this worker's copy: its thumbnails are computed once
    result = Decomposer(primitives, **settings).fit(trajectory).result_
    names = [segment.primitive for segment in result.segments]
    paths = primitives.stacked(_THUMB_POINTS)
    used = [{"id": name, "count": names.count(name), "path": np.round(paths[primitives.index(name)], 4).tolist()}
            for name in dict.fromkeys(names)]
    return canonical_json({**result.to_dict(), "points": to_pixels(result.segmentation_points),
                           "reproduction": to_pixels(result.reproduce(30)), "used": used,
                           "warnings": sampling_warnings(trajectory, result.settings["precision"], result.thickness)})


def sampling_warnings(trajectory, precision: float, used: float, share: float = 0.1) -> list[str]:
    """A warning when the pen turned between the recording's samples more than the
    decomposition resolves: where the chord between two samples strays from the curve
    through them (its sagitta, step length x turning angle / 8) by more than the
    thickness (the drawing's size over the precision) on more than ``share`` of the
    steps, the decomposition sees straight lines where the pen drew curves. ``used`` is
    the thickness the decomposition worked at: it widens its own where it reads the
    samples' scatter as noise (Sec. 7.2.3), which sparse samples also cause.

    Written at 120 Hz, handwriting stays far below (under 2 % of the steps at p = 100);
    the same words sampled at 20 Hz, or a word dashed off in a few dozen samples,
    exceed it on 65-90 % of their steps.
    """
    from mplearn.decompose import drawing_size
    thickness = drawing_size(trajectory.x) / precision
    steps = np.diff(trajectory.x, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    steps, lengths = steps[lengths > 0], lengths[lengths > 0]
    cosine = np.sum(steps[1:] * steps[:-1], axis=1) / (lengths[1:] * lengths[:-1])
    sagitta = 0.5 * (lengths[1:] + lengths[:-1]) * np.arccos(np.clip(cosine, -1.0, 1.0)) / 8.0
    beyond = float(np.mean(sagitta > thickness)) if sagitta.size else 0.0
    if beyond <= share:
        return []
    widened = (f" (it worked at {used:.2f} mm instead, reading the scatter as noise)"
               if used > 1.01 * thickness else "")
    return [f"the pen turned between its samples more than the decomposition resolves at precision "
            f"{precision:g}: on {100 * beyond:.0f} % of the steps the line between two samples strays more "
            f"than {thickness:.2f} mm from the curve{widened}, so it sees straight lines there. Draw "
            "slower, or choose a lower precision"]


def label_warnings(labels: list[str]) -> list[str]:
    """A warning when one model is fitted to recordings of several labels (different movements)."""
    if len(labels) < 2:
        return []
    return [f"the recordings have {len(labels)} labels ({', '.join(repr(label) for label in labels)}): one "
            "model of different movements averages them; fit one label at a time"]


def init_worker(nice: int = 0) -> None:
    """Set up a worker process: one BLAS thread (see :mod:`mplearn._threads`), lower priority,
    deaf to Ctrl-C (the terminal sends it to the whole process group)."""
    from mplearn._threads import single_thread
    single_thread()     # applies the limit to the whole process
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # Ctrl-C stops the server, which stops its workers
    if nice:
        os.nice(nice)


def niceness() -> int:
    """This process's niceness (a no-op task that also starts a pool's worker)."""
    return os.nice(0)


# ------------------------------------------------------------------- runs
def run_job(db_path: str, run_id: int, owner: str, parent: int) -> None:
    """Entry point of a run's worker process: do the run and record everything in the store.

    ``parent`` is the server's process id: the run dies with it, even on its ``kill -9``."""
    from mplearn._processes import die_with
    die_with(parent, init_worker, (RUN_NICE,))
    store = Store(db_path, owner)
    if not store.start_run(run_id):
        return
    run = store.run(run_id)
    try:
        demos = [recording_trajectory(store.recording(i)["strokes"]) for i in run["inputs"]]

        def report(entry, snapshot=None):
            if os.getppid() != parent or not store.report(run_id, entry, snapshot):
                os._exit(3)     # the server is gone or gave the run up: stop, write nothing more

        job = {"bootstrap": _bootstrap, "nivf": _nivf, "dmp": _dmp}[run["kind"]]
        result, library = job(demos, run["params"], report)
        if library is not None:
            library = (f"{run['params'].get('name') or 'bootstrap'} (run {run_id})",
                       library_bytes(library), len(library))
        store.finish_run(run_id, "done", result, library=library)
    except (ValueError, TypeError, ArithmeticError, np.linalg.LinAlgError) as error:
        store.finish_run(run_id, "failed", error=" ".join(str(error).split()) or type(error).__name__)


def _snapshot(library) -> dict:
    """The library as the pad draws it: each primitive's normalised path and its state."""
    paths = library.primitives.stacked(_THUMB_POINTS)
    return {"primitives": [{**row, "path": np.round(path, 4).tolist()}
                           for row, path in zip(library.table(), paths)]}


def _bootstrap(demos, params, report):
    """Bootstrap a library (Fig. 8.1), reporting each iteration and the library after it."""
    from mplearn.bootstrap import Bootstrapper

    class Live(Bootstrapper):
        # the cycle decomposes with the current library at the start of every iteration
        # (Fig. 8.1, block 1): that is where the live library is seen
        def decompose(self, X, library=None, client=None):
            if library is not None:
                self.live_ = library
            return super().decompose(X, library, client)

    started = time.perf_counter()
    model = Live(params["iterations"], random_state=params["seed"])

    def on_iteration(entry):
        report({**entry, "seconds": time.perf_counter() - started}, _snapshot(model.live_))

    model.fit(demos, callback=on_iteration)
    result = model.result_
    summary = {key: value for key, value in result.summary().items() if key != "library"}
    decompositions = [{"points": to_pixels(d.segmentation_points), "reproduction": to_pixels(d.reproduce(30))}
                      for d in result.decompositions]
    return {**summary, "decompositions": decompositions, **_snapshot(result.library)}, result.library


def _thin(x) -> list:
    x = np.asarray(x)
    step = max(1, int(np.ceil(len(x) / _REPRODUCTION_POINTS)))
    return to_pixels(np.vstack([x[::step], x[-1:]]))


def _nivf(demos, params, report):
    """Fit an NiVF (Ch. 3) and return its field on a grid over Omega and its reproductions."""
    from mplearn.stable import NiVF, reproduce
    report({"stage": "fitting"})
    model = NiVF(params["lyapunov"], random_state=params["seed"], on_unstable="ignore").fit(demos)
    low, high = model.workspace_.low, model.workspace_.high
    grid = np.stack(np.meshgrid(*(np.linspace(a, b, _FIELD_GRID) for a, b in zip(low, high))), -1).reshape(-1, 2)
    velocity = model.predict(grid)
    # directions only (speeds near the target are orders of magnitude below those far away)
    cell = float(np.min(high - low)) / (_FIELD_GRID - 1)
    tips = grid + 0.6 * cell * velocity / np.maximum(np.linalg.norm(velocity, axis=1, keepdims=True), 1e-12)
    summary = model.summary()
    return {"model": "nivf", "lyapunov": params["lyapunov"], "stable": bool(summary["stable"]),
            "warnings": label_warnings(params.get("labels", [])),
            "violation": summary["violation"], "train_seconds": summary["train_seconds"],
            "field": {"from": to_pixels(grid), "to": to_pixels(tips)},
            "target": to_pixels(model.target_[None])[0],
            "reproductions": [_thin(path) for path in reproduce(model.predict, demos)]}, None


def _dmp(demos, params, report):
    """Fit one DMP (Ch. 5) on the collection and return its reproductions from each start."""
    from mplearn.dmp import DMP
    report({"stage": "fitting"})
    model = DMP(random_state=params["seed"]).fit(demos)
    copies = model.reproduce(demos)
    return {"model": "dmp", "rmse": float(model.rmse(demos)), "warnings": label_warnings(params.get("labels", [])),
            "reproductions": [_thin(copy.x) for copy in copies]}, None
