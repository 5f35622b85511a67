"""Participants of the benchmark: the trained-module interface and the registry (Sec. 4.2).

A *participant* is a factory ``factory(demos, *, dt, random_state) -> Module`` that
trains on the demonstrations of one shape (a list of :class:`~mplearn.Trajectory`,
LASA: millimetres, goal at the origin) and returns a trained *module*. A module is
driven by the simulation of Fig. 4.1 through two methods, batched over draws:

``start(x0, target, dt) -> state``
    ``x0`` and ``target`` of shape ``(n, d)``; ``state`` is the module's own rollout
    state (never stored on the module, which stays immutable).
``step(state, x, target, t, dt) -> (v, done)``
    Given the feedback of Fig. 4.1 (current positions ``x`` and targets, shape
    ``(n, d)``, time ``t`` in seconds), return the velocity command ``v`` ``(n, d)``
    (mm/s); the simulation integrates ``x + dt v`` (Eq. 4.1). ``done`` ``(n,)`` says
    which motions have finished.

Two kinds are provided: :class:`VectorFieldModule` wraps a first-order system
``x -> v``, batched ``(n, d) -> (n, d)``, with the run-time control of Alg. 4.3
(position relative to the target, optional projection onto a workspace box, stop when
``||v|| < tolerance`` after ``min_steps`` steps); :class:`SteppingModule` is the base of
time-dependent or second-order generators (DMP, ProMP), which return the velocity that
takes ``x`` to their next position.

Third parties plug in without editing mplearn: a participant name may be an import
path ``package.module:factory``, or a name registered in the entry-point group
``mplearn.participants`` (``[project.entry-points."mplearn.participants"]``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from typing import Any, TypeVar

import numpy as np

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._typing import ArrayLike, VectorField

__all__ = ["Module", "VectorFieldModule", "SteppingModule", "ParticipantUnavailable",
           "BUILTIN_PARTICIPANTS", "register", "resolve", "available_participants",
           "participant_names"]


F = TypeVar("F", bound=Callable[..., Any])


def _available_if(check: Callable[[], object]) -> Callable[[F], F]:
    """Mark a participant factory with ``check``, which raises ImportError when its implementation
    (an optional package) cannot be imported; :func:`resolve` calls it before listing the factory."""
    def mark(factory: F) -> F:
        factory.check_available = check  # type: ignore[attr-defined]
        return factory
    return mark


class Module:
    """A trained module (abstract): ``start`` then ``step`` until every draw is done."""

    kind = "module"

    def start(self, x0: np.ndarray, target: np.ndarray, dt: float) -> Any:
        raise NotImplementedError

    def step(self, state: Any, x: np.ndarray, target: np.ndarray, t: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError


class VectorFieldModule(Module):
    """A first-order dynamical system ``v = f(x - g)`` with the control of Alg. 4.3.

    Parameters
    ----------
    field : callable, (n, d) -> (n, d)
        Velocity (mm/s) at positions relative to the target (mm).
    tolerance : float, default 1
        ``epsilon`` of Alg. 4.3 (mm/s): the motion stops when ``||v|| < tolerance``...
    min_steps : int, default 40
        ...but not during the first ``min_steps`` steps.
    workspace : (low, high), optional
        A box (relative to the target) onto whose border positions outside it are
        projected before ``field`` is called (Alg. 4.3, lines 2-4).
    """

    kind = "first-order"

    def __init__(self, field: VectorField, tolerance: float = 1.0, min_steps: int = 40,
                 workspace: tuple[ArrayLike, ArrayLike] | None = None):
        self.field = field
        self.tolerance = float(tolerance)
        self.min_steps = int(min_steps)
        self.workspace = None if workspace is None else tuple(np.asarray(b, dtype=float) for b in workspace)

    def start(self, x0: np.ndarray, target: np.ndarray, dt: float) -> dict[str, int]:
        return {"step": 0}

    def step(self, state: dict[str, int], x: np.ndarray, target: np.ndarray, t: float, dt: float) -> tuple[np.ndarray,
             np.ndarray]:
        relative = np.asarray(x, dtype=float) - target
        if self.workspace is not None:
            relative = np.clip(relative, self.workspace[0], self.workspace[1])
        v = np.array(self.field(relative), dtype=float).reshape(relative.shape)
        state["step"] += 1
        done = np.zeros(len(v), dtype=bool)
        if state["step"] > self.min_steps:
            done = np.linalg.norm(v, axis=1) < self.tolerance
            v[done] = 0.0
        return v, done


class SteppingModule(Module):
    """Base of time-dependent / second-order generators; subclasses implement both methods."""

    kind = "stepping"


class ParticipantUnavailable(MplearnValueError):
    """A participant whose implementation cannot be imported (yet)."""


@dataclass(frozen=True)
class _Entry:
    path: str
    description: str


#: Stable names of the built-in participants and the factories behind them.
BUILTIN_PARTICIPANTS: dict[str, _Entry] = {
    "nivf-p": _Entry("mplearn.benchmark._adapters:nivf_p", "NiVF with the P-quadratic Lyapunov candidate L_P (Ch. 3)"),
    "nivf-elm": _Entry("mplearn.benchmark._adapters:nivf_elm", "NiVF with the learned Lyapunov candidate L_ELM (Ch. 3)"),
    "seds": _Entry("mplearn.benchmark._adapters:seds", "SEDS (Khansari-Zadeh & Billard 2011)"),
    "dmp": _Entry("mplearn.benchmark._adapters:dmp", "DMP, Ijspeert et al. 2013 transformation system (Eq. 2.3)"),
    "dmp2": _Entry("mplearn.benchmark._adapters:dmp2", "DMP2, Park et al. 2008 transformation system (Eq. 2.5)"),
    "tpgmm": _Entry("mplearn.benchmark._baselines:tpgmm", "TP-GMM (Calinon et al. 2013): start and goal frames, variable-stiffness spring-damper"),
    "promp": _Entry("mplearn.benchmark._baselines:promp", "ProMP (Paraschos et al. 2013) via movement_primitives"),
    "gmr": _Entry("mplearn.benchmark._baselines:gmr", "GMR dynamical system (gmr package), no stability guarantee"),
    "clfdm": _Entry("mplearn.benchmark._baselines:clfdm", "CLF-DM (Khansari-Zadeh & Billard 2014): GMR + control Lyapunov correction"),
    "linear": _Entry("mplearn.benchmark._baselines:linear", "stable linear system v = -A x (least squares)"),
    "elm": _Entry("mplearn.benchmark._baselines:elm", "plain ELM vector field, no stability constraints"),
}

_registered: dict[str, _Entry] = {}


def register(name: str, factory_path: str, description: str = "") -> None:
    """Register a participant ``name`` for the factory at ``package.module:factory``."""
    if not isinstance(name, str) or not name or "," in name:
        raise MplearnValueError(f"participant name must be a non-empty string without commas, got {name!r}")
    if ":" not in factory_path:
        raise MplearnValueError(f"factory_path must look like 'package.module:factory', got {factory_path!r}")
    _registered[name] = _Entry(factory_path, description)


def _entry_points() -> dict:
    try:
        return {ep.name: ep for ep in metadata.entry_points(group="mplearn.participants")}
    except Exception:  # broken metadata of some installed distribution
        return {}


def _import(path: str):
    module_name, _, attribute = path.partition(":")
    module = importlib.import_module(module_name)
    factory = module
    for part in attribute.split("."):
        factory = getattr(factory, part)
    if not callable(factory):
        raise MplearnTypeError(f"{path} is not callable")
    return factory


def participant_names() -> list[str]:
    """Every known name: built-in, registered and entry points (importable or not)."""
    return list(dict.fromkeys([*BUILTIN_PARTICIPANTS, *_registered, *_entry_points()]))


def _probe(name: str):
    """The factory behind ``name``; raises ImportError/AttributeError if it cannot be loaded."""
    if name in _registered:
        return _import(_registered[name].path)
    if name in BUILTIN_PARTICIPANTS:
        factory = _import(BUILTIN_PARTICIPANTS[name].path)
        check = getattr(factory, "check_available", None)
        if check is not None:
            check()
        return factory
    entry_points = _entry_points()
    if name in entry_points:
        return entry_points[name].load()
    if ":" in name:
        return _import(name)
    raise KeyError(name)


def available_participants() -> dict[str, str]:
    """``{name: description}`` of the participants whose implementation imports now."""
    found = {}
    for name in participant_names():
        try:
            _probe(name)
        except Exception:
            continue
        entry = BUILTIN_PARTICIPANTS.get(name) or _registered.get(name)
        found[name] = entry.description if entry else "plug-in (entry point)"
    return found


def resolve(name: str) -> Callable[..., Any]:
    """The factory of a participant name or ``package.module:factory`` import path.

    Raises
    ------
    ParticipantUnavailable
        When the name is unknown or its implementation cannot be imported; the message
        lists the available participants.
    """
    if not isinstance(name, str) or not name.strip():
        raise MplearnValueError(f"participant name must be a non-empty string, got {name!r}")
    name = name.strip()
    try:
        return _probe(name)
    except KeyError:
        reason = "unknown participant"
    except (ImportError, AttributeError, TypeError) as error:
        reason = f"not importable ({' '.join(str(error).split()) or type(error).__name__})"
    raise ParticipantUnavailable(
        f"participant {name!r}: {reason}; available: {', '.join(available_participants()) or 'none'}"
        " (or give an import path package.module:factory)")
