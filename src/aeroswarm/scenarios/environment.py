"""The environment of every scenario: wind, the drones' sensors and estimators, batteries.

:func:`add_environment` adds the stages the configuration asks for, after the
scenario's own command stages (so the battery can take over the commands of drones
that land) and before the recorder:

* ``wind``, at ``rates.wind_hz``, when the config has a steady wind, turbulence or a
  gust: one :class:`~aeroswarm.world.wind.Wind` over the drones of all groups, so the
  gusts of neighbours correlate across groups too; it writes each group's ``wind_ned``
  (recorded as ``<group>/wind_ned``). Aircraft start trimmed in the air mass: the
  wind at their start is added to their ground velocity;
* ``estimation``, at ``sensors.gyro.rate_hz``, with ``estimation.enabled`` or
  ``use_estimates`` (:mod:`aeroswarm.sensing.onboard`);
* ``battery``, at ``rates.command_hz``, with ``battery`` (:mod:`aeroswarm.sensing.power`).

:func:`environment_summary` is their part of ``summary.json``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from aeroswarm.core.status import Status
from aeroswarm.sensing.onboard import EstimationStage
from aeroswarm.sensing.power import BatteryStage
from aeroswarm.vehicles.fixed_wing import FixedWingGroup
from aeroswarm.world.wind import Wind, WindConfig

if TYPE_CHECKING:
    from aeroswarm.config.schema import ScenarioConfig
    from aeroswarm.core.simulation import Simulation


def wind_is_set(config: WindConfig) -> bool:
    """Whether the wind config blows at all (steady wind, turbulence or a gust)."""
    steady = np.any(config.reference_velocity_ned != 0.0) and config.level_pct > 0
    return bool(steady or config.turbulence != "none" or config.gusts)


class WindStage:
    """The wind every drone of every group feels, updated at ``rates.wind_hz``."""

    name = "wind"

    def __init__(self, sim: Simulation, config: ScenarioConfig) -> None:
        self.rate_hz = config.rates.wind_hz
        self.groups = list(sim.groups.values())
        total = sum(group.n for group in self.groups)
        self.wind = Wind(config.wind, total, sim.rng.generator("wind"))
        self.bounds = np.cumsum([0] + [group.n for group in self.groups])
        single = len(self.groups) == 1
        self._position = None if single else np.zeros((total, 3))
        self._velocity = None if single else np.zeros((total, 3))
        self.speed_sum = 0.0
        self.speed_max = 0.0
        self.updates = 0
        self.calls = 0
        self.stats_every = max(1, round(self.rate_hz / 10.0))
        for group in self.groups:
            group.add_record_field("wind_ned", group.wind_ned)
        self(sim)  # the wind at the start, for the aircraft's trim below
        self.speed_sum, self.speed_max, self.updates, self.calls = 0.0, 0.0, 0, 0
        for group in self.groups:
            if isinstance(group, FixedWingGroup):
                flying = group.status.code == int(Status.FLYING)
                group.state.velocity_ned[flying] += group.wind_ned[flying]

    def __call__(self, sim: Simulation) -> None:
        if self._position is None:
            group = self.groups[0]
            wind = self.wind.update(
                sim.time, group.position_ned, group.velocity_ned, group.wind_ned
            )
        else:
            rows = list(zip(self.groups, self.bounds[:-1], self.bounds[1:], strict=True))
            for group, start, end in rows:
                self._position[start:end] = group.position_ned
                self._velocity[start:end] = group.velocity_ned
            wind = self.wind.update(sim.time, self._position, self._velocity)
            for group, start, end in rows:
                group.wind_ned[:] = wind[start:end]
        self.calls += 1
        if (self.calls - 1) % self.stats_every:
            return  # the summary's statistics are sampled at about 10 Hz
        speed = np.linalg.norm(wind, axis=1)
        self.speed_sum += float(np.mean(speed))
        self.speed_max = max(self.speed_max, float(np.max(speed)))
        self.updates += 1

    def summary(self) -> dict[str, Any]:
        return {
            "turbulence": self.wind.turbulence,
            "mean_speed_m_s": self.speed_sum / self.updates if self.updates else 0.0,
            "max_speed_m_s": self.speed_max,
        }


def add_environment(sim: Simulation, config: ScenarioConfig) -> None:
    """Add the wind, estimation and battery stages that ``config`` asks for."""
    stages: dict[str, Any] = {}
    if wind_is_set(config.wind):
        stages["wind"] = WindStage(sim, config)
        sim.add_stage(stages["wind"], rate_field="rates.wind_hz")
    if config.estimation.enabled or config.use_estimates:
        stages["estimation"] = EstimationStage(sim, config)
        sim.add_stage(stages["estimation"], rate_field="sensors.gyro.rate_hz")
    if config.battery is not None:
        stages["battery"] = BatteryStage(sim, config)
        sim.add_stage(stages["battery"], rate_field="rates.command_hz")
    sim.scenario_state["environment"] = stages


def environment_summary(sim: Simulation) -> dict[str, Any]:
    """``wind``, ``estimation`` and ``battery`` sections of the summary (those that ran)."""
    stages = sim.scenario_state.get("environment", {})
    return {name: stage.summary() for name, stage in stages.items()}
