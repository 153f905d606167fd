"""Olfati-Saber's flocking rule as a policy of the PettingZoo swarm, against random actions.

Each agent reads only its own observation (its velocity, the migration velocity, its k
nearest neighbours' relative positions and velocities, the nearest obstacle point) and
returns a velocity command: the rule's acceleration (Olfati-Saber 2006, algorithm 3:
the gradient of the pairwise potential, velocity consensus, obstacle repulsion and the
migration term) integrated over a short lead time. Its return is far above random
actions', which shows the observation and the reward carry what flocking needs.

    python examples/swarm_policy.py [--drones 10] [--seconds 10]
"""

from __future__ import annotations

import argparse

import numpy as np

from aeroswarm.envs.flocking import NEIGHBOR_SIZE, parallel_env

EPSILON, H_ALPHA, A, B = 0.1, 0.2, 5.0, 5.0  # σ-norm ε, bump h, φ's a and b (the paper's)
C1_ALPHA, C1_BETA, C2_GAMMA = 1.0, 10.0, 2.0  # gains: lattice, obstacles, migration
LEAD_S = 0.5  # s, the acceleration becomes a velocity command over this time


def _sigma_norm(z: np.ndarray) -> np.ndarray:
    return (np.sqrt(1.0 + EPSILON * z * z) - 1.0) / EPSILON


def _bump(z: np.ndarray, h: float) -> np.ndarray:
    inside = (z >= h) & (z <= 1.0)
    return np.where(z < h, 1.0, np.where(inside, 0.5 * (1 + np.cos(np.pi * (z - h) / (1 - h))), 0))


def _phi_alpha(s: np.ndarray, r_sigma: float, d_sigma: float) -> np.ndarray:
    c = abs(A - B) / np.sqrt(4 * A * B)
    z = s - d_sigma
    phi = 0.5 * ((A + B) * (z + c) / np.sqrt(1 + (z + c) ** 2) + (A - B))
    return _bump(s / r_sigma, H_ALPHA) * phi


def olfati_saber_policy(
    observation: np.ndarray, k: int, distance: float, speed_max: float
) -> np.ndarray:
    """The action a ∈ [−1, 1]³ of one agent from its observation (layout: the env's docs)."""
    velocity, migration = observation[0:3], observation[3:6]
    slots = observation[9 : 9 + NEIGHBOR_SIZE * k].reshape(k, NEIGHBOR_SIZE)
    present = slots[:, 6] > 0
    q, p = slots[present, 0:3], slots[present, 3:6]
    r_sigma, d_sigma = _sigma_norm(np.array(1.2 * distance)), _sigma_norm(np.array(distance))
    s = _sigma_norm(np.linalg.norm(q, axis=1))
    n_ij = q / np.sqrt(1.0 + EPSILON * np.sum(q * q, axis=1))[:, None]
    a_ij = _bump(s / r_sigma, H_ALPHA)
    u = C1_ALPHA * (_phi_alpha(s, r_sigma, d_sigma)[:, None] * n_ij).sum(axis=0)
    u += 2 * np.sqrt(C1_ALPHA) * (a_ij[:, None] * p).sum(axis=0)
    obstacle = observation[9 + NEIGHBOR_SIZE * k : 12 + NEIGHBOR_SIZE * k]
    gap = np.linalg.norm(obstacle)
    safe = 0.6 * distance
    if 0.0 < gap < safe:  # β-agent: push away from the nearest obstacle point
        u -= C1_BETA * (safe - gap) / gap * obstacle
    u += C2_GAMMA * (migration - velocity)
    return np.clip((velocity + LEAD_S * u) / speed_max, -1.0, 1.0)


def episode_return(policy: str, drones: int, seconds: float, seed: int) -> float:
    """The swarm's return (the agents' rewards summed) of one episode."""
    env = parallel_env(drones=drones, max_episode_s=seconds)
    observations, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    total = 0.0
    while env.agents:
        if policy == "olfati-saber":
            actions = {a: olfati_saber_policy(o, env.k, env.distance, env.speed_max)
                       for a, o in observations.items()}  # fmt: skip
        else:
            actions = {a: rng.uniform(-1.0, 1.0, 3) for a in env.agents}
        observations, rewards, _, _, _ = env.step(actions)
        total += sum(rewards.values())
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drones", type=int, default=10)
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    for policy in ("olfati-saber", "random"):
        value = episode_return(policy, args.drones, args.seconds, seed=0)
        print(f"{policy:>12}: return {value:10.1f} ({args.drones} drones, {args.seconds:g} s)")


if __name__ == "__main__":
    main()
