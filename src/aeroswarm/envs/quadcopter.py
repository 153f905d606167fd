"""Quadcopter tasks as Gymnasium vector environments: N envs are N drones of one group.

One :meth:`QuadcopterVectorEnv.step` writes the N actions into the group's command
records, makes **one** kernel call that advances every drone by
``physics_hz / control_hz`` physics steps with the autopilot below the action level
inlined (:mod:`aeroswarm.vehicles.quadcopter.step`), and computes the observations,
rewards and terminations as array operations. Envs that end are reset in the same step
(``metadata["autoreset_mode"]`` is ``SAME_STEP``; their last observations are in
``info["final_obs"]``, masked by ``info["_final_obs"]``). The tasks, spaces and reward
formulas are in docs/rl.md.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from aeroswarm.core.clock import Clock
from aeroswarm.core.records import records_of
from aeroswarm.core.status import Status
from aeroswarm.envs.kernels import evaluate, evaluation_buffers
from aeroswarm.envs.options import (
    aero_config,
    observation_options,
    quadcopter_group,
    random_wind,
    randomization,
    randomize_physics,
    wind_config,
)
from aeroswarm.envs.recording import RECORD_HZ, EpisodeRecorder
from aeroswarm.envs.single import same_step_reset
from aeroswarm.vehicles.rotation import quaternions_from_euler
from aeroswarm.world.wind import Wind

GRAVITY = 9.81  # m/s², the group's default
CRASH_PENALTY = 1.0  # reward of the step in which an env terminates by failure
SPIN_WEIGHT = 0.01  # s/rad, the body-rate penalty
START_ALTITUDE = 3.0  # m, every env's origin (its target for Hover)


class QuadcopterVectorEnv(VectorEnv):
    """N quadcopter envs stepped together (the base of the tasks below).

    ``action``: ``rotor_speeds`` | ``thrust_body_rates`` | ``attitude`` | ``velocity``;
    ``control_hz``: agent decisions per second (divides ``physics_hz``); ``preset``:
    ``swarmlab`` | ``crazyflie``; ``wind``: the scenarios' wind keys
    (``{"speed": 3, "turbulence": "light"}``); ``domain_randomization``: see
    :data:`~aeroswarm.envs.options.RANDOMIZED`; ``max_episode_s``: the truncation time
    [s]; ``observation``: :class:`~aeroswarm.envs.options.ObservationOptions` keys;
    ``start_radius``: the start's offset range [m] per axis; ``bound``: an env whose
    drone gets farther than this [m] from its origin terminates; ``record_path``: a
    folder to record the first 16 envs' episodes to (``aeroswarm replay`` opens it;
    :class:`~aeroswarm.envs.recording.EpisodeRecorder`), written when the env is closed;
    ``aero``: the aerodynamic effects (``{"rotor_drag": True, "ground_effect": True}``;
    downwash and battery sag have no place in a one-drone env).
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": [],
        "autoreset_mode": AutoresetMode.SAME_STEP,
    }
    task = 0.0  # the target is a position (1.0: a velocity)
    reward_rate = 2.0  # k of the reward exp(−k ‖e‖) − 0.01 ‖ω‖, 1/m (s/m for a velocity)
    default_episode_s = 5.0
    default_bound = 5.0

    def __init__(
        self,
        num_envs: int = 1,
        *,
        action: str = "attitude",
        control_hz: float = 100.0,
        physics_hz: float = 500.0,
        preset: str = "swarmlab",
        wind: Any = None,
        domain_randomization: dict[str, float] | None = None,
        max_episode_s: float | None = None,
        observation: dict[str, Any] | None = None,
        start_radius: float = 1.0,
        bound: float | None = None,
        record_path: str | None = None,
        render_mode: str | None = None,
        aero: Any = None,
    ) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs: must be ≥ 1 (got {num_envs})")
        self.num_envs = n = int(num_envs)
        self.action_level = action
        self.render_mode = render_mode
        self.group = quadcopter_group(n, action, preset, physics_hz)
        self.clock = Clock(physics_hz)
        self.steps_per_action = self.clock.period(control_hz, "control_hz")
        self.max_episode_s = float(max_episode_s or self.default_episode_s)
        self.bound = float(bound or self.default_bound)
        self.start_radius = float(start_radius)
        self.observe = observation_options(observation)
        self.ranges = randomization(domain_randomization)
        self.wind_config = wind_config(wind)
        self.group.use_aero(aero_config(aero))
        self._nominal = self.group.physics[0].copy()
        self._nominal_hover = float(self.group.hover_rotor_command()[0])
        self._hover_thrust = float(self._nominal["mass"]) * GRAVITY
        self._limits = self.group.limits[0]
        self.origin = np.zeros((n, 3))
        self.origin[:, 2] = -START_ALTITUDE
        self.target = np.zeros((n, 3))  # the task's target (position or velocity)
        self.elapsed = np.zeros(n)  # s, since each env's reset
        self._steady_wind = np.zeros((n, 3))
        self._wind: Wind | None = None
        self._step = 0
        size = 13 + (4 if self.observe.rotor_speeds else 0)
        self._settings = np.array([
            self.task, self.reward_rate, SPIN_WEIGHT, CRASH_PENALTY, self.bound**2,
            self.max_episode_s, float(self.observe.frame == "body"),
            float(self.observe.rotor_speeds),
        ])  # fmt: skip
        self._buffers = evaluation_buffers(n, size)
        self.recorder = None
        if record_path is not None:
            self.recorder = EpisodeRecorder(
                record_path, self.group, physics_hz, min(RECORD_HZ, control_hz)
            )
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (size,), np.float32)
        actions = 3 if action == "velocity" else 4
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (actions,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)

    # -- the task (overridden by each task) -------------------------------------------

    def _draw_task(self, rows: np.ndarray) -> None:
        """Draw ``target[rows]`` (a position for this base: the origin itself). The
        observation starts with the task error target − p [m] (or v* − v [m/s])."""
        self.target[rows] = self.origin[rows]

    # -- Gymnasium API ----------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Every env anew (``seed``: the one stream all draws come from)."""
        super().reset(seed=seed)
        self._step = 0
        if self.wind_config is not None:
            self._wind = Wind(self.wind_config, self.num_envs, self.np_random)
        self._reset_rows(np.arange(self.num_envs))
        return self._evaluate()[0].copy(), {}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Every env one decision: one kernel call of ``steps_per_action`` physics steps."""
        self._command(np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0))
        group, steps = self.group, self.steps_per_action
        self._blow()
        group.advance(self._step, steps, self.clock.dt)
        self._step += steps
        self.elapsed += steps * self.clock.dt
        if self.recorder is not None:
            self.recorder.advanced(steps)
        observation, reward, failed, truncated = (a.copy() for a in self._evaluate())
        info = same_step_reset(
            observation, failed | truncated, self._reset_rows, lambda: self._evaluate()[0]
        )
        return observation, reward, failed, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        """Close the recording (``record_path``), if any."""
        if self.recorder is not None:
            self.recorder.close()

    # -- the pieces -------------------------------------------------------------------

    def _command(self, a: np.ndarray) -> None:
        """The normalised actions a ∈ [−1, 1] → the autopilot's commands (docs/rl.md)."""
        group, limits = self.group, self._limits
        if self.action_level == "rotor_speeds":
            group.command.rotors[:] = np.clip(self._nominal_hover * (1.0 + a), 0.0, 1.0)
        elif self.action_level == "velocity":
            velocity = group.command.velocity_ned
            velocity[:, :2] = a[:, :2] * limits["speed_max_horizontal"]
            velocity[:, 2] = a[:, 2] * limits["speed_max_vertical"]
        else:
            body = group.controller.body_command
            body.thrust[:] = self._hover_thrust * (1.0 + a[:, 0])
            if self.action_level == "thrust_body_rates":
                body.body_rates[:, :2] = a[:, 1:3] * limits["rate_max_roll_pitch"]
                body.body_rates[:, 2] = a[:, 3] * limits["rate_max_yaw"]
            else:
                body.attitude_euler[:, :2] = a[:, 1:3] * limits["tilt_max"]
                body.attitude_euler[:, 2] = a[:, 3] * math.pi

    def _blow(self) -> None:
        """The wind each drone feels this step: the field's, plus its drawn steady wind."""
        state, wind = self.group.state, self.group.wind_ned
        if self._wind is not None:
            time = self._step * self.clock.dt
            self._wind.update(time, state.position_ned, state.velocity_ned, wind)
            wind += self._steady_wind
        elif self.ranges.get("wind"):
            wind[:] = self._steady_wind

    def _evaluate(self) -> tuple[np.ndarray, ...]:
        """Observations, rewards, failures and truncations of every env now (buffers
        reused between calls: :func:`~aeroswarm.envs.kernels.evaluate`)."""
        state, group = self.group.state, self.group
        evaluate(
            self.num_envs, state.position_ned, state.velocity_ned, state.quaternion,
            state.angular_velocity_body, state.rotor_speed, group.physics["rotor_max_speed"],
            group.status.code, self.origin, self.target, self.elapsed, self._settings,
            *self._buffers,
        )  # fmt: skip
        return self._buffers

    def _reset_rows(self, rows: np.ndarray) -> None:
        """Put the drones ``rows`` at rest near their origins, level, rotors at hover."""
        rng, group, k = self.np_random, self.group, rows.size
        if self.ranges:
            randomize_physics(self._nominal, group.physics, rows, self.ranges, rng)
            self._steady_wind[rows] = random_wind(k, self.ranges.get("wind", 0.0), rng)
        radius = self.start_radius
        state = group.state
        state.position_ned[rows] = self.origin[rows] + rng.uniform(-radius, radius, (k, 3))
        for array in (state.velocity_ned, state.acceleration_ned, state.angular_velocity_body):
            array[rows] = 0.0
        state.quaternion[rows] = quaternions_from_euler(np.zeros((k, 3)))
        hover = group.hover_rotor_command()[rows]
        group.rotor_command[rows] = hover[:, None]
        state.rotor_speed[rows] = (hover * group.physics["rotor_max_speed"][rows])[:, None]
        group.status.code[rows] = int(Status.FLYING)
        for array in group.status[1:]:
            array[rows] = 0
        _zero_rows(records_of(group.controller.state), rows)
        _zero_rows(group.command.records, rows)
        group.command.rotors[rows] = hover[:, None]
        if self.action_level not in ("rotor_speeds", "velocity"):
            _zero_rows(records_of(group.controller.body_command), rows)
            group.controller.body_command.thrust[rows] = self._hover_thrust
        self.elapsed[rows] = 0.0
        self._draw_task(rows)


def _zero_rows(records: np.ndarray, rows: np.ndarray) -> None:
    """Every field of ``records[rows]`` zero (False)."""
    records[rows] = np.zeros((), records.dtype)


class HoverVectorEnv(QuadcopterVectorEnv):
    """Hover: hold the origin (3 m up) from a random start within ± ``start_radius``."""


class ReachPositionVectorEnv(QuadcopterVectorEnv):
    """ReachPosition: fly to a goal drawn within ± ``goal_radius`` [m] of the origin."""

    default_bound = 10.0

    def __init__(self, num_envs: int = 1, *, goal_radius: float = 2.0, **kwargs: Any) -> None:
        self.goal_radius = float(goal_radius)
        super().__init__(num_envs, start_radius=kwargs.pop("start_radius", 0.0), **kwargs)

    def _draw_task(self, rows: np.ndarray) -> None:
        r = self.goal_radius
        self.target[rows] = self.origin[rows] + self.np_random.uniform(-r, r, (rows.size, 3))


class VelocityTrackingVectorEnv(QuadcopterVectorEnv):
    """VelocityTracking: fly at a velocity drawn within ± ``speed`` [m/s] per axis."""

    default_episode_s = 5.0
    default_bound = 30.0
    task = 1.0
    reward_rate = 1.0

    def __init__(self, num_envs: int = 1, *, speed: float = 2.0, **kwargs: Any) -> None:
        self.speed = float(speed)
        super().__init__(num_envs, start_radius=kwargs.pop("start_radius", 0.0), **kwargs)

    def _draw_task(self, rows: np.ndarray) -> None:
        s = self.speed
        self.target[rows] = self.np_random.uniform(-s, s, (rows.size, 3))
        self.target[rows, 2] *= 0.5  # gentler climbs and descents
