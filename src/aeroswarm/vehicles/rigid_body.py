"""Rigid-body pieces every 6-DOF vehicle shares (Beard & McLain 2012, ch. 3).

Rotational dynamics with a symmetric inertia tensor (J_x, J_y, J_z, J_xz) through the
book's constants Γ = J_x J_z − J_xz² and γ₁…γ₈:

    ṗ = γ₁ p q − γ₂ q r + γ₃ l + γ₄ n
    q̇ = γ₅ p r − γ₆ (p² − r²) + m / J_y
    ṙ = γ₇ p q − γ₁ q r + γ₄ l + γ₈ n

With J_xz = 0 these are Euler's equations J ω̇ = τ − ω × J ω.

A drone's packed state starts with the rigid body, 13 floats: position p (NED) [m],
velocity v (NED) [m/s], quaternion q (body → NED, scalar first) and body rates ω
[rad/s]; a kind appends its own states (a quadcopter's rotor speeds) after them.
"""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.core.kernel import kernel
from aeroswarm.core.status import divergence, mark_diverged

POSITION = 0
VELOCITY = 3
QUATERNION = 6
ANGULAR_VELOCITY = 10
RIGID_BODY_SIZE = 13


@kernel(inline="always")
def load_rigid_body(state, i: int, x: np.ndarray) -> None:
    """Copy drone ``i``'s rigid-body rows of the group's ``state`` arrays into ``x``."""
    for k in range(3):
        x[POSITION + k] = state.position_ned[i, k]
        x[VELOCITY + k] = state.velocity_ned[i, k]
        x[ANGULAR_VELOCITY + k] = state.angular_velocity_body[i, k]
    for k in range(4):
        x[QUATERNION + k] = state.quaternion[i, k]


@kernel(inline="always")
def store_rigid_body(state, i: int, x: np.ndarray) -> None:
    """Copy the rigid-body part of ``x`` back into drone ``i``'s rows of ``state``."""
    for k in range(3):
        state.position_ned[i, k] = x[POSITION + k]
        state.velocity_ned[i, k] = x[VELOCITY + k]
        state.angular_velocity_body[i, k] = x[ANGULAR_VELOCITY + k]
    for k in range(4):
        state.quaternion[i, k] = x[QUATERNION + k]


def inertia_gammas(jx: float, jy: float, jz: float, jxz: float = 0.0) -> np.ndarray:
    """γ₁…γ₈ (index 0…7) and 1/J_y (index 8) of an inertia tensor [kg m²]."""
    gamma = jx * jz - jxz**2
    return np.array(
        [
            jxz * (jx - jy + jz) / gamma,
            (jz * (jz - jy) + jxz**2) / gamma,
            jz / gamma,
            jxz / gamma,
            (jz - jx) / jy,
            jxz / jy,
            ((jx - jy) * jx + jxz**2) / gamma,
            jx / gamma,
            1.0 / jy,
        ]
    )


@kernel(inline="always")
def angular_acceleration(p, q, r, roll_torque, pitch_torque, yaw_torque, gammas):
    """Body angular acceleration (ṗ, q̇, ṙ) [rad/s²] from rates [rad/s] and torques [N m]."""
    return (
        gammas[0] * p * q - gammas[1] * q * r + gammas[2] * roll_torque + gammas[3] * yaw_torque,
        gammas[4] * p * r - gammas[5] * (p * p - r * r) + gammas[8] * pitch_torque,
        gammas[6] * p * q - gammas[0] * q * r + gammas[3] * roll_torque + gammas[7] * yaw_torque,
    )


@kernel(inline="always")
def quaternion_rate(qw, qx, qy, qz, p, q, r):
    """q̇ = ½ q ⊗ (0, ω) for body rates ω = (p, q, r)."""
    return (
        0.5 * (-qx * p - qy * q - qz * r),
        0.5 * (qw * p + qy * r - qz * q),
        0.5 * (qw * q + qz * p - qx * r),
        0.5 * (qw * r + qx * q - qy * p),
    )


@kernel(inline="always")
def normalize_quaternion(x: np.ndarray, offset: int) -> None:
    """Rescale the quaternion stored at ``x[offset:offset + 4]`` to unit norm."""
    inverse_norm = 1.0 / math.sqrt(
        x[offset] ** 2 + x[offset + 1] ** 2 + x[offset + 2] ** 2 + x[offset + 3] ** 2
    )
    for k in range(4):
        x[offset + k] *= inverse_norm


@kernel(inline="always")
def stop_if_diverged(x, x_previous, i, status_code, status_time, status_cause, status_value, time):
    """A non-finite or absurd state (``core.status.divergence``): restore the last sound
    one, mark the drone diverged. True if so."""
    total = 0.0
    for k in range(x.shape[0]):
        total += x[k]
    p2 = x[POSITION] ** 2 + x[POSITION + 1] ** 2 + x[POSITION + 2] ** 2
    v2 = x[VELOCITY] ** 2 + x[VELOCITY + 1] ** 2 + x[VELOCITY + 2] ** 2
    cause = divergence(p2, v2, total)
    if cause == 0:
        return False
    x[:] = x_previous
    mark_diverged(i, status_code, status_time, status_cause, status_value, time, cause, p2, v2)
    return True
