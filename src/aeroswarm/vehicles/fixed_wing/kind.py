"""The ``fixed-wing`` vehicle kind: the 6-DOF aircraft (realistic), guidance models (fast).

Its autopilot (successive loop closure, modes ``course`` and ``surfaces``) is registered
by :mod:`aeroswarm.control.fixed_wing` for the plant ``fixed-wing``; at the fast
fidelity the guidance model flies the ``course`` command itself, at the cruise airspeed
the autopilot is designed for (``fixed_wing_autopilot.trim_airspeed``), so that both
fidelities start alike.
"""

from __future__ import annotations

from aeroswarm.config.sections import Section
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.fixed_wing.adapter import AircraftAdapter
from aeroswarm.vehicles.fixed_wing.commands import COURSE
from aeroswarm.vehicles.fixed_wing.fast import FixedWingFastGroup, FixedWingFastParameters
from aeroswarm.vehicles.fixed_wing.group import FixedWingGroup
from aeroswarm.vehicles.fixed_wing.parameters import FIXED_WING_PRESETS, FixedWingParameters
from aeroswarm.vehicles.kinds import GroupSetup, VehicleKind, VehicleModel

PLANT = "fixed-wing"
"""The key of the aircraft's autopilots in :mod:`aeroswarm.control.autopilots`."""

FIXED_WING_SECTION = Section(
    "fixed_wing", FixedWingParameters, "aircraft parameters (mass, inertia, aerodynamics)",
    presets=FIXED_WING_PRESETS,
)  # fmt: skip
FAST_SECTION = Section(
    "fixed_wing_fast", FixedWingFastParameters, "fast fidelity: the guidance model's coefficients"
)


def build_aircraft(setup: GroupSetup) -> FixedWingGroup:
    """The 6-DOF group of a configuration, flown by the controller its autopilot built."""
    if setup.controller is None:
        raise ConfigError(f"autopilot: {setup.autopilot!r} needs a fixed-wing controller")
    return FixedWingGroup(
        setup.name, setup.drones, setup.section("fixed_wing"), setup.controller,
        integrator=setup.integrator, physics_hz=setup.physics_hz, gravity=setup.gravity,
        air_density=setup.air_density,
    )  # fmt: skip


def build_guidance_models(setup: GroupSetup) -> FixedWingFastGroup:
    """The fast group of a configuration, cruising at the autopilot's trim airspeed."""
    return FixedWingFastGroup(
        setup.name, setup.drones, setup.section("fixed_wing_fast"),
        cruise_airspeed=setup.section("fixed_wing_autopilot").trim_airspeed,
        gravity=setup.gravity, mode=setup.autopilot,
    )  # fmt: skip


FIXED_WING = VehicleKind(
    name="fixed-wing",
    models={
        "realistic": VehicleModel(
            group_name="aircraft",
            label="aircraft",
            sections=(FIXED_WING_SECTION,),
            modes={},
            build=build_aircraft,
            plant=PLANT,
        ),
        "fast": VehicleModel(
            group_name="aircraft",
            label="aircraft",
            sections=(FAST_SECTION,),
            modes={COURSE.name: COURSE},
            build=build_guidance_models,
        ),
    },
    presets=tuple(FIXED_WING_PRESETS),
    defaults={
        "autopilot": "course",
        "duration": 120.0,
        "start": {"altitude": 100.0, "spacing": 30.0, "yaw_deg": 180.0},
        "guidance": {
            "speed": 25.0,
            "turn_radius": 120.0,
            "hold_radius": 120.0,
            "goal_radius": 30.0,
            "follower": {"l1_period": 6.0},
        },
    },
    adapter=AircraftAdapter(),
    description="the book's 6-DOF Aerosonde, or its chapter-9 guidance model",
)
