"""Scenario ``controller``: drones follow a generated command (the seed's main_controller_6).

Each axis of the autopilot's command is a square wave (``high`` first, then ``low``,
switching every ``half_period``) or a constant; axes not given hold their start value.
Position commands are offsets from each drone's start; angles are in degrees.

Defaults by autopilot (when ``command`` is not set):

* velocity: east velocity +6 / −6 m/s every 6 s (the seed's test);
* attitude: roll +10° / −10° every 3 s at the start altitude;
* acceleration: east acceleration +2 / −2 m/s² every 2 s;
* position: east offset 10 m / 0 m every 6 s;
* rotors: every rotor at the hover command;
* lqr, hinf: those of ``linear_control.mode`` (velocity or position);
* course (fixed-wing): the book's chapter-6 test, airspeed 28 / 22 m/s every 20 s,
  altitude 120 / 80 m every 40 s, course 225° / 135° every 30 s;
* surfaces (fixed-wing): the trim controls.

With ``groups`` (a mixed fleet) every group gets its own generator for its autopilot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroswarm.config.schema import ScenarioConfig, SquareWave
from aeroswarm.control.step_response import axis_tracking
from aeroswarm.core.simulation import Simulation
from aeroswarm.errors import ConfigError
from aeroswarm.io.recorder import Recording
from aeroswarm.scenarios.common import grid_positions, vehicle_group


@dataclass(frozen=True)
class Axis:
    """One commanded quantity: where it goes in the command, where its response is recorded.

    Values in the config are in ``unit``; ``to_si`` converts them (degrees → radians).
    """

    name: str
    unit: str
    command_field: str
    index: int | None
    response_field: str
    response_index: int | None
    to_si: float = 1.0
    response_sign: float = 1.0
    relative: bool = False
    wrap: float | None = None
    tracking_key: str | None = None  # key in summary.json's tracking (default: name)
    tracked: bool = True


def _vector_axes(prefix: str, field: str, unit: str, relative: bool = False) -> list[Axis]:
    return [
        Axis(f"{prefix}_{letter}", unit, field, k, field, k, relative=relative)
        for k, letter in enumerate("ned")
    ]


YAW = Axis("yaw_deg", "deg", "yaw", None, "attitude_euler", 2, to_si=math.pi / 180, wrap=360.0)
MODE_AXES: dict[str, list[Axis]] = {
    "velocity": [*_vector_axes("velocity", "velocity_ned", "m/s"), YAW],
    "acceleration": [*_vector_axes("acceleration", "acceleration_ned", "m/s^2"), YAW],
    "position": [*_vector_axes("position", "position_ned", "m", relative=True), YAW],
    "attitude": [
        Axis("altitude", "m", "altitude", None, "position_ned", 2, response_sign=-1.0),
        Axis("roll_deg", "deg", "roll_pitch", 0, "attitude_euler", 0, to_si=math.pi / 180),
        Axis("pitch_deg", "deg", "roll_pitch", 1, "attitude_euler", 1, to_si=math.pi / 180),
        YAW,
    ],
    "rotors": [Axis(f"rotor_{j + 1}", "-", "rotors", j, "rotor_command", j) for j in range(4)],
    "course": [
        Axis("airspeed", "m/s", "airspeed", None, "airspeed", None),
        Axis("altitude", "m", "altitude", None, "position_ned", 2, response_sign=-1.0),
        Axis(
            "course_deg",
            "deg",
            "course",
            None,
            "course",
            None,
            to_si=math.pi / 180,
            wrap=360.0,
            tracking_key="course",
        ),
        Axis(
            "roll_feedforward_deg",
            "deg",
            "roll_feedforward",
            None,
            "attitude_euler",
            0,
            to_si=math.pi / 180,
            tracked=False,
        ),
    ],
    "surfaces": [
        *(
            Axis(f"{name}_deg", "deg", "surfaces", k, "controls", k, to_si=math.pi / 180)
            for k, name in enumerate(("elevator", "aileron", "rudder"))
        ),
        Axis("throttle", "-", "surfaces", 3, "controls", 3),
    ],
}

DEFAULT_COMMANDS: dict[str, dict[str, SquareWave]] = {
    "velocity": {"velocity_e": SquareWave(high=6.0, low=-6.0, half_period=6.0)},
    "attitude": {"roll_deg": SquareWave(high=10.0, low=-10.0, half_period=3.0)},
    "acceleration": {"acceleration_e": SquareWave(high=2.0, low=-2.0, half_period=2.0)},
    "position": {"position_e": SquareWave(high=10.0, low=0.0, half_period=6.0)},
    "rotors": {},
    "course": {
        "airspeed": SquareWave(high=28.0, low=22.0, half_period=20.0),
        "altitude": SquareWave(high=120.0, low=80.0, half_period=40.0),
        "course_deg": SquareWave(high=225.0, low=135.0, half_period=30.0),
    },
    "surfaces": {},
}


def square_wave(wave: SquareWave | float, time: float) -> float | None:
    """Value of a command axis at ``time``: a constant, or the wave (None before its delay)."""
    if not isinstance(wave, SquareWave):
        return float(wave)
    if time < wave.delay:
        return None
    phase = (time - wave.delay) % (2.0 * wave.half_period)
    return wave.high if phase < wave.half_period else wave.low


def command_axes(config: ScenarioConfig) -> dict[str, SquareWave | float]:
    """The mode's default waves merged with the config's ``command`` (validated)."""
    axes = {axis.name: axis for axis in MODE_AXES[config.command_mode]}
    if config.command is None:
        return dict(DEFAULT_COMMANDS[config.command_mode])
    for name in config.command:
        if name not in axes:
            raise ConfigError(
                f"command.{name}: not an axis of the {config.autopilot} autopilot; "
                f"allowed: {', '.join(axes)}"
            )
    return dict(config.command)


class CommandGenerator:
    """Stage that writes the command waves into a group's command arrays."""

    name = "command"

    def __init__(
        self, group, waves: dict[str, SquareWave | float], rate_hz: float, mode: str
    ) -> None:
        self.group = group
        self.rate_hz = rate_hz
        axes = {axis.name: axis for axis in MODE_AXES[mode]}
        self.waves = [(axes[name], wave) for name, wave in waves.items()]
        self.start = {axis.name: self._current(axis) for axis, _ in self.waves}

    def _current(self, axis: Axis) -> np.ndarray:
        target = getattr(self.group.command, axis.command_field)
        values = target if axis.index is None else target[:, axis.index]
        return values.copy()

    def __call__(self, sim: Simulation) -> None:
        for axis, wave in self.waves:
            start = self.start[axis.name]
            value = square_wave(wave, sim.time)
            target = getattr(self.group.command, axis.command_field)
            if value is None:
                new = start
            elif axis.relative:
                new = start + value * axis.to_si
            else:
                new = value * axis.to_si
            if axis.index is None:
                target[:] = new
            else:
                target[:, axis.index] = new


def build(config: ScenarioConfig) -> Simulation:
    """Every group on its grid, hovering or cruising, each with its command generator."""
    groups, generators = [], []
    for name, group_config in config.group_configs():
        group = vehicle_group(group_config, name)
        group.place(grid_positions(group_config), math.radians(group_config.start.yaw_deg))
        generator = CommandGenerator(
            group, command_axes(group_config), config.rates.command_hz, group_config.command_mode
        )
        groups.append(group)
        generators.append(generator)
    sim = Simulation(groups, physics_hz=config.rates.physics_hz, seed=config.seed, config=config)
    for generator in generators:
        sim.add_stage(generator, rate_field="rates.command_hz")
    return sim


def group_tracking(recording: Recording, group: str, autopilot: str) -> dict:
    """Rise time, overshoot and RMS error of every commanded axis of one group."""
    fields = recording.group(group)
    tracking = {}
    for axis in MODE_AXES[autopilot]:
        key = f"command/{axis.command_field}"
        if not axis.tracked or key not in fields or axis.response_field not in fields:
            continue
        command = fields[key] if axis.index is None else fields[key][..., axis.index]
        response = fields[axis.response_field]
        if axis.response_index is not None:
            response = response[..., axis.response_index]
        command, response = command / axis.to_si, axis.response_sign * response / axis.to_si
        if axis.wrap is not None:  # an angle: the response taken the short way to the command
            response = command + ((response - command + axis.wrap / 2) % axis.wrap - axis.wrap / 2)
        entry = axis_tracking(recording.time, command, response, axis.wrap)  # fmt: skip
        tracking[axis.tracking_key or axis.name] = {"unit": axis.unit, **entry}
    return tracking


def summarize(sim: Simulation, recording: Recording) -> dict:
    """``tracking`` of the first group; ``tracking_by_group`` when there are several."""
    by_group = {
        name: group_tracking(recording, name, group_config.command_mode)
        for name, group_config in sim.config.group_configs()
    }
    result = {"tracking": next(iter(by_group.values()))}
    if len(by_group) > 1:
        result["tracking_by_group"] = by_group
    return result


def plot(recording: Recording, config: ScenarioConfig, folder: Path) -> list[Path]:
    """``states.png`` for the first group, ``states_<group>.png`` for the others."""
    from aeroswarm.io.plots import state_plot

    paths = []
    for index, (name, group_config) in enumerate(config.group_configs()):
        path = folder / ("states.png" if index == 0 else f"states_{name}.png")
        title = f"controller — {name}, {group_config.autopilot} autopilot"
        paths.append(state_plot(recording, path, group=name, title=title))
    return paths
