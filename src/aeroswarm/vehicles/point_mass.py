"""Point-mass vehicles for ``fidelity=fast``: velocity tracking with bounded speed and acceleration.

Each agent tracks its commanded velocity v_c (from a velocity, position or
acceleration command) through a first-order lag, v̇ = (v_c − v)/τ (τ = 0: in one
step), with ‖v̇‖ ≤ a_max, horizontal speed ≤ v_max,h and vertical ≤ v_max,v. It is
integrated with the semi-implicit forward Euler rule v ← v + v̇ Δt, p ← p + v Δt, so
with τ = 0 the position moves by v_c Δt per step, as in the seed's fast mode.

Wind: the limits and the lag act on the air-relative velocity v − f w, so an agent
drifts by the fraction f = ``wind_fraction`` of the wind w (0, the default, ignores it
as the seed's fast mode did; 1 drifts with the air mass like a real multirotor).

Point masses are the ``point-mass`` vehicle kind and the ``fast`` model of quadcopters.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import prange

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.config.sections import Section
from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, drone_loop, kernel
from aeroswarm.core.status import (
    Status,
    StatusArrays,
    divergence,
    lift_off,
    mark_diverged,
    touch_ground,
)
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.adapters import HoverAdapter
from aeroswarm.vehicles.commands import ACCELERATION, POSITION, VELOCITY, CommandMode
from aeroswarm.vehicles.group import VehicleGroup
from aeroswarm.vehicles.kinds import GroupSetup, VehicleKind, VehicleModel

_CRASHED = int(Status.CRASHED)
_MODE_IDS = {"velocity": 0, "acceleration": 1, "position": 2}
_VELOCITY, _ACCELERATION, _POSITION = _MODE_IDS.values()
MODES = {mode.name: mode for mode in (VELOCITY, ACCELERATION, POSITION)}


class PointMassParameters(StrictModel):
    """Limits and response of a point-mass agent."""

    velocity_time_constant: float = quantity(
        0.3, "s", "first-order lag of the velocity response (0 = instant)", ge=0
    )
    acceleration_max: float = quantity(8.0, "m/s^2", "maximum acceleration magnitude", gt=0)
    speed_max_horizontal: float = quantity(10.0, "m/s", "maximum horizontal speed", gt=0)
    speed_max_vertical: float = quantity(5.0, "m/s", "maximum vertical speed", gt=0)
    position_gain: float = quantity(1.0, "1/s", "position mode: v_c = K (p_c − p)", gt=0)
    crash_speed: float = quantity(3.0, "m/s", "ground impact speed that counts as a crash", gt=0)
    wind_fraction: float = quantity(
        0.0, "-", "fraction f of the wind the agent drifts with (0 ignores it)", ge=0, le=1
    )


POINT_MASS_DTYPE = np.dtype([(name, np.float64) for name in PointMassParameters.model_fields])
"""Per-agent parameters: one record per agent (``group.physics["acceleration_max"]`` is (N,))."""


class PointMassCommand(NamedTuple):
    yaw: np.ndarray  # (N,) rad
    position_ned: np.ndarray  # (N, 3) m
    velocity_ned: np.ndarray  # (N, 3) m/s
    acceleration_ned: np.ndarray  # (N, 3) m/s²


class PointMassState(NamedTuple):
    position_ned: np.ndarray  # (N, 3) m
    velocity_ned: np.ndarray  # (N, 3) m/s
    acceleration_ned: np.ndarray  # (N, 3) m/s²
    velocity_setpoint: np.ndarray  # (N, 3) m/s, the tracked velocity v_c


@kernel(inline="always")
def _advance_agent(
    i, position, velocity, acceleration, velocity_setpoint, physics, command_position,
    command_velocity, command_acceleration, status_code, status_time, status_cause,
    status_value, wind_ned, mode, first_step, n_steps, dt,
):  # fmt: skip
    """Advance agent ``i``; returns 1 if its status changed."""
    if status_code[i] >= _CRASHED:
        return 0
    initial_status = status_code[i]
    p = position[i]
    v = velocity[i]
    a = acceleration[i]
    v_c = velocity_setpoint[i]
    tau = max(physics.velocity_time_constant, dt)
    a_max = physics.acceleration_max
    speed_h = physics.speed_max_horizontal
    speed_v = physics.speed_max_vertical
    drift = (
        physics.wind_fraction * wind_ned[i, 0],
        physics.wind_fraction * wind_ned[i, 1],
        physics.wind_fraction * wind_ned[i, 2],
    )
    drifting = physics.wind_fraction > 0.0  # most fast runs ignore the wind: skip the work
    for k in range(n_steps):
        p0, p1, p2, v0, v1, v2 = p[0], p[1], p[2], v[0], v[1], v[2]
        if drifting:
            for j in range(3):
                v[j] -= drift[j]  # the air-relative velocity
        if mode == _POSITION:
            for j in range(3):
                v_c[j] = physics.position_gain * (command_position[i, j] - p[j])
        elif mode == _VELOCITY:
            for j in range(3):
                v_c[j] = command_velocity[i, j]
        if mode == _ACCELERATION:
            for j in range(3):
                a[j] = command_acceleration[i, j]
                v_c[j] = math.nan
        else:
            horizontal = math.sqrt(v_c[0] * v_c[0] + v_c[1] * v_c[1])
            if horizontal > speed_h:
                v_c[0] *= speed_h / horizontal
                v_c[1] *= speed_h / horizontal
            v_c[2] = min(speed_v, max(-speed_v, v_c[2]))
            for j in range(3):
                a[j] = (v_c[j] - v[j]) / tau
        norm = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        if norm > a_max:
            for j in range(3):
                a[j] *= a_max / norm
        for j in range(3):
            v[j] += a[j] * dt
        horizontal = math.sqrt(v[0] * v[0] + v[1] * v[1])
        if horizontal > speed_h:
            v[0] *= speed_h / horizontal
            v[1] *= speed_h / horizontal
        v[2] = min(speed_v, max(-speed_v, v[2]))
        if drifting:
            for j in range(3):
                v[j] += drift[j]
        for j in range(3):
            p[j] += v[j] * dt
        time = (first_step + k + 1) * dt
        p_sq = p[0] * p[0] + p[1] * p[1] + p[2] * p[2]
        v_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        cause = divergence(p_sq, v_sq, 0.0)
        if cause != 0:
            p[0], p[1], p[2], v[0], v[1], v[2] = p0, p1, p2, v0, v1, v2
            mark_diverged(
                i, status_code, status_time, status_cause, status_value, time, cause, p_sq, v_sq
            )
            return 1
        if p[2] >= 0.0:
            impact = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            p[2] = 0.0
            if v[2] > 0.0:
                v[2] = 0.0
            crash = physics.crash_speed
            if not touch_ground(i, impact, crash, status_code, status_time, status_cause,
                                status_value, time):  # fmt: skip
                return 1
        else:
            lift_off(i, status_code, status_time, status_cause, status_value, time)
    return 1 if status_code[i] != initial_status else 0


@drone_loop(PARALLEL_FROM_LIGHT)
def _advance_all(
    position, velocity, acceleration, velocity_setpoint, physics, command_position,
    command_velocity, command_acceleration, status_code, status_time, status_cause,
    status_value, wind_ned, mode, first_step, n_steps, dt,
):  # fmt: skip
    # Arrays one by one: the helper is inlined (the kernel-boundary rule, core/kernel.py).
    changed = 0
    for i in prange(position.shape[0]):
        changed += _advance_agent(
            i, position, velocity, acceleration, velocity_setpoint, physics[i], command_position,
            command_velocity, command_acceleration, status_code, status_time, status_cause,
            status_value, wind_ned, mode, first_step, n_steps, dt,
        )  # fmt: skip
    return changed


class PointMassGroup(VehicleGroup):
    """N point-mass agents (the fast fidelity), stepped together."""

    kind = "point-mass"
    shape = "point"

    def __init__(
        self, name: str, n: int, parameters: PointMassParameters, mode: str = "velocity"
    ) -> None:
        if mode not in MODES:
            raise ConfigError(
                f"autopilot: {mode!r} is not available for point masses; use {', '.join(MODES)}"
            )
        self.name = name
        self.n = n
        self.mode: CommandMode = MODES[mode]
        self.autopilot = mode
        self.integrator = "euler"
        self.parameters = parameters
        self.physics = np.zeros(n, dtype=POINT_MASS_DTYPE)
        for field in PointMassParameters.model_fields:
            self.physics[field] = getattr(parameters, field)
        self.state = PointMassState(
            position_ned=np.zeros((n, 3)),
            velocity_ned=np.zeros((n, 3)),
            acceleration_ned=np.zeros((n, 3)),
            velocity_setpoint=np.zeros((n, 3)),
        )
        self.command = PointMassCommand(
            yaw=np.zeros(n),
            position_ned=np.zeros((n, 3)),
            velocity_ned=np.zeros((n, 3)),
            acceleration_ned=np.zeros((n, 3)),
        )
        self.status = StatusArrays.create(n)
        self.wind_ned = np.zeros((n, 3))
        self._euler = np.zeros((n, 3))

    def place(self, position_ned: np.ndarray, yaw: np.ndarray | float = 0.0) -> None:
        """Put every agent at rest at ``position_ned`` (N, 3); on the ground = landed."""
        position = np.asarray(position_ned, dtype=np.float64).reshape(self.n, 3)
        self.state.position_ned[:] = position
        self.state.position_ned[:, 2] = np.minimum(position[:, 2], 0.0)
        for name in ("velocity_ned", "acceleration_ned", "velocity_setpoint"):
            getattr(self.state, name)[:] = 0.0
        self.command.yaw[:] = yaw
        self.command.position_ned[:] = self.state.position_ned
        self.command.velocity_ned[:] = 0.0
        self.command.acceleration_ned[:] = 0.0
        airborne = position[:, 2] < 0.0
        self.status.code[:] = np.where(airborne, int(Status.FLYING), int(Status.LANDED))

    def advance(self, first_step: int, n_steps: int, dt: float) -> int:
        """Advance all agents by ``n_steps`` steps; returns how many changed status."""
        command = self.command
        return _advance_all(
            self.n, *self.state, self.physics, command.position_ned, command.velocity_ned,
            command.acceleration_ned, *self.status, self.wind_ned, _MODE_IDS[self.mode.name],
            first_step, n_steps, dt,
        )  # fmt: skip

    def update_derived(self) -> None:
        """Refresh the derived arrays (heading) that ``record_fields`` exposes."""
        self._euler[:, 2] = self.command.yaw

    def extra_record_fields(self) -> dict[str, np.ndarray]:
        return {"setpoint/velocity_ned": self.state.velocity_setpoint}

    @property
    def velocity_response_time(self) -> np.ndarray:
        """The first-order lag τ of the velocity response [s]."""
        return self.physics["velocity_time_constant"].copy()


POINT_MASS_SECTION = Section(
    "point_mass", PointMassParameters, "fast fidelity: the point masses' response and limits"
)


def build_point_masses(setup: GroupSetup) -> PointMassGroup:
    """The point-mass group of a configuration (``point_mass`` section)."""
    return PointMassGroup(setup.name, setup.drones, setup.section("point_mass"), setup.autopilot)


POINT_MASS_MODEL = VehicleModel(
    group_name="point_masses",
    label="point masses",
    sections=(POINT_MASS_SECTION,),
    modes=MODES,
    build=build_point_masses,
)
"""Point masses: the ``point-mass`` kind, and quadcopters at the fast fidelity."""

HOVER_DEFAULTS = {
    "autopilot": "velocity",
    "duration": 20.0,
    "start": {"altitude": 20.0, "spacing": 3.0, "yaw_deg": 0.0},
    "guidance": {"speed": 5.0, "turn_radius": 10.0, "hold_radius": 0.0, "goal_radius": 5.0},
}
"""Defaults of the vehicles that hover: a 3 m grid at 20 m, guided at 5 m/s."""

POINT_MASS = VehicleKind(
    name="point-mass",
    models={"realistic": POINT_MASS_MODEL, "fast": POINT_MASS_MODEL},
    presets=("swarmlab", "crazyflie"),
    defaults=HOVER_DEFAULTS,
    adapter=HoverAdapter(),
    description="agents that track their commanded velocity (the seed's fast mode)",
)
