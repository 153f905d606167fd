"""A swarm as a PettingZoo ``ParallelEnv``: every drone is an agent (``parallel_env(drones=…)``).

The drones are one quadcopter group flown by the velocity autopilot; one step writes every
agent's velocity command and makes one kernel call. Each agent observes itself, its k
nearest neighbours heard over the radio (:class:`~aeroswarm.swarm.communication.
Communication`'s ``radio_range``, found by the flocking stage's neighbour search,
:func:`~aeroswarm.swarm.neighbors.find_neighbors`), the nearest obstacle point (its
β-agent, :meth:`~aeroswarm.swarm.obstacles.Obstacles.surface_points`) and the migration
objective. Collisions are those of the ``flocking`` scenario
(:func:`~aeroswarm.swarm.collisions.find_collisions`: drones closer than 2 r_c, a drone
within r_c of an obstacle, the ground); a drone that collides or crashes leaves
``agents``. Rewards (Olfati-Saber 2006's three goals, per agent and step; docs/rl.md):

* lattice (cohesion and separation): −mean over neighbours of |‖q_j − q_i‖ − d| / d;
* alignment: −mean over neighbours of ‖p_j − p_i‖ / v_max;
* migration: −‖p_i − p_r‖ / v_max;
* alive: +1 per step (leaving early is no way out of the terms above);
* collision: −10 in the step the agent collides (it then terminates).
"""

from __future__ import annotations

import functools
import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from aeroswarm.core.clock import Clock
from aeroswarm.core.status import Status
from aeroswarm.envs.options import quadcopter_group
from aeroswarm.swarm.collisions import find_collisions
from aeroswarm.swarm.communication import Communication
from aeroswarm.swarm.neighbors import find_neighbors
from aeroswarm.swarm.obstacles import Obstacles

COLLISION_PENALTY = 10.0
ALIVE_BONUS = 1.0
ALTITUDE = 10.0  # m, the start grid's altitude
NEIGHBOR_SIZE = 7  # relative position (3), relative velocity (3), present (1)


class FlockingParallelEnv(ParallelEnv):
    """``drones`` quadcopters flocking; each agent commands its velocity.

    Keyword arguments: ``neighbors`` k (observed nearest neighbours), ``radio_range`` [m]
    (no link beyond it), ``distance`` d [m] (desired spacing, the start grid's too),
    ``migration_velocity`` p_r (NED) [m/s], ``obstacles`` (a list of spheres
    ``(north, east, down, radius)`` [m], default one ahead of the flock), ``collision_radius``
    r_c [m], ``speed_max`` v_max [m/s] (the action a ∈ [−1, 1]³ is a · v_max),
    ``control_hz`` (decisions per second), ``max_episode_s`` [s], ``preset``.
    Observation per agent (9 + 7 k + 3): own velocity (3), p_r (3), goal-free migration
    aid 0 (3: reserved for a goal point, zero), then per neighbour slot, nearest first,
    q_j − q_i, p_j − p_i and 1 (zeros for an empty slot), then the nearest obstacle point
    minus q_i (zeros without obstacles).
    """

    metadata: ClassVar[dict[str, Any]] = {"name": "aeroswarm_flocking_v0", "render_modes": []}

    def __init__(
        self,
        drones: int = 10,
        *,
        neighbors: int = 6,
        radio_range: float = 20.0,
        distance: float = 7.0,
        migration_velocity: tuple[float, float, float] = (3.0, 0.0, 0.0),
        obstacles: list[tuple[float, float, float, float]] | None = None,
        collision_radius: float = 0.5,
        speed_max: float = 5.0,
        control_hz: float = 20.0,
        physics_hz: float = 500.0,
        max_episode_s: float = 20.0,
        preset: str = "swarmlab",
        render_mode: str | None = None,
    ) -> None:
        self.n = int(drones)
        self.k = int(neighbors)
        self.communication = Communication(radio_range=radio_range)
        self.distance = float(distance)
        self.migration = np.asarray(migration_velocity, dtype=np.float64)
        spheres = np.asarray(
            [(40.0, 4.0, -ALTITUDE, 4.0)] if obstacles is None else obstacles, dtype=np.float64
        ).reshape(-1, 4)
        self.obstacles = (
            Obstacles(sphere_centers=spheres[:, :3], sphere_radii=spheres[:, 3])
            if len(spheres)
            else Obstacles()
        )
        self.collision_radius = float(collision_radius)
        self.speed_max = float(speed_max)
        self.max_episode_s = float(max_episode_s)
        self.render_mode = render_mode
        self.group = quadcopter_group(self.n, "velocity", preset, physics_hz, name="swarm")
        self.clock = Clock(physics_hz)
        self.steps_per_action = self.clock.period(control_hz, "control_hz")
        self.possible_agents = [f"drone_{i}" for i in range(self.n)]
        self.agents: list[str] = []
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}
        self._alive = np.zeros(self.n, dtype=bool)
        size = 9 + NEIGHBOR_SIZE * self.k + 3
        self._observation_space = gym.spaces.Box(-np.inf, np.inf, (size,), np.float32)
        self._action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self._step = 0
        self._rng, _ = seeding.np_random(None)

    @functools.cache  # noqa: B019 (one space object per agent, as the API asks)
    def observation_space(self, agent: str) -> gym.spaces.Box:
        return self._observation_space

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> gym.spaces.Box:
        return self._action_space

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Every drone at rest on a square grid of spacing d (scattered by ± d/4) at 10 m."""
        if seed is not None:
            self._rng, _ = seeding.np_random(seed)
        side = math.ceil(math.sqrt(self.n))
        grid = np.array([(i // side, i % side) for i in range(self.n)], dtype=np.float64)
        position = np.zeros((self.n, 3))
        position[:, :2] = (grid - 0.5 * (side - 1)) * self.distance
        position[:, :2] += self._rng.uniform(-0.25, 0.25, (self.n, 2)) * self.distance
        position[:, 2] = -ALTITUDE
        self.group.place(position)
        self._step = 0
        self._alive[:] = True
        self.agents = list(self.possible_agents)
        observations = self._observe()
        return observations, {agent: {} for agent in self.agents}

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        """Every living agent one decision; one kernel call for the whole swarm."""
        group = self.group
        command = np.zeros((self.n, 3))
        for agent, action in actions.items():
            command[self._index[agent]] = np.clip(action, -1.0, 1.0)
        group.command.velocity_ned[:] = command * self.speed_max
        group.advance(self._step, self.steps_per_action, self.clock.dt)
        self._step += self.steps_per_action
        living = np.flatnonzero(self._alive)
        neighbors = self._neighbors(living)
        reward = self._rewards(living, neighbors)
        collided = np.zeros(self.n, dtype=bool)
        collisions = find_collisions(group.state.position_ned[living], self.collision_radius,
                                     self.obstacles)  # fmt: skip
        collided[living[collisions.drones]] = True
        collided |= group.status.code != int(Status.FLYING)
        reward[collided] -= COLLISION_PENALTY
        group.status.code[collided & self._alive] = int(Status.CRASHED)  # frozen from now on
        observations = self._observe(neighbors)
        out_of_time = self._step * self.clock.dt >= self.max_episode_s - 1e-9
        agents = self.agents
        rewards = {a: float(reward[self._index[a]]) for a in agents}
        terminations = {a: bool(collided[self._index[a]]) for a in agents}
        truncations = {a: out_of_time and not terminations[a] for a in agents}
        self._alive &= ~collided
        if out_of_time:
            self._alive[:] = False
        self.agents = [a for a in agents if self._alive[self._index[a]]]
        return observations, rewards, terminations, truncations, {a: {} for a in agents}

    # -- the pieces -------------------------------------------------------------------

    def _neighbors(self, living: np.ndarray) -> np.ndarray:
        """(N, k) agent index of each agent's neighbour slots (nearest first, −1 empty),
        among the living, within the radio range."""
        slots = np.full((self.n, self.k), -1, dtype=np.int64)
        if living.size < 2:
            return slots
        found = find_neighbors(self.group.state.position_ned[living],
                               self.communication.radio_range, max_neighbors=self.k)  # fmt: skip
        counts = found.counts
        rows = np.repeat(np.arange(living.size), counts)
        columns = np.arange(found.indices.size) - np.repeat(found.offsets[:-1], counts)
        slots[living[rows], columns] = living[found.indices]
        return slots

    def _observe(self, slots: np.ndarray | None = None) -> dict[str, np.ndarray]:
        living = np.flatnonzero(self._alive)
        slots = self._neighbors(living) if slots is None else slots
        state = self.group.state
        position, velocity = state.position_ned, state.velocity_ned
        present = slots >= 0
        other = np.where(present, slots, np.arange(self.n)[:, None])
        relative_q = np.where(present[..., None], position[other] - position[:, None], 0.0)
        relative_p = np.where(present[..., None], velocity[other] - velocity[:, None], 0.0)
        neighbors = np.concatenate([relative_q, relative_p, present[..., None]], axis=2)
        obstacle = np.zeros((self.n, 3))
        if len(self.obstacles):
            beta = self.obstacles.surface_points(position, velocity)
            nearest = np.argmin(beta.signed_distances, axis=1)
            obstacle = beta.positions[np.arange(self.n), nearest] - position
        table = np.concatenate(
            [velocity, np.broadcast_to(self.migration, (self.n, 3)), np.zeros((self.n, 3)),
             neighbors.reshape(self.n, -1), obstacle],
            axis=1, dtype=np.float32,
        )  # fmt: skip
        return {a: table[self._index[a]] for a in self.agents}

    def _rewards(self, living: np.ndarray, slots: np.ndarray) -> np.ndarray:
        """The lattice, alignment and migration terms (N,) (the module's formulas)."""
        state = self.group.state
        position, velocity = state.position_ned, state.velocity_ned
        present = slots >= 0
        other = np.where(present, slots, np.arange(self.n)[:, None])
        count = np.maximum(present.sum(axis=1), 1)
        gap = np.linalg.norm(position[other] - position[:, None], axis=2)
        lattice = -np.where(present, np.abs(gap - self.distance) / self.distance, 0.0).sum(1)
        drift = np.linalg.norm(velocity[other] - velocity[:, None], axis=2)
        alignment = -np.where(present, drift / self.speed_max, 0.0).sum(axis=1)
        migration = -np.linalg.norm(velocity - self.migration, axis=1) / self.speed_max
        lonely = ~present.any(axis=1)  # no neighbour heard: as far off as the radio allows
        lattice[lonely] = -self.communication.radio_range / self.distance
        return ALIVE_BONUS + lattice / count + alignment / count + migration

    def render(self) -> None:
        """No rendering (``render_modes`` is empty)."""

    def close(self) -> None:
        """Nothing to release."""


def parallel_env(drones: int = 10, **kwargs: Any) -> FlockingParallelEnv:
    """The swarm of ``drones`` agents (keyword arguments: :class:`FlockingParallelEnv`)."""
    return FlockingParallelEnv(drones, **kwargs)
