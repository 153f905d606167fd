"""What the PID cascade keeps per drone: its set-points, states, gains and limits.

The records and arrays of :mod:`~aeroswarm.control.quadcopter.cascade`, one row (or
record) per drone; the loops are in :mod:`~aeroswarm.control.quadcopter.outer_loop` and
:mod:`~aeroswarm.control.quadcopter.inner_loop`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from aeroswarm.core.records import record_views

THRUST_HEADROOM = 0.9  # share of full thrust the outer loops may ask for; the rest is for torques


SETPOINT_DTYPE = np.dtype(
    [
        ("position_ned", np.float64, (3,)),
        ("velocity_ned", np.float64, (3,)),
        ("acceleration_ned", np.float64, (3,)),
        ("attitude_quaternion", np.float64, (4,)),
        ("angular_velocity_body", np.float64, (3,)),
        ("thrust", np.float64),
    ],
    align=True,
)


class QuadcopterSetpoint(NamedTuple):
    """The autopilot's internal set-points (NaN where a mode has none); views of a
    record array of :data:`SETPOINT_DTYPE`."""

    position_ned: np.ndarray  # (N, 3) m
    velocity_ned: np.ndarray  # (N, 3) m/s
    acceleration_ned: np.ndarray  # (N, 3) m/s²
    attitude_quaternion: np.ndarray  # (N, 4) desired attitude, body → NED
    angular_velocity_body: np.ndarray  # (N, 3) rad/s
    thrust: np.ndarray  # (N,) N


GAINS_DTYPE = np.dtype(
    [
        ("position_horizontal", np.float64),  # 1/s
        ("position_vertical", np.float64),  # 1/s
        ("velocity_horizontal", np.float64),  # 1/s
        ("velocity_integral_horizontal", np.float64),  # 1/s²
        ("velocity_derivative_horizontal", np.float64),  # -
        ("velocity_vertical", np.float64),  # 1/s
        ("velocity_integral_vertical", np.float64),  # 1/s²
        ("velocity_derivative_vertical", np.float64),  # -
        ("attitude_roll_pitch", np.float64),  # 1/s
        ("attitude_yaw", np.float64),  # 1/s
        ("rate_roll_pitch", np.float64),  # 1/s
        ("rate_integral_roll_pitch", np.float64),  # 1/s²
        ("rate_derivative_roll_pitch", np.float64),  # -
        ("rate_yaw", np.float64),  # 1/s
        ("rate_integral_yaw", np.float64),  # 1/s²
        ("derivative_time_constant", np.float64),  # s, dirty-derivative filter
        ("velocity_integration_band", np.float64),  # m/s, integrate only smaller errors
    ]
)
"""Loop gains, one record per drone (see :mod:`aeroswarm.control.quadcopter.gains`)."""

LIMITS_DTYPE = np.dtype(
    [
        ("tilt_max", np.float64),  # rad
        ("tilt_max_tan", np.float64),  # tan(tilt_max), derived
        ("rate_max_roll_pitch", np.float64),  # rad/s
        ("rate_max_yaw", np.float64),  # rad/s
        ("speed_max_horizontal", np.float64),  # m/s
        ("speed_max_vertical", np.float64),  # m/s
        ("braking_acceleration", np.float64),  # m/s², position mode square-root braking
    ]
)
"""Autopilot limits, one record per drone (SI units, radians)."""


STATE_DTYPE = np.dtype(
    [(name, np.float64, (3,)) for name in (
        "velocity_integral", "velocity_derivative", "previous_velocity", "rate_integral",
        "rate_derivative", "previous_rate", "thrust_vector", "rate_feedforward",
    )] + [("initialized", np.bool_)],
    align=True,
)  # fmt: skip


class QuadcopterAutopilotState(NamedTuple):
    """Integrators, derivative filters and the outer loop's output, for every drone;
    views of a record array of :data:`STATE_DTYPE`."""

    velocity_integral: np.ndarray  # (N, 3) m
    velocity_derivative: np.ndarray  # (N, 3) m/s², filtered (the measured acceleration)
    previous_velocity: np.ndarray  # (N, 3) m/s
    rate_integral: np.ndarray  # (N, 3) rad
    rate_derivative: np.ndarray  # (N, 3) rad/s²
    previous_rate: np.ndarray  # (N, 3) rad/s
    thrust_vector: np.ndarray  # (N, 3) N, NED: what the outer loop asks of the rotors
    rate_feedforward: np.ndarray  # (N, 3) rad/s, body
    initialized: np.ndarray  # (N,) bool

    @classmethod
    def create(cls, n: int) -> QuadcopterAutopilotState:
        return record_views(cls, STATE_DTYPE, n)
