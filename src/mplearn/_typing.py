"""Type aliases of mplearn's public signatures (see ``py.typed``)."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Protocol, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["ArrayLike", "FloatArray", "LyapunovFunction", "PathLike", "Seed", "VectorField"]

#: a file path as ``open`` takes it
PathLike = Union[str, "os.PathLike[str]"]
#: an array of floats, e.g. positions of shape (n_steps, n_dims)
FloatArray = NDArray[np.float64]
#: a batched vector field: states (n, d) -> velocities (n, d)
VectorField = Callable[[np.ndarray], ArrayLike]
#: what seeds the random draws of an estimator (``random_state``): an integer, a numpy
#: Generator (drawn from), or None (fresh entropy)
Seed = int | np.integer | np.random.Generator | None


class LyapunovFunction(Protocol):
    """A Lyapunov candidate ``L`` of positions relative to the target (Sec. 3.4)."""

    def value(self, x: ArrayLike) -> np.ndarray:
        """``L(x)``, shape (n,), for ``x`` (n, d)."""

    def gradient(self, x: ArrayLike) -> np.ndarray:
        """``grad L(x)``, shape (n, d)."""
