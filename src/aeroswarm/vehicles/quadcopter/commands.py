"""What a quadcopter group can be commanded: the command arrays and the five modes.

Modes (one per group; the seed's ``autopilot_version`` 1–4, plus direct rotors):

==============  =======================================
mode            command fields
==============  =======================================
``attitude``    altitude h, roll φ, pitch θ, yaw ψ
``velocity``    yaw ψ, velocity (v_n, v_e, v_d)
``acceleration`` yaw ψ, acceleration (a_n, a_e, a_d)
``position``    yaw ψ, position (p_n, p_e, p_d)
``rotors``      normalised rotor commands δ₁…δ₄
==============  =======================================

Every autopilot of a quadcopter (:mod:`aeroswarm.control.quadcopter`) reads these arrays.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np

from aeroswarm.vehicles.commands import (
    ACCELERATION,
    DEGREE,
    POSITION,
    VELOCITY,
    YAW_AXIS,
    CommandAxis,
    CommandMode,
)

COMMAND_DTYPE = np.dtype(
    [
        ("yaw", np.float64),  # rad
        ("position_ned", np.float64, (3,)),  # m
        ("velocity_ned", np.float64, (3,)),  # m/s
        ("acceleration_ned", np.float64, (3,)),  # m/s²
        ("roll_pitch", np.float64, (2,)),  # rad
        ("altitude", np.float64),  # m
        ("rotors", np.float64, (4,)),  # normalised rotor speed, [0, 1]
    ],
    align=True,
)
"""One drone's commands as a record: what an autopilot's kernel reads (see
:mod:`aeroswarm.core.kernel`, rule 5)."""


class QuadcopterCommand(NamedTuple):
    """Commands of a group (one row per drone); each mode reads its own fields. The
    arrays are views of one record array of :data:`COMMAND_DTYPE` (``records``)."""

    yaw: np.ndarray  # (N,) rad
    position_ned: np.ndarray  # (N, 3) m
    velocity_ned: np.ndarray  # (N, 3) m/s
    acceleration_ned: np.ndarray  # (N, 3) m/s²
    roll_pitch: np.ndarray  # (N, 2) rad
    altitude: np.ndarray  # (N,) m
    rotors: np.ndarray  # (N, 4) normalised rotor speed, [0, 1]

    @classmethod
    def create(cls, n: int) -> QuadcopterCommand:
        """Zero commands for ``n`` drones, views of a new record array."""
        records = np.zeros(n, dtype=COMMAND_DTYPE)
        return cls(*(records[name] for name in cls._fields))

    @property
    def records(self) -> np.ndarray:
        """The record array (N,) of :data:`COMMAND_DTYPE` the fields are views of."""
        return self.yaw.base


class AutopilotMode(IntEnum):
    """The modes as the kernels number them."""

    ROTORS = 0
    ATTITUDE = 1
    VELOCITY = 2
    ACCELERATION = 3
    POSITION = 4

    @property
    def label(self) -> str:
        return self.name.lower()


ATTITUDE = CommandMode(
    "attitude", ("altitude", "roll_pitch", "yaw"),
    (
        CommandAxis("altitude", "m", "altitude", None, "position_ned", 2, response_sign=-1.0),
        CommandAxis("roll_deg", "deg", "roll_pitch", 0, "attitude_euler", 0, DEGREE),
        CommandAxis("pitch_deg", "deg", "roll_pitch", 1, "attitude_euler", 1, DEGREE),
        YAW_AXIS,
    ),
    {"roll_deg": {"high": 10.0, "low": -10.0, "half_period": 3.0}},
)  # fmt: skip
ROTORS = CommandMode(
    "rotors", ("rotors",),
    tuple(CommandAxis(f"rotor_{j + 1}", "-", "rotors", j, "rotor_command", j) for j in range(4)),
)  # fmt: skip
MODES = {mode.name: mode for mode in (ATTITUDE, VELOCITY, ACCELERATION, POSITION, ROTORS)}
"""The quadcopter's command modes by name."""
