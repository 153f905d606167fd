"""What the path manager's state machines share: the states of a drone's route, the
half-plane test and the writers of the path a drone follows (Numba helpers).

The switching rule is the book's (Beard & McLain 2012, ch. 11): a drone passes a point
r in direction n when it enters the half-plane H(r, n) = {p : (p − r)ᵀ n ≥ 0}.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import Literal

from aeroswarm.core.kernel import kernel
from aeroswarm.guidance.paths import PathKind

End = Literal["hold", "loop", "continue"]
ENDS: tuple[End, ...] = ("hold", "loop", "continue")


class ManagerState(IntEnum):
    """Where a drone is on its route (``PathManager.state``)."""

    LINE = 0  # lines, fillets: the leg into the target waypoint; Dubins: the line z1 → z2
    FILLET = 1  # the fillet at the target waypoint
    START_ARC_LONG = 2  # Dubins start circle, arc > π: not yet back behind z1
    START_ARC = 3  # Dubins start circle until H(z1, q1)
    END_ARC_LONG = 4  # Dubins end circle, arc > π: not yet back behind z3
    END_ARC = 5  # Dubins end circle until H(z3, q3)
    MIDDLE_ARC_LONG = 6  # Dubins CCC middle circle, arc > π: not yet back behind z2
    MIDDLE_ARC = 7  # Dubins CCC middle circle until H(z2, q2)
    HOLD = 8  # final (as are the values after it): over or around the last waypoint
    CONTINUE = 9  # done: flying on along the last line


HOLD_END, LOOP_END = ENDS.index("hold"), ENDS.index("loop")
S_LINE = int(ManagerState.LINE)
S_FILLET = int(ManagerState.FILLET)
S_START_ARC_LONG = int(ManagerState.START_ARC_LONG)
S_START_ARC = int(ManagerState.START_ARC)
S_END_ARC_LONG = int(ManagerState.END_ARC_LONG)
S_END_ARC = int(ManagerState.END_ARC)
S_MIDDLE_ARC_LONG = int(ManagerState.MIDDLE_ARC_LONG)
S_MIDDLE_ARC = int(ManagerState.MIDDLE_ARC)
S_HOLD = int(ManagerState.HOLD)
S_CONTINUE = int(ManagerState.CONTINUE)
K_LINE, K_ORBIT, K_HOVER = int(PathKind.LINE), int(PathKind.ORBIT), int(PathKind.HOVER)


@kernel(inline="always")
def unit(x, y, z):
    norm = math.sqrt(x * x + y * y + z * z)
    return x / norm, y / norm, z / norm


@kernel(inline="always")
def along(p, r, n):
    """(p − r)ᵀ n for 3-vectors: p is in the half-plane H(r, n) where this is ≥ 0, and
    in H(r, −n) where it is ≤ 0."""
    return (p[0] - r[0]) * n[0] + (p[1] - r[1]) * n[1] + (p[2] - r[2]) * n[2]


@kernel(inline="always")
def set_line(path, origin, qn, qe, qd, speed):
    path.kind = K_LINE
    path.line_origin[0], path.line_origin[1], path.line_origin[2] = origin[0], origin[1], origin[2]
    path.line_direction[0], path.line_direction[1], path.line_direction[2] = qn, qe, qd
    path.speed = speed


@kernel(inline="always")
def set_orbit(path, kind, cn, ce, cd, radius, direction, speed):
    path.kind = kind
    path.orbit_center[0], path.orbit_center[1], path.orbit_center[2] = cn, ce, cd
    path.orbit_radius = radius
    path.orbit_direction = direction
    path.speed = speed


@kernel(inline="always")
def finish(end, last, qn, qe, qd, speed, path, hold_radius):
    """Past the last waypoint ``last`` (3,), reached along (qn, qe, qd): set the final
    path; returns the final state."""
    set_line(path, last, qn, qe, qd, speed)  # continue; hold: the heading to hover with
    if end != HOLD_END:
        return S_CONTINUE
    kind = K_ORBIT if hold_radius > 0.0 else K_HOVER
    set_orbit(path, kind, last[0], last[1], last[2], hold_radius, 1.0, speed)
    return S_HOLD
