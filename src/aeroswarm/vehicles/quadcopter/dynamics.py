"""Quadcopter 6-DOF rigid-body dynamics as Numba kernels (one drone per call).

State of one drone, packed only inside the kernels into a local vector ``x`` of 17
numbers (the offsets below name every slice; the group exposes named arrays):

* position p (NED) [m], velocity v (NED) [m/s],
* attitude quaternion q (w, x, y, z), body → NED,
* angular velocity ω (body) [rad/s], rotor speeds Ω₁…Ω₄ [rad/s].

Equations (Beard & McLain 2012 ch. 3, written with a quaternion and NED velocity):

* ṗ = v
* m v̇ = −R(q) e₃ Σ k_T Ω² + m g e₃ − ½ ρ S ‖v_a‖ v_a,   v_a = v − wind
  (plus the rotor drag, ground effect and downwash of :mod:`~aeroswarm.vehicles.
  quadcopter.aero` where the ``aero`` section switches them on)
* q̇ = ½ q ⊗ (0, ω)
* J ω̇ = τ − ω × (J ω + h_r e₃), τ from rotor thrusts and drag torques,
  h_r = J_r Σ sᵢ Ωᵢ the rotors' angular momentum (gyroscopic torque)
* Ω̇ = (Ω_cmd − Ω) / τ_m   (τ_m = 0: Ω = Ω_cmd at once)

The rotor-acceleration reaction torque J_r Ω̇ is neglected. Ground: the plane p_d = 0.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from aeroswarm.core import integrators
from aeroswarm.core.kernel import kernel
from aeroswarm.core.status import lift_off, touch_ground
from aeroswarm.vehicles.quadcopter.aero import (
    DOWNWASH,
    GROUND_EFFECT,
    ROTOR_DRAG,
    ground_effect_ratio,
)
from aeroswarm.vehicles.rigid_body import (
    ANGULAR_VELOCITY,
    POSITION,
    QUATERNION,
    RIGID_BODY_SIZE,
    VELOCITY,
    angular_acceleration,
    load_rigid_body,
    normalize_quaternion,
    quaternion_rate,
    stop_if_diverged,
    store_rigid_body,
)
from aeroswarm.vehicles.rotation import euler_from_quaternion, rotation_matrix

ROTOR_SPEED = RIGID_BODY_SIZE  # the four rotor speeds follow the rigid body
STATE_SIZE = 17

RK4 = integrators.RK4
EULER = integrators.EULER


class QuadcopterState(NamedTuple):
    """Named state arrays of a quadcopter group (one row per drone)."""

    position_ned: np.ndarray  # (N, 3) m
    velocity_ned: np.ndarray  # (N, 3) m/s
    quaternion: np.ndarray  # (N, 4) body → NED, scalar first
    angular_velocity_body: np.ndarray  # (N, 3) rad/s
    rotor_speed: np.ndarray  # (N, 4) rad/s
    acceleration_ned: np.ndarray  # (N, 3) m/s², mean over the last physics step


@kernel(inline="always")
def load_state(state: QuadcopterState, i: int, x: np.ndarray) -> None:
    """Copy drone ``i``'s rows of ``state`` into its packed state ``x``."""
    load_rigid_body(state, i, x)
    for k in range(4):
        x[ROTOR_SPEED + k] = state.rotor_speed[i, k]


@kernel(inline="always")
def store_state(state: QuadcopterState, i: int, x: np.ndarray) -> None:
    """Copy the packed state ``x`` back into drone ``i``'s rows of ``state``."""
    store_rigid_body(state, i, x)
    for k in range(4):
        state.rotor_speed[i, k] = x[ROTOR_SPEED + k]


@kernel(inline="always")
def derivative(
    x: np.ndarray,
    rotor_speed_command: np.ndarray,
    params,
    gravity: float,
    air_density: float,
    wind_n: float,
    wind_e: float,
    wind_d: float,
    dx: np.ndarray,
) -> None:
    """Time derivative ``dx`` of the packed state ``x`` of a drone with record ``params``.

    The effects of :mod:`~aeroswarm.vehicles.quadcopter.aero` switched on in
    ``params.aero`` add their terms (rotor drag, ground effect, downwash)."""
    k_thrust = params.thrust_coefficient
    k_torque = params.torque_coefficient
    rotor_rate = params.rotor_rate
    thrust = 0.0
    roll_torque = 0.0
    pitch_torque = 0.0
    yaw_torque = 0.0
    rotor_momentum = 0.0
    for j in range(4):
        speed = x[ROTOR_SPEED + j]
        rotor_thrust = k_thrust * speed * speed
        thrust += rotor_thrust
        roll_torque -= params.rotor_y[j] * rotor_thrust
        pitch_torque += params.rotor_x[j] * rotor_thrust
        spin = params.rotor_spin[j]
        yaw_torque -= spin * k_torque * speed * speed
        rotor_momentum += spin * speed
        dx[ROTOR_SPEED + j] = (rotor_speed_command[j] - speed) * rotor_rate
    rotor_momentum *= params.rotor_inertia

    qw, qx, qy, qz = x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    _, _, r02, _, _, r12, _, _, r22 = rotation_matrix(qw, qx, qy, qz)
    air_n = x[VELOCITY] - wind_n
    air_e = x[VELOCITY + 1] - wind_e
    air_d = x[VELOCITY + 2] - wind_d
    aero = params.aero
    if aero != 0:  # the downwash in the air, the ground under the rotors
        if aero & DOWNWASH != 0:
            air_n -= params.downwash_ned[0]
            air_e -= params.downwash_ned[1]
            air_d -= params.downwash_ned[2]
        if aero & GROUND_EFFECT != 0:
            more_thrust, more_roll, more_pitch = ground_effect_terms(x, params)
            thrust += more_thrust
            roll_torque += more_roll
            pitch_torque += more_pitch
    drag = (
        0.5
        * air_density
        * params.drag_area
        * math.sqrt(air_n * air_n + air_e * air_e + air_d * air_d)
    )
    inverse_mass = params.inverse_mass
    dx[POSITION] = x[VELOCITY]
    dx[POSITION + 1] = x[VELOCITY + 1]
    dx[POSITION + 2] = x[VELOCITY + 2]
    dx[VELOCITY] = (-thrust * r02 - drag * air_n) * inverse_mass
    dx[VELOCITY + 1] = (-thrust * r12 - drag * air_e) * inverse_mass
    dx[VELOCITY + 2] = (-thrust * r22 - drag * air_d) * inverse_mass + gravity
    if aero & ROTOR_DRAG != 0:
        f_n, f_e, f_d = rotor_drag_force(x, params, air_n, air_e, air_d)
        dx[VELOCITY] += f_n * inverse_mass
        dx[VELOCITY + 1] += f_e * inverse_mass
        dx[VELOCITY + 2] += f_d * inverse_mass

    p, q, r = x[ANGULAR_VELOCITY], x[ANGULAR_VELOCITY + 1], x[ANGULAR_VELOCITY + 2]
    (
        dx[QUATERNION],
        dx[QUATERNION + 1],
        dx[QUATERNION + 2],
        dx[QUATERNION + 3],
    ) = quaternion_rate(qw, qx, qy, qz, p, q, r)
    # Gyroscopic torque of the rotors: −ω × (0, 0, h_r).
    (
        dx[ANGULAR_VELOCITY],
        dx[ANGULAR_VELOCITY + 1],
        dx[ANGULAR_VELOCITY + 2],
    ) = angular_acceleration(
        p,
        q,
        r,
        roll_torque - q * rotor_momentum,
        pitch_torque + p * rotor_momentum,
        yaw_torque,
        params.inertia_gammas,
    )


@kernel(inline="always")
def ground_effect_terms(x: np.ndarray, params) -> tuple[float, float, float]:
    """Extra thrust [N], roll and pitch torque [N m] of the rotors in ground effect: each
    rotor's thrust times (T/T∞ − 1) at its hub height (:mod:`~aeroswarm.vehicles.
    quadcopter.aero`)."""
    qw, qx, qy, qz = x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    _, _, _, _, _, _, r20, r21, _ = rotation_matrix(qw, qx, qy, qz)
    thrust = roll = pitch = 0.0
    for j in range(4):
        speed = x[ROTOR_SPEED + j]
        hub_down = x[POSITION + 2] + r20 * params.rotor_x[j] + r21 * params.rotor_y[j]
        ratio = ground_effect_ratio(-hub_down, params.rotor_radius)
        extra = params.thrust_coefficient * speed * speed * (ratio - 1.0)
        thrust += extra
        roll -= params.rotor_y[j] * extra
        pitch += params.rotor_x[j] * extra
    return thrust, roll, pitch


@kernel(inline="always")
def rotor_drag_force(
    x: np.ndarray, params, air_n: float, air_e: float, air_d: float
) -> tuple[float, float, float]:
    """Rotor drag [N] in NED: f_b = −(Σ Ωᵢ) diag(k_d, k_d, k_z) Rᵀ v_a, rotated back."""
    qw, qx, qy, qz = x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_matrix(qw, qx, qy, qz)
    speed_sum = x[ROTOR_SPEED] + x[ROTOR_SPEED + 1] + x[ROTOR_SPEED + 2] + x[ROTOR_SPEED + 3]
    in_plane = speed_sum * params.rotor_drag[0]
    axial = speed_sum * params.rotor_drag[1]
    f_x = -in_plane * (r00 * air_n + r10 * air_e + r20 * air_d)
    f_y = -in_plane * (r01 * air_n + r11 * air_e + r21 * air_d)
    f_z = -axial * (r02 * air_n + r12 * air_e + r22 * air_d)
    return (
        r00 * f_x + r01 * f_y + r02 * f_z,
        r10 * f_x + r11 * f_y + r12 * f_z,
        r20 * f_x + r21 * f_y + r22 * f_z,
    )


@kernel(inline="always")
def _rate(x, args, dx):
    speed_command, params, gravity, air_density, wind_n, wind_e, wind_d = args
    derivative(x, speed_command, params, gravity, air_density, wind_n, wind_e, wind_d, dx)


@kernel(inline="always")
def integrate(
    x: np.ndarray,
    rotor_speed_command: np.ndarray,
    params,
    gravity: float,
    air_density: float,
    wind_n: float,
    wind_e: float,
    wind_d: float,
    dt: float,
    method: int,
    work: np.ndarray,
) -> None:
    """Advance ``x`` by one step ``dt`` with RK4 or Euler, the rotor command held."""
    args = (rotor_speed_command, params, gravity, air_density, wind_n, wind_e, wind_d)
    integrators.step(_rate, x, dt, method, work, args)


@kernel(inline="always")
def finish_step(
    x: np.ndarray,
    x_previous: np.ndarray,
    params,
    i: int,
    status_code: np.ndarray,
    status_time: np.ndarray,
    status_cause: np.ndarray,
    status_value: np.ndarray,
    time: float,
) -> bool:
    """Normalise q, stop a non-finite drone, apply ground contact. False: drone stopped."""
    if stop_if_diverged(
        x, x_previous, i, status_code, status_time, status_cause, status_value, time
    ):
        return False
    normalize_quaternion(x, QUATERNION)
    if x[POSITION + 2] < 0.0:
        lift_off(i, status_code, status_time, status_cause, status_value, time)
        return True

    # On or below the ground: put the drone on it, level, at rest.
    speed = math.sqrt(x[VELOCITY] ** 2 + x[VELOCITY + 1] ** 2 + x[VELOCITY + 2] ** 2)
    alive = touch_ground(
        i, speed, params.crash_speed, status_code, status_time, status_cause, status_value, time
    )
    x[POSITION + 2] = 0.0
    for k in range(3):
        x[VELOCITY + k] = 0.0
        x[ANGULAR_VELOCITY + k] = 0.0
    _, _, yaw = euler_from_quaternion(
        x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    )
    x[QUATERNION] = math.cos(0.5 * yaw)
    x[QUATERNION + 1] = 0.0
    x[QUATERNION + 2] = 0.0
    x[QUATERNION + 3] = math.sin(0.5 * yaw)
    return alive
