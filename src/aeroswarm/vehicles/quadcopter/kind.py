"""The ``quadcopter`` vehicle kind: the 6-DOF model (realistic) and point masses (fast).

Its autopilots (the PID cascade's five modes, LQR and H∞) are registered by
:mod:`aeroswarm.control.quadcopter` for the plant ``quadcopter``; at the fast fidelity
the point masses fly the velocity, acceleration and position commands themselves.
"""

from __future__ import annotations

from aeroswarm.config.sections import Section
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.adapters import HoverAdapter
from aeroswarm.vehicles.kinds import GroupSetup, VehicleKind, VehicleModel
from aeroswarm.vehicles.point_mass import HOVER_DEFAULTS, POINT_MASS_MODEL
from aeroswarm.vehicles.quadcopter.aero import AeroConfig
from aeroswarm.vehicles.quadcopter.group import QuadcopterGroup
from aeroswarm.vehicles.quadcopter.parameters import QUADCOPTER_PRESETS, QuadcopterParameters

PLANT = "quadcopter"
"""The key of the quadcopter's autopilots in :mod:`aeroswarm.control.autopilots`."""

QUADCOPTER_SECTION = Section(
    "quadcopter", QuadcopterParameters, "quadcopter parameters (mass, inertia, rotors, drag)",
    presets=QUADCOPTER_PRESETS,
)  # fmt: skip
AERO_SECTION = Section(
    "aero", AeroConfig, "aerodynamic effects: rotor drag, ground effect, downwash, battery sag"
)


def build_quadcopters(setup: GroupSetup) -> QuadcopterGroup:
    """The 6-DOF group of a configuration, flown by the controller its autopilot built."""
    if setup.controller is None:
        raise ConfigError(f"autopilot: {setup.autopilot!r} needs a quadcopter controller")
    group = QuadcopterGroup(
        setup.name, setup.drones, setup.section("quadcopter"), setup.controller,
        integrator=setup.integrator, physics_hz=setup.physics_hz, gravity=setup.gravity,
        air_density=setup.air_density,
    )  # fmt: skip
    group.use_aero(setup.sections.get("aero") or AeroConfig())
    return group


QUADCOPTER = VehicleKind(
    name="quadcopter",
    models={
        "realistic": VehicleModel(
            group_name="quadcopters",
            label="quadcopters",
            sections=(QUADCOPTER_SECTION, AERO_SECTION),
            modes={},
            build=build_quadcopters,
            plant=PLANT,
        ),
        "fast": POINT_MASS_MODEL,
    },
    presets=tuple(QUADCOPTER_PRESETS),
    defaults=HOVER_DEFAULTS,
    adapter=HoverAdapter(),
    description="6-DOF quadcopters (quaternion rigid body, rotor lag, drag)",
)
