"""The measures of Tab. 4.1 (Sec. 4.5), plus DTW and Fréchet distances of the paths.

Conventions (Sec. 4.5): a *path* is a trajectory resampled at equal Euclidean arc-length
steps (:func:`mplearn.trajectory.arc_length_path`), ``n_points`` points; a
*standardised* trajectory is resampled at ``n_points`` equally spaced instants of the
normalised time ``s = t / T in [0, 1]`` (``T`` its own duration), so kinematics are
compared independently of the total duration; its velocity is ``dx/ds`` (mm per
movement duration). LASA units: mm, s.

R^2 (Eq. 4.5, 4.7): the thesis prints the denominators without the square; the
standard coefficient of determination ``1 - sum |a - b|^2 / sum |a - mean(a)|^2`` is
used here (with ``|.|`` the Euclidean norm for vectors).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._typing import ArrayLike
from mplearn.metrics import r_squared, rmse
from mplearn.trajectory import arc_length_path, cumulative_arc_length

if TYPE_CHECKING:
    from mplearn.benchmark._simulation import Rollouts
    from mplearn.trajectory import Trajectory

__all__ = ["MEASURES", "Measure", "standardized", "velocity_rmse",
           "speed_r2", "trajectory_r2", "duration_error", "jerk_rmsd", "power_law_windows",
           "power_law_ground_truth", "power_law_score", "ShapeReference", "measure_rollouts",
           "POWER_LAW_DURATIONS", "meets_threshold"]

#: Window durations tau_w of Sec. 4.5.3 (s).
POWER_LAW_DURATIONS = tuple(np.round(np.arange(0.2, 2.0001, 0.1), 10))


class Measure:
    """Metadata of one measure: label, unit, category, threshold (Tab. 4.1), direction."""

    def __init__(self, name: str, label: str, unit: str, category: str, scope: str, higher_is_better: bool,
                 threshold: float | None = None,
                 strict: bool = False, table41: bool = True, description: str = ""):
        self.name, self.label, self.unit, self.category, self.scope = name, label, unit, category, scope
        self.higher_is_better, self.threshold, self.strict = higher_is_better, threshold, strict
        self.table41, self.description = table41, description

    def meets(self, value: ArrayLike) -> np.ndarray:
        """Whether ``value`` (array) attains the optimality threshold (False where none)."""
        value = np.asarray(value, dtype=float)
        if self.threshold is None:
            return np.zeros(value.shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            if self.higher_is_better:
                return value > self.threshold if self.strict else value >= self.threshold
            return value < self.threshold if self.strict else value <= self.threshold

    def threshold_text(self) -> str:
        if self.threshold is None:
            return "-"
        sign = (">" if self.strict else ">=") if self.higher_is_better else ("<" if self.strict else "<=")
        return f"{sign} {self.threshold:g}"


_G, _K, _KG, _S = "geometric", "kinematic", "kinematic & geometric", "software model"
MEASURES = {m.name: m for m in [
    Measure("path_rmse", "path RMSE", "mm", _G, "global", False, description="Eq. (4.3) on arc-length paths"),
    Measure("goal_distance", "distance to goal", "mm", _G, "local", False, 1.0,
            description="L2 distance of the last position to the (final) target"),
    Measure("velocity_rmse", "velocity RMSE", "mm/T", _K, "global", False,
            description="Eq. (4.4) on standardised durations (velocity dx/ds)"),
    Measure("speed_r2", "speed R2", "-", _K, "global", True, 0.8,
            description="Eq. (4.5) (squared denominator) on standardised durations"),
    Measure("end_velocity", "velocity at goal", "mm/s", _K, "local", False, 1.0,
            description="L2 norm of the last velocity command; Tab. 4.1 gives no threshold, "
                        "here the stop tolerance of Alg. 4.3 (1 mm/s): below it the module has "
                        "stopped deliberately (Sec. 4.7)"),
    Measure("duration_error", "movement duration", "-", _K, "global", False, 0.1,
            description="Eq. (4.6): |1 - t_r / t_d|"),
    Measure("trajectory_r2", "trajectory R2", "-", _KG, "global", True, 0.95,
            description="Eq. (4.7) (squared denominator) on standardised durations"),
    Measure("power_law", "power law dR2", "-", _KG, "global", True, 0.0, strict=True,
            description="relative score F of Sec. 4.5.3"),
    Measure("jerk_rmsd", "minimum jerk RMSD", "mm/s^3", _KG, "global", False,
            description="Eq. (4.8), perturbation interval excluded"),
    Measure("processing_ms", "processing time", "ms", _S, "global", False,
            description="time per call of the module, per draw"),
    Measure("path_r2", "path R2", "-", _G, "global", True, table41=False,
            description="R2 of the arc-length paths (Fig. 4.6a)"),
    Measure("dtw", "DTW distance", "mm", _G, "global", False, table41=False,
            description="dynamic time warping of the paths (similaritymeasures)"),
    Measure("frechet", "Frechet distance", "mm", _G, "global", False, table41=False,
            description="discrete Frechet distance of the paths (similaritymeasures)"),
]}


def meets_threshold(name: str, value: ArrayLike) -> np.ndarray:
    """Whether values of measure ``name`` attain its Tab. 4.1 threshold."""
    return MEASURES[name].meets(value)


# ----------------------------------------------------------------- primitives
def standardized(x: ArrayLike, t: ArrayLike | None = None, n_points: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities ``dx/ds`` at ``n_points`` instants of ``s = (t - t0)/T``.

    Parameters
    ----------
    x : array-like, shape (n_steps, n_dims)
    t : array-like, shape (n_steps,), optional
        Times; default equally spaced.
    """
    x = np.asarray(x, dtype=float)
    t = np.linspace(0.0, 1.0, len(x)) if t is None else np.asarray(t, dtype=float)
    s = (t - t[0]) / (t[-1] - t[0])
    grid = np.linspace(0.0, 1.0, n_points)
    positions = np.column_stack([np.interp(grid, s, x[:, j]) for j in range(x.shape[1])])
    return positions, np.gradient(positions, grid, axis=0, edge_order=2)


def velocity_rmse(v_demo: ArrayLike, v_repro: ArrayLike) -> float:
    """Eq. (4.4): ``sqrt(1/M sum_i ||v_demo(i) - v_repro(i)||^2)``."""
    return float(rmse(v_demo, v_repro))


def speed_r2(v_demo: ArrayLike, v_repro: ArrayLike) -> float:
    """Eq. (4.5) with the squared denominator: R^2 of the speed profiles."""
    return float(r_squared(np.linalg.norm(v_demo, axis=1), np.linalg.norm(v_repro, axis=1)))


def trajectory_r2(x_demo: ArrayLike, x_repro: ArrayLike) -> float:
    """Eq. (4.7) with the squared denominator: R^2 of the (standardised) trajectories."""
    return float(r_squared(x_demo, x_repro))


def duration_error(t_demo: float, t_repro: float) -> float:
    """Eq. (4.6): ``|1 - t_r^f / t_d^f|``."""
    if not t_demo > 0:
        raise MplearnValueError(f"the demonstration's duration must be positive, got {t_demo}")
    return float(abs(1.0 - t_repro / t_demo))


def jerk_rmsd(x: ArrayLike, dt: float, exclude: Sequence[tuple[float, float]] = ()) -> float:
    """Eq. (4.8): ``sqrt(1/T int |d^3 r/dt^3|^2 dt)`` by third differences.

    Parameters
    ----------
    x : array-like, shape (n_steps, n_dims)
        Positions sampled every ``dt`` seconds (at least 4).
    exclude : sequence of (start, stop) in seconds
        Intervals (the perturbations) whose samples are left out: every third
        difference whose stencil ``[t_k, t_{k+3}]`` overlaps ``[start - dt, stop + dt]``.
    """
    x = np.asarray(x, dtype=float)
    if len(x) < 4:
        return float("nan")
    jerk = np.diff(x, n=3, axis=0) / dt**3
    begin = np.arange(len(jerk)) * dt
    keep = np.ones(len(jerk), dtype=bool)
    for start, stop in exclude:
        keep &= (begin + 3 * dt < start - dt) | (begin > stop + dt)
    if not keep.any():
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(jerk[keep] ** 2, axis=1))))


# ----------------------------------------------------------- the power law
@functools.lru_cache(maxsize=256)
def _butter(cutoff_hz: float, fs: float):
    from scipy.signal import butter
    return butter(4, cutoff_hz, fs=fs, output="sos")


def _kinematics(x, dt, cutoff_hz):
    from scipy.signal import sosfiltfilt
    fs = 1.0 / dt
    if cutoff_hz is not None and cutoff_hz < 0.5 * fs and len(x) > 15:
        sos = _butter(float(cutoff_hz), float(fs))
        x = sosfiltfilt(sos, x, axis=0, padlen=min(len(x) - 1, 3 * (2 * len(sos) + 1)))
    v = np.gradient(x, dt, axis=0, edge_order=2)
    a = np.gradient(v, dt, axis=0, edge_order=2)
    speed = np.linalg.norm(v, axis=1)
    cross2 = np.maximum(speed**2 * np.sum(a * a, axis=1) - np.sum(v * a, axis=1) ** 2, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        curvature = np.sqrt(cross2) / speed**3
    return speed, curvature


def power_law_windows(x: ArrayLike, dt: float, durations: Sequence[float] = POWER_LAW_DURATIONS, *,
                      cutoff_hz: float = 10.0,
                      percentile: float = 30.0, hop: float = 0.1, min_points: int = 10) -> np.ndarray:
    """Mean power-law fitness ``S(W_n) = E[R^2]`` per window duration (Sec. 4.5.3).

    The positions are low-pass filtered (4th-order Butterworth, ``cutoff_hz``, zero
    phase); the motion is trimmed to the first and last samples whose speed reaches half
    the median speed; samples whose curvature is below its ``percentile`` are discarded;
    in windows of each duration ``tau_w`` (sliding by ``hop * tau_w``) the line
    ``log ds/dt = log alpha + beta log kappa`` (Eq. 4.10) is fitted and its R^2 kept
    (windows with fewer than ``min_points`` samples are skipped); the R^2 are averaged.

    Returns
    -------
    ndarray, shape (len(durations),)
        NaN where no window fits (e.g. a motion shorter than the window).
    """
    x = np.asarray(x, dtype=float)
    out = np.full(len(durations), np.nan)
    if len(x) < 8:
        return out
    speed, curvature = _kinematics(x, dt, cutoff_hz)
    fast = np.flatnonzero(speed >= 0.5 * np.median(speed))
    if len(fast) < min_points:
        return out
    speed, curvature = speed[fast[0]: fast[-1] + 1], curvature[fast[0]: fast[-1] + 1]
    valid = np.isfinite(curvature) & (curvature > 0) & (speed > 0)
    if valid.sum() < min_points:
        return out
    keep = valid & (curvature >= np.percentile(curvature[valid], percentile))
    with np.errstate(divide="ignore"):
        lx = np.where(keep, np.log(np.where(keep, curvature, 1.0)), 0.0)
        ly = np.where(keep, np.log(np.where(keep, speed, 1.0)), 0.0)
    m = keep.astype(float)
    sums = [np.concatenate([[0.0], np.cumsum(q)]) for q in (m, lx, ly, lx * lx, ly * ly, lx * ly)]
    n = len(speed)
    for j, duration in enumerate(durations):
        length = max(2, int(round(duration / dt)))
        if length > n:
            continue
        step = max(1, int(round(hop * length)))
        a = np.arange(0, n - length + 1, step)
        b = a + length
        c, sx, sy, sxx, syy, sxy = (s[b] - s[a] for s in sums)
        with np.errstate(divide="ignore", invalid="ignore"):
            vx, vy, cxy = sxx - sx * sx / c, syy - sy * sy / c, sxy - sx * sy / c
            r2 = cxy * cxy / (vx * vy)
        good = (c >= min_points) & (vx > 1e-12) & (vy > 1e-12) & np.isfinite(r2)
        if good.any():
            out[j] = float(np.mean(np.clip(r2[good], 0.0, 1.0)))
    return out


def power_law_ground_truth(demo_windows: ArrayLike, threshold: float = 0.35) -> tuple[np.ndarray, np.ndarray]:
    """Ground-truth compliance ``S(W_n)`` of a shape's demonstrations (Sec. 4.5.3).

    Parameters
    ----------
    demo_windows : array-like, shape (n_demos, n_durations)
        :func:`power_law_windows` of each demonstration.

    Returns
    -------
    kept : ndarray of bool, shape (n_durations,)
        Durations for which every demonstration scores above ``threshold``.
    S : ndarray, shape (n_durations,)
        Mean score over demonstrations (NaN where not kept).
    """
    windows = np.asarray(demo_windows, dtype=float)
    with np.errstate(invalid="ignore"):
        kept = np.all(np.isfinite(windows) & (windows > threshold), axis=0)
    S = np.where(kept, np.mean(np.where(np.isfinite(windows), windows, 0.0), axis=0), np.nan)
    return kept, S


def power_law_score(repro_windows: ArrayLike, kept: np.ndarray, S: np.ndarray) -> float:
    """``F = E_n[(S_repro(W_n) - S(W_n)) / S(W_n)]`` over the kept durations (Sec. 4.5.3).

    Durations for which the reproduction has no window are left out; NaN when none is
    left (or the shape's demonstrations comply at no duration).
    """
    repro = np.asarray(repro_windows, dtype=float)
    use = np.asarray(kept, dtype=bool) & np.isfinite(repro)
    if not use.any():
        return float("nan")
    return float(np.mean((repro[use] - S[use]) / S[use]))


# ------------------------------------------------------------- per draw
def _coarse(path, n_points):
    """A path of ``n_points`` at equal arc-length steps, interpolated along a finer path."""
    s = cumulative_arc_length(path)
    grid = np.linspace(0.0, s[-1], n_points)
    return np.column_stack([np.interp(grid, s, path[:, j]) for j in range(path.shape[1])])


class ShapeReference:
    """Everything the measures need from a shape's demonstrations, computed once.

    Parameters
    ----------
    demos : sequence of Trajectory
    n_points : int, default 200
        ``M``: points of paths and standardised trajectories.
    n_similarity : int, default 50
        Points of the paths given to DTW and Fréchet (quadratic cost).
    """

    def __init__(self, demos: Sequence[Trajectory], n_points: int = 200, n_similarity: int = 50):
        self.demos = list(demos)
        self.n_points, self.n_similarity = int(n_points), int(n_similarity)
        self.paths = [arc_length_path(demo.x, self.n_points, oversampling=4) for demo in self.demos]
        self.coarse = [_coarse(path, self.n_similarity) for path in self.paths]
        self.standard = [standardized(demo.x, demo.t, self.n_points) for demo in self.demos]
        self.durations = np.array([demo.duration for demo in self.demos])
        windows = [power_law_windows(demo.x, demo.duration / (demo.n_steps - 1)) for demo in self.demos]
        self.power_law_windows = np.array(windows)
        self.power_law_kept, self.power_law_S = power_law_ground_truth(self.power_law_windows)


def _draw_measures(x, dt, v_end, target_end, n_steps, step_ms, exclude, reference, demo):
    from similaritymeasures import dtw, frechet_dist
    result = dict.fromkeys(MEASURES, float("nan"))
    result["goal_distance"] = float(np.linalg.norm(x[-1] - target_end))
    result["end_velocity"] = float(np.linalg.norm(v_end))
    result["duration_error"] = duration_error(reference.durations[demo], n_steps * dt)
    result["processing_ms"] = float(step_ms)
    result["jerk_rmsd"] = jerk_rmsd(x, dt, exclude)
    moved = len(x) >= 2 and np.ptp(x, axis=0).max() > 0.0
    if not moved:
        return result
    try:
        path = arc_length_path(x, reference.n_points, oversampling=4)
        coarse = _coarse(path, reference.n_similarity)
    except ValueError:
        return result
    result["path_rmse"] = rmse(reference.paths[demo], path)
    result["path_r2"] = r_squared(reference.paths[demo], path)
    result["dtw"] = float(dtw(reference.coarse[demo], coarse)[0])
    result["frechet"] = float(frechet_dist(reference.coarse[demo], coarse))
    x_std, v_std = standardized(x, None, reference.n_points)
    x_demo, v_demo = reference.standard[demo]
    result["velocity_rmse"] = velocity_rmse(v_demo, v_std)
    result["speed_r2"] = speed_r2(v_demo, v_std)
    result["trajectory_r2"] = trajectory_r2(x_demo, x_std)
    result["power_law"] = power_law_score(power_law_windows(x, dt), reference.power_law_kept,
                                          reference.power_law_S)
    return result


def measure_rollouts(rollouts: Rollouts, reference: ShapeReference, demo_indices: Sequence[int],
                     scenario: str) -> list[dict]:
    """All measures of every draw of a :class:`~mplearn.benchmark.Rollouts` batch.

    Returns
    -------
    list of dict
        One ``{measure: value}`` per draw; failed draws get NaN everywhere.
    """
    out = []
    for i, demo in enumerate(np.asarray(demo_indices, dtype=int)):
        if rollouts.failed[i]:
            out.append(dict.fromkeys(MEASURES, float("nan")))
            continue
        k = int(rollouts.n_steps[i])
        exclude = []
        if scenario != "generalization":
            exclude.append((float(rollouts.onset[i]), float(rollouts.onset[i] + rollouts.length[i])))
        out.append(_draw_measures(rollouts.x[: k + 1, i], rollouts.dt, rollouts.v[k, i],
                                  rollouts.target[k, i], k, rollouts.step_ms[i], exclude,
                                  reference, demo))
    return out
