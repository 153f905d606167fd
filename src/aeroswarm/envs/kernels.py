"""The quadcopter envs' observation, reward and termination in one Numba loop over envs.

A step's Python side is then two calls (the tick and this), whatever N: NumPy's ~40
small array operations cost more than the physics step of a single drone.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from aeroswarm.core.kernel import drone_loop
from aeroswarm.vehicles.rotation import rotation_matrix

FLYING = 0


@drone_loop()
def evaluate(
    position, velocity, quaternion, rates, rotor_speed, rotor_max_speed, status, origin, target,
    elapsed, settings, observation, reward, failed, truncated,
):  # fmt: skip
    """Fill ``observation`` (N, size) float32, ``reward`` (N,) float32, ``failed`` and
    ``truncated`` (N,) bool for every env.

    ``settings`` (float64): the task (0: ``target`` is a position [m], 1: a velocity
    [m/s]), the reward's exponent rate k [1/m or s/m], the spin weight [s/rad], the
    crash reward, the bound² [m²], the episode length [s], body frame (1) or world (0),
    rotor speeds observed (1) or not. Reward: exp(−k ‖e‖) − w ‖ω‖; −crash reward for a
    failure (status not flying, farther than the bound from the origin, or tilted past
    90°); truncated at the episode length unless failed.
    """
    task, rate, spin, crash, bound_sq, episode_s, body, rotors = (
        settings[0], settings[1], settings[2], settings[3], settings[4], settings[5],
        settings[6], settings[7],
    )  # fmt: skip
    for i in prange(position.shape[0]):
        w, x, y, z = quaternion[i, 0], quaternion[i, 1], quaternion[i, 2], quaternion[i, 3]
        r22 = 1.0 - 2.0 * (x * x + y * y)
        error_sq = 0.0
        away_sq = 0.0
        for k in range(3):
            now = velocity[i, k] if task == 1.0 else position[i, k]
            e = target[i, k] - now
            error_sq += e * e
            a = position[i, k] - origin[i, k]
            away_sq += a * a
            observation[i, k] = e
            observation[i, 3 + k] = velocity[i, k]
        if body == 1.0:  # Rᵀ e and Rᵀ v, R the rotation body → NED
            r00, r01, r02, r10, r11, r12, r20, r21, _ = rotation_matrix(w, x, y, z)
            for j in (0, 3):
                n, e, d = observation[i, j], observation[i, j + 1], observation[i, j + 2]
                observation[i, j] = r00 * n + r10 * e + r20 * d
                observation[i, j + 1] = r01 * n + r11 * e + r21 * d
                observation[i, j + 2] = r02 * n + r12 * e + r22 * d
        for k in range(4):
            observation[i, 6 + k] = quaternion[i, k]
            if rotors == 1.0:
                observation[i, 13 + k] = rotor_speed[i, k] / rotor_max_speed[i]
        spin_sq = 0.0
        for k in range(3):
            observation[i, 10 + k] = rates[i, k]
            spin_sq += rates[i, k] * rates[i, k]
        fail = status[i] != FLYING or away_sq > bound_sq or r22 < 0.0
        failed[i] = fail
        truncated[i] = (not fail) and elapsed[i] >= episode_s - 1e-9
        if fail:
            reward[i] = -crash
        else:
            reward[i] = math.exp(-rate * math.sqrt(error_sq)) - spin * math.sqrt(spin_sq)


def evaluation_buffers(n: int, size: int) -> tuple[np.ndarray, ...]:
    """The output arrays of :func:`evaluate` for ``n`` envs of observation ``size``."""
    return (
        np.zeros((n, size), dtype=np.float32), np.zeros(n, dtype=np.float32),
        np.zeros(n, dtype=bool), np.zeros(n, dtype=bool),
    )  # fmt: skip
