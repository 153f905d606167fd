"""``Simulation.from_scenario``: a simulation built from a scenario, with its configuration.

The engine (:class:`aeroswarm.core.simulation.Simulation`) knows groups and stages only;
this subclass adds the configuration it was built from and the two constructors users
call (``aeroswarm.Simulation`` is this class)::

    sim = Simulation.from_scenario("controller", drones=100, duration=10)
    sim.run()                       # or sim.step() tick by tick
    sim.group.position_ned          # (100, 3) array, NED [m]
    sim.recording.group("quadcopters")["velocity_ned"]   # (T, 100, 3)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from aeroswarm.core import simulation as engine
from aeroswarm.io.recorder import Recorder
from aeroswarm.scenarios.environment import add_environment
from aeroswarm.scenarios.loading import dump_yaml, load_scenario
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.scenarios.types import scenario_builder


class Simulation(engine.Simulation):
    """The engine plus the configuration it was built from (None when built by hand)."""

    config: ScenarioConfig | None = None

    @classmethod
    def from_scenario(
        cls,
        name_or_path: str | Path,
        *,
        sets: list[str] | None = None,
        record: bool | str | Path = True,
        **overrides: Any,
    ) -> Simulation:
        """Build a built-in or YAML scenario; keyword overrides use the config's keys.

        ``Simulation.from_scenario("controller", drones=10, rates={"physics_hz": 1000})``;
        ``sets`` takes ``--set`` style strings; ``record`` is True (in memory), False,
        or the path of an HDF5 file to write.
        """
        config = load_scenario(name_or_path, sets=sets, overrides=overrides)
        return cls.from_config(config, record=record)

    @classmethod
    def from_config(cls, config: ScenarioConfig, *, record: bool | str | Path = True) -> Simulation:
        """Build the scenario ``config`` describes (groups, stages, environment, recorder)."""
        assembly = scenario_builder(config.scenario).build(config)
        sim = cls(assembly.groups, physics_hz=config.rates.physics_hz, seed=config.seed,
                  duration=config.duration)  # fmt: skip
        sim.config = config
        for stage, rate_field in assembly.stages:
            sim.add_stage(stage, rate_field=rate_field)
        sim.static.update(assembly.static)
        add_environment(sim, config)
        if record is not False:
            sim.attach_recorder(recorder(sim, config, None if record is True else Path(record)))
        return sim


def recorder(sim: Simulation, config: ScenarioConfig, path: Path | None) -> Recorder:
    """A recorder of ``sim`` at ``rates.record_hz`` (to ``path``, or in memory), whose file
    holds the scenario, the seed and the resolved configuration."""
    attributes = {"scenario": config.scenario, "seed": config.seed, "config": dump_yaml(config)}
    recording = config.recording
    return Recorder(sim, config.rates.record_hz, path=path, drones=recording.drones,
                    dtype=recording.dtype, attributes=attributes)  # fmt: skip
