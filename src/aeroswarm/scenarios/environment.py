"""The environment of every scenario: wind, the drones' sensors and estimators, batteries.

:func:`add_environment` adds the stages the configuration asks for, after the
scenario's own command stages (so the battery can take over the commands of drones
that land) and before the recorder:

* ``wind`` (:mod:`aeroswarm.stages.wind`), at ``rates.wind_hz``, when the config has a
  steady wind, turbulence or a gust: one wind field over the drones of all groups;
* ``estimation`` (:mod:`aeroswarm.stages.estimation`), at ``sensors.gyro.rate_hz``, with
  ``estimation.enabled`` or ``use_estimates``;
* ``battery`` (:mod:`aeroswarm.stages.battery`), at ``rates.command_hz``, with ``battery``;
* ``downwash`` (:mod:`aeroswarm.stages.downwash`), at ``aero.downwash_hz``, for the
  quadcopter groups with ``aero.downwash`` on.

:func:`environment_summary` is their part of ``summary.json``.
"""

from __future__ import annotations

from typing import Any

from aeroswarm.core.simulation import Simulation
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.stages.battery import BatteryStage
from aeroswarm.stages.downwash import DownwashStage, downwash_groups
from aeroswarm.stages.estimation import EstimationStage
from aeroswarm.stages.wind import WindStage, wind_is_set
from aeroswarm.world.wind import Wind

ENVIRONMENT_STAGES = ("wind", "estimation", "battery", "downwash")


def add_environment(sim: Simulation, config: ScenarioConfig) -> None:
    """Add the wind, estimation, battery and downwash stages that ``config`` asks for."""
    groups = list(sim.groups.values())
    if wind_is_set(config.wind):
        wind = Wind(config.wind, sim.drones, sim.rng.generator("wind"))
        sim.add_stage(WindStage(groups, wind, config.rates.wind_hz), rate_field="rates.wind_hz")
    if config.estimation.enabled or config.use_estimates:
        stage = EstimationStage(groups, config.sensors, config.estimation, config.environment,
                                sim.rng, config.use_estimates)  # fmt: skip
        sim.add_stage(stage, rate_field="sensors.gyro.rate_hz")
    if config.battery is not None:
        stage = BatteryStage(groups, config.battery, config.rates.command_hz)
        sim.add_stage(stage, rate_field="rates.command_hz")
    jets = downwash_groups(groups)
    if jets:
        stage = DownwashStage(jets, jets[0].aero.downwash_hz, config.environment.air_density)
        sim.add_stage(stage, rate_field="aero.downwash_hz")


def environment_summary(sim: Simulation) -> dict[str, Any]:
    """``wind``, ``estimation``, ``battery``, ``downwash`` sections of the summary (those
    that ran)."""
    return {name: sim.stage(name).summary() for name in ENVIRONMENT_STAGES if sim.has_stage(name)}
