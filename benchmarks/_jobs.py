"""One measured job per process: ``python benchmarks/_jobs.py '<json spec>'`` prints one JSON line.

Each job loads its data first, then times the work alone (``seconds``) and reports the
peak resident memory the work added (``peak_mb``: ``ru_maxrss`` after the work minus the
resident size before it), so that the points of a scaling curve do not share a heap. The
spec's ``"guard": false`` switches mplearn's single-thread guard off (the behaviour before
it existed: thread pools as the environment leaves them), to measure whether threads help;
``"scan_threads": n`` sets the threads of mplearn's block scans (``mplearn.set_scan_threads``).

Jobs (keys of the spec besides ``job``):

- ``nivf``: ``lyapunov``, ``data`` (a data URI, or ``joint:<d>`` for :func:`joint_demos`),
  ``n_demos``, ``n_samples`` (per demo, by subsampling), ``n_candidates``, ``verify``,
  ``per_round`` (``constraints_per_round``), ``epsilon``, ``bound`` (also the lower
  bounds of :func:`_nivf_floor`), ``check_radius`` (after the fit: the share
  of 100 random starts ending within this radius, and E_traj of the reproductions);
- ``nivf_scans``: ``lyapunov``, ``data``, ``pairs``: in one process, after a warm-up fit,
  ``pairs`` fits with the block scans on one thread alternating with as many on the
  default threads (``mplearn.set_scan_threads``): their median ``train_seconds``;
- ``seds``: ``data``;
- ``dmp``: ``data``, ``n_starts``, ``n_basis``, ``reference`` (also time movement_primitives);
- ``decompose``: ``word``, ``repeat``, ``n_samples`` (0: as loaded);
- ``etraj``: ``n_samples`` (per demo, 3 demos; E_traj both ways), ``kd_tree``;
- ``bootstrap``: ``word``, ``iterations``;
- ``benchmark``: ``models``, ``shapes``, ``draws``, ``workers``.
"""

from __future__ import annotations

import contextlib
import inspect
import json
import platform
import resource
import sys
import time
import warnings
from pathlib import Path

import numpy as np


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what :mod:`platform` knows."""
    try:
        with open("/proc/cpuinfo") as stream:
            return next(line.split(":", 1)[1].strip() for line in stream if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def cpu_flags() -> set[str]:
    """The CPU's feature flags (``/proc/cpuinfo``; empty where there is none)."""
    try:
        with open("/proc/cpuinfo") as stream:
            return set(next(line.split(":", 1)[1].split() for line in stream if line.startswith("flags")))
    except (OSError, StopIteration):
        return set()


def rss_mb() -> float:
    with open("/proc/self/statm") as stream:
        return int(stream.read().split()[1]) * resource.getpagesize() / 2**20


_BASE = [0.0]


def start() -> float:
    """Mark the start of the measured work: its resident size is the memory baseline."""
    _BASE[0] = rss_mb()
    return time.perf_counter()


def added_peak_mb() -> float:
    return max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024 - _BASE[0], 0.0)


def joint_demos(d: int = 7, n_demos: int = 3, n_samples: int = 600, seed: int = 0):
    """Joint-space-like demonstrations (rad): minimum-jerk strokes to one goal with a detour.

    ``n_demos`` starts scattered by 0.05 rad around one start up to 1 rad from the goal in
    every joint, a common bend of 0.3 rad (sine of the phase), 3 s, ``n_samples`` samples;
    the shape of a 7-DoF arm's teach-in (the robot issue's real use).
    """
    from mplearn import Trajectory
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 3.0, int(n_samples))
    s = 10 * (t / 3) ** 3 - 15 * (t / 3) ** 4 + 6 * (t / 3) ** 5
    goal = rng.uniform(-0.5, 0.5, d)
    base = goal + rng.uniform(-1.0, 1.0, d)
    bend = rng.normal(0.0, 0.3, d)
    return [Trajectory(t, start + np.outer(s, goal - start) + np.outer(np.sin(np.pi * s), bend))
            for start in base + rng.normal(0.0, 0.05, (int(n_demos), d))]


def _demos(spec):
    from mplearn import Trajectory
    from mplearn.data import load
    data = spec.get("data", "lasa:Angle")
    if data.startswith("joint:"):
        return joint_demos(int(data.split(":")[1]), spec.get("n_demos", 3), spec.get("n_samples", 600))
    demos = load(data)[:spec.get("n_demos", None)]
    if spec.get("n_samples"):
        demos = [Trajectory(d.t[idx], d.x[idx], v=d.v[idx]) for d in demos
                 for idx in [np.linspace(0, d.n_steps - 1, spec["n_samples"]).round().astype(int)]]
    return demos


def _count_roll_outs(counts: dict) -> None:
    """Count the field evaluations of the fit's roll-outs (point-steps) into ``counts``."""
    from mplearn.stable._elm_field import ELMControl
    call = ELMControl.__call__

    def counted(self, x):
        counts["point_steps"] += len(x)
        return call(self, x)

    ELMControl.__call__ = counted


def job_nivf(spec):
    from mplearn.stable import NiVF, _readout
    demos = _demos(spec)
    last, counts = {}, {"point_steps": 0}
    solve = _readout.WhitenedReadout.solve

    def keep(readout):
        last["readout"] = readout
        return solve(readout)

    _readout.WhitenedReadout.solve = keep
    if spec.get("bound"):
        _count_roll_outs(counts)
    model = NiVF(spec.get("lyapunov", "pquadratic"), n_candidates=spec.get("n_candidates", 5000),
                 n_starts=spec.get("n_starts", 100), verify=spec.get("verify", True),
                 constraints_per_round=spec.get("per_round", 10), epsilon=spec.get("epsilon"),
                 on_unstable="ignore", random_state=spec.get("seed", 0))
    started, cpu = start(), time.process_time()
    model.fit(demos)
    out = {"seconds": model.train_seconds_, "total_seconds": time.perf_counter() - started,
           "cpu_seconds": time.process_time() - cpu,
           "n_constraints": int(model.n_constraints_["lyapunov"] + model.n_constraints_["border"]),
           "stable": bool(model.stable_), "attempts": int(model.sampling_["attempts"]),
           "rounds": int(model.sampling_["rounds"]) + int(model.lyapunov_info_.get("rounds", 0))}
    if spec.get("check_radius"):
        from mplearn.stable import convergence_share, reproduce, trajectory_error
        radius = spec["check_radius"]
        share, distances = convergence_share(model.control, model.workspace_, model.target_, dt=model.sim_dt_,
                                             n_steps=model.sim_steps_, radius=radius, random_state=0)
        with np.errstate(all="ignore"):
            paths = reproduce(model.control, demos, tolerance=radius)
        out.update(check_share=share, check_median_end=float(np.median(distances)),
                   e_traj=float(trajectory_error(paths, demos)))
    if spec.get("bound"):
        out.update(_nivf_floor(model, demos, last["readout"], int(model.sampling_["rounds"]),
                               int(model.lyapunov_info_.get("rounds", 0)), counts["point_steps"]))
    return out


def job_nivf_scans(spec):
    from mplearn import set_scan_threads
    from mplearn.stable import NiVF
    demos = _demos(spec)

    def fit() -> float:
        return NiVF(spec.get("lyapunov", "pquadratic"), on_unstable="ignore", random_state=0).fit(demos).train_seconds_

    fit()  # warm-up: imports and caches of the first fit are in neither column
    times: dict = {1: [], None: []}
    started = start()
    for _ in range(spec.get("pairs", 7)):
        for threads in times:
            set_scan_threads(threads)
            times[threads].append(fit())
    set_scan_threads(None)
    return {"seconds": time.perf_counter() - started, "one_thread": float(np.median(times[1])),
            "default": float(np.median(times[None])), "pairs": spec.get("pairs", 7)}


def _fastest(work, repeats: int = 5) -> float:
    """The shortest of ``repeats`` timings of ``work()`` on one thread, seconds."""
    from mplearn._threads import single_thread
    times = []
    with single_thread():
        for _ in range(repeats):
            began = time.perf_counter()
            work()
            times.append(time.perf_counter() - began)
    return float(np.min(times))


def _nivf_floor(model, demos, readout, rounds: int, candidate_rounds: int, point_steps: int) -> dict:
    """Lower bounds of an NiVF fit: the QP solver alone, the algorithm's kernels, the fit's kernels.

    Each kernel is timed warm on this machine as one batched numpy call.

    - The algorithm's floor is what Alg. 3.1 (with Alg. 3.2 for L_ELM) cannot skip: the
      ridge regressions' QR factorisations (Eq. 3.5 and, for L_ELM, Eq. 3.18 once per
      member network), one scoring per round of Alg. 3.1 of N_C fresh candidates for each
      of its two conditions (inside Omega: the field's hidden states and the candidate's
      gradient; on its border, Eq. 3.12: the hidden states), the hidden states of one
      member network at N_C candidates per round of Alg. 3.2 (its two conditions share
      them), and one QP solve of the final constraint set.
    - The fit's floor adds what the default fit does beyond the thesis, at the same rate:
      one evaluation of the refinement grid and of the ex-post check's grid (field, candidate
      gradient and value; border grid), and every Euler step of the fit's roll-outs (the
      repairs, the outlier check and the ex-post check's starts: ``point_steps`` field
      evaluations, counted) at the per-point cost of one batched
      evaluation of 100 points. Not in it: L_P's L-BFGS candidate (Eq. 3.14), an
      optimisation whose work is its own.
    """
    from scipy.linalg import qr

    from mplearn.elm import draw_hidden_layer
    from mplearn.stable import ELMCandidate, learn_elm_lyapunov
    from mplearn.stable._nivf_passes import _REFINE_GRID
    from mplearn.stable._verify import _GRID, _value_and_gradient
    X = np.vstack([demo.x for demo in demos]) - model.target_
    d = X.shape[1]
    rows = [len(X)]  # Eq. 3.5: one row per sample; Eq. 3.18: d rows per (sub)sample, per member
    learner = model.lyapunov if isinstance(model.lyapunov, ELMCandidate) else None
    if model.lyapunov_.kind == "elm":
        learner = learner or ELMCandidate()
        rows += [min(len(X), inspect.signature(learn_elm_lyapunov).parameters["max_samples"].default) * d
                 ] * learner.n_members
    rng = np.random.default_rng(0)  # a QR's cost depends on the matrix's shape alone
    widths = [model.n_hidden] + [learner.n_hidden] * (len(rows) - 1) if learner else [model.n_hidden]
    stacks = [rng.uniform(size=(n + width, width)) for n, width in zip(rows, widths)]
    factorise = _fastest(lambda: [qr(stack.copy(), mode="raw", overwrite_a=True) for stack in stacks])
    box, layer, candidate, W = model.box_, model.layer_, model.lyapunov_, model.coef_

    def scan(points, normals=None):
        """The work of one condition at ``points``: the field, and the candidate's gradient
        (inside) or the outward normals (border)."""
        direction = candidate.gradient(points) if normals is None else normals
        return np.sum(direction * (layer.states(points) @ W), axis=1)

    inside = box.sample_interior(np.random.default_rng(0), model.n_candidates)
    border, normals = box.sample_border(np.random.default_rng(0), model.n_candidates)
    score = _fastest(lambda: (scan(inside), scan(border, normals)))
    member = 0.0
    if learner is not None:
        network = draw_hidden_layer(d, learner.n_hidden, input_low=box.low, input_high=box.high, random_state=0)
        member = _fastest(lambda: network.states(inside))
    solve = _fastest(readout._qp.solve)
    algorithm = factorise + score * (rounds + 1) + member * candidate_rounds + solve
    grids = [box.grid(n) for n in (_REFINE_GRID.get(d, 9), _GRID.get(d, 11))]
    borders = [box.border_grid(n) for n in (_REFINE_GRID.get(d, 9), _GRID.get(d, 11))]
    refine_grid, check_grid = grids

    def check(points):
        """The ex-post check's scan: candidate value and gradient from one evaluation, and the field."""
        value, gradient = _value_and_gradient(candidate, points)
        return value, np.sum(gradient * (layer.states(points) @ W), axis=1)

    scans = _fastest(lambda: [scan(refine_grid), check(check_grid)] + [scan(b, n) for b, n in borders])
    batch = box.sample_interior(np.random.default_rng(1), 100) + model.target_
    control = model._control
    per_point = _fastest(lambda: control(batch), repeats=50) / len(batch)
    return {"bound_seconds": solve, "final_rows": int(readout.n_inequalities),
            "round_floor_seconds": algorithm,
            "fit_floor_seconds": algorithm + scans + point_steps * per_point,
            "floor_parts": {"factorisations": factorise, "scoring": score, "rounds": rounds + 1,
                            "member_states": member, "candidate_rounds": candidate_rounds,
                            "solve": solve, "grid_scans": scans, "point_steps": point_steps,
                            "seconds_per_point_step": per_point}}


def job_seds(spec):
    from mplearn.baselines import SEDS
    demos = _demos(spec)
    started = start()
    SEDS(objective="mse", random_state=0).fit(demos)
    return {"seconds": time.perf_counter() - started}


def job_dmp(spec):
    from mplearn.dmp import DMP, reproduction_rmse
    demo = _demos(spec)[0]
    n_starts, n_basis = spec.get("n_starts", 100), spec.get("n_basis", 50)
    starts = demo.start + np.random.default_rng(0).normal(scale=5.0, size=(n_starts, demo.n_dims))
    dt = demo.duration / (demo.n_steps - 1)
    out = {}
    began = start()
    model = DMP("park", "gbf", n_basis=n_basis).fit(demo)
    model.open_loop(starts, demo.goal, dt=dt)
    out["seconds"] = time.perf_counter() - began
    began = time.perf_counter()
    model.open_loop(starts, demo.goal, dt=dt)
    out["rollout_seconds"] = time.perf_counter() - began
    out["rmse"] = float(model.rmse(demo))
    # lower bound of a batched roll-out: one (n_starts, 2d) x (2d, 2d) product per step
    x, step = np.ones((n_starts, 2 * demo.n_dims)), np.eye(2 * demo.n_dims) * 0.999
    began = time.perf_counter()
    for _ in range(demo.n_steps):
        x = x @ step
    out["bound_seconds"] = time.perf_counter() - began
    if spec.get("reference", True):
        from movement_primitives.dmp import DMP as ReferenceDMP
        began = time.perf_counter()
        reference = ReferenceDMP(n_dims=demo.n_dims, execution_time=demo.duration, dt=dt,
                                 n_weights_per_dim=n_basis)
        reference.imitate(demo.t - demo.t[0], demo.x)
        for x0 in starts:
            reference.configure(start_y=x0, goal_y=demo.goal)
            reference.open_loop(step_function="rk4-cython")
        out["reference_seconds"] = time.perf_counter() - began
        reference.configure(start_y=demo.start, goal_y=demo.goal)
        out["reference_rmse"] = float(reproduction_rmse(
            [demo.x], [reference.open_loop(step_function="rk4-cython")[1][:demo.n_steps]]))
    return out


def job_decompose(spec):
    from mplearn.data import load
    from mplearn.decompose import Decomposer, mjm51
    from mplearn.trajectory import arc_length_path
    x = load("words:" + spec.get("word", "Amarsi") * spec.get("repeat", 1))[0].x
    if spec.get("n_samples"):
        x = arc_length_path(x, spec["n_samples"])
    library = mjm51()
    library.stacked(100), library.reach_envelope()
    began = start()
    result = Decomposer(library).fit(x).result_
    seconds = time.perf_counter() - began
    # lower bound: one vectorised pass over the trajectory (segment lengths and their sum)
    times = []
    for _ in range(5):
        began = time.perf_counter()
        np.cumsum(np.linalg.norm(np.diff(x, axis=0), axis=1))
        times.append(time.perf_counter() - began)
    return {"seconds": seconds, "n_steps": int(len(x)), "segments": int(result.n_segments),
            "iterations": int(result.iterations), "bound_seconds": float(np.min(times))}


def job_etraj(spec):
    """E_traj (Eq. 3.22) both ways on 3 LASA Angle demos upsampled to ``n_samples`` each.

    ``kd_tree``: search nearest points with the KD-tree alone, as without the ``fast`` extra.
    """
    from mplearn import Trajectory, _curve_index
    from mplearn.data import load
    from mplearn.metrics import trajectory_error
    if spec.get("kd_tree"):
        _curve_index.available = lambda: False
    n = int(spec.get("n_samples", 10**6))
    demos, reproductions = [], []
    for demo in load("lasa:Angle")[:3]:
        t = np.linspace(demo.t[0], demo.t[-1], n)
        x = np.column_stack([np.interp(t, demo.t, demo.x[:, k]) for k in range(demo.n_dims)])
        demos.append(Trajectory(t, x))
        # a reproduction beside the demo: shifted by up to 1 mm, smoothly along the path
        reproductions.append(x + np.sin(np.linspace(0, 6 * np.pi, n))[:, None] * [1.0, -0.5])
    began = start()
    forward = trajectory_error(reproductions, demos)
    backward = trajectory_error(reproductions, demos, reverse=True)
    return {"seconds": time.perf_counter() - began, "n_samples": n, "e_traj": forward,
            "e_traj_reverse": backward}


@contextlib.contextmanager
def timed_decompositions():
    """Time every decomposition of a bootstrapping run in this process, within the ``with`` block.

    Yields ``spent``, whose ``"decompose"`` sums the seconds: it wraps the one function
    through which the cycle decomposes (``mplearn.bootstrap._parallel``), under the
    cycle's rule and at the budgets alike, and restores it on leaving.
    """
    from mplearn.bootstrap import _parallel
    spent = {"decompose": 0.0}
    original = _parallel._decompose

    def decompose(task):
        began = time.perf_counter()
        try:
            return original(task)
        finally:
            spent["decompose"] += time.perf_counter() - began

    _parallel._decompose = decompose
    try:
        yield spent
    finally:
        _parallel._decompose = original


def job_bootstrap(spec):
    from mplearn.bootstrap import Bootstrapper
    from mplearn.data import load
    word = load("words:" + spec.get("word", "Hello"))[0]
    model = Bootstrapper(spec.get("iterations", 10), random_state=0)
    with timed_decompositions() as spent:
        began = start()
        model.fit(word)
    return {"seconds": time.perf_counter() - began, "decompose_seconds": spent["decompose"],
            "n_steps": int(word.n_steps), "pmse": float(model.result_.pmse)}


def job_benchmark(spec):
    import tempfile
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_scaling import timed_run
    with tempfile.TemporaryDirectory() as folder:
        seconds, _ = timed_run(Path(folder) / "run", spec.get("workers", 1), spec.get("models", "linear"),
                               spec.get("shapes", "Angle"), spec.get("draws", 4))
    return {"seconds": seconds}


def plain_environment(**extra) -> dict:
    """The environment of a user's plain shell: no thread-count variable set, plus ``extra``."""
    import os
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    env.update(extra)
    return env


def run(spec: dict, python: str | None = None, pythonpath: str | None = None, timeout: float = 600,
        **env) -> dict:
    """Run one job in a fresh process (``python``, default this one) and return its JSON.

    ``env`` adds variables to :func:`plain_environment` (e.g. ``OPENBLAS_NUM_THREADS="1"``);
    ``pythonpath`` puts another copy of ``mplearn`` first on the path.
    """
    import subprocess
    environment = plain_environment(**env)
    if pythonpath:
        environment["PYTHONPATH"] = pythonpath
    done = subprocess.run([python or sys.executable, str(Path(__file__).resolve()), json.dumps(spec)],
                          env=environment, capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        raise RuntimeError(f"job {spec} failed: {done.stderr.strip().splitlines()[-1:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


#: modules a job imports, loaded before the memory baseline and the profiler start
IMPORTS = {"nivf": ["mplearn.stable"], "nivf_scans": ["mplearn.stable"], "seds": ["mplearn.baselines", "sklearn.mixture", "sklearn.cluster"],
           "dmp": ["mplearn.dmp", "movement_primitives.dmp"], "decompose": ["mplearn.decompose"],
           "bootstrap": ["mplearn.bootstrap", "mplearn.decompose", "mplearn.dmp"],
           "benchmark": ["mplearn.benchmark", "distributed"], "etraj": ["mplearn.metrics", "scipy.spatial"]}


def main(argv=None):
    spec = json.loads((argv or sys.argv[1:])[0])
    import importlib

    import mplearn.data  # noqa: F401  (LASA, words: loaded by every job)
    for module in IMPORTS[spec["job"]]:
        importlib.import_module(module)
    if spec.get("guard", True) is False:
        from mplearn import _threads
        _threads._SingleThread.__enter__ = lambda self: self
        _threads._SingleThread.__exit__ = lambda self, *exc: False
    if "scan_threads" in spec:
        from mplearn import set_scan_threads
        set_scan_threads(spec["scan_threads"])
    warnings.simplefilter("ignore")
    start()
    job = globals()["job_" + spec["job"]]
    if spec.get("profile"):
        out = profiled(job, spec)
    else:
        out = job(spec)
        out["peak_mb"] = added_peak_mb()
    print(json.dumps(out))


def profiled(job, spec, top: int = 6) -> dict:
    """Run ``job`` under pyinstrument; returns its output and the functions with most own time.

    The block scans stay on the calling thread, the one pyinstrument samples.
    """
    from pyinstrument import Profiler

    from mplearn import set_scan_threads
    set_scan_threads(1)
    profiler = Profiler(interval=0.001)
    profiler.start()
    out = job(spec)
    profiler.stop()
    own = {}
    stack = [profiler.last_session.root_frame()]
    while stack:
        frame = stack.pop()
        stack.extend(frame.children)
        if frame.function and not frame.function.startswith("["):
            where = f"{Path(frame.file_path or '?').name}:{frame.function}"
            own[where] = own.get(where, 0.0) + frame.total_self_time
    total = sum(own.values()) or 1.0
    out["profile"] = [[name, seconds / total] for name, seconds in
                      sorted(own.items(), key=lambda item: -item[1])[:top]]
    return out


if __name__ == "__main__":
    main()
