"""Hyperparameter constraints declared once per estimator and checked in one place.

The shape of scikit-learn's ``_parameter_constraints`` (``utils/_param_validation.py``),
small and raising :class:`~mplearn.MplearnValueError`, under a name of its own
(``_constraints``: scikit-learn's estimator checks read the other with its own
validator): an estimator lists, per parameter, what it accepts, and :meth:`mplearn._estimator.BaseEstimator.validate_params`
checks them all, then the relations between parameters (``_check_relations``)::

    _constraints = {
        "n_basis": [Interval(int, 2, None)],               # an integer >= 2
        "theta": [Interval(float, 0, 1, closed="neither")],  # a number in (0, 1)
        "forcing": [Options("elm", "gbf")],
        "patience": [Interval(int, 1, None), None],         # None is allowed
    }

A value is accepted when one entry accepts it; the message names the parameter, every
entry's description and the value.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mplearn._errors import MplearnValueError

__all__ = ["POSITIVE", "POSITIVE_SEQUENCE", "RANGE", "Check", "Interval", "Options", "validate"]


def _integer(value) -> bool:
    return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, (bool, np.bool_))


def _real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


@dataclass(frozen=True)
class Interval:
    """Numbers of ``kind`` (``int``: integers only; ``float``: any real) between ``low`` and ``high``.

    ``None`` leaves a side open-ended; ``closed`` says which bounds belong to the
    interval (``"both"``, ``"left"``, ``"right"``, ``"neither"``). Reals must be finite.
    """

    kind: type
    low: float | None
    high: float | None
    closed: str = "both"

    def accepts(self, value) -> bool:
        if not (_integer(value) if self.kind is int else _real(value) and np.isfinite(value)):
            return False
        low_ok = self.low is None or (value >= self.low if self.closed in ("both", "left") else value > self.low)
        high_ok = self.high is None or (value <= self.high if self.closed in ("both", "right") else value < self.high)
        return bool(low_ok and high_ok)

    def describe(self) -> str:
        noun = "an integer" if self.kind is int else "a number"
        left, right = self.closed in ("both", "left"), self.closed in ("both", "right")
        if self.high is None and self.low is not None:
            if (self.low == 0 and not left) or (self.kind is int and self.low == 1 and left):
                return "a positive integer" if self.kind is int else "a positive number"
            return f"{noun} {'>=' if left else '>'} {self.low:g}"
        if self.low is None and self.high is not None:
            return f"{noun} {'<=' if right else '<'} {self.high:g}"
        if self.low is None:
            return noun if self.kind is int else "a finite number"
        if left and right:
            return f"{noun} from {self.low:g} to {self.high:g}"
        return f"{noun} in {'[' if left else '('}{self.low:g}, {self.high:g}{']' if right else ')'}"


@dataclass(frozen=True, init=False)
class Options:
    """One of the given values (strings compared exactly)."""

    values: tuple

    def __init__(self, *values):
        object.__setattr__(self, "values", tuple(values))

    def accepts(self, value) -> bool:
        return isinstance(value, str) and value in self.values

    def describe(self) -> str:
        return f"one of {self.values}"


@dataclass(frozen=True)
class Check:
    """Anything ``test`` accepts, described as ``description`` (e.g. "a sequence of positive numbers")."""

    test: Callable[[object], bool]
    description: str

    def accepts(self, value) -> bool:
        return bool(self.test(value))

    def describe(self) -> str:
        return self.description


#: a finite number > 0
POSITIVE = Interval(float, 0, None, closed="neither")


def _is_range(value) -> bool:
    return (isinstance(value, (tuple, list)) and len(value) == 2 and all(_real(v) and np.isfinite(v) for v in value)
            and value[0] <= value[1])


#: ``(low, high)``: two finite numbers, ``low <= high``
RANGE = Check(_is_range, "(low, high) with finite low <= high")


def _is_positive_sequence(value) -> bool:
    return (not isinstance(value, (str, bytes)) and isinstance(value, (tuple, list, np.ndarray)) and len(value) > 0
            and all(POSITIVE.accepts(v) for v in value))


#: a non-empty sequence of finite numbers > 0
POSITIVE_SEQUENCE = Check(_is_positive_sequence, "a non-empty sequence of positive numbers")


def validate(owner: object, constraints: dict[str, list]) -> None:
    """Check ``owner``'s attributes against ``constraints`` (``{name: [entry, ...]}``).

    Raises
    ------
    MplearnValueError
        For the first parameter no entry accepts: ``"<name> must be <what>, got <value>"``.
    """
    for name, allowed in constraints.items():
        value = getattr(owner, name)
        if any(value is None if entry is None else entry.accepts(value) for entry in allowed):
            continue
        described = [("None" if entry is None else entry.describe()) for entry in allowed]
        raise MplearnValueError(f"{name} must be {' or '.join(described)}, got {value!r}")
