"""Cascaded quadcopter autopilot: an outer loop and an inner loop, per drone, in Numba.

Modes (one per group; the seed's ``autopilot_version`` 1–4, plus direct rotors):

==============  =======================================  ==============================
mode            command                                  loops closed
==============  =======================================  ==============================
``attitude``    altitude h, roll φ, pitch θ, yaw ψ       h → v_d → thrust; attitude
``velocity``    yaw ψ, velocity (v_n, v_e, v_d)          velocity → thrust vector
``acceleration`` yaw ψ, acceleration (a_n, a_e, a_d)     thrust vector
``position``    yaw ψ, position (p_n, p_e, p_d)          position → velocity → …
``rotors``      normalised rotor commands δ₁…δ₄          none
==============  =======================================  ==============================

The *outer loop* (``rates.outer_loop_hz``, like the Crazyflie's 100 Hz position
controller) runs position (P, square-root braking, speed limits) → velocity (PID with
anti-windup) → desired acceleration → thrust vector, which cancels gravity and the
model's body drag on the air-relative velocity v − ŵ (ŵ the wind the autopilot knows:
the true wind when it flies on the truth, its estimate on estimates) and is clipped to
the tilt and thrust limits, vertical first → attitude set-point from the thrust
direction and ψ (Lee et al., CDC 2010), plus the body-rate feed-forward of the drag's
change. The *inner loop* (``rates.autopilot_hz``)
runs the attitude error 2·vec(q⁻¹ ⊗ q_d) (PX4's form) → body-rate command (P, rate
limits) → angular acceleration (PID) → torques with ω × Jω and gyroscopic
compensation → thrust along the current body axis → mixer. Every internal set-point
is written to ``setpoint`` so that the state plot can show it beside the true value
(the seed's figure 6).
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from aeroswarm.control.mixer import mix
from aeroswarm.control.pid import dirty_derivative, integrate_with_antiwindup
from aeroswarm.core.kernel import kernel
from aeroswarm.vehicles.quadcopter_dynamics import (
    ANGULAR_VELOCITY,
    POSITION,
    QUATERNION,
    ROTOR_SPEED,
    VELOCITY,
)
from aeroswarm.vehicles.rotation import (
    quaternion_from_euler,
    quaternion_from_rotation,
    quaternion_multiply,
    rotation_matrix,
)


class AutopilotMode(IntEnum):
    ROTORS = 0
    ATTITUDE = 1
    VELOCITY = 2
    ACCELERATION = 3
    POSITION = 4

    @property
    def label(self) -> str:
        return self.name.lower()


_ROTORS = int(AutopilotMode.ROTORS)
_ATTITUDE = int(AutopilotMode.ATTITUDE)
_VELOCITY = int(AutopilotMode.VELOCITY)
_ACCELERATION = int(AutopilotMode.ACCELERATION)
_POSITION = int(AutopilotMode.POSITION)

THRUST_HEADROOM = 0.9  # share of full thrust the outer loops may ask for; the rest is for torques


class QuadcopterCommand(NamedTuple):
    """Commands of a group (one row per drone); each mode reads its own fields."""

    yaw: np.ndarray  # (N,) rad
    position_ned: np.ndarray  # (N, 3) m
    velocity_ned: np.ndarray  # (N, 3) m/s
    acceleration_ned: np.ndarray  # (N, 3) m/s²
    roll_pitch: np.ndarray  # (N, 2) rad
    altitude: np.ndarray  # (N,) m
    rotors: np.ndarray  # (N, 4) normalised rotor speed, [0, 1]


class QuadcopterSetpoint(NamedTuple):
    """The autopilot's internal set-points (NaN where a mode has none)."""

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
"""Loop gains, one record per drone (see :mod:`aeroswarm.control.quadcopter_gains`)."""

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


class QuadcopterAutopilotState(NamedTuple):
    """Integrators, derivative filters and the outer loop's output, for every drone."""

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
        vectors = [np.zeros((n, 3)) for _ in range(8)]
        return cls(*vectors, initialized=np.zeros(n, dtype=np.bool_))


@kernel(inline="always")
def _clip(value: float, limit: float) -> float:
    return min(limit, max(-limit, value))


@kernel(inline="always")
def _sign(value: float) -> float:
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)


@kernel(inline="always")
def _velocity_pid(i, error, gain_p, gain_i, gain_d, axis, state):
    return (
        gain_p * error
        + gain_i * state.velocity_integral[i, axis]
        - gain_d * state.velocity_derivative[i, axis]
    )


@kernel(inline="always")
def outer_loop(
    i: int,
    x: np.ndarray,
    mode: int,
    command: QuadcopterCommand,
    params,
    gain,
    limit,
    state: QuadcopterAutopilotState,
    setpoint: QuadcopterSetpoint,
    gravity: float,
    air_density: float,
    wind: tuple[float, float, float],
    dt: float,
) -> None:
    """Commands → desired attitude (``setpoint.attitude_quaternion``) and thrust vector.

    ``params``, ``gain`` and ``limit`` are the drone's physics, gains and limits records;
    ``wind`` the NED wind [m/s] the autopilot knows; ``dt`` the outer-loop period [s].
    """
    if mode == _ROTORS:
        return
    qw, qx, qy, qz = x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    r00, r01, _, r10, r11, _, r20, r21, _ = rotation_matrix(qw, qx, qy, qz)
    vn, ve, vd = x[VELOCITY], x[VELOCITY + 1], x[VELOCITY + 2]
    mass = params.mass
    thrust_budget = THRUST_HEADROOM * 4.0 * params.thrust_coefficient * params.rotor_max_speed**2
    tilt_max = limit.tilt_max
    nan = np.nan

    if not state.initialized[i]:
        state.previous_velocity[i, 0], state.previous_velocity[i, 1] = vn, ve
        state.previous_velocity[i, 2] = vd
        state.previous_rate[i, 0] = x[ANGULAR_VELOCITY]
        state.previous_rate[i, 1] = x[ANGULAR_VELOCITY + 1]
        state.previous_rate[i, 2] = x[ANGULAR_VELOCITY + 2]
        state.initialized[i] = True
    velocity = (vn, ve, vd)
    for k in range(3):
        state.velocity_derivative[i, k] = dirty_derivative(
            velocity[k],
            state.previous_velocity[i, k],
            state.velocity_derivative[i, k],
            gain.derivative_time_constant,
            dt,
        )
        state.previous_velocity[i, k] = velocity[k]
        setpoint.position_ned[i, k] = nan
        setpoint.velocity_ned[i, k] = nan
        state.rate_feedforward[i, k] = 0.0

    # Body drag the model predicts on the air-relative velocity: thrust cancels it.
    air_n, air_e, air_d = vn - wind[0], ve - wind[1], vd - wind[2]
    speed = math.sqrt(air_n * air_n + air_e * air_e + air_d * air_d)
    drag_per_mass = 0.5 * air_density * params.drag_area * speed * params.inverse_mass

    if mode == _ATTITUDE:
        # Altitude → vertical speed → vertical acceleration; the inner loop divides the
        # vertical thrust by the current tilt.
        vd_c = _clip(
            -gain.position_vertical * (command.altitude[i] + x[POSITION + 2]),
            limit.speed_max_vertical,
        )
        setpoint.position_ned[i, 2] = -command.altitude[i]
        setpoint.velocity_ned[i, 2] = vd_c
        error_d = vd_c - vd
        ad_c = _velocity_pid(
            i,
            error_d,
            gain.velocity_vertical,
            gain.velocity_integral_vertical,
            gain.velocity_derivative_vertical,
            2,
            state,
        )
        td = mass * (ad_c - gravity + drag_per_mass * air_d)
        saturation_d = 0.0
        if td > 0.0:
            td, saturation_d = 0.0, 1.0
        elif td < -thrust_budget:
            td, saturation_d = -thrust_budget, -1.0
        if abs(error_d) < gain.velocity_integration_band:
            state.velocity_integral[i, 2] = integrate_with_antiwindup(
                state.velocity_integral[i, 2],
                error_d,
                dt,
                saturation_d,
                gravity / max(gain.velocity_integral_vertical, 1e-9),
            )
        setpoint.acceleration_ned[i, 0] = nan
        setpoint.acceleration_ned[i, 1] = nan
        setpoint.acceleration_ned[i, 2] = ad_c
        state.thrust_vector[i, 0] = 0.0
        state.thrust_vector[i, 1] = 0.0
        state.thrust_vector[i, 2] = td
        dw, dx_, dy, dz = quaternion_from_euler(
            _clip(command.roll_pitch[i, 0], tilt_max),
            _clip(command.roll_pitch[i, 1], tilt_max),
            command.yaw[i],
        )
    else:
        error_n = error_e = error_d = 0.0
        if mode == _ACCELERATION:
            an_c = command.acceleration_ned[i, 0]
            ae_c = command.acceleration_ned[i, 1]
            ad_c = command.acceleration_ned[i, 2]
        else:
            if mode == _POSITION:
                en = command.position_ned[i, 0] - x[POSITION]
                ee = command.position_ned[i, 1] - x[POSITION + 1]
                distance = math.sqrt(en * en + ee * ee)
                approach = min(
                    gain.position_horizontal * distance,
                    math.sqrt(2.0 * limit.braking_acceleration * distance),
                )
                scale = approach / distance if distance > 0.0 else 0.0
                vn_c, ve_c = en * scale, ee * scale
                vd_c = gain.position_vertical * (command.position_ned[i, 2] - x[POSITION + 2])
                for k in range(3):
                    setpoint.position_ned[i, k] = command.position_ned[i, k]
            else:
                vn_c = command.velocity_ned[i, 0]
                ve_c = command.velocity_ned[i, 1]
                vd_c = command.velocity_ned[i, 2]
            horizontal = math.sqrt(vn_c * vn_c + ve_c * ve_c)
            if horizontal > limit.speed_max_horizontal:
                vn_c *= limit.speed_max_horizontal / horizontal
                ve_c *= limit.speed_max_horizontal / horizontal
            vd_c = _clip(vd_c, limit.speed_max_vertical)
            setpoint.velocity_ned[i, 0], setpoint.velocity_ned[i, 1] = vn_c, ve_c
            setpoint.velocity_ned[i, 2] = vd_c
            error_n, error_e, error_d = vn_c - vn, ve_c - ve, vd_c - vd
            kp, ki, kd = (
                gain.velocity_horizontal,
                gain.velocity_integral_horizontal,
                gain.velocity_derivative_horizontal,
            )
            an_c = _velocity_pid(i, error_n, kp, ki, kd, 0, state)
            ae_c = _velocity_pid(i, error_e, kp, ki, kd, 1, state)
            ad_c = _velocity_pid(
                i,
                error_d,
                gain.velocity_vertical,
                gain.velocity_integral_vertical,
                gain.velocity_derivative_vertical,
                2,
                state,
            )
        setpoint.acceleration_ned[i, 0] = an_c
        setpoint.acceleration_ned[i, 1] = ae_c
        setpoint.acceleration_ned[i, 2] = ad_c

        # Thrust vector (NED, N) for the desired acceleration, then its limits.
        tn = mass * (an_c + drag_per_mass * air_n)
        te = mass * (ae_c + drag_per_mass * air_e)
        td = mass * (ad_c - gravity + drag_per_mass * air_d)
        saturation_d = 0.0
        lift_min = 0.1 * mass * gravity
        if td > -lift_min:
            td, saturation_d = -lift_min, 1.0
        elif td < -thrust_budget:
            td, saturation_d = -thrust_budget, -1.0
        horizontal = math.sqrt(tn * tn + te * te)
        horizontal_max = min(-td * limit.tilt_max_tan, math.sqrt(thrust_budget**2 - td * td))
        saturated_h = horizontal > horizontal_max
        if saturated_h:
            tn *= horizontal_max / horizontal
            te *= horizontal_max / horizontal
        state.thrust_vector[i, 0], state.thrust_vector[i, 1], state.thrust_vector[i, 2] = tn, te, td

        # Integrate only near the set-point (large errors are transients, not bias) and
        # never into a saturation: no slow integral tail after big steps.
        band = gain.velocity_integration_band
        if mode != _ACCELERATION and error_n * error_n + error_e * error_e < band * band:
            limit_h = gravity * limit.tilt_max_tan / max(gain.velocity_integral_horizontal, 1e-9)
            state.velocity_integral[i, 0] = integrate_with_antiwindup(
                state.velocity_integral[i, 0],
                error_n,
                dt,
                _sign(an_c) if saturated_h else 0.0,
                limit_h,
            )
            state.velocity_integral[i, 1] = integrate_with_antiwindup(
                state.velocity_integral[i, 1],
                error_e,
                dt,
                _sign(ae_c) if saturated_h else 0.0,
                limit_h,
            )
        if mode != _ACCELERATION and abs(error_d) < band:
            state.velocity_integral[i, 2] = integrate_with_antiwindup(
                state.velocity_integral[i, 2],
                error_d,
                dt,
                saturation_d,
                gravity / max(gain.velocity_integral_vertical, 1e-9),
            )

        # Desired attitude: body z along −thrust, heading ψ_c (Lee et al. 2010).
        norm = math.sqrt(tn * tn + te * te + td * td)
        b3n, b3e, b3d = -tn / norm, -te / norm, -td / norm
        cn, ce = math.cos(command.yaw[i]), math.sin(command.yaw[i])
        b2n, b2e, b2d = -b3d * ce, b3d * cn, b3n * ce - b3e * cn  # b3 × (cos ψ, sin ψ, 0)
        b2_norm = math.sqrt(b2n * b2n + b2e * b2e + b2d * b2d)
        b2n, b2e, b2d = b2n / b2_norm, b2e / b2_norm, b2d / b2_norm
        b1n = b2e * b3d - b2d * b3e  # b2 × b3
        b1e = b2d * b3n - b2n * b3d
        b1d = b2n * b3e - b2e * b3n
        dw, dx_, dy, dz = quaternion_from_rotation(b1n, b2n, b3n, b1e, b2e, b3e, b1d, b2d, b3d)

        # Acceleration mode: feed-forward of the tilt rate that the changing body drag
        # asks for. With the command held, the thrust vector changes only through its
        # drag term m c ‖v‖ v (v air-relative, the wind held), at m c (‖v‖ a + (v·a) v/‖v‖)
        # with a the measured
        # acceleration, so b3 turns at −(I − b3 b3ᵀ) Ṫ / ‖T‖. (In the velocity modes the
        # loop's own demand changes too, and the loop itself handles drag.) Not while the
        # tilt limit pins the thrust direction.
        if mode == _ACCELERATION and speed > 1e-6 and drag_per_mass > 0.0 and not saturated_h:
            an = state.velocity_derivative[i, 0]
            ae = state.velocity_derivative[i, 1]
            ad = state.velocity_derivative[i, 2]
            along = (air_n * an + air_e * ae + air_d * ad) / speed
            c = mass * drag_per_mass / speed
            dtn = c * (speed * an + along * air_n)
            dte = c * (speed * ae + along * air_e)
            dtd = c * (speed * ad + along * air_d)
            radial = b3n * dtn + b3e * dte + b3d * dtd
            db3n = -(dtn - b3n * radial) / norm
            db3e = -(dte - b3e * radial) / norm
            db3d = -(dtd - b3d * radial) / norm
            wn = b3e * db3d - b3d * db3e  # b3 × ḃ3, world frame
            we = b3d * db3n - b3n * db3d
            wd = b3n * db3e - b3e * db3n
            state.rate_feedforward[i, 0] = r00 * wn + r10 * we + r20 * wd
            state.rate_feedforward[i, 1] = r01 * wn + r11 * we + r21 * wd

    setpoint.attitude_quaternion[i, 0], setpoint.attitude_quaternion[i, 1] = dw, dx_
    setpoint.attitude_quaternion[i, 2], setpoint.attitude_quaternion[i, 3] = dy, dz


@kernel(inline="always")
def inner_loop(
    i: int,
    x: np.ndarray,
    mode: int,
    command: QuadcopterCommand,
    params,
    gain,
    limit,
    state: QuadcopterAutopilotState,
    setpoint: QuadcopterSetpoint,
    dt: float,
    rotor_command: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Desired attitude and thrust vector → rotor commands (4,); ``dt`` is its period [s]."""
    if mode == _ROTORS:
        for j in range(4):
            rotor_command[j] = min(1.0, max(0.0, command.rotors[i, j]))
        return
    qw, qx, qy, qz = x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    _, _, r02, _, _, r12, _, _, r22 = rotation_matrix(qw, qx, qy, qz)
    p, q, r = x[ANGULAR_VELOCITY], x[ANGULAR_VELOCITY + 1], x[ANGULAR_VELOCITY + 2]
    thrust_budget = THRUST_HEADROOM * 4.0 * params.thrust_coefficient * params.rotor_max_speed**2

    # Thrust: the attitude mode keeps the vertical component, the others project the
    # thrust vector on the current body axis (−b3).
    tn, te, td = state.thrust_vector[i, 0], state.thrust_vector[i, 1], state.thrust_vector[i, 2]
    thrust = -td / max(r22, 0.2) if mode == _ATTITUDE else -(tn * r02 + te * r12 + td * r22)
    thrust = min(thrust_budget, max(0.0, thrust))
    setpoint.thrust[i] = thrust

    # Attitude error 2·vec(q⁻¹ ⊗ q_d) (shortest way) → body-rate command.
    ew, ex, ey, ez = quaternion_multiply(
        qw,
        -qx,
        -qy,
        -qz,
        setpoint.attitude_quaternion[i, 0],
        setpoint.attitude_quaternion[i, 1],
        setpoint.attitude_quaternion[i, 2],
        setpoint.attitude_quaternion[i, 3],
    )
    sign = 2.0 if ew >= 0.0 else -2.0
    rate_max = limit.rate_max_roll_pitch
    p_c = _clip(gain.attitude_roll_pitch * sign * ex + state.rate_feedforward[i, 0], rate_max)
    q_c = _clip(gain.attitude_roll_pitch * sign * ey + state.rate_feedforward[i, 1], rate_max)
    r_c = _clip(gain.attitude_yaw * sign * ez, limit.rate_max_yaw)
    setpoint.angular_velocity_body[i, 0] = p_c
    setpoint.angular_velocity_body[i, 1] = q_c
    setpoint.angular_velocity_body[i, 2] = r_c

    # Rate loop: angular acceleration command, then torques with the rigid-body terms.
    rate = (p, q, r)
    rate_c = (p_c, q_c, r_c)
    alpha = scratch[8:11]
    for k in range(3):
        state.rate_derivative[i, k] = dirty_derivative(
            rate[k],
            state.previous_rate[i, k],
            state.rate_derivative[i, k],
            gain.derivative_time_constant,
            dt,
        )
        state.previous_rate[i, k] = rate[k]
        if k < 2:
            kp, ki, kd = (
                gain.rate_roll_pitch,
                gain.rate_integral_roll_pitch,
                gain.rate_derivative_roll_pitch,
            )
        else:
            kp, ki, kd = gain.rate_yaw, gain.rate_integral_yaw, 0.0
        error = rate_c[k] - rate[k]
        alpha[k] = kp * error + ki * state.rate_integral[i, k] - kd * state.rate_derivative[i, k]
        state.rate_integral[i, k] = integrate_with_antiwindup(
            state.rate_integral[i, k], error, dt, 0.0, 0.5 * kp / max(ki, 1e-9)
        )
    jx, jy, jz = params.inertia[0], params.inertia[1], params.inertia[2]
    rotor_momentum = 0.0
    for j in range(4):
        rotor_momentum += params.rotor_spin[j] * x[ROTOR_SPEED + j]
    rotor_momentum *= params.rotor_inertia
    roll_torque = jx * alpha[0] + (jz - jy) * q * r + q * rotor_momentum
    pitch_torque = jy * alpha[1] + (jx - jz) * p * r - p * rotor_momentum
    yaw_torque = jz * alpha[2] + (jy - jx) * p * q
    mix(params, thrust, roll_torque, pitch_torque, yaw_torque, rotor_command, scratch)
