"""The cascade's inner loop: attitude → body rates → torques → rotor commands (Numba).

Runs at ``rates.autopilot_hz``: the attitude error 2·vec(q⁻¹ ⊗ q_d) (PX4's form) →
body-rate command (P, rate limits, plus the outer loop's feed-forward) → angular
acceleration (PID) → torques with ω × Jω and gyroscopic compensation → thrust along
the current body axis → mixer (:mod:`aeroswarm.control.mixer`).
"""

from __future__ import annotations

import numpy as np

from aeroswarm.control.mixer import mix
from aeroswarm.control.pid import clip, dirty_derivative, integrate_with_antiwindup
from aeroswarm.control.quadcopter.cascade_state import (
    THRUST_HEADROOM,
)
from aeroswarm.core.kernel import kernel
from aeroswarm.vehicles.quadcopter.commands import AutopilotMode
from aeroswarm.vehicles.quadcopter.dynamics import ANGULAR_VELOCITY, QUATERNION, ROTOR_SPEED
from aeroswarm.vehicles.rotation import quaternion_multiply, rotation_matrix

_ROTORS = int(AutopilotMode.ROTORS)
_ATTITUDE = int(AutopilotMode.ATTITUDE)


@kernel(inline="always")
def inner_loop(
    x: np.ndarray,
    mode: int,
    command,
    params,
    gain,
    limit,
    state,
    setpoint,
    dt: float,
    rotor_command: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Desired attitude and thrust vector → rotor commands (4,); ``dt`` is its period [s]."""
    if mode == _ROTORS:
        for j in range(4):
            rotor_command[j] = min(1.0, max(0.0, command.rotors[j]))
        return
    qw, qx, qy, qz = x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    _, _, r02, _, _, r12, _, _, r22 = rotation_matrix(qw, qx, qy, qz)
    p, q, r = x[ANGULAR_VELOCITY], x[ANGULAR_VELOCITY + 1], x[ANGULAR_VELOCITY + 2]
    thrust_budget = THRUST_HEADROOM * 4.0 * params.thrust_coefficient * params.rotor_max_speed**2

    # Thrust: the attitude mode keeps the vertical component, the others project the
    # thrust vector on the current body axis (−b3).
    tn, te, td = state.thrust_vector[0], state.thrust_vector[1], state.thrust_vector[2]
    thrust = -td / max(r22, 0.2) if mode == _ATTITUDE else -(tn * r02 + te * r12 + td * r22)
    thrust = min(thrust_budget, max(0.0, thrust))
    setpoint.thrust = thrust

    # Attitude error 2·vec(q⁻¹ ⊗ q_d) (shortest way) → body-rate command.
    ew, ex, ey, ez = quaternion_multiply(
        qw,
        -qx,
        -qy,
        -qz,
        setpoint.attitude_quaternion[0],
        setpoint.attitude_quaternion[1],
        setpoint.attitude_quaternion[2],
        setpoint.attitude_quaternion[3],
    )
    sign = 2.0 if ew >= 0.0 else -2.0
    rate_max = limit.rate_max_roll_pitch
    p_c = clip(gain.attitude_roll_pitch * sign * ex + state.rate_feedforward[0], rate_max)
    q_c = clip(gain.attitude_roll_pitch * sign * ey + state.rate_feedforward[1], rate_max)
    r_c = clip(gain.attitude_yaw * sign * ez, limit.rate_max_yaw)
    setpoint.angular_velocity_body[0] = p_c
    setpoint.angular_velocity_body[1] = q_c
    setpoint.angular_velocity_body[2] = r_c

    # Rate loop: angular acceleration command, then torques with the rigid-body terms.
    rate = (p, q, r)
    rate_c = (p_c, q_c, r_c)
    alpha = 8  # scratch[8:11]: the angular acceleration command
    for k in range(3):
        state.rate_derivative[k] = dirty_derivative(
            rate[k],
            state.previous_rate[k],
            state.rate_derivative[k],
            gain.derivative_time_constant,
            dt,
        )
        state.previous_rate[k] = rate[k]
        if k < 2:
            kp, ki, kd = (
                gain.rate_roll_pitch,
                gain.rate_integral_roll_pitch,
                gain.rate_derivative_roll_pitch,
            )
        else:
            kp, ki, kd = gain.rate_yaw, gain.rate_integral_yaw, 0.0
        error = rate_c[k] - rate[k]
        integral, derivative = state.rate_integral[k], state.rate_derivative[k]
        scratch[alpha + k] = kp * error + ki * integral - kd * derivative
        state.rate_integral[k] = integrate_with_antiwindup(
            state.rate_integral[k], error, dt, 0.0, 0.5 * kp / max(ki, 1e-9)
        )
    jx, jy, jz = params.inertia[0], params.inertia[1], params.inertia[2]
    rotor_momentum = 0.0
    for j in range(4):
        rotor_momentum += params.rotor_spin[j] * x[ROTOR_SPEED + j]
    rotor_momentum *= params.rotor_inertia
    roll_torque = jx * scratch[alpha] + (jz - jy) * q * r + q * rotor_momentum
    pitch_torque = jy * scratch[alpha + 1] + (jx - jz) * p * r - p * rotor_momentum
    yaw_torque = jz * scratch[alpha + 2] + (jy - jx) * p * q
    mix(params, thrust, roll_torque, pitch_torque, yaw_torque, rotor_command, scratch)
