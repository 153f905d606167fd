"""Per-drone status: flying, landed, crashed or diverged, with the time and the cause.

The vehicle kernels write the status arrays in place; the simulation turns every
change into a :class:`StatusEvent` after each tick. A crashed or diverged drone is
frozen at its last finite state and skipped by every later stage, so a NaN never
reaches its neighbours. A state beyond :data:`MAX_DISTANCE_M` from the origin or
faster than :data:`MAX_SPEED_M_S` is a numerical blow-up too (a drone of a microgram,
a step far too long): diverged as well, so nothing absurd is recorded.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from aeroswarm.core.kernel import kernel


class Status(IntEnum):
    """What a drone is doing. Values ≥ ``CRASHED`` are final."""

    FLYING = 0
    LANDED = 1
    CRASHED = 2
    DIVERGED = 3


class Cause(IntEnum):
    """Why the status last changed (``StatusArrays.value`` holds the number it names)."""

    NONE = 0
    TOUCHDOWN = 1  # value: vertical speed at contact [m/s]
    GROUND_IMPACT = 2  # value: vertical speed at contact [m/s]
    NON_FINITE_STATE = 3  # value: unused
    LIFTOFF = 4  # value: unused
    COMMANDED = 5  # set from Python (e.g. disarmed by the user)
    BUILDING_IMPACT = 6  # value: index of the building
    TOO_FAR = 7  # value: distance from the origin [m]
    TOO_FAST = 8  # value: speed [m/s]


MAX_DISTANCE_M = 1e6
"""A drone farther than this from the origin [m] has diverged."""

MAX_SPEED_M_S = 1e4
"""A drone faster than this [m/s] has diverged."""


CAUSE_TEXT = {
    Cause.NONE: "",
    Cause.TOUCHDOWN: "touched down at {value:.2f} m/s",
    Cause.GROUND_IMPACT: "hit the ground at {value:.2f} m/s",
    Cause.NON_FINITE_STATE: "state became NaN or infinite; drone stopped at its last finite state",
    Cause.LIFTOFF: "lifted off",
    Cause.COMMANDED: "set by the user",
    Cause.BUILDING_IMPACT: "hit building {value:.0f}",
    Cause.TOO_FAR: f"flew {{value:.3g}} m from the origin (more than {MAX_DISTANCE_M:.0e} m): "
    "numerical blow-up; drone stopped at its last state within bounds",
    Cause.TOO_FAST: f"reached {{value:.3g}} m/s (more than {MAX_SPEED_M_S:.0e} m/s): "
    "numerical blow-up; drone stopped at its last state within bounds",
}


class StatusArrays(NamedTuple):
    """Status of every drone of a group; written in place by the kernels."""

    code: np.ndarray  # (N,) int8, a Status
    time: np.ndarray  # (N,) float64, sim time of the last change [s]
    cause: np.ndarray  # (N,) int8, a Cause
    value: np.ndarray  # (N,) float64, the number the cause refers to

    @classmethod
    def create(cls, n: int, initial: Status = Status.FLYING) -> StatusArrays:
        return cls(
            code=np.full(n, int(initial), dtype=np.int8),
            time=np.zeros(n),
            cause=np.zeros(n, dtype=np.int8),
            value=np.zeros(n),
        )

    def count(self, status: Status) -> int:
        return int(np.count_nonzero(self.code == int(status)))

    def active(self) -> np.ndarray:
        """Boolean mask of drones still simulated (flying or landed)."""
        return self.code < int(Status.CRASHED)


@dataclass(frozen=True)
class StatusEvent:
    """One status change of one drone."""

    time: float
    group: str
    drone: int
    status: str
    cause: str

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self) -> str:
        return f"t={self.time:.3f} s  {self.group}[{self.drone}] {self.status}: {self.cause}"


def status_events(group: str, previous: np.ndarray, status: StatusArrays) -> list[StatusEvent]:
    """Events for every drone whose status code differs from ``previous``."""
    changed = np.flatnonzero(previous != status.code)
    events = []
    for drone in changed:
        cause = Cause(int(status.cause[drone]))
        events.append(
            StatusEvent(
                time=float(status.time[drone]),
                group=group,
                drone=int(drone),
                status=Status(int(status.code[drone])).name.lower(),
                cause=CAUSE_TEXT[cause].format(value=float(status.value[drone])),
            )
        )
    return events


# -- the transitions every vehicle kernel applies after a physics step --------------------

_FLYING = int(Status.FLYING)
_LANDED = int(Status.LANDED)
_CRASHED = int(Status.CRASHED)
_DIVERGED = int(Status.DIVERGED)
_TOUCHDOWN = int(Cause.TOUCHDOWN)
_GROUND_IMPACT = int(Cause.GROUND_IMPACT)
_NON_FINITE = int(Cause.NON_FINITE_STATE)
_LIFTOFF = int(Cause.LIFTOFF)
_NONE = int(Cause.NONE)
_TOO_FAR = int(Cause.TOO_FAR)
_TOO_FAST = int(Cause.TOO_FAST)
_MAX_DISTANCE_SQ = MAX_DISTANCE_M**2
_MAX_SPEED_SQ = MAX_SPEED_M_S**2


@kernel(inline="always")
def divergence(distance_sq: float, speed_sq: float, total: float) -> int:
    """The Cause of a diverged state, ``NONE`` for a sound one, from its squared distance
    from the origin [m²], its squared speed [m²/s²] and the sum of all its entries (NaN
    or infinite when one is)."""
    if distance_sq <= _MAX_DISTANCE_SQ and speed_sq <= _MAX_SPEED_SQ and math.isfinite(total):
        return _NONE
    if not math.isfinite(distance_sq + speed_sq + total):
        return _NON_FINITE
    return _TOO_FAR if distance_sq > _MAX_DISTANCE_SQ else _TOO_FAST


@kernel(inline="always")
def mark_diverged(
    i, status_code, status_time, status_cause, status_value, time, cause, distance_sq, speed_sq
) -> None:
    """Drone ``i``'s state diverged at ``time`` [s] for ``cause`` (the caller restored its
    last sound one): it is diverged and frozen from now on."""
    status_code[i] = _DIVERGED
    status_time[i] = time
    status_cause[i] = cause
    if cause == _TOO_FAR:
        status_value[i] = math.sqrt(distance_sq)
    elif cause == _TOO_FAST:
        status_value[i] = math.sqrt(speed_sq)
    else:
        status_value[i] = 0.0


@kernel(inline="always")
def touch_ground(
    i, impact_speed, crash_speed, status_code, status_time, status_cause, status_value, time
):
    """Contact with the ground: a flying drone lands, or crashes above ``crash_speed``.

    Returns False when the drone crashed (it is frozen from now on).
    """
    if status_code[i] != _FLYING:
        return status_code[i] != _CRASHED
    status_time[i] = time
    status_value[i] = impact_speed
    if impact_speed > crash_speed:
        status_code[i] = _CRASHED
        status_cause[i] = _GROUND_IMPACT
        return False
    status_code[i] = _LANDED
    status_cause[i] = _TOUCHDOWN
    return True


@kernel(inline="always")
def lift_off(i, status_code, status_time, status_cause, status_value, time) -> None:
    """A landed drone that left the ground flies again."""
    if status_code[i] == _LANDED:
        status_code[i] = _FLYING
        status_time[i] = time
        status_cause[i] = _LIFTOFF
        status_value[i] = 0.0
