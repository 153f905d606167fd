"""The command generator: square waves or constants on a group's command axes.

Each axis of a command mode (:class:`~aeroswarm.vehicles.commands.CommandMode`) is a
square wave (``high`` first, then ``low``, switching every ``half_period``, after an
optional ``delay``) or a constant; axes not given hold their start value. Axes marked
``relative`` (position offsets) add the value to each drone's start; angles are in the
axis's unit (degrees), converted with ``to_si``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.commands import CommandAxis, CommandMode

if TYPE_CHECKING:
    from aeroswarm.core.simulation import Simulation
    from aeroswarm.vehicles.group import VehicleGroup


class SquareWave(StrictModel):
    """A command that alternates ``high`` (first) and ``low`` every ``half_period``."""

    high: float = quantity(..., "axis unit", "value during the first half period")
    low: float = quantity(..., "axis unit", "value during the second half period")
    half_period: float = quantity(..., "s", "time between switches", gt=0)
    delay: float = quantity(0.0, "s", "hold the start value this long first", ge=0)


def square_wave(wave: SquareWave | float, time: float) -> float | None:
    """Value of a command axis at ``time``: a constant, or the wave (None before its delay)."""
    if not isinstance(wave, SquareWave):
        return float(wave)
    if time < wave.delay:
        return None
    phase = (time - wave.delay) % (2.0 * wave.half_period)
    return wave.high if phase < wave.half_period else wave.low


def next_switch(wave: SquareWave | float, time: float) -> float:
    """The time [s] of the wave's first switch after ``time`` (or, by rounding, the one at
    ``time`` itself; never a later one): inf for a constant."""
    if not isinstance(wave, SquareWave):
        return math.inf
    if time < wave.delay:
        return wave.delay
    switches = math.floor((time - wave.delay) / wave.half_period - 1e-9)
    return wave.delay + (switches + 1) * wave.half_period


def command_waves(
    mode: CommandMode, command: dict[str, SquareWave | float] | None, autopilot: str
) -> dict[str, SquareWave | float]:
    """The mode's default waves, or the configured ``command`` checked against its axes."""
    if command is None:
        return {name: SquareWave(**wave) for name, wave in mode.default_waves.items()}
    axes = [axis.name for axis in mode.axes]
    for name in command:
        if name not in axes:
            raise ConfigError(
                f"command.{name}: not an axis of the {autopilot} autopilot; "
                f"allowed: {', '.join(axes)}"
            )
    return dict(command)


class CommandGenerator:
    """Stage that writes the command waves into a group's command arrays.

    It samples the waves at ``rate_hz``, but only around their switches: between two,
    its calls would write the same values again (:meth:`quiet_until`), so the
    simulation advances the vehicles in one kernel call from one switch to the next.
    """

    name = "command"

    def __init__(
        self, group: VehicleGroup, waves: dict[str, SquareWave | float], rate_hz: float
    ) -> None:
        self.group = group
        self.rate_hz = rate_hz
        self.waves = [(group.mode.axis(name), wave) for name, wave in waves.items()]
        self.start = {axis.name: self._current(axis) for axis, _ in self.waves}

    def _current(self, axis: CommandAxis) -> np.ndarray:
        target = getattr(self.group.command, axis.command_field)
        values = target if axis.index is None else target[:, axis.index]
        return values.copy()

    def quiet_until(self, sim: Simulation) -> float:
        """The next switch of any wave [s]: until then every call writes what it just did."""
        return min((next_switch(wave, sim.time) for _, wave in self.waves), default=math.inf)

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
