"""Pieces every scenario builder uses: vehicle groups from the config, start grids."""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.config.schema import ScenarioConfig
from aeroswarm.control.fixed_wing_autopilot import FixedWingMode
from aeroswarm.control.linear_design import LinearDesign, design_hinf, design_lqr
from aeroswarm.control.quadcopter_autopilot import AutopilotMode
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.fixed_wing import FixedWingGroup
from aeroswarm.vehicles.fixed_wing_fast import FixedWingFastGroup
from aeroswarm.vehicles.group import VehicleGroup
from aeroswarm.vehicles.point_mass import PointMassGroup
from aeroswarm.vehicles.quadcopter import QuadcopterGroup
from aeroswarm.world.city import CityMap


def vehicle_group(config: ScenarioConfig, name: str) -> VehicleGroup:
    """The vehicle group one (group) configuration asks for."""
    rates, environment = config.rates, config.environment
    try:
        if config.vehicle == "fixed-wing":
            design = config.fixed_wing_autopilot
            if config.fidelity == "fast":
                return FixedWingFastGroup(
                    name, config.drones, config.fixed_wing_fast,
                    cruise_airspeed=design.trim_airspeed, gravity=environment.gravity,
                )  # fmt: skip
            return FixedWingGroup(
                name, config.drones, config.fixed_wing, FixedWingMode[config.autopilot.upper()],
                design=design, trim_airspeed=design.trim_airspeed, integrator=config.integrator,
                physics_hz=rates.physics_hz, autopilot_hz=rates.autopilot_hz,
                outer_loop_hz=rates.outer_loop_hz, gravity=environment.gravity,
                air_density=environment.air_density,
            )  # fmt: skip
        mode = AutopilotMode[config.command_mode.upper()]
        if config.uses_point_masses:
            return PointMassGroup(name, config.drones, config.point_mass, mode)
        return QuadcopterGroup(
            name, config.drones, config.quadcopter, mode, limits=config.limits,
            gains=config.gains, integrator=config.integrator, physics_hz=rates.physics_hz,
            autopilot_hz=rates.autopilot_hz, outer_loop_hz=rates.outer_loop_hz,
            gravity=environment.gravity, air_density=environment.air_density,
            linear=linear_design(config), linear_control=config.linear_control,
        )  # fmt: skip
    except ValueError as error:
        if isinstance(error, ConfigError):
            raise
        raise ConfigError(str(error)) from None


def linear_design(config: ScenarioConfig) -> LinearDesign | None:
    """The LQR or H∞ design of an ``lqr`` or ``hinf`` quadcopter config (None otherwise),
    at the autopilot rate, for the preset's parameters."""
    if config.autopilot not in ("lqr", "hinf"):
        return None
    design = design_lqr if config.autopilot == "lqr" else design_hinf
    weights = config.lqr if config.autopilot == "lqr" else config.hinf
    return design(
        config.quadcopter, weights, config.command_mode, 1.0 / config.rates.autopilot_hz,
        config.environment.gravity,
    )  # fmt: skip


def grid_positions(config: ScenarioConfig) -> np.ndarray:
    """Start positions (N, 3) NED: a square grid around (start.north, start.east)."""
    start, n = config.start, config.drones
    side = math.ceil(math.sqrt(n))
    index = np.arange(n)
    positions = np.zeros((n, 3))
    positions[:, 0] = start.north + (index // side - (side - 1) / 2.0) * start.spacing
    positions[:, 1] = start.east + (index % side - (side - 1) / 2.0) * start.spacing
    positions[:, 2] = -start.altitude
    return positions


def placed_group(
    name: str,
    config: ScenarioConfig,
    autopilots: dict[str, str],
    purpose: str,
    city: CityMap | None = None,
    rng: np.random.Generator | None = None,
) -> tuple[VehicleGroup, np.ndarray]:
    """A group of the config, placed on its start grid; returns it and the starts (N, 3).

    autopilots: the autopilot each vehicle must fly for this scenario (``purpose`` names
    the scenario in the error); a quadcopter may fly it with the lqr or hinf autopilot
    in that mode. Each start is scattered by ``start.scatter`` with ``rng``,
    and must lie outside the ``city``'s buildings.
    """
    expected = autopilots[config.vehicle]
    if config.command_mode != expected:
        linear = " (or lqr, hinf with linear_control.mode=" + expected + ")"
        raise ConfigError(
            f"autopilot: {purpose} flies a {config.vehicle} with the {expected} autopilot"
            f"{linear if config.vehicle == 'quadcopter' else ''} (got {config.autopilot!r})"
        )
    group = vehicle_group(config, name)
    starts = grid_positions(config)
    if rng is not None and config.start.scatter > 0:
        starts[:, :2] += rng.uniform(-config.start.scatter, config.start.scatter, (group.n, 2))
    if city is not None:
        inside = city.contains(starts)
        if (inside >= 0).any():
            drone = int(np.flatnonzero(inside >= 0)[0])
            raise ConfigError(
                f"start: drone {drone} of {name} starts inside building {inside[drone]}"
            )
    group.place(starts, math.radians(config.start.yaw_deg))
    return group, starts
