"""Decompositions here or on a Dask cluster: the unit of work of a bootstrapping iteration.

One iteration decomposes every demonstration under the cycle's rule and, in the compact
cycle, again at each via-point budget: independent tasks of a fraction of a second to a
few seconds each. :func:`decompose_all` runs them in this process or, given a Dask
client, across the cluster's workers (in order either way), so a corpus of hundreds of
words is a matter of workers; :func:`connect` opens that client from an address.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mplearn._errors import MplearnValueError

if TYPE_CHECKING:
    from mplearn.decompose import Decomposer, Decomposition

__all__ = ["connect", "decompose_all"]


def connect(scheduler: str) -> Any:
    """A ``dask.distributed.Client`` of the scheduler at ``scheduler`` (``tcp://host:8786``).

    Raises
    ------
    MplearnValueError
        When dask.distributed is missing or the scheduler cannot be reached in 10 s.
    """
    try:
        from dask.distributed import Client
    except ImportError as error:  # pragma: no cover
        raise MplearnValueError("--scheduler needs dask[distributed] installed") from error
    try:
        return Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:
        raise MplearnValueError(f"cannot reach the Dask scheduler at {scheduler!r}: {error}") from None


def _decompose(task: tuple[Decomposer, np.ndarray]) -> Decomposition:
    decomposer, path = task
    return decomposer.fit(path).result_


def decompose_all(tasks: Sequence[tuple[Decomposer, np.ndarray]], client: Any = None) -> list[Decomposition]:
    """``decomposer.fit(path).result_`` for every ``(decomposer, path)``, in order.

    Parameters
    ----------
    tasks : sequence of (Decomposer, ndarray (n_steps, 2))
    client : dask.distributed.Client, optional
        Run the tasks on its workers (each decomposer travels with its library);
        default: here, one after the other.

    Returns
    -------
    list of Decomposition
    """
    if client is None:
        return [_decompose(task) for task in tasks]
    return client.gather(client.map(_decompose, list(tasks), pure=False))
