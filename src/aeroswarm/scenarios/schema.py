"""The scenario configuration: one validated model, loaded from YAML or built in Python.

A scenario file names its ``scenario`` type (which builder runs it) and sets the keys
below. The schema is a thin aggregator: the sections belong to the packages that
interpret them (``wind`` to :mod:`aeroswarm.world.wind`, ``swarm`` to
:mod:`aeroswarm.swarm`…), and the vehicle kinds and autopilots register theirs
(``quadcopter``, ``limits``, ``fixed_wing``…, see :mod:`aeroswarm.config.sections`), so
the complete model (:meth:`ScenarioConfig.complete`) has a field for every registered
section and accepts every registered vehicle, preset, autopilot and flocking rule.

Keys that depend on the vehicle (``preset``, ``autopilot``, ``duration``, ``start``,
``guidance``) default per kind; the preset fills the kind's sections, and any key
written there overrides the preset's value. Only the sections the vehicle uses are
kept. The resolved model (every value explicit) is what a run folder's
``config.yaml`` holds, so re-running it reproduces the run.

Mixed fleets: ``groups`` lists vehicle groups; each entry overrides the top-level keys
for its group (``vehicle``, ``drones``, ``preset``, ``autopilot``, ``fidelity``,
``start``, ``command`` and the vehicle sections). :meth:`ScenarioConfig.group_configs`
resolves each into a complete configuration.
"""

from __future__ import annotations

import functools
from typing import Any, Literal

from pydantic import Field, ValidationError, ValidationInfo, field_validator, model_validator

from aeroswarm.config.base import AssembledModel, StrictModel, assemble, merge, quantity
from aeroswarm.config.environment import Environment
from aeroswarm.config.sections import SECTIONS
from aeroswarm.config.validation_errors import describe_validation_error
from aeroswarm.control import autopilots as autopilot_registry
from aeroswarm.control.autopilots import autopilot_names, command_mode, kind_sections
from aeroswarm.core.registry import one_of
from aeroswarm.errors import ConfigError
from aeroswarm.guidance.config import Goal, GuidanceConfig, PathSpec, RandomWaypoints, Waypoint
from aeroswarm.io.recorder import AUTO_DRONES
from aeroswarm.scenarios.aero_config import DownwashScenario, GroundEffectScenario
from aeroswarm.scenarios.robustness_config import WindRobustnessConfig
from aeroswarm.scenarios.types import SCENARIO_TYPES
from aeroswarm.sensing.battery import BATTERY_PACKS
from aeroswarm.sensing.config import BatteryConfig, EstimationConfig
from aeroswarm.sensing.sensors import SensorsConfig
from aeroswarm.stages.command import SquareWave
from aeroswarm.swarm.config import RULES, SwarmConfig, check_algorithm
from aeroswarm.swarm.obstacle_spec import ObstacleSpec, obstacle_preset
from aeroswarm.vehicles import VEHICLES
from aeroswarm.vehicles.commands import CommandMode
from aeroswarm.vehicles.kinds import VehicleKind, VehicleModel
from aeroswarm.world.city_config import CityConfig
from aeroswarm.world.wind import WindConfig

Fidelity = Literal["realistic", "fast"]
Integrator = Literal["rk4", "euler", "reference"]
MAX_DRONES = 10_000_000
KIND_KEYS = ("preset", "autopilot", "duration")  # top-level keys each kind gives defaults
KIND_SECTIONS = ("start", "guidance")  # sections each kind gives defaults of its own


class Rates(StrictModel):
    """Rates of the simulation stages; each must divide ``physics_hz``."""

    physics_hz: float = quantity(500.0, "Hz", "rigid-body integration rate", gt=0, le=100_000)
    autopilot_hz: float = quantity(500.0, "Hz", "autopilot inner loop (attitude, body rates)", gt=0)
    outer_loop_hz: float = quantity(
        100.0, "Hz", "autopilot outer loop (position, velocity, course, altitude…)", gt=0
    )
    command_hz: float = quantity(50.0, "Hz", "command generator / guidance rate", gt=0)
    swarm_hz: float = quantity(20.0, "Hz", "flocking rule rate", gt=0)
    metrics_hz: float = quantity(5.0, "Hz", "swarm metrics (metrics.csv) rate", gt=0)
    connectivity_hz: float = quantity(
        1.0, "Hz", "λ₂ eigen-solve (connectivity column, held in between)", gt=0
    )
    wind_hz: float = quantity(100.0, "Hz", "wind and turbulence update rate", gt=0)
    record_hz: float = quantity(100.0, "Hz", "recording rate", gt=0)


class Start(StrictModel):
    """Where the drones start: a square grid, level, at rest (aircraft: trimmed cruise)."""

    altitude: float = quantity(20.0, "m", "start altitude h = −p_d (0 = on the ground)", ge=0)
    spacing: float = quantity(3.0, "m", "distance between neighbours on the start grid", gt=0)
    yaw_deg: float = quantity(0.0, "deg", "initial heading (aircraft: course)", ge=-360, le=360)
    scatter: float = quantity(
        0.0, "m", "each drone placed uniformly within ± this of its grid point", ge=0
    )
    north: float = quantity(0.0, "m", "north of the grid's centre")
    east: float = quantity(0.0, "m", "east of the grid's centre")


class Recording(StrictModel):
    drones: int | Literal["all", "auto"] = Field(
        "auto",
        description=(
            f"drones of each group to record: auto (all up to {AUTO_DRONES:,}, else the "
            "first ones), all, or the first N; aggregates cover every drone"
        ),
    )
    dtype: Literal["float64", "float32"] = Field(
        "float64", description="floating-point fields of the recording (float32 halves them)"
    )

    @model_validator(mode="after")
    def _positive(self) -> Recording:
        if isinstance(self.drones, int) and self.drones < 1:
            raise ValueError("must be ≥ 1, 'all' or 'auto'")
        return self


class GroupSpec(AssembledModel):
    """One vehicle group of a mixed fleet: the keys that differ from the top level (and
    any registered section, as a mapping)."""

    name: str | None = Field(None, description="group name in the recording and summary")
    vehicle: str | None = None
    drones: int | None = quantity(None, "-", "number of drones", ge=1, le=MAX_DRONES)
    preset: str | None = None
    autopilot: str | None = None
    fidelity: Fidelity | None = None
    start: dict[str, Any] | None = None
    command: dict[str, Any] | None = None

    @classmethod
    def complete(cls) -> type[GroupSpec]:
        return _complete_group_spec(_registry_version())


class ScenarioConfig(AssembledModel):
    """Everything a run needs. Units are SI; angles in degrees only in ``*_deg`` keys."""

    scenario: str = Field(..., description="scenario type (which builder runs it)")
    description: str = Field("", description="one line shown by `aeroswarm list`")
    seed: int = quantity(0, "-", "seed of every random stream of the run", ge=0)
    duration: float = quantity(20.0, "s", "simulated time (default by vehicle)", gt=0, le=1e7)
    drones: int = quantity(1, "-", "number of drones", ge=1, le=MAX_DRONES)
    vehicle: str = Field(
        "quadcopter", description="vehicle model: quadcopter | fixed-wing | point-mass"
    )
    fidelity: Fidelity = Field(
        "realistic", description="realistic = 6-DOF; fast = point masses / guidance models"
    )
    integrator: Integrator = Field(
        "rk4", description="6-DOF integrator: rk4 | euler | reference (SciPy DOP853, quadcopters)"
    )
    preset: str = Field(
        "swarmlab",
        description="vehicle preset: swarmlab | crazyflie | hummingbird (quadcopter), aerosonde",
    )
    autopilot: str = Field(
        "velocity",
        description="quadcopter: attitude | velocity | acceleration | position | rotors | "
        "lqr | hinf; fixed-wing: course | surfaces",
    )
    rates: Rates = Field(default_factory=Rates)
    environment: Environment = Field(default_factory=Environment)
    wind: WindConfig = Field(
        default_factory=WindConfig, description="steady wind, turbulence, gusts"
    )
    sensors: SensorsConfig = Field(
        default_factory=SensorsConfig, description="each drone's sensors"
    )
    estimation: EstimationConfig = Field(
        default_factory=EstimationConfig, description="state estimators (estimation.enabled)"
    )
    use_estimates: bool = Field(
        False, description="quadcopter autopilots fly on the estimates instead of the truth"
    )
    battery: BatteryConfig | None = Field(
        None, description="a battery per drone; `battery=true` is the preset's pack"
    )
    start: Start = Field(default_factory=Start)
    command: dict[str, SquareWave | float] | None = Field(
        None, description="controller: command per axis (square wave or constant); unset = default"
    )
    guidance: GuidanceConfig = Field(default_factory=GuidanceConfig)
    path: PathSpec | None = Field(None, description="path-follower: the line or orbit to follow")
    path_type: Literal["lines", "fillet", "dubins"] = Field(
        "lines", description="path-manager: how waypoints become paths: lines | fillet | dubins"
    )
    waypoints: list[Waypoint] | None = Field(
        None, description="path-manager: the waypoints (relative to each drone's start offset)"
    )
    random_waypoints: RandomWaypoints | None = Field(
        None, description="path-manager: every drone its own random list instead"
    )
    planner: Literal["rrt", "rrt-dubins"] = Field(
        "rrt", description="path-planner: rrt (straight lines) | rrt-dubins"
    )
    goal: Goal | None = Field(None, description="path-planner: where to go")
    city: CityConfig | None = Field(
        None, description="buildings (none when unset); `city=true` is the book's city"
    )
    algorithm: str = Field(
        "olfati-saber", description="flocking: olfati-saber | vasarhelyi | vicsek | reynolds"
    )
    dims: Literal[2, 3] = Field(3, description="flocking: 3, or 2 to keep the swarm in a plane")
    obstacles: ObstacleSpec | None = Field(
        None, description="flocking: squeeze | swarmlab | none, or {spheres, cylinders, walls}"
    )
    swarm: SwarmConfig | None = Field(None, description="flocking: rule parameters, limits, goal")
    video: bool = Field(True, description="flocking: write an animated GIF of the flight")
    stop_at_first_collision: bool = Field(
        False, description="flocking: end the run at the first collision"
    )
    robustness: WindRobustnessConfig | None = Field(
        None, description="wind-robustness: controllers, turbulence levels and tasks"
    )
    downwash: DownwashScenario | None = Field(
        None, description="downwash: the crossing (separation_m, crossing_speed, …)"
    )
    ground_effect: GroundEffectScenario | None = Field(
        None, description="ground-effect: the hover heights"
    )
    groups: list[GroupSpec] | None = Field(
        None,
        min_length=1,
        description="mixed fleets: one entry per vehicle group (overrides the keys above)",
    )
    recording: Recording = Field(default_factory=Recording)
    plots: bool = Field(True, description="write PNG plots into the run folder")

    @classmethod
    def complete(cls) -> type[ScenarioConfig]:
        return _complete_scenario(_registry_version())

    @model_validator(mode="before")
    @classmethod
    def _vehicle_defaults(cls, data: Any) -> Any:
        """Fill the per-kind defaults and the preset's sections; given keys win."""
        if not isinstance(data, dict) or str(data.get("vehicle", "quadcopter")) not in VEHICLES:
            return data  # the field validators report it
        data = dict(data)
        kind = VEHICLES[data.get("vehicle", "quadcopter")]
        defaults = {"preset": kind.presets[0], **kind.defaults}
        for key in KIND_KEYS:
            if key in defaults:
                data.setdefault(key, defaults[key])
        for section in KIND_SECTIONS:
            if isinstance(data.get(section, {}), dict) and section in defaults:
                data[section] = merge(defaults[section], data.get(section) or {})
        preset = data["preset"] if isinstance(data["preset"], str) else None  # else: reported
        for section in kind_sections(kind):
            given = data.get(section.name) or {}
            if isinstance(given, dict):
                data[section.name] = {**section.defaults(preset).model_dump(), **given}
        battery = data.get("battery")
        if preset in BATTERY_PACKS and (battery is True or isinstance(battery, dict)):
            given = battery if isinstance(battery, dict) else {}
            data["battery"] = {**BATTERY_PACKS[preset].model_dump(), **given}
        return data

    @field_validator("scenario")
    @classmethod
    def _known_scenario(cls, scenario: str) -> str:
        if scenario not in SCENARIO_TYPES:
            raise ValueError(f"must be one of {one_of(SCENARIO_TYPES.names())}")
        return scenario

    @field_validator("vehicle")
    @classmethod
    def _known_vehicle(cls, vehicle: str) -> str:
        if vehicle not in VEHICLES:
            raise ValueError(f"must be one of {one_of(VEHICLES.names())}")
        return vehicle

    @field_validator("city", mode="before")
    @classmethod
    def _city_switch(cls, city: Any) -> Any:
        """``city: true`` is the book's city, ``false`` none."""
        if city is True:
            return {"preset": "book"}
        return None if city is False else city

    @field_validator("battery", mode="before")
    @classmethod
    def _battery_switch(cls, battery: Any) -> Any:
        """``battery: true`` is the preset's pack with the defaults, ``false`` none."""
        if battery is True:
            return {}
        return None if battery is False else battery

    @field_validator("obstacles", mode="before")
    @classmethod
    def _obstacle_preset(cls, obstacles: Any) -> Any:
        return obstacle_preset(obstacles) if isinstance(obstacles, str) else obstacles

    @field_validator("preset")
    @classmethod
    def _preset_fits_vehicle(cls, preset: str, info: ValidationInfo) -> str:
        every = list(dict.fromkeys(p for kind in VEHICLES.values() for p in kind.presets))
        if preset not in every:
            raise ValueError(f"must be one of {one_of(every)}")
        vehicle = info.data.get("vehicle")
        if vehicle in VEHICLES and preset not in VEHICLES[vehicle].presets:
            allowed = ", ".join(VEHICLES[vehicle].presets)
            raise ValueError(f"{preset!r} is not a {vehicle} preset; use {allowed}")
        return preset

    @field_validator("autopilot")
    @classmethod
    def _autopilot_fits_vehicle(cls, autopilot: str, info: ValidationInfo) -> str:
        every = list(dict.fromkeys(
            name for kind in VEHICLES.values() for model in kind.models.values()
            for name in autopilot_names(model)
        ))  # fmt: skip
        if autopilot not in every:
            raise ValueError(f"must be one of {one_of(every)}")
        vehicle, fidelity = info.data.get("vehicle"), info.data.get("fidelity")
        if vehicle in VEHICLES and fidelity in VEHICLES[vehicle].models:
            allowed = autopilot_names(VEHICLES[vehicle].models[fidelity])
            if autopilot not in allowed:
                raise ValueError(
                    f"{autopilot!r} is not an autopilot of a {fidelity} {vehicle}; "
                    f"use {', '.join(allowed)}"
                )
        return autopilot

    @field_validator("algorithm")
    @classmethod
    def _known_algorithm(cls, algorithm: str) -> str:
        return check_algorithm(algorithm)

    @model_validator(mode="after")
    def _swarm_follows_the_top_level(self) -> ScenarioConfig:
        """``algorithm`` and ``dims`` are the swarm's (the top-level keys win)."""
        if self.swarm is not None:
            self.swarm.algorithm = self.algorithm
            self.swarm.dims = self.dims
        return self

    @model_validator(mode="after")
    def _only_the_vehicle_sections(self) -> ScenarioConfig:
        """Sections the vehicle does not use are dropped (they would only mislead)."""
        used = {section.name for section in kind_sections(self.vehicle_kind)}
        for name in SECTIONS:
            if name not in used and name in type(self).model_fields:
                object.__setattr__(self, name, None)
        return self

    # -- what the configuration asks for ------------------------------------------------

    @property
    def vehicle_kind(self) -> VehicleKind:
        return VEHICLES[self.vehicle]

    @property
    def vehicle_model(self) -> VehicleModel:
        """The model of the kind at this fidelity."""
        return self.vehicle_kind.model(self.fidelity)

    def sections(self) -> dict[str, Any]:
        """The kind's sections (``quadcopter``, ``limits``…) by name."""
        return {s.name: getattr(self, s.name) for s in kind_sections(self.vehicle_kind)}

    @property
    def mode(self) -> CommandMode:
        """The command mode the autopilot flies (lqr, hinf: ``linear_control.mode``)."""
        return command_mode(self.vehicle_model, self.autopilot, self.sections())

    @property
    def command_mode(self) -> str:
        """The name of :attr:`mode`."""
        return self.mode.name

    def group_configs(self) -> list[tuple[str, ScenarioConfig]]:
        """(name, complete configuration) of every vehicle group of the run."""
        if not self.groups:
            return [(self.vehicle_model.group_name, self)]
        resolved = []
        for index, spec in enumerate(self.groups):
            base = self.model_dump(exclude={"groups"}, exclude_none=True)
            overrides = spec.model_dump(exclude={"name"}, exclude_none=True)
            new_vehicle = overrides.get("vehicle", self.vehicle) != self.vehicle
            if new_vehicle or overrides.get("preset", self.preset) != self.preset:
                for key in (*SECTIONS, "preset", "autopilot"):
                    base.pop(key, None)
                if new_vehicle:
                    base.pop("start", None)
            try:
                config = type(self).model_validate(merge(base, overrides))
            except ValidationError as error:
                prefix = f"groups[{index}]."
                raise ConfigError(describe_validation_error(error, type(self), prefix)) from None
            resolved.append((spec.name or f"{config.vehicle_model.group_name}_{index}", config))
        names = [name for name, _ in resolved]
        if len(set(names)) != len(names):
            raise ConfigError(f"groups: names must be unique (got {', '.join(names)})")
        return resolved


def _registry_version() -> tuple[int, int, int, int]:
    """Changes whenever a kind, section, autopilot or rule is registered."""
    return (VEHICLES.version, SECTIONS.version, autopilot_registry.registry_version(),
            RULES.version)  # fmt: skip


@functools.cache
def _complete_group_spec(version: tuple) -> type[GroupSpec]:
    fields = {name: (dict[str, Any] | None, None) for name in SECTIONS}
    return assemble(GroupSpec, fields)


@functools.cache
def _complete_scenario(version: tuple) -> type[ScenarioConfig]:
    fields: dict[str, Any] = {
        section.name: (section.model | None, Field(None, description=section.description))
        for section in SECTIONS.values()
    }
    fields["swarm"] = (
        SwarmConfig.complete() | None,
        Field(None, description="flocking: rule parameters, limits, goal"),
    )
    fields["groups"] = (
        list[GroupSpec.complete()] | None,
        Field(None, min_length=1, description="mixed fleets: one entry per vehicle group "
              "(overrides the keys above)"),
    )  # fmt: skip
    return assemble(ScenarioConfig, fields)
