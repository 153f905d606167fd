"""The quadcopter's autopilots as controllers of its groups, and their records.

* the PID cascade (:mod:`~aeroswarm.control.quadcopter.cascade`) in each of the five
  modes ``attitude``, ``velocity``, ``acceleration``, ``position``, ``rotors``; gains
  derived from the vehicle (:mod:`~aeroswarm.control.quadcopter.gains`);
* the linear laws ``lqr`` and ``hinf`` (:mod:`~aeroswarm.control.quadcopter.linear_law`),
  designed at start-up from the hover linearisation for the mode of
  ``linear_control.mode`` (velocity or position).

Each controller owns the group's command arrays, its set-points and states, and hands
the fused tick kernel its Numba step and arrays (the contract of
:mod:`aeroswarm.vehicles.quadcopter.group`).
"""

from __future__ import annotations

import numpy as np

from aeroswarm.config.sections import Section
from aeroswarm.control.autopilots import Autopilot
from aeroswarm.control.quadcopter.cascade import cascade_bind, cascade_step
from aeroswarm.control.quadcopter.cascade_state import (
    SETPOINT_DTYPE,
    QuadcopterAutopilotState,
    QuadcopterSetpoint,
)
from aeroswarm.control.quadcopter.gains import (
    QUADCOPTER_LIMIT_PRESETS,
    QuadcopterGainOverrides,
    QuadcopterLimits,
    gain_records,
    limit_records,
)
from aeroswarm.control.quadcopter.linear_design import (
    HinfWeights,
    LinearControlConfig,
    LinearDesign,
    LqrWeights,
    design_hinf,
    design_lqr,
)
from aeroswarm.control.quadcopter.linear_law import (
    SETTINGS_SIZE,
    LinearAutopilot,
    linear_law_bind,
    linear_law_step,
)
from aeroswarm.core.clock import Clock
from aeroswarm.core.records import record_views, records_of
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.commands import CommandMode
from aeroswarm.vehicles.kinds import GroupSetup
from aeroswarm.vehicles.quadcopter.commands import MODES, AutopilotMode, QuadcopterCommand
from aeroswarm.vehicles.quadcopter.kind import PLANT
from aeroswarm.vehicles.rotation import euler_from_quaternions

LIMITS = Section(
    "limits", QuadcopterLimits, "quadcopter autopilots: tilt, rate and speed limits",
    presets=QUADCOPTER_LIMIT_PRESETS,
)  # fmt: skip
GAINS = Section("gains", QuadcopterGainOverrides, "PID cascade: gains instead of the derived ones")
LINEAR_CONTROL = Section(
    "linear_control", LinearControlConfig,
    "lqr and hinf autopilots: the mode they fly and their error limits",
)  # fmt: skip
LQR = Section("lqr", LqrWeights, "lqr autopilot: Q and R weights")
HINF = Section("hinf", HinfWeights, "hinf autopilot: weighting functions")
SETPOINT_FIELDS = ("position_ned", "velocity_ned", "acceleration_ned", "angular_velocity_body",
                   "thrust")  # fmt: skip


class _QuadcopterController:
    """What the cascade and the linear laws share: command, set-points, limits, records."""

    def __init__(self, setup: GroupSetup, mode: CommandMode) -> None:
        n = setup.drones
        self.mode = mode
        self.name = setup.autopilot
        self.clock = Clock(setup.physics_hz)
        self.inner_period = self.clock.period(setup.autopilot_hz, "rates.autopilot_hz")
        self.command = QuadcopterCommand.create(n)
        self.setpoint = record_views(QuadcopterSetpoint, SETPOINT_DTYPE, n, np.nan)
        self.limits = limit_records(setup.section("limits"), n, setup.gravity)
        self._setpoint_euler = np.full((n, 3), np.nan)
        self._arrays: tuple = ()

    def arrays(self) -> tuple:
        """What the kernel step receives: one flat tuple of arrays (the kernel-boundary
        rule: a nested tuple cannot cross into a parallel loop), the same every call."""
        return self._arrays

    def update_derived(self) -> None:
        euler_from_quaternions(self.setpoint.attitude_quaternion, out=self._setpoint_euler)

    def record_fields(self) -> dict[str, np.ndarray]:
        fields = {f"setpoint/{name}": getattr(self.setpoint, name) for name in SETPOINT_FIELDS}
        fields["setpoint/attitude_euler"] = self._setpoint_euler
        return fields


class CascadeController(_QuadcopterController):
    """The PID cascade flying one mode, its gains derived from the rotor lag and the
    autopilot rate (``gains`` overrides any of them)."""

    bind = staticmethod(cascade_bind)
    step = staticmethod(cascade_step)
    scratch_size = 11  # the mixer's 8 floats, then the angular acceleration command

    def __init__(self, setup: GroupSetup, mode: CommandMode) -> None:
        super().__init__(setup, mode)
        if setup.outer_loop_hz > setup.autopilot_hz:
            raise ConfigError(
                f"rates.outer_loop_hz: must be ≤ rates.autopilot_hz = {setup.autopilot_hz:g} Hz "
                f"(got {setup.outer_loop_hz:g})"
            )
        n = setup.drones
        outer_period = self.clock.period(setup.outer_loop_hz, "rates.outer_loop_hz")
        tau = np.full(n, setup.section("quadcopter").rotor_time_constant)
        self.gains = gain_records(tau, setup.autopilot_hz, setup.section("gains"))
        self.state = QuadcopterAutopilotState.create(n)
        loops = np.array([int(AutopilotMode[mode.name.upper()]), self.inner_period, outer_period])
        scalars = np.array([setup.gravity, setup.air_density, self.clock.dt])
        self._arrays = (loops, scalars, self.command.records, records_of(self.setpoint),
                        records_of(self.state), self.gains, self.limits)  # fmt: skip

    def reset(self) -> None:
        for array in self.state:
            array[:] = 0

    @property
    def velocity_response_time(self) -> np.ndarray:
        """1/K_v of the horizontal velocity loop [s] (its dominant time constant)."""
        return 1.0 / self.gains["velocity_horizontal"]


class LinearController(_QuadcopterController):
    """A linear law (LQR or H∞ design) at the autopilot rate, with its error limits."""

    bind = staticmethod(linear_law_bind)
    step = staticmethod(linear_law_step)

    def __init__(self, setup: GroupSetup, mode: CommandMode, design: LinearDesign) -> None:
        super().__init__(setup, mode)
        n, config = setup.drones, setup.section("linear_control")
        self.design = design
        settings = np.zeros(SETTINGS_SIZE)
        settings[:] = (
            float(design.mode == "position"),
            design.hover_speed,
            config.velocity_error_max,
            config.position_error_max,
            np.radians(config.yaw_error_max_deg),
            config.integration_band,
            np.radians(config.integration_band_yaw_deg),
            self.limits["tilt_max"][0],
            config.integration_speed,
            design.period,
            config.reference_bandwidth,
            config.velocity_reference_bandwidth,
        )
        self.law = LinearAutopilot(
            design.gain, design.a_c, design.b_e, design.b_u, settings,
            np.zeros((n, design.a_c.shape[0])), np.full((n, 9), np.nan),
        )  # fmt: skip
        self.scratch_size = 28 + design.a_c.shape[0]
        scalars = np.array([self.inner_period, setup.gravity, setup.air_density], dtype=float)
        self._arrays = (scalars, *self.command, *self.setpoint, self.limits, *self.law)

    def reset(self) -> None:
        self.law.state[:] = 0.0
        self.law.reference[:] = np.nan

    @property
    def velocity_response_time(self) -> np.ndarray:
        """The 63 % time of the design model's horizontal velocity step [s]."""
        return np.full(self.law.state.shape[0], self.design.velocity_time_constant)


def _linear(design_function, weights: str):
    """The factory of a linear autopilot: its design at the autopilot rate, then the law."""

    def build(setup: GroupSetup, mode: CommandMode) -> LinearController:
        design = design_function(
            setup.section("quadcopter"), setup.section(weights), mode.name,
            1.0 / setup.autopilot_hz, setup.gravity,
        )  # fmt: skip
        return LinearController(setup, mode, design)

    return build


LINEAR_MODES = {name: MODES[name] for name in ("velocity", "position")}
CASCADE = tuple(
    Autopilot(name, PLANT, (LIMITS, GAINS), {name: mode}, CascadeController,
              description=f"PID cascade, {name} mode")
    for name, mode in MODES.items()
)  # fmt: skip
LINEAR = (
    Autopilot("lqr", PLANT, (LIMITS, LINEAR_CONTROL, LQR), LINEAR_MODES,
              _linear(design_lqr, "lqr"), mode_key=("linear_control", "mode"),
              description="LQR with integral action"),
    Autopilot("hinf", PLANT, (LIMITS, LINEAR_CONTROL, HINF), LINEAR_MODES,
              _linear(design_hinf, "hinf"), mode_key=("linear_control", "mode"),
              description="H∞ state feedback"),
)  # fmt: skip
QUADCOPTER_AUTOPILOTS = (*CASCADE, *LINEAR)
"""In the order the configuration lists them."""
