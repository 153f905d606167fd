"""The cascade's outer loop: commands → desired attitude and thrust vector (Numba).

Runs at ``rates.outer_loop_hz`` (like the Crazyflie's 100 Hz position controller); by
mode:

* ``position``: P with square-root braking and speed limits → the velocity loop;
* ``velocity``: PID with anti-windup → desired acceleration;
* ``acceleration``: the commanded acceleration itself;
* ``attitude``: altitude → vertical speed → vertical thrust; the commanded roll and pitch.

The desired acceleration becomes a thrust vector that cancels gravity and the model's
body drag on the air-relative velocity v − ŵ (ŵ the wind the autopilot knows: the
true wind when it flies on the truth, its estimate on estimates), clipped to the tilt
and thrust limits, vertical first; the attitude set-point follows from the thrust
direction and ψ (Lee et al., CDC 2010), plus (acceleration mode) the body-rate
feed-forward of the drag's change.

The command, set-point and state arguments are drone ``i``'s records (rule 5 of
:mod:`aeroswarm.core.kernel`); the helpers are functions of scalars and records only
(rule 4: helpers that took the state tuples made the whole tick about a tenth slower).
"""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.control.pid import clip, dirty_derivative, integrate_with_antiwindup, sign
from aeroswarm.control.quadcopter.cascade_state import (
    THRUST_HEADROOM,
)
from aeroswarm.core.kernel import kernel
from aeroswarm.vehicles.quadcopter.commands import AutopilotMode
from aeroswarm.vehicles.quadcopter.dynamics import ANGULAR_VELOCITY, POSITION, QUATERNION, VELOCITY
from aeroswarm.vehicles.rotation import (
    quaternion_from_euler,
    quaternion_from_rotation,
    rotation_matrix,
)

_ROTORS = int(AutopilotMode.ROTORS)
_ATTITUDE = int(AutopilotMode.ATTITUDE)
_ACCELERATION = int(AutopilotMode.ACCELERATION)
_POSITION = int(AutopilotMode.POSITION)


@kernel(inline="always")
def _pid(error, gain_p, gain_i, gain_d, integral, derivative):
    """PID on a velocity error, the D term on the measured (filtered) acceleration."""
    return gain_p * error + gain_i * integral - gain_d * derivative


@kernel(inline="always")
def _velocity_of_position(en, ee, ed, gain, limit):
    """Position mode: the velocity towards the commanded position, error (en, ee, ed)
    (NED) [m]: P, the horizontal approach limited by square-root braking."""
    distance = math.sqrt(en * en + ee * ee)
    approach = min(
        gain.position_horizontal * distance,
        math.sqrt(2.0 * limit.braking_acceleration * distance),
    )
    scale = approach / distance if distance > 0.0 else 0.0
    return en * scale, ee * scale, gain.position_vertical * ed


@kernel(inline="always")
def _speed_limited(vn_c, ve_c, vd_c, limit):
    """The velocity command within the horizontal and vertical speed limits."""
    horizontal = math.sqrt(vn_c * vn_c + ve_c * ve_c)
    if horizontal > limit.speed_max_horizontal:
        vn_c *= limit.speed_max_horizontal / horizontal
        ve_c *= limit.speed_max_horizontal / horizontal
    return vn_c, ve_c, clip(vd_c, limit.speed_max_vertical)


@kernel(inline="always")
def _vertical_thrust_limited(td, highest, thrust_budget):
    """The vertical thrust (NED, N; negative is up) within [−``thrust_budget``,
    ``highest``], and the side it saturates on (+1 at ``highest``, −1 at the budget)."""
    if td > highest:
        return highest, 1.0
    if td < -thrust_budget:
        return -thrust_budget, -1.0
    return td, 0.0


@kernel(inline="always")
def _attitude_of_thrust(tn, te, td, yaw):
    """Desired attitude: body z along −thrust, heading ψ (Lee et al. 2010); returns the
    quaternion, the body z axis b3 and the thrust's norm."""
    norm = math.sqrt(tn * tn + te * te + td * td)
    b3n, b3e, b3d = -tn / norm, -te / norm, -td / norm
    cn, ce = math.cos(yaw), math.sin(yaw)
    b2n, b2e, b2d = -b3d * ce, b3d * cn, b3n * ce - b3e * cn  # b3 × (cos ψ, sin ψ, 0)
    b2_norm = math.sqrt(b2n * b2n + b2e * b2e + b2d * b2d)
    b2n, b2e, b2d = b2n / b2_norm, b2e / b2_norm, b2d / b2_norm
    b1n = b2e * b3d - b2d * b3e  # b2 × b3
    b1e = b2d * b3n - b2n * b3d
    b1d = b2n * b3e - b2e * b3n
    quaternion = quaternion_from_rotation(b1n, b2n, b3n, b1e, b2e, b3e, b1d, b2d, b3d)
    return quaternion, (b3n, b3e, b3d), norm


@kernel(inline="always")
def _drag_rate_feedforward(quaternion, air, acceleration, speed, drag, b3, norm):
    """Acceleration mode: the body roll and pitch rates [rad/s] that the changing body
    drag asks for. With the command held, the thrust vector changes only through its
    drag term ``drag`` ‖v‖ v (v = ``air``, air-relative, the wind held; ``drag`` = m c),
    at m c (‖v‖ a + (v·a) v/‖v‖) with a the measured ``acceleration``, so b3 turns at
    −(I − b3 b3ᵀ) Ṫ / ‖T‖. (In the velocity modes the loop's own demand changes too, and
    the loop itself handles drag.)"""
    air_n, air_e, air_d = air
    an, ae, ad = acceleration
    b3n, b3e, b3d = b3
    qw, qx, qy, qz = quaternion
    r00, r01, _, r10, r11, _, r20, r21, _ = rotation_matrix(qw, qx, qy, qz)
    along = (air_n * an + air_e * ae + air_d * ad) / speed
    c = drag / speed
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
    return r00 * wn + r10 * we + r20 * wd, r01 * wn + r11 * we + r21 * wd


@kernel(inline="always")
def _integrate_velocity(
    integral, horizontal, errors, acceleration, saturated_h, saturation_d, gain, limit, gravity,
    dt,
):  # fmt: skip
    """The velocity integrators (``integral``, (N, 3)): only near the set-point (large
    errors are transients, not bias) and never into a saturation, so no slow integral
    tail after big steps; the horizontal ones only if ``horizontal``."""
    error_n, error_e, error_d = errors
    band = gain.velocity_integration_band
    if horizontal and error_n * error_n + error_e * error_e < band * band:
        limit_h = gravity * limit.tilt_max_tan / max(gain.velocity_integral_horizontal, 1e-9)
        for k in range(2):
            integral[k] = integrate_with_antiwindup(
                integral[k], errors[k], dt, sign(acceleration[k]) if saturated_h else 0.0,
                limit_h,
            )  # fmt: skip
    if abs(error_d) < band:
        integral[2] = integrate_with_antiwindup(
            integral[2], error_d, dt, saturation_d,
            gravity / max(gain.velocity_integral_vertical, 1e-9),
        )  # fmt: skip


@kernel(inline="always")
def outer_loop(
    x: np.ndarray, mode: int, command, params, gain, limit, state, setpoint, gravity: float,
    air_density: float, wind: tuple[float, float, float], dt: float,
) -> None:  # fmt: skip
    """Commands → desired attitude (``setpoint.attitude_quaternion``) and thrust vector.

    ``params``, ``gain`` and ``limit`` are the drone's physics, gains and limits records;
    ``wind`` the NED wind [m/s] the autopilot knows; ``dt`` the outer-loop period [s].
    """
    if mode == _ROTORS:
        return
    nan = np.nan
    mass = params.mass
    thrust_budget = THRUST_HEADROOM * 4.0 * params.thrust_coefficient * params.rotor_max_speed**2

    # The filtered acceleration (dirty derivative of the velocity); set-points cleared.
    velocity = (x[VELOCITY], x[VELOCITY + 1], x[VELOCITY + 2])
    if not state.initialized:
        for k in range(3):
            state.previous_velocity[k] = velocity[k]
            state.previous_rate[k] = x[ANGULAR_VELOCITY + k]
        state.initialized = True
    for k in range(3):
        state.velocity_derivative[k] = dirty_derivative(
            velocity[k], state.previous_velocity[k], state.velocity_derivative[k],
            gain.derivative_time_constant, dt,
        )  # fmt: skip
        state.previous_velocity[k] = velocity[k]
        setpoint.position_ned[k] = nan
        setpoint.velocity_ned[k] = nan
        state.rate_feedforward[k] = 0.0

    # Body drag the model predicts on the air-relative velocity: thrust cancels it.
    air = (velocity[0] - wind[0], velocity[1] - wind[1], velocity[2] - wind[2])
    speed = math.sqrt(air[0] * air[0] + air[1] * air[1] + air[2] * air[2])
    drag_per_mass = 0.5 * air_density * params.drag_area * speed * params.inverse_mass
    derivative = state.velocity_derivative
    kp, ki, kd = (gain.velocity_horizontal, gain.velocity_integral_horizontal,
                  gain.velocity_derivative_horizontal)  # fmt: skip
    kp_d, ki_d, kd_d = (gain.velocity_vertical, gain.velocity_integral_vertical,
                        gain.velocity_derivative_vertical)  # fmt: skip
    error_n = error_e = error_d = 0.0
    if mode == _ATTITUDE:  # altitude → vertical speed → vertical acceleration
        vd_c = clip(-gain.position_vertical * (command.altitude + x[POSITION + 2]),
                    limit.speed_max_vertical)  # fmt: skip
        setpoint.position_ned[2] = -command.altitude
        setpoint.velocity_ned[2] = vd_c
        error_d = vd_c - velocity[2]
        an_c = ae_c = nan
        ad_c = _pid(error_d, kp_d, ki_d, kd_d, state.velocity_integral[2], derivative[2])
    elif mode == _ACCELERATION:
        an_c = command.acceleration_ned[0]
        ae_c = command.acceleration_ned[1]
        ad_c = command.acceleration_ned[2]
    else:  # position → velocity → acceleration
        if mode == _POSITION:
            for k in range(3):
                setpoint.position_ned[k] = command.position_ned[k]
            target = command.position_ned
            velocity_c = _velocity_of_position(
                target[0] - x[POSITION], target[1] - x[POSITION + 1],
                target[2] - x[POSITION + 2], gain, limit,
            )  # fmt: skip
        else:
            velocity_c = (command.velocity_ned[0], command.velocity_ned[1],
                          command.velocity_ned[2])  # fmt: skip
        velocity_c = _speed_limited(velocity_c[0], velocity_c[1], velocity_c[2], limit)
        for k in range(3):
            setpoint.velocity_ned[k] = velocity_c[k]
        error_n, error_e = velocity_c[0] - velocity[0], velocity_c[1] - velocity[1]
        error_d = velocity_c[2] - velocity[2]
        an_c = _pid(error_n, kp, ki, kd, state.velocity_integral[0], derivative[0])
        ae_c = _pid(error_e, kp, ki, kd, state.velocity_integral[1], derivative[1])
        ad_c = _pid(error_d, kp_d, ki_d, kd_d, state.velocity_integral[2], derivative[2])
    setpoint.acceleration_ned[0] = an_c
    setpoint.acceleration_ned[1] = ae_c
    setpoint.acceleration_ned[2] = ad_c

    # Thrust vector (NED, N) for the desired acceleration within its limits, vertical
    # first; in attitude mode only its vertical part (the inner loop divides by the tilt).
    td = mass * (ad_c - gravity + drag_per_mass * air[2])
    if mode == _ATTITUDE:
        tn = te = 0.0
        td, saturation_d = _vertical_thrust_limited(td, 0.0, thrust_budget)
        saturated_h = False
        tilt_max = limit.tilt_max
        quaternion = quaternion_from_euler(clip(command.roll_pitch[0], tilt_max),
                                           clip(command.roll_pitch[1], tilt_max),
                                           command.yaw)  # fmt: skip
    else:
        tn = mass * (an_c + drag_per_mass * air[0])
        te = mass * (ae_c + drag_per_mass * air[1])
        td, saturation_d = _vertical_thrust_limited(td, -0.1 * mass * gravity, thrust_budget)
        horizontal = math.sqrt(tn * tn + te * te)
        horizontal_max = min(-td * limit.tilt_max_tan, math.sqrt(thrust_budget**2 - td * td))
        saturated_h = horizontal > horizontal_max
        if saturated_h:
            tn *= horizontal_max / horizontal
            te *= horizontal_max / horizontal
        quaternion, b3, norm = _attitude_of_thrust(tn, te, td, command.yaw)
        # Not while the tilt limit pins the thrust direction.
        if mode == _ACCELERATION and speed > 1e-6 and drag_per_mass > 0.0 and not saturated_h:
            acceleration = (derivative[0], derivative[1], derivative[2])
            rates = _drag_rate_feedforward(
                (x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]), air,
                acceleration, speed, mass * drag_per_mass, b3, norm,
            )  # fmt: skip
            state.rate_feedforward[0], state.rate_feedforward[1] = rates
    state.thrust_vector[0], state.thrust_vector[1], state.thrust_vector[2] = tn, te, td
    for k in range(4):
        setpoint.attitude_quaternion[k] = quaternion[k]

    if mode != _ACCELERATION:
        _integrate_velocity(state.velocity_integral, mode != _ATTITUDE, (error_n, error_e,
                            error_d), (an_c, ae_c), saturated_h, saturation_d, gain, limit,
                            gravity, dt)  # fmt: skip
