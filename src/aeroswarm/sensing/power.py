"""Batteries during a run: the power each drone draws, its discharge, landing when low.

Each step of a :class:`GroupBattery` (the battery stage, :mod:`aeroswarm.stages.battery`,
runs them) draws from every pack the power of the last physics step, from the power
model registered for the group's class (:func:`~aeroswarm.sensing.battery.rotor_power`
of the quadcopters' rotor speeds, :func:`~aeroswarm.sensing.battery.throttle_power` of
the aircraft's throttle) and, with ``battery.land_when_empty``, takes over the commands
of the drones whose charge has fallen to ``battery.land_at_charge``: they descend where
they are at ``battery.descent_speed`` until they touch down, commanded by their kind's
adapter (quadcopters in the velocity, acceleration, position and attitude modes;
aircraft in course mode glide down along their course). Each group records
``battery/state_of_charge``, ``battery/voltage`` [V] and ``battery/current`` [A]. Point
masses and fast aircraft have no power model and no battery. After each discharge step
the limit registered for the group's class (:data:`SUPPLY_LIMITS`) reads the loaded
voltage: with ``aero.battery_sag`` the quadcopters' rotor-speed limit follows it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from aeroswarm.core.registry import ClassRegistry
from aeroswarm.core.status import Status
from aeroswarm.sensing.battery import Battery, rotor_power, throttle_power
from aeroswarm.sensing.config import BatteryConfig
from aeroswarm.vehicles.adapters import CommandAdapter
from aeroswarm.vehicles.fixed_wing.group import FixedWingGroup
from aeroswarm.vehicles.quadcopter.group import QuadcopterGroup

_FROZEN = int(Status.CRASHED)
_LANDED = int(Status.LANDED)
PowerModel = Callable[[Any, BatteryConfig], np.ndarray]


def _rotor_power(group: QuadcopterGroup, config: BatteryConfig) -> np.ndarray:
    return rotor_power(group.state.rotor_speed, group.physics["torque_coefficient"], config)


def _throttle_power(group: FixedWingGroup, config: BatteryConfig) -> np.ndarray:
    return throttle_power(group.controls[:, 3], config.aircraft_max_power, config)


POWER_MODELS: ClassRegistry[PowerModel] = ClassRegistry(
    {QuadcopterGroup: _rotor_power, FixedWingGroup: _throttle_power}
)
"""The electrical power (N,) [W] a group of each class draws now, ``model(group, config)``;
``POWER_MODELS.register(MyGroup, my_power)`` gives a kind of your own a battery."""


def _rotor_sag(group: QuadcopterGroup, voltage: np.ndarray, config: BatteryConfig) -> None:
    """``aero.battery_sag``: ω_max(V) = ω_max V/e₀ (:mod:`~aeroswarm.vehicles.quadcopter.aero`)."""
    if group.aero.battery_sag:
        share = np.clip(voltage / config.e0, 0.0, 1.0)
        group.physics["rotor_max_speed"] = group.nominal_rotor_max_speed * share


SUPPLY_LIMITS: ClassRegistry[Callable[[Any, np.ndarray, BatteryConfig], None]] = ClassRegistry(
    {QuadcopterGroup: _rotor_sag}
)
"""What the pack's loaded voltage (N,) [V] limits in a group of each class, applied after
every discharge step: ``limit(group, voltage, config)``."""


class GroupBattery:
    """The packs of one group, the power they feed and the landing they command."""

    def __init__(
        self, group: Any, config: BatteryConfig, adapter: CommandAdapter, power: PowerModel
    ) -> None:
        self.group = group
        self.config = config
        self.adapter = adapter
        self._power = power
        self._limit = SUPPLY_LIMITS.lookup(group)
        self.pack = Battery(config, group.n)
        self.state_of_charge = np.ones(group.n)
        self.landing = np.zeros(group.n, dtype=bool)
        self.landing_time = np.full(group.n, np.nan)
        self.empty_time = np.full(group.n, np.nan)
        self.target_down = np.zeros(group.n)  # p_d the descent has reached [m]
        self.hold = np.zeros((group.n, 2))  # where a landing drone holds (n, e) [m]
        self.energy_wh = np.zeros(group.n)
        self.elapsed = 0.0
        group.add_record_field("battery/state_of_charge", self.state_of_charge)
        group.add_record_field("battery/voltage", self.pack.voltage)
        group.add_record_field("battery/current", self.pack.current)

    def power(self) -> np.ndarray:
        """Electrical power (N,) [W] each drone draws now; 0 for crashed ones."""
        power = self._power(self.group, self.config)
        return np.where(self.group.status.code < _FROZEN, power, 0.0)

    def discharge(self, time: float, dt: float) -> None:
        was_empty = self.pack.empty.copy()
        self.pack.discharge(dt, power=self.power())
        if self._limit is not None:
            self._limit(self.group, self.pack.voltage, self.config)
        self.energy_wh += self.pack.voltage * self.pack.current * dt / 3600.0
        self.elapsed += dt
        self.state_of_charge[:] = self.pack.state_of_charge
        self.empty_time[self.pack.empty & ~was_empty] = time
        if self.config.land_when_empty:
            low = (self.state_of_charge <= self.config.land_at_charge) | self.pack.empty
            self._start_landing(low & ~self.landing, time)
            self._land(dt)

    def _start_landing(self, starting: np.ndarray, time: float) -> None:
        if not starting.any():
            return
        self.landing |= starting
        self.landing_time[starting] = time
        position = self.group.state.position_ned[starting]
        self.target_down[starting] = position[:, 2]
        self.hold[starting] = position[:, :2]

    def _land(self, dt: float) -> None:
        """Command the landing drones down at the descent speed."""
        index = np.flatnonzero(self.landing & (self.group.status.code < _FROZEN))
        if index.size == 0:
            return
        speed = self.config.descent_speed
        self.target_down[index] = np.minimum(self.target_down[index] + speed * dt, 0.5)
        self.adapter.descend(self.group, index, self.target_down[index], self.hold[index], speed)

    def summary(self) -> dict[str, Any]:
        """Endurance, charge and landing figures of the group."""
        pack, capacity = self.pack, self.config.capacity
        hours = max(self.elapsed, 1e-12) / 3600.0
        mean_current = float(np.mean(pack.charge_drawn)) / hours
        endurance = capacity / mean_current * 3600.0 if mean_current > 0 else math.inf
        return {
            "endurance_s": endurance,
            "mean_current_a": mean_current,
            "mean_power_w": float(np.mean(self.energy_wh)) / hours,
            "energy_used_wh": float(np.sum(self.energy_wh)),
            "state_of_charge_min": float(np.min(self.state_of_charge)),
            "state_of_charge_mean": float(np.mean(self.state_of_charge)),
            "voltage_min_v": float(np.min(pack.voltage)),
            "empty": int(np.count_nonzero(pack.empty)),
            "landing": int(np.count_nonzero(self.landing)),
            "landed_after_landing": int(
                np.count_nonzero(self.landing & (self.group.status.code == _LANDED))
            ),
            "first_landing_s": float(np.nanmin(self.landing_time)) if self.landing.any() else None,
        }
