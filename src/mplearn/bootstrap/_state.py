"""The bootstrapped library: primitives with their DMPs and per-primitive state (Sec. 8.2).

:class:`BootstrapLibrary` pairs a :class:`mplearn.decompose.PrimitiveLibrary` (what the
decomposition sees: normalised paths) with, per primitive, the DMP that generates its
path (``None`` for the straight primitive, whose forcing term is ``f = 0``) and its
state: ``usage`` (segments of decompositions that used it, summed over iterations),
``age`` (iterations it has been in the library), ``life`` (the life counter gamma of
Sec. 8.2.3) and ``n_chunks`` (training chunks it has learned).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from mplearn._errors import MplearnValueError
from mplearn._persist import Persistent, pack, unpack
from mplearn._typing import ArrayLike
from mplearn.decompose import Primitive, PrimitiveLibrary
from mplearn.dmp import DMP

__all__ = ["BootstrapLibrary", "PrimitiveState", "STRAIGHT"]

STRAIGHT = "line"
#: A bootstrapped library is saved as a primitive library (plus its DMPs and counters).
_KIND = "PrimitiveLibrary"
_BOOTSTRAP = "bootstrap"
_HEADER = ("format", "version", "kind")


@dataclass
class PrimitiveState:
    """Book-keeping of one primitive: usage count, age, life counter, chunks learned."""

    usage: int = 0
    age: int = 0
    life: int = 1
    n_chunks: int = 0
    created: int = 0


_STATE_FIELDS = tuple(PrimitiveState.__dataclass_fields__)


class BootstrapLibrary(Persistent):
    """A primitive library that learns: paths, DMPs and per-primitive state.

    Parameters
    ----------
    precision : float, default 40
        ``p`` of the decomposition (Sec. 7.2.3): ``1 / epsilon`` with the error margin
        ``epsilon = 0.025`` of Tab. 8.1. Saved with the library, so that ``mplearn
        decompose --library FILE`` decomposes at the precision it was learned at.
    n_points : int, default 201
        Points of each stored normalised path.

    Notes
    -----
    A new library holds only the straight primitive ``"line"`` (Eq. 5.1 with f = 0),
    which is never deleted and never refined.
    """

    _KIND = _KIND

    def __init__(self, precision: float = 40.0, n_points: int = 201):
        self.primitives = PrimitiveLibrary(precision=precision, name="bootstrapped")
        self.dmps: dict[str, DMP | None] = {}
        self.state: dict[str, PrimitiveState] = {}
        self.n_created = 0
        line = np.column_stack([np.linspace(0.0, 1.0, n_points), np.zeros(n_points)])
        self.primitives.add(line, STRAIGHT, {"source": "straight", "f": 0})
        self.dmps[STRAIGHT] = None
        self.state[STRAIGHT] = PrimitiveState(life=1)

    # ------------------------------------------------------------ contents
    def __len__(self) -> int:
        return len(self.primitives)

    def __contains__(self, id) -> bool:
        return id in self.primitives

    @property
    def ids(self) -> list[str]:
        return self.primitives.ids

    def new_id(self) -> str:
        self.n_created += 1
        return f"mp{self.n_created}"

    def set(self, id: str, path: ArrayLike, dmp: DMP, iteration: int = 0, n_chunks: int = 0) -> None:
        """Add primitive ``id`` (or replace its path after a refinement)."""
        if id == STRAIGHT:
            raise MplearnValueError("the straight primitive cannot be replaced")
        fresh = id not in self.primitives
        self.primitives.add(Primitive(id, path, {"source": "bootstrap"}), replace=True)
        self.dmps[id] = dmp
        if fresh:
            self.state[id] = PrimitiveState(created=int(iteration))
        self.state[id].n_chunks += int(n_chunks)

    def remove(self, id: str) -> None:
        if id == STRAIGHT:
            raise MplearnValueError("the straight primitive is never deleted")
        self.primitives.remove(id)
        del self.dmps[id], self.state[id]

    def consolidate(self, ids: Sequence[str], used: dict) -> list[str]:
        """Step (5) of Fig. 8.1 (Sec. 8.2.3): age, usage and the life counter gamma.

        Each primitive of ``ids`` (those the decomposition saw) ages by one iteration;
        one that the decomposition used gains ``used[id]`` uses and one life, one it did
        not use loses a life and is deleted when its counter falls below 1, except the
        straight primitive, which is never deleted.

        Returns
        -------
        list of str
            The deleted primitives.
        """
        deleted = []
        for id in ids:
            state = self.state[id]
            state.age += 1
            if id in used:
                state.usage += used[id]
                state.life += 1
                continue
            state.life -= 1
            if state.life < 1 and id != STRAIGHT:
                self.remove(id)
                deleted.append(id)
        return deleted

    def snapshot(self) -> PrimitiveLibrary:
        """A copy of the paths with the state in each primitive's metadata (for decomposing, saving)."""
        out = PrimitiveLibrary(precision=self.primitives.precision, name="bootstrapped")
        for p in self.primitives:
            out.add(p.with_metadata({**p.metadata, **asdict(self.state[p.id])}))
        return out

    def table(self) -> list[dict]:
        """One row per primitive: ``{"id", "usage", "age", "life", "n_chunks", "created"}``."""
        return [{"id": id, **asdict(self.state[id])} for id in self.ids]

    def copy(self) -> BootstrapLibrary:
        import copy
        return copy.deepcopy(self)

    # ------------------------------------------------------------ persistence
    def _to_document(self) -> tuple[dict, dict]:
        """The library as a :class:`~mplearn.decompose.PrimitiveLibrary` document with its DMPs.

        The file is a regular primitive library (versioned mplearn format, one ``.npz``,
        no pickle): :func:`mplearn.decompose.load_library` and ``mplearn decompose
        --library FILE`` read its paths, precision and per-primitive state (in each
        primitive's metadata). It also holds every DMP's own versioned document (its
        metadata in the primitive's entry, its arrays under ``dmp<i>/``), so :meth:`load`
        restores a library that can be bootstrapped further.
        """
        snapshot = self.snapshot()
        entries, arrays = [], {}
        for i, p in enumerate(snapshot):
            arrays[f"path_{i}"] = p.path
            entry = {"id": p.id, "metadata": p.metadata, "dmp": None}
            dmp = self.dmps[p.id]
            if dmp is not None:
                meta, dmp_arrays = unpack(dmp.to_arrays(), "DMP")
                entry["dmp"] = {k: v for k, v in meta.items() if k not in _HEADER}
                arrays.update({f"dmp{i}/{k}": v for k, v in dmp_arrays.items()})
            entries.append(entry)
        meta = {"name": snapshot.name, "precision": snapshot.precision, "primitives": entries,
                _BOOTSTRAP: {"n_created": self.n_created}}
        return meta, arrays

    @classmethod
    def _check_kind(cls, meta: dict, source: str) -> None:
        if _BOOTSTRAP not in meta:
            raise MplearnValueError(f"{source} is a primitive library without DMPs, not a bootstrapped one; "
                                    "it can be decomposed with but not bootstrapped further")

    @classmethod
    def _from_document(cls, meta: dict, arrays: dict) -> BootstrapLibrary:
        """A library written by :meth:`save`; fails clearly on a corrupt or foreign file."""
        library = cls(precision=meta["precision"])
        library.n_created = int(meta[_BOOTSTRAP]["n_created"])
        for i, entry in enumerate(meta["primitives"]):
            id = entry["id"]
            state = PrimitiveState(**{k: entry["metadata"][k] for k in _STATE_FIELDS})
            if id == STRAIGHT:
                library.state[STRAIGHT] = state
                continue
            prefix = f"dmp{i}/"
            dmp_arrays = {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}
            library.primitives.add(Primitive(id, arrays[f"path_{i}"], {"source": "bootstrap"}))
            library.dmps[id] = DMP.from_arrays(pack("DMP", entry["dmp"], dmp_arrays))
            library.state[id] = state
        return library

    def __repr__(self) -> str:
        return f"BootstrapLibrary(n_primitives={len(self)})"
