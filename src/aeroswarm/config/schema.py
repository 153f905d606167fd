"""The scenario configuration: one validated model, loaded from YAML or built in Python.

A scenario file names its ``scenario`` type (which builder runs it) and sets the keys
below. Keys that depend on the vehicle (``preset``, ``autopilot``, ``duration``, the
``start``) default per vehicle; the preset fills the vehicle's sections (``quadcopter``
and ``limits``, or ``fixed_wing``), and any key written there overrides the preset's
value. Only the sections the vehicle uses are kept. The resolved model (every value
explicit) is what a run folder's ``config.yaml`` holds, so re-running it reproduces the
run.

Mixed fleets: ``groups`` lists vehicle groups; each entry overrides the top-level keys
for its group (``vehicle``, ``drones``, ``preset``, ``autopilot``, ``fidelity``,
``start``, ``command`` and the vehicle sections). :meth:`ScenarioConfig.group_configs`
resolves each into a complete configuration.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, ValidationError, ValidationInfo, field_validator, model_validator

from aeroswarm.config.base import StrictModel, merge, quantity
from aeroswarm.config.environment import BatteryConfig, EstimationConfig
from aeroswarm.config.flocking import ObstacleSpec, obstacle_preset
from aeroswarm.config.guidance import Goal, GuidanceConfig, PathSpec, RandomWaypoints, Waypoint
from aeroswarm.config.robustness import WindRobustnessConfig
from aeroswarm.config.validation_errors import describe_validation_error
from aeroswarm.control.fixed_wing_gains import FixedWingAutopilotDesign
from aeroswarm.control.linear_design import HinfWeights, LinearControlConfig, LqrWeights
from aeroswarm.control.quadcopter_gains import (
    QUADCOPTER_LIMIT_PRESETS,
    QuadcopterGainOverrides,
    QuadcopterLimits,
)
from aeroswarm.errors import ConfigError
from aeroswarm.sensing.sensors import SensorsConfig
from aeroswarm.swarm.config import Algorithm, SwarmConfig
from aeroswarm.vehicles.fixed_wing_fast import FixedWingFastParameters
from aeroswarm.vehicles.fixed_wing_parameters import FIXED_WING_PRESETS, FixedWingParameters
from aeroswarm.vehicles.point_mass import PointMassParameters
from aeroswarm.vehicles.quadcopter_parameters import QUADCOPTER_PRESETS, QuadcopterParameters
from aeroswarm.world.city import CityConfig
from aeroswarm.world.wind import WindConfig

ScenarioType = Literal[
    "controller", "path-follower", "path-manager", "path-planner", "flocking", "wind-robustness"
]
Vehicle = Literal["quadcopter", "point-mass", "fixed-wing"]
Fidelity = Literal["realistic", "fast"]
Integrator = Literal["rk4", "euler", "reference"]
Preset = Literal["swarmlab", "crazyflie", "aerosonde"]
Autopilot = Literal[
    "attitude",
    "velocity",
    "acceleration",
    "position",
    "rotors",
    "lqr",
    "hinf",
    "course",
    "surfaces",
]
LINEAR_AUTOPILOTS = ("lqr", "hinf")  # fly linear_control.mode's command

MAX_DRONES = 10_000_000

PRESETS_BY_VEHICLE = {
    "quadcopter": tuple(QUADCOPTER_PRESETS),
    "point-mass": tuple(QUADCOPTER_PRESETS),
    "fixed-wing": tuple(FIXED_WING_PRESETS),
}
AUTOPILOTS = {
    ("quadcopter", "realistic"): (
        "attitude",
        "velocity",
        "acceleration",
        "position",
        "rotors",
        "lqr",
        "hinf",
    ),
    ("quadcopter", "fast"): ("velocity", "acceleration", "position"),
    ("point-mass", "realistic"): ("velocity", "acceleration", "position"),
    ("point-mass", "fast"): ("velocity", "acceleration", "position"),
    ("fixed-wing", "realistic"): ("course", "surfaces"),
    ("fixed-wing", "fast"): ("course",),
}
VEHICLE_DEFAULTS: dict[str, dict[str, Any]] = {
    "quadcopter": {
        "preset": "swarmlab",
        "autopilot": "velocity",
        "duration": 20.0,
        "start": {"altitude": 20.0, "spacing": 3.0, "yaw_deg": 0.0},
        "guidance": {"speed": 5.0, "turn_radius": 10.0, "hold_radius": 0.0, "goal_radius": 5.0},
    },
    "fixed-wing": {
        "preset": "aerosonde",
        "autopilot": "course",
        "duration": 120.0,
        "start": {"altitude": 100.0, "spacing": 30.0, "yaw_deg": 180.0},
        "guidance": {
            "speed": 25.0,
            "turn_radius": 120.0,
            "hold_radius": 120.0,
            "goal_radius": 30.0,
        },
    },
}
VEHICLE_DEFAULTS["point-mass"] = VEHICLE_DEFAULTS["quadcopter"]
VEHICLE_SECTIONS = {
    "quadcopter": ("quadcopter", "limits", "gains", "point_mass", "linear_control", "lqr", "hinf"),
    "point-mass": ("point_mass",),
    "fixed-wing": ("fixed_wing", "fixed_wing_autopilot", "fixed_wing_fast"),
}
ALL_VEHICLE_SECTIONS = sorted({s for sections in VEHICLE_SECTIONS.values() for s in sections})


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
    wind_hz: float = quantity(100.0, "Hz", "wind and turbulence update rate", gt=0)
    record_hz: float = quantity(100.0, "Hz", "recording rate", gt=0)


class Environment(StrictModel):
    gravity: float = quantity(9.81, "m/s^2", "gravitational acceleration", ge=0)
    air_density: float = quantity(1.2682, "kg/m^3", "air density ρ", gt=0)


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


class SquareWave(StrictModel):
    """A command that alternates ``high`` (first) and ``low`` every ``half_period``."""

    high: float = quantity(..., "axis unit", "value during the first half period")
    low: float = quantity(..., "axis unit", "value during the second half period")
    half_period: float = quantity(..., "s", "time between switches", gt=0)
    delay: float = quantity(0.0, "s", "hold the start value this long first", ge=0)


class Recording(StrictModel):
    drones: int | Literal["all"] = Field(
        "all", description="how many drones (the first ones) of each group to record, or all"
    )

    @model_validator(mode="after")
    def _positive(self) -> Recording:
        if self.drones != "all" and self.drones < 1:
            raise ValueError("must be ≥ 1 or 'all'")
        return self


class GroupSpec(StrictModel):
    """One vehicle group of a mixed fleet: the keys that differ from the top level."""

    name: str | None = Field(None, description="group name in the recording and summary")
    vehicle: Vehicle | None = None
    drones: int | None = quantity(None, "-", "number of drones", ge=1, le=MAX_DRONES)
    preset: Preset | None = None
    autopilot: Autopilot | None = None
    fidelity: Fidelity | None = None
    start: dict[str, Any] | None = None
    command: dict[str, Any] | None = None
    quadcopter: dict[str, Any] | None = None
    limits: dict[str, Any] | None = None
    gains: dict[str, Any] | None = None
    linear_control: dict[str, Any] | None = None
    lqr: dict[str, Any] | None = None
    hinf: dict[str, Any] | None = None
    point_mass: dict[str, Any] | None = None
    fixed_wing: dict[str, Any] | None = None
    fixed_wing_autopilot: dict[str, Any] | None = None
    fixed_wing_fast: dict[str, Any] | None = None


class ScenarioConfig(StrictModel):
    """Everything a run needs. Units are SI; angles in degrees only in ``*_deg`` keys."""

    scenario: ScenarioType = Field(..., description="scenario type (which builder runs it)")
    description: str = Field("", description="one line shown by `aeroswarm list`")
    seed: int = quantity(0, "-", "seed of every random stream of the run", ge=0)
    duration: float = quantity(20.0, "s", "simulated time (default by vehicle)", gt=0, le=1e7)
    drones: int = quantity(1, "-", "number of drones", ge=1, le=MAX_DRONES)
    vehicle: Vehicle = Field(
        "quadcopter", description="vehicle model: quadcopter | fixed-wing | point-mass"
    )
    fidelity: Fidelity = Field(
        "realistic", description="realistic = 6-DOF; fast = point masses / guidance models"
    )
    integrator: Integrator = Field(
        "rk4", description="6-DOF integrator: rk4 | euler | reference (SciPy DOP853, quadcopters)"
    )
    preset: Preset = Field(
        "swarmlab", description="vehicle preset: swarmlab | crazyflie (quadcopter), aerosonde"
    )
    autopilot: Autopilot = Field(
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
        None, description="a battery per drone; `battery=true` is SwarmLab's pack"
    )
    start: Start = Field(default_factory=Start)
    quadcopter: QuadcopterParameters | None = None
    limits: QuadcopterLimits | None = None
    gains: QuadcopterGainOverrides | None = None
    linear_control: LinearControlConfig | None = Field(
        None, description="lqr and hinf autopilots: the mode they fly and their error limits"
    )
    lqr: LqrWeights | None = Field(None, description="lqr autopilot: Q and R weights")
    hinf: HinfWeights | None = Field(None, description="hinf autopilot: weighting functions")
    point_mass: PointMassParameters | None = None
    fixed_wing: FixedWingParameters | None = None
    fixed_wing_autopilot: FixedWingAutopilotDesign | None = None
    fixed_wing_fast: FixedWingFastParameters | None = None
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
    algorithm: Algorithm = Field(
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
    groups: list[GroupSpec] | None = Field(
        None, description="mixed fleets: one entry per vehicle group (overrides the keys above)"
    )
    recording: Recording = Field(default_factory=Recording)
    plots: bool = Field(True, description="write PNG plots into the run folder")

    @model_validator(mode="before")
    @classmethod
    def _vehicle_defaults(cls, data: Any) -> Any:
        """Fill the per-vehicle defaults and the preset's sections; given keys win."""
        if not isinstance(data, dict):
            return data
        vehicle = data.get("vehicle", "quadcopter")
        if vehicle not in VEHICLE_DEFAULTS:
            return data  # the Literal check reports it
        data = dict(data)
        defaults = VEHICLE_DEFAULTS[vehicle]
        for key in ("preset", "autopilot", "duration"):
            data.setdefault(key, defaults[key])
        for section in ("start", "guidance"):
            if isinstance(data.get(section, {}), dict):
                data[section] = merge(defaults[section], data.get(section) or {})
        preset = data["preset"]
        sections = VEHICLE_SECTIONS[vehicle]
        filled = {
            "quadcopter": QUADCOPTER_PRESETS.get(preset),
            "limits": QUADCOPTER_LIMIT_PRESETS.get(preset),
            "fixed_wing": FIXED_WING_PRESETS.get(preset),
            "gains": QuadcopterGainOverrides(),
            "linear_control": LinearControlConfig(),
            "lqr": LqrWeights(),
            "hinf": HinfWeights(),
            "point_mass": PointMassParameters(),
            "fixed_wing_autopilot": FixedWingAutopilotDesign(),
            "fixed_wing_fast": FixedWingFastParameters(),
        }
        for section in sections:
            given = data.get(section) or {}
            if isinstance(given, dict) and filled[section] is not None:
                data[section] = {**filled[section].model_dump(), **given}
        return data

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
        """``battery: true`` is SwarmLab's pack with the defaults, ``false`` none."""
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
        vehicle = info.data.get("vehicle")
        if vehicle in PRESETS_BY_VEHICLE and preset not in PRESETS_BY_VEHICLE[vehicle]:
            allowed = ", ".join(PRESETS_BY_VEHICLE[vehicle])
            raise ValueError(f"{preset!r} is not a {vehicle} preset; use {allowed}")
        return preset

    @field_validator("autopilot")
    @classmethod
    def _autopilot_fits_vehicle(cls, autopilot: str, info: ValidationInfo) -> str:
        key = (info.data.get("vehicle"), info.data.get("fidelity"))
        if key in AUTOPILOTS and autopilot not in AUTOPILOTS[key]:
            vehicle, fidelity = key
            allowed = ", ".join(AUTOPILOTS[key])
            raise ValueError(
                f"{autopilot!r} is not an autopilot of a {fidelity} {vehicle}; use {allowed}"
            )
        return autopilot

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
        for section in ALL_VEHICLE_SECTIONS:
            if section not in VEHICLE_SECTIONS[self.vehicle]:
                object.__setattr__(self, section, None)
        return self

    @property
    def command_mode(self) -> str:
        """The mode whose command the autopilot flies (lqr, hinf: ``linear_control.mode``)."""
        if self.autopilot in LINEAR_AUTOPILOTS and self.linear_control is not None:
            return self.linear_control.mode
        return self.autopilot

    @property
    def uses_point_masses(self) -> bool:
        return self.vehicle == "point-mass" or (
            self.vehicle == "quadcopter" and self.fidelity == "fast"
        )

    def group_configs(self) -> list[tuple[str, ScenarioConfig]]:
        """(name, complete configuration) of every vehicle group of the run."""
        if not self.groups:
            return [(default_group_name(self), self)]
        resolved = []
        for index, spec in enumerate(self.groups):
            base = self.model_dump(exclude={"groups"}, exclude_none=True)
            overrides = spec.model_dump(exclude={"name"}, exclude_none=True)
            new_vehicle = overrides.get("vehicle", self.vehicle) != self.vehicle
            if new_vehicle or overrides.get("preset", self.preset) != self.preset:
                for key in (*ALL_VEHICLE_SECTIONS, "preset", "autopilot"):
                    base.pop(key, None)
                if new_vehicle:
                    base.pop("start", None)
            try:
                config = ScenarioConfig.model_validate(merge(base, overrides))
            except ValidationError as error:
                prefix = f"groups[{index}]."
                raise ConfigError(
                    describe_validation_error(error, ScenarioConfig, prefix)
                ) from None
            resolved.append((spec.name or f"{default_group_name(config)}_{index}", config))
        names = [name for name, _ in resolved]
        if len(set(names)) != len(names):
            raise ConfigError(f"groups: names must be unique (got {', '.join(names)})")
        return resolved


def default_group_name(config: ScenarioConfig) -> str:
    """The recording's group name for a single-group run: quadcopters, point_masses, aircraft."""
    if config.vehicle == "fixed-wing":
        return "aircraft"
    return "point_masses" if config.uses_point_masses else "quadcopters"
