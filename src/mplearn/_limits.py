"""Resource limits checked before any large allocation, each liftable by the user.

A small input must never make mplearn exhaust memory or run for hours without saying so
first. Every size that a file, a URI or an option can set (decompressed array bytes, the
number of simulation steps, hidden neurons, ...) is compared with a named limit *before*
the work; the error names the limit and the environment variable that lifts it::

    MPLEARN_LIMIT_STEPS=5000000 mplearn dmp plot --model big.npz ...

The defaults are far above what the thesis's experiments need (LASA demonstrations have
1000 samples; the largest networks have a few hundred neurons) and far below what a
2-core laptop with a few GB can hold.
"""

from __future__ import annotations

import os

from mplearn._errors import MplearnValueError

__all__ = ["LIMITS", "limit", "check_limit", "limit_message"]

#: name -> (default, what it bounds)
LIMITS = {
    "ARRAY_BYTES": (1 << 30, "bytes of arrays decompressed from one .npz file"),
    "META_BYTES": (1 << 20, "bytes of JSON metadata in one model file"),
    "TEXT_BYTES": (128 << 20, "bytes of one CSV or JSON trajectory file"),
    "JSON_DEPTH": (64, "nesting depth of a JSON document"),
    "STEPS": (1_000_000, "time steps of one trajectory or rollout"),
    "DIMS": (64, "dimensions of a trajectory"),
    "N_BASIS": (1_000, "basis functions / hidden neurons of a DMP forcing term"),
    "N_HIDDEN": (2_000, "hidden neurons of a vector field or Lyapunov network"),
    "N_CANDIDATES": (1_000_000, "candidate constraint samples"),
    "ITERATIONS": (10_000, "iterations of an iterative command"),
    "TRIALS": (1_000, "independent trials of one command"),
    "ROLLOUTS": (100_000, "rollouts of one command"),
    "DRAWS": (100_000, "draws per shape and scenario of a benchmark"),
    "COMPONENTS": (200, "mixture components"),
    "JOBS": (256, "worker processes"),
}


def _variable(name: str) -> str:
    return f"MPLEARN_LIMIT_{name}"


def limit(name: str) -> int:
    """The current value of limit ``name`` (its default, or ``$MPLEARN_LIMIT_<name>``)."""
    default, _ = LIMITS[name]
    raw = os.environ.get(_variable(name))
    if raw is None:
        return default
    try:
        value = int(float(raw))
    except (ValueError, OverflowError):   # a word, nan, inf
        raise MplearnValueError(f"{_variable(name)} must be a whole number such as {default}, got {raw!r}") from None
    if value < 1:
        raise MplearnValueError(f"{_variable(name)} must be positive, got {raw!r}")
    return value


def limit_message(name: str, what, value) -> str:
    """``"<what> is <value>, above the limit of N <thing>; set MPLEARN_LIMIT_<name>=... to lift it"``.

    Without ``what`` the message starts ``"<value> is above"``.
    """
    bound, (_, thing) = limit(name), LIMITS[name]
    subject = f"{value} is" if what is None else f"{what} is {value},"
    return (f"{subject} above the limit of {bound} {thing}; "
            f"set {_variable(name)}={value} to lift it")


def check_limit(name: str, value, what: str):
    """Raise ``ValueError`` (see :func:`limit_message`) when ``value`` exceeds limit ``name``."""
    if value > limit(name):
        raise MplearnValueError(limit_message(name, what, value))
    return value
