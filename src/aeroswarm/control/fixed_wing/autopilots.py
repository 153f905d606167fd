"""The fixed-wing autopilot as the controller of an aircraft group, and its records.

The successive-loop-closure autopilot (:mod:`~aeroswarm.control.fixed_wing.autopilot`)
in mode ``course`` (airspeed, altitude, course, roll feed-forward) or ``surfaces``
(elevator, aileron, rudder, throttle), its gains designed from the trim at
``fixed_wing_autopilot.trim_airspeed`` (:mod:`~aeroswarm.control.fixed_wing.gains`),
where the aircraft start.
"""

from __future__ import annotations

import numpy as np

from aeroswarm.config.sections import Section
from aeroswarm.control.autopilots import Autopilot
from aeroswarm.control.fixed_wing.autopilot import (
    AltitudeZone,
    FixedWingAutopilotState,
    FixedWingMode,
    FixedWingSetpoint,
    slc_bind,
    slc_step,
)
from aeroswarm.control.fixed_wing.gains import FixedWingAutopilotDesign, design_gains
from aeroswarm.core.clock import Clock
from aeroswarm.core.records import records_of
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.commands import CommandMode
from aeroswarm.vehicles.fixed_wing.commands import COURSE, SURFACES, FixedWingCommand
from aeroswarm.vehicles.fixed_wing.kind import PLANT
from aeroswarm.vehicles.fixed_wing.trim import trim
from aeroswarm.vehicles.kinds import GroupSetup

DESIGN = Section(
    "fixed_wing_autopilot", FixedWingAutopilotDesign,
    "aircraft autopilot: loop frequencies, dampings, limits and the trim airspeed",
)  # fmt: skip


class FixedWingController:
    """The autopilot of a group of aircraft, designed at the trim it starts them in."""

    bind = staticmethod(slc_bind)
    step = staticmethod(slc_step)

    def __init__(self, setup: GroupSetup, mode: CommandMode) -> None:
        n = setup.drones
        parameters, design = setup.section("fixed_wing"), setup.section("fixed_wing_autopilot")
        self.name = setup.autopilot
        self.mode = mode
        clock = Clock(setup.physics_hz)
        inner_period = clock.period(setup.autopilot_hz, "rates.autopilot_hz")
        outer_period = clock.period(setup.outer_loop_hz, "rates.outer_loop_hz")
        self.course_response_time = 2.0 * design.course_damping / design.course_frequency
        self.trim = trim(
            parameters, design.trim_airspeed, gravity=setup.gravity, air_density=setup.air_density
        )
        if self.trim.residual > 1e-6:
            raise ConfigError(
                f"fixed_wing.trim_airspeed: no trim at {design.trim_airspeed:g} m/s "
                f"(residual {self.trim.residual:.1e}); try a speed between stall and full throttle"
            )
        self.gains = design_gains(
            parameters, self.trim, design, n, setup.gravity, setup.air_density
        )
        self.command = FixedWingCommand.create(n, design.trim_airspeed, self.trim.controls)
        self.setpoint = FixedWingSetpoint.create(n)
        self.state = FixedWingAutopilotState.create(n)
        settings = np.array([int(FixedWingMode[mode.name.upper()]), inner_period, outer_period,
                             clock.dt], dtype=float)  # fmt: skip
        self._arrays = (settings, self.command.records, records_of(self.setpoint),
                        records_of(self.state), self.gains)  # fmt: skip

    def arrays(self) -> tuple:
        """What the kernel step receives: one flat tuple of arrays, the same every call."""
        return self._arrays

    def reset(self, controls: np.ndarray, angular_velocity_body: np.ndarray) -> None:
        """Aircraft were placed at trim (``controls`` (N, 4), body rates (N, 3)): the
        loops start from the trim, as if they had been flying it."""
        trim_point, state = self.trim, self.state
        self.setpoint.roll[:] = trim_point.roll
        self.setpoint.pitch[:] = trim_point.pitch
        self.setpoint.altitude_zone[:] = int(AltitudeZone.HOLD)
        for array in state:
            array[:] = 0.0
        state.throttle[:] = controls[:, 3]
        state.washout[:] = angular_velocity_body[:, 2]
        state.course_integral[:] = trim_point.roll / np.maximum(self.gains["course_i"], 1e-9)
        state.altitude_integral[:] = trim_point.pitch / np.maximum(self.gains["altitude_i"], 1e-9)

    def update_derived(self) -> None:
        """Nothing to derive: the set-points are recorded as they are."""

    def record_fields(self) -> dict[str, np.ndarray]:
        return {
            "setpoint/roll": self.setpoint.roll,
            "setpoint/pitch": self.setpoint.pitch,
            "setpoint/altitude_zone": self.setpoint.altitude_zone,
        }

    @property
    def velocity_response_time(self) -> np.ndarray:
        """2ζ_χ/ω_χ of the course loop [s]: how fast the velocity turns to a command."""
        return np.full(self.gains.shape[0], self.course_response_time)


FIXED_WING_AUTOPILOTS = (
    Autopilot("course", PLANT, (DESIGN,), {"course": COURSE}, FixedWingController,
              description="successive loop closure: airspeed, altitude and course"),
    Autopilot("surfaces", PLANT, (DESIGN,), {"surfaces": SURFACES}, FixedWingController,
              description="the surfaces and throttle directly"),
)  # fmt: skip
