"""Request bodies of the pad's API, validated by pydantic, with the bounds on work.

A 4xx answer names the field and what was wrong: NaN or infinite numbers, empty
strokes, times that do not increase, too many points or strokes, unknown libraries.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from mplearn._errors import MplearnValueError

__all__ = ["LIMITS", "SQLITE_INTEGERS", "CollectionIn", "DecomposeIn", "RecordingIn", "RecordingPatch", "RunIn", "Stroke"]

LIMITS = {
    "points": 20_000,          # samples of one recording (about 2.5 min at 120 Hz)
    "strokes": 500,            # pen-down strokes of one recording
    "duration_ms": 600_000,    # from first touch to last lift
    "coordinate_px": 100_000,  # |x|, |y| on the pad
    "recordings_per_run": 50,  # recordings a fit or bootstrap reads
    "iterations": 200,         # G of a bootstrap (Tab. 8.1 uses 100)
    "body_bytes": 8_000_000,   # request body
}

#: SQLite's INTEGER, a signed 64-bit number: an id outside it is refused (422), never a 500.
SQLITE_INTEGERS = {"ge": -(2 ** 63), "le": 2 ** 63 - 1}

Number = Annotated[float, Field(allow_inf_nan=False)]
Coordinate = Annotated[float, Field(allow_inf_nan=False, ge=-LIMITS["coordinate_px"],
                                    le=LIMITS["coordinate_px"])]
Pressure = Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=1.0)]


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Stroke(_Body):
    """One pen-down stroke: times in ms (strictly increasing), positions in CSS px, y down."""

    t: list[Number] = Field(min_length=1, max_length=LIMITS["points"])
    x: list[Coordinate] = Field(min_length=1, max_length=LIMITS["points"])
    y: list[Coordinate] = Field(min_length=1, max_length=LIMITS["points"])
    p: list[Pressure] | None = Field(None, max_length=LIMITS["points"],
                                     description="pressure in [0, 1] where the device gives it")
    pointer: Literal["mouse", "pen", "touch"] = "mouse"

    @model_validator(mode="after")
    def _consistent(self):
        lengths = {"t": len(self.t), "x": len(self.x), "y": len(self.y)}
        if self.p is not None:
            lengths["p"] = len(self.p)
        if len(set(lengths.values())) != 1:
            raise MplearnValueError(f"t, x, y (and p) must have one length each, got {lengths}")
        bad = next((i for i in range(1, len(self.t)) if self.t[i] <= self.t[i - 1]), None)
        if bad is not None:
            raise MplearnValueError(f"t must be strictly increasing; sample {bad} at {self.t[bad]} ms "
                                    f"follows {self.t[bad - 1]} ms")
        return self


class RecordingIn(_Body):
    """A recording: its strokes in the order they were drawn."""

    label: str = Field("", max_length=80)
    strokes: list[Stroke] = Field(min_length=1, max_length=LIMITS["strokes"])

    @model_validator(mode="after")
    def _bounded(self):
        n = sum(len(stroke.t) for stroke in self.strokes)
        if n > LIMITS["points"]:
            raise MplearnValueError(f"a recording may hold at most {LIMITS['points']} points, got {n}")
        if n < 2:
            raise MplearnValueError("a recording needs at least 2 points")
        for k in range(1, len(self.strokes)):
            if self.strokes[k].t[0] <= self.strokes[k - 1].t[-1]:
                raise MplearnValueError(f"stroke {k} starts at {self.strokes[k].t[0]} ms, not after stroke "
                                        f"{k - 1} ends ({self.strokes[k - 1].t[-1]} ms)")
        duration = self.strokes[-1].t[-1] - self.strokes[0].t[0]
        if duration > LIMITS["duration_ms"]:
            raise MplearnValueError(f"a recording may last at most {LIMITS['duration_ms']} ms, got {duration:g}")
        points = {(x, y) for stroke in self.strokes for x, y in zip(stroke.x, stroke.y)}
        if len(points) < 2:
            raise MplearnValueError("the recording does not move: all its points coincide")
        return self


class RecordingPatch(_Body):
    """A new label and/or another collection for a recording; at least one of them."""

    label: str | None = Field(None, max_length=80)
    collection_id: int | None = Field(None, **SQLITE_INTEGERS)

    @model_validator(mode="after")
    def _something(self):
        if self.label is None and self.collection_id is None:
            raise MplearnValueError("give a label, a collection_id or both")
        return self


class CollectionIn(_Body):
    name: str = Field(min_length=1, max_length=80, pattern=r"^[^\x00-\x1f]+$")


class DecomposeIn(_Body):
    """``library``: ``mjm7``, ``mjm51`` or ``lib:<id>`` (a learned library of this store)."""

    library: str = Field("mjm51", pattern=r"^(mjm7|mjm51|lib:[0-9]{1,12})$")
    criterion: Literal["mpe", "pmse", "area", "parallel"] = "pmse"


class RunIn(_Body):
    """A background run on a collection: a bootstrap (Ch. 8) or a fit of an NiVF or a DMP."""

    kind: Literal["bootstrap", "nivf", "dmp"]
    iterations: int = Field(30, ge=1, le=LIMITS["iterations"])
    seed: int = Field(0, ge=0, le=2**31 - 1)
    lyapunov: Literal["quadratic", "pquadratic", "elm"] = "pquadratic"
    name: str = Field("", max_length=80)
