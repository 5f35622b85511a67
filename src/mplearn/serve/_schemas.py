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

    # the samples are counted once, over the whole recording (RecordingIn); the body's size bounds each list
    t: list[Number]
    x: list[Coordinate]
    y: list[Coordinate]
    p: list[Pressure] | None = Field(None, description="pressure in [0, 1] where the device gives it")
    pointer: Literal["mouse", "pen", "touch"] = "mouse"

    @model_validator(mode="after")
    def _consistent(self):
        lengths = {"t": len(self.t), "x": len(self.x), "y": len(self.y)}
        if self.p is not None:
            lengths["p"] = len(self.p)
        if len(set(lengths.values())) != 1:
            raise MplearnValueError(f"t, x, y (and p) must have one length each, got {lengths}")
        if not self.t:
            raise MplearnValueError("a stroke needs at least 1 sample")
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
            raise MplearnValueError(f"this recording has {n} samples, more than the {LIMITS['points']} one "
                                    "recording may hold (about 2.5 minutes of drawing): save it in parts")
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
    """``library``: ``mjm7``, ``mjm51`` or ``lib:<id>`` (a learned library of this store);
    ``precision`` p (default the library's) and at most one stop rule besides the thesis's
    intersection test: ``max_error`` (a fraction of the drawing's size) or ``via_points``
    (a budget: the least PMSE with at most this many)."""

    library: str = Field("mjm51", pattern=r"^(mjm7|mjm51|lib:[0-9]{1,12})$")
    criterion: Literal["mpe", "pmse", "area", "parallel"] = "pmse"
    precision: float | None = Field(None, gt=0, le=1000, allow_inf_nan=False)
    max_error: float | None = Field(None, gt=0, le=1, allow_inf_nan=False)
    via_points: int | None = Field(None, ge=2, le=1000)

    @model_validator(mode="after")
    def _one_rule(self):
        if self.max_error is not None and self.via_points is not None:
            raise MplearnValueError("give at most one stop rule: max_error or via_points")
        return self

    def settings(self) -> dict:
        """The decomposer's settings besides the library, as :func:`decompose_recording` takes them."""
        return self.model_dump(exclude={"library"})


class RunIn(_Body):
    """A background run on a collection: a bootstrap (Ch. 8) or a fit of an NiVF or a DMP,
    on all its recordings or (``label``) those of one label."""

    kind: Literal["bootstrap", "nivf", "dmp"]
    label: str | None = Field(None, max_length=80)
    iterations: int = Field(30, ge=1, le=LIMITS["iterations"])
    seed: int = Field(0, ge=0, le=2**31 - 1)
    lyapunov: Literal["quadratic", "pquadratic", "elm"] = "pquadratic"
    name: str = Field("", max_length=80)
