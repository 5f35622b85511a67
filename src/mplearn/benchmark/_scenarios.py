"""The four benchmark scenarios of Sec. 4.4 frozen in a versioned, seeded perturbation plan.

Every draw is a parameter vector drawn from the distributions of the thesis:

``generalization`` (Sec. 4.4.1)
    The start is displaced at ``t = 0`` by ``v_p = a * v / ||v||``: per-axis amplitudes
    ``a ~ N(0.1 l, 0.05 l)`` (Eq. 4.2; ``l`` the span of the shape's demonstrations along
    each axis, mm) and a direction ``v`` uniform in ``[-0.5, 0.5]^d``.
``push`` (Sec. 4.4.2)
    The same displacement (mm) applied once, at ``t_p = t_s tau`` with ``t_s ~ U[0, 1]``
    and ``tau`` the mean duration of the shape's demonstrations.
``cont-push`` (Sec. 4.4.3)
    A velocity ``v_p`` (mm/s, amplitudes ``N(0.5 v_bar, 0.25 v_bar)``, ``v_bar`` the mean
    speed over all demonstrations of all 30 shapes) added to the motion during
    ``[t_p, t_p + tau_d)``, ``tau_d = t_d tau``, ``t_d ~ U[0.1, 0.3]``.
``target`` (Sec. 4.4.4)
    The target moves with that velocity during that interval (same distributions).

Each draw also names the demonstration whose start, goal and recording serve as its
initial condition and ground truth (draw ``i`` uses demo ``i mod 7``). Each draw has
its own random stream, derived from ``(seed, shape, scenario, draw)``, so the first
draws of a plan with more draws, and the draws of one shape, never depend on what
else the plan holds. The plan always covers all 30 LASA shapes and the four
scenarios; a run may pick a subset, and its rows carry the hash of the whole plan.
Where Eq. (4.2) gives a negative amplitude it is kept (the push then points the other
way along that axis), as the thesis specifies a normal distribution.
"""

from __future__ import annotations

import functools
import hashlib
import json
import zlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mplearn._errors import MplearnValueError

__all__ = ["PLAN_VERSION", "SCENARIOS", "PerturbationPlan", "make_plan", "shape_statistics"]

PLAN_VERSION = 1
SCENARIOS = ("generalization", "push", "cont-push", "target")

#: Distribution parameters of Sec. 4.4, as fractions of l (displacements), v_bar
#: (velocities) and tau (timing).
DEFAULT_PARAMETERS = {
    "displacement_mean": 0.1, "displacement_std": 0.05,      # x l, Eq. (4.2)
    "velocity_mean": 0.5, "velocity_std": 0.25,              # x v_bar, Sec. 4.4.3
    "direction_low": -0.5, "direction_high": 0.5,            # Sec. 4.4.1
    "onset_low": 0.0, "onset_high": 1.0,                     # t_s, x tau, Sec. 4.4.2
    "duration_low": 0.1, "duration_high": 0.3,               # t_d, x tau, Sec. 4.4.3
}


@functools.cache
def _library_statistics() -> tuple[dict, float]:
    from mplearn.data import LASA_SHAPES, load_lasa
    per_shape, speeds = {}, []
    for shape in LASA_SHAPES:
        demos = load_lasa(shape)
        points = np.vstack([demo.x for demo in demos])
        per_shape[shape] = {"span": np.ptp(points, axis=0).tolist(),
                            "tau": float(np.mean([demo.duration for demo in demos])),
                            "n_demos": len(demos)}
        speeds.append(np.concatenate([np.linalg.norm(demo.v, axis=1) for demo in demos]))
    return per_shape, float(np.mean(np.concatenate(speeds)))


def shape_statistics(shape: str) -> dict:
    """``span`` l per axis (mm), mean duration ``tau`` (s), ``n_demos`` and ``v_bar`` (mm/s)."""
    per_shape, v_bar = _library_statistics()
    if shape not in per_shape:
        from mplearn.data import LASA_SHAPES
        raise MplearnValueError(f"unknown LASA shape {shape!r}; known shapes: {', '.join(LASA_SHAPES)}")
    return {**per_shape[shape], "v_bar": v_bar}


def _stream(seed: int, shape: str, scenario: str, draw: int) -> np.random.Generator:
    key = [int(seed), zlib.crc32(shape.encode()), SCENARIOS.index(scenario), int(draw)]
    return np.random.default_rng(np.random.SeedSequence(key))


def _draw(rng, scenario: str, stats: dict, p: dict, n_dims: int) -> tuple[np.ndarray, float, float]:
    if scenario in ("generalization", "push"):
        scale = np.asarray(stats["span"], dtype=float)
        mean, std = p["displacement_mean"], p["displacement_std"]
    else:
        scale = np.full(n_dims, stats["v_bar"])
        mean, std = p["velocity_mean"], p["velocity_std"]
    amplitude = rng.normal(mean * scale, std * scale)
    direction = rng.uniform(p["direction_low"], p["direction_high"], size=n_dims)
    while not np.linalg.norm(direction) > 0:  # measure zero; keeps the formula defined
        direction = rng.uniform(p["direction_low"], p["direction_high"], size=n_dims)
    offset = amplitude * direction / np.linalg.norm(direction)
    onset = 0.0 if scenario == "generalization" else rng.uniform(p["onset_low"], p["onset_high"]) * stats["tau"]
    length = (rng.uniform(p["duration_low"], p["duration_high"]) * stats["tau"]
              if scenario in ("cont-push", "target") else 0.0)
    return offset, float(onset), float(length)


@dataclass(frozen=True)
class PerturbationPlan:
    """A frozen set of perturbation draws for every (shape, scenario).

    Attributes
    ----------
    draws : int
        Draws per shape and scenario (100 in the thesis, Sec. 4.6).
    seed : int
    version : int
        :data:`PLAN_VERSION`; part of the hash.
    parameters : dict
        The distribution parameters (:data:`DEFAULT_PARAMETERS` unless changed).
    table : dict
        ``{(shape, scenario): dict of arrays}`` with ``demo`` (draws,), ``offset``
        (draws, d) in mm (displacements) or mm/s (velocities), ``onset`` and ``length``
        (draws,) in seconds.
    hash : str
        SHA-256 (first 16 hex digits) of version, seed, parameters and every drawn number.
    """

    draws: int
    seed: int
    version: int
    parameters: dict
    table: dict = field(repr=False)
    hash: str = ""

    def select(self, shape: str, scenario: str) -> dict:
        """The draws of one shape and scenario: ``demo``, ``offset``, ``onset``, ``length``."""
        if scenario not in SCENARIOS:
            raise MplearnValueError(f"unknown scenario {scenario!r}; known: {', '.join(SCENARIOS)}")
        if (shape, scenario) not in self.table:
            raise MplearnValueError(f"the plan has no shape {shape!r}")
        return self.table[(shape, scenario)]

    def to_json(self) -> dict:
        """A JSON-able description (parameters and hash, not the arrays)."""
        return {"version": self.version, "seed": self.seed, "draws": self.draws,
                "parameters": self.parameters, "hash": self.hash}


def _digest(version, seed, draws, parameters, table) -> str:
    sha = hashlib.sha256(json.dumps({"version": version, "seed": seed, "draws": draws,
                                     "parameters": parameters}, sort_keys=True).encode())
    for key in sorted(table):
        sha.update(repr(key).encode())
        for name in ("demo", "offset", "onset", "length"):
            sha.update(np.ascontiguousarray(table[key][name]).tobytes())
    return sha.hexdigest()[:16]


@functools.lru_cache(maxsize=8)
def _cached_plan(draws: int, seed: int, frozen_parameters: tuple) -> PerturbationPlan:
    from mplearn.data import LASA_SHAPES
    parameters = dict(frozen_parameters)
    table = {}
    for shape in LASA_SHAPES:
        stats = shape_statistics(shape)
        n_dims = len(stats["span"])
        for scenario in SCENARIOS:
            offsets, onsets, lengths = [], [], []
            for index in range(draws):
                offset, onset, length = _draw(_stream(seed, shape, scenario, index), scenario,
                                              stats, parameters, n_dims)
                offsets.append(offset)
                onsets.append(onset)
                lengths.append(length)
            entry = {"demo": np.arange(draws) % stats["n_demos"],
                     "offset": np.array(offsets).reshape(draws, n_dims),
                     "onset": np.array(onsets), "length": np.array(lengths)}
            for value in entry.values():
                value.setflags(write=False)
            table[(shape, scenario)] = entry
    digest = _digest(PLAN_VERSION, seed, draws, parameters, table)
    return PerturbationPlan(draws, seed, PLAN_VERSION, parameters, table, digest)


def make_plan(draws: int = 100, seed: int = 0, **parameters: Any) -> PerturbationPlan:
    """Draw the perturbation plan for all 30 LASA shapes and the four scenarios.

    Parameters
    ----------
    draws : int, default 100
        Parameter vectors per shape and scenario (Sec. 4.6).
    seed : int, default 0
    **parameters
        Overrides of :data:`DEFAULT_PARAMETERS` (e.g. ``displacement_mean=0.2``); any
        change changes the plan's hash.

    Returns
    -------
    PerturbationPlan
    """
    if isinstance(draws, bool) or int(draws) != draws or draws < 1:
        raise MplearnValueError(f"draws must be a positive integer, got {draws!r}")
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise MplearnValueError(f"seed must be a non-negative integer, got {seed!r}")
    unknown = set(parameters) - set(DEFAULT_PARAMETERS)
    if unknown:
        raise MplearnValueError(f"unknown plan parameters {sorted(unknown)}; known: {sorted(DEFAULT_PARAMETERS)}")
    merged = {**DEFAULT_PARAMETERS, **{k: float(v) for k, v in parameters.items()}}
    return _cached_plan(int(draws), int(seed), tuple(sorted(merged.items())))
