"""What a fixed-wing group can be commanded: the command arrays and the two modes.

Mode ``course``: airspeed V_a,c, altitude h_c, course χ_c and a roll feed-forward φ_ff,
flown by the autopilot's loops; mode ``surfaces``: the elevator, aileron, rudder and
throttle directly.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from aeroswarm.vehicles.commands import DEGREE, CommandAxis, CommandMode

COMMAND_DTYPE = np.dtype(
    [
        ("airspeed", np.float64),  # m/s
        ("altitude", np.float64),  # m
        ("course", np.float64),  # rad
        ("roll_feedforward", np.float64),  # rad
        ("surfaces", np.float64, (4,)),  # δe, δa, δr [rad], δt [0, 1]
    ],
    align=True,
)
"""One aircraft's commands as a record: what an autopilot's kernel reads (see
:mod:`aeroswarm.core.kernel`, rule 5)."""


class FixedWingCommand(NamedTuple):
    """Commands of a group (one row per aircraft); each mode reads its own fields. The
    arrays are views of one record array of :data:`COMMAND_DTYPE` (``records``)."""

    airspeed: np.ndarray  # (N,) m/s
    altitude: np.ndarray  # (N,) m
    course: np.ndarray  # (N,) rad, from north, clockwise
    roll_feedforward: np.ndarray  # (N,) rad
    surfaces: np.ndarray  # (N, 4) δe, δa, δr [rad], δt [0, 1] (mode "surfaces")

    @classmethod
    def create(cls, n: int, airspeed: float, surfaces: np.ndarray) -> FixedWingCommand:
        """Commands of ``n`` aircraft at ``airspeed`` [m/s] with the ``surfaces`` (4,),
        views of a new record array."""
        records = np.zeros(n, dtype=COMMAND_DTYPE)
        records["airspeed"] = airspeed
        records["surfaces"] = surfaces
        return cls(*(records[name] for name in cls._fields))

    @property
    def records(self) -> np.ndarray:
        """The record array (N,) of :data:`COMMAND_DTYPE` the fields are views of."""
        return self.airspeed.base


def _wave(high: float, low: float, half_period: float) -> dict[str, float]:
    return {"high": high, "low": low, "half_period": half_period}


COURSE = CommandMode(
    "course", ("airspeed", "altitude", "course", "roll_feedforward"),
    (
        CommandAxis("airspeed", "m/s", "airspeed", None, "airspeed", None),
        CommandAxis("altitude", "m", "altitude", None, "position_ned", 2, response_sign=-1.0),
        CommandAxis("course_deg", "deg", "course", None, "course", None, DEGREE, wrap=360.0,
                    tracking_key="course"),
        CommandAxis("roll_feedforward_deg", "deg", "roll_feedforward", None, "attitude_euler", 0,
                    DEGREE, tracked=False),
    ),
    # The book's chapter-6 test: airspeed, altitude and course steps.
    {"airspeed": _wave(28.0, 22.0, 20.0), "altitude": _wave(120.0, 80.0, 40.0),
     "course_deg": _wave(225.0, 135.0, 30.0)},
)  # fmt: skip
SURFACES = CommandMode(
    "surfaces", ("surfaces",),
    (
        *(CommandAxis(f"{name}_deg", "deg", "surfaces", k, "controls", k, DEGREE)
          for k, name in enumerate(("elevator", "aileron", "rudder"))),
        CommandAxis("throttle", "-", "surfaces", 3, "controls", 3),
    ),
)  # fmt: skip
