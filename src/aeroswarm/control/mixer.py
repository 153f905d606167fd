"""Quadcopter mixer: rotor commands from total thrust and body torques, with desaturation.

Rotor thrusts come from the inverse allocation matrix of the layout ("+" or "x", see
:func:`aeroswarm.vehicles.quadcopter.parameters.mixer_matrix`). When a rotor would
leave [0, T_max], authority is given up in this order: yaw torque first (scaled down),
then collective thrust (shifted so roll and pitch torques are kept), and only then
roll and pitch (scaled about the mean). Commands are normalised rotor speeds
δ = Ω / Ω_max ∈ [0, 1], with Ω = √(T / k_T).
"""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.core.kernel import kernel


@kernel(inline="always")
def mix(
    params,
    thrust: float,
    roll_torque: float,
    pitch_torque: float,
    yaw_torque: float,
    rotor_command: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Write the normalised rotor commands (4,) of a drone with physics record ``params``.

    ``scratch`` is caller-owned work space of at least 8 floats (no allocation here).
    """
    k_thrust = params.thrust_coefficient
    max_speed = params.rotor_max_speed
    max_thrust = k_thrust * max_speed * max_speed
    mixer = params.mixer

    # scratch[0:4]: each rotor's thrust without yaw, then with it; scratch[4:8]: the yaw
    # part (indexed, not sliced: a slice is an array whose reference count a kernel pays).
    for j in range(4):
        scratch[j] = mixer[j, 0] * thrust + mixer[j, 1] * roll_torque + mixer[j, 2] * pitch_torque
        scratch[4 + j] = mixer[j, 3] * yaw_torque

    yaw_scale = 1.0
    for j in range(4):
        base, yaw_part = scratch[j], scratch[4 + j]
        total = base + yaw_part
        if total > max_thrust and yaw_part > 0.0:
            yaw_scale = min(yaw_scale, max(0.0, (max_thrust - base) / yaw_part))
        elif total < 0.0 and yaw_part < 0.0:
            yaw_scale = min(yaw_scale, max(0.0, -base / yaw_part))
    for j in range(4):
        scratch[j] = scratch[j] + yaw_scale * scratch[4 + j]

    low, high = _low_high(scratch)
    if high - low > max_thrust:
        mean = (scratch[0] + scratch[1] + scratch[2] + scratch[3]) / 4.0
        scale = max_thrust / (high - low)
        for j in range(4):
            scratch[j] = mean + (scratch[j] - mean) * scale
        low, high = _low_high(scratch)
    shift = 0.0
    if high > max_thrust:
        shift = max_thrust - high
    elif low < 0.0:
        shift = -low
    for j in range(4):
        value = min(max_thrust, max(0.0, scratch[j] + shift))
        rotor_command[j] = math.sqrt(value / k_thrust) / max_speed


@kernel(inline="always")
def _low_high(values: np.ndarray) -> tuple[float, float]:
    """The smallest and largest of ``values[0:4]``."""
    low = high = values[0]
    for j in range(1, 4):
        low = min(low, values[j])
        high = max(high, values[j])
    return low, high
