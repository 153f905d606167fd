"""The fixed-wing aircraft to a waypoint: N envs are N aircraft of one group, flown by
the course/altitude/airspeed autopilot (successive loop closure, Beard & McLain 2012
ch. 6), one kernel call per step for all of them."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from aeroswarm.control.autopilots import flown_group
from aeroswarm.core.clock import Clock
from aeroswarm.core.status import Status
from aeroswarm.envs.single import same_step_reset

ALTITUDE = 100.0  # m, the start altitude and the waypoints' mean
REACHED = 20.0  # m, a waypoint is reached closer than this
BONUS = 10.0  # reward of reaching it; minus that for a crash or leaving the bound
COURSE_STEP = math.pi / 2  # rad, the course command's range about the current course
ALTITUDE_STEP = 20.0  # m, the altitude command's range about the current altitude
AIRSPEED_STEP = 5.0  # m/s, the airspeed command's range about the trim airspeed
SCALE = 100.0  # m, the waypoint offset in the observation is divided by this


class FixedWingWaypointVectorEnv(VectorEnv):
    """Fly each aircraft to a waypoint drawn 150–300 m away at 100 ± 20 m.

    Actions a ∈ [−1, 1]³: course χ + a₀ π/2, altitude h + 20 a₁ m, airspeed V_trim +
    5 a₂ m/s (commands to the autopilot, which flies the surfaces). Observation (14):
    (waypoint − p)/100 m, v/V_trim, q, ω [rad/s], V_a/V_trim. Reward: the progress
    (d_before − d)/(V_trim Δt) per step, +10 on reaching the waypoint (terminated), −10
    on a crash or beyond ``bound`` [m] (terminated). ``control_hz``, ``physics_hz`` and
    ``max_episode_s`` as for the quadcopter envs.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": [],
        "autoreset_mode": AutoresetMode.SAME_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        *,
        control_hz: float = 100.0,
        physics_hz: float = 500.0,
        preset: str = "aerosonde",
        max_episode_s: float = 60.0,
        bound: float = 1000.0,
        render_mode: str | None = None,
    ) -> None:
        self.num_envs = n = int(num_envs)
        self.render_mode = render_mode
        self.group = flown_group("fixed-wing", n, autopilot="course", preset=preset,
                                 physics_hz=physics_hz, name="envs")  # fmt: skip
        self.clock = Clock(physics_hz)
        self.steps_per_action = self.clock.period(control_hz, "control_hz")
        self.max_episode_s = float(max_episode_s)
        self.bound = float(bound)
        self.trim_airspeed = float(self.group.trim.airspeed)
        self.waypoint = np.zeros((n, 3))
        self.distance = np.zeros(n)
        self.elapsed = np.zeros(n)
        self._step = 0
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (14,), np.float32)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._step = 0
        self._reset_rows(np.arange(self.num_envs))
        return self._observe(), {}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        a = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0)
        group, command = self.group, self.group.command
        command.course[:] = group.course + a[:, 0] * COURSE_STEP
        command.altitude[:] = -group.state.position_ned[:, 2] + a[:, 1] * ALTITUDE_STEP
        command.airspeed[:] = self.trim_airspeed + a[:, 2] * AIRSPEED_STEP
        group.advance(self._step, self.steps_per_action, self.clock.dt)
        self._step += self.steps_per_action
        dt = self.steps_per_action * self.clock.dt
        self.elapsed += dt
        before = self.distance.copy()
        self.distance[:] = np.linalg.norm(self.waypoint - group.state.position_ned, axis=1)
        reward = (before - self.distance) / (self.trim_airspeed * dt)
        reached = self.distance < REACHED
        failed = group.status.code != int(Status.FLYING)
        failed |= np.linalg.norm(group.state.position_ned[:, :2], axis=1) > self.bound
        reward[reached] += BONUS
        reward[failed] = -BONUS
        terminated = reached | failed
        truncated = ~terminated & (self.elapsed >= self.max_episode_s - 1e-9)
        observation = self._observe()
        info = same_step_reset(observation, terminated | truncated, self._reset_rows, self._observe)
        return observation, reward.astype(np.float32), terminated, truncated, info

    def _observe(self) -> np.ndarray:
        state = self.group.state
        return np.concatenate(
            [(self.waypoint - state.position_ned) / SCALE, state.velocity_ned / self.trim_airspeed,
             state.quaternion, state.angular_velocity_body,
             state.air_data[:, :1] / self.trim_airspeed],
            axis=1, dtype=np.float32,
        )  # fmt: skip

    def _reset_rows(self, rows: np.ndarray) -> None:
        """Aircraft ``rows`` trimmed at the origin, 100 m up, on a random course; a new
        waypoint each. The group's placement is for all aircraft: the others' rows of
        every per-aircraft array are kept and put back."""
        rng, group, k = self.np_random, self.group, rows.size
        arrays = [*group.state, *group.status, group.controls, group.command.records]
        arrays += [a for a in group.controller.arrays() if a.shape[:1] == (self.num_envs,)]
        kept = np.ones(self.num_envs, dtype=bool)
        kept[rows] = False
        saved = [a[kept].copy() for a in arrays]
        position = group.state.position_ned.copy()
        position[rows] = (0.0, 0.0, -ALTITUDE)
        course = group.course.copy()
        course[rows] = rng.uniform(-math.pi, math.pi, k)
        group.place(position, course)
        for array, rows_kept in zip(arrays, saved, strict=True):
            array[kept] = rows_kept
        bearing = rng.uniform(-math.pi, math.pi, k)
        reach = rng.uniform(150.0, 300.0, k)
        self.waypoint[rows] = np.column_stack([
            reach * np.cos(bearing), reach * np.sin(bearing),
            -ALTITUDE + rng.uniform(-20.0, 20.0, k),
        ])  # fmt: skip
        self.distance[rows] = np.linalg.norm(self.waypoint[rows] - group.state.position_ned[rows],
                                             axis=1)  # fmt: skip
        self.elapsed[rows] = 0.0
