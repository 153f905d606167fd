"""A group of quadcopters: named arrays (one row per drone), flown by an autopilot.

The plant is the 6-DOF model of :mod:`~aeroswarm.vehicles.quadcopter.dynamics`; the
autopilot (a *controller*: the PID cascade or a linear law of
:mod:`aeroswarm.control.quadcopter`, or one of your own) brings its command arrays,
its internal set-points and states, and the Numba step that the fused tick kernel
(:mod:`~aeroswarm.vehicles.quadcopter.step`) inlines. A controller provides:

* ``name`` (the recorded autopilot), ``mode`` (the :class:`~aeroswarm.vehicles.
  commands.CommandMode` it flies), ``command`` (a :class:`QuadcopterCommand`);
* ``step`` (see :func:`~aeroswarm.vehicles.quadcopter.step.controller_step`),
  ``arrays()`` (what ``step`` receives), ``scratch_size`` (floats of work space);
* ``reset()`` (the drones were placed at rest), ``update_derived()`` and
  ``record_fields()`` (its set-points for the recording), ``velocity_response_time``
  (N,) [s], and optionally ``gains``, ``limits`` and ``setpoint``.
"""

from __future__ import annotations

import numpy as np

from aeroswarm.core.status import Status
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.group import ControlledGroup
from aeroswarm.vehicles.quadcopter.aero import AeroConfig
from aeroswarm.vehicles.quadcopter.dynamics import EULER, RK4, QuadcopterState
from aeroswarm.vehicles.quadcopter.parameters import QuadcopterParameters, physics_records
from aeroswarm.vehicles.quadcopter.reference import advance_reference
from aeroswarm.vehicles.quadcopter.step import (
    FEEDBACK_SIZE,
    NO_FEEDBACK,
    StepSettings,
    tick_kernel,
)
from aeroswarm.vehicles.rotation import euler_from_quaternions, quaternions_from_euler

INTEGRATORS = {"rk4": RK4, "euler": EULER, "reference": -1}


class QuadcopterGroup(ControlledGroup):
    """N quadcopters flown by one controller, stepped together.

    Every array has one row per drone and may be read or written between ticks:
    ``state.position_ned`` (N, 3) [m], ``state.velocity_ned`` (N, 3) [m/s],
    ``state.quaternion`` (N, 4), ``state.angular_velocity_body`` (N, 3) [rad/s],
    ``state.rotor_speed`` (N, 4) [rad/s]; ``command`` (the controller's); ``physics``
    (one record per drone); ``wind_ned`` (N, 3) [m/s], the wind each drone feels.
    """

    kind = "quadcopter"
    shape = "quadcopter"

    integrators = tuple(INTEGRATORS)
    parameters: QuadcopterParameters

    def _build(self) -> None:
        n, parameters, controller = self.n, self.parameters, self.controller
        self.physics = physics_records(parameters, n)
        self.state = QuadcopterState(
            position_ned=np.zeros((n, 3)),
            velocity_ned=np.zeros((n, 3)),
            quaternion=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
            angular_velocity_body=np.zeros((n, 3)),
            rotor_speed=np.zeros((n, 4)),
            acceleration_ned=np.zeros((n, 3)),
        )
        self.rotor_command = np.zeros((n, 4))
        self.feedback: np.ndarray | None = None
        self.knows_wind = True
        """The autopilot is told the true wind when it flies on the truth (it cancels
        the body drag with it); False: none (the wind is then an unmeasured
        disturbance)."""
        self._tick = tick_kernel(controller.bind, controller.step)
        self.aero = AeroConfig()
        self.nominal_rotor_max_speed = self.physics["rotor_max_speed"].copy()
        """ω_max [rad/s] at a full pack (``aero.battery_sag`` lowers the record's)."""

    def use_aero(self, aero: AeroConfig) -> None:
        """Switch the aerodynamic effects of ``aero`` on (and the others off)."""
        self.aero = aero
        self.physics["aero"] = aero.flags
        self.physics["downwash_ned"] = 0.0

    @property
    def limits(self) -> np.ndarray:
        """The controller's limit records (one per drone)."""
        return self.controller.limits

    # -- set-up ---------------------------------------------------------------------

    def fly_on(self, feedback: np.ndarray | None) -> None:
        """Let the autopilot read ``feedback`` (N, 20) instead of the true state and wind:
        position, velocity, quaternion, body rates in the state's layout (columns 0–12,
        13–16 unused), then the wind estimate (17–19), NED; a stage keeps it up to date.
        None returns to the truth."""
        if feedback is not None:
            if feedback.shape != (self.n, FEEDBACK_SIZE) or feedback.dtype != np.float64:
                raise ValueError(f"feedback: needs a float64 ({self.n}, {FEEDBACK_SIZE}) array")
            if self.integrator == "reference":
                raise ConfigError("use_estimates: needs the rk4 or euler integrator")
        self.feedback = feedback

    def hover_rotor_command(self) -> np.ndarray:
        """Normalised rotor command (N,) that holds each drone's weight."""
        physics = self.physics
        speed = np.sqrt(physics["mass"] * self.gravity / (4.0 * physics["thrust_coefficient"]))
        return speed / physics["rotor_max_speed"]

    def place(self, position_ned: np.ndarray, yaw: np.ndarray | float = 0.0) -> None:
        """Put every drone at rest at ``position_ned`` (N, 3), level, with heading ``yaw``.

        Drones above the ground hover (rotors at hover speed, the command holds them
        there); drones on the ground (p_d ≥ 0) are landed with rotors stopped.
        """
        position = np.asarray(position_ned, dtype=np.float64).reshape(self.n, 3)
        yaw = np.broadcast_to(np.asarray(yaw, dtype=np.float64), (self.n,))
        airborne = position[:, 2] < 0.0
        self.state.position_ned[:] = position
        self.state.position_ned[~airborne, 2] = 0.0
        self.state.velocity_ned[:] = 0.0
        self.state.acceleration_ned[:] = 0.0
        self.state.angular_velocity_body[:] = 0.0
        euler = np.zeros((self.n, 3))
        euler[:, 2] = yaw
        self.state.quaternion[:] = quaternions_from_euler(euler)
        hover = self.hover_rotor_command()
        command = np.where(airborne, hover, 0.0)
        self.rotor_command[:] = command[:, None]
        self.state.rotor_speed[:] = (command * self.physics["rotor_max_speed"])[:, None]
        self.status.code[:] = np.where(airborne, int(Status.FLYING), int(Status.LANDED))
        self.command.yaw[:] = yaw
        self.command.position_ned[:] = self.state.position_ned
        self.command.velocity_ned[:] = 0.0
        self.command.acceleration_ned[:] = 0.0
        self.command.roll_pitch[:] = 0.0
        self.command.altitude[:] = -self.state.position_ned[:, 2]
        self.command.rotors[:] = command[:, None]
        self.controller.reset()

    # -- stepping -------------------------------------------------------------------

    def advance(self, first_step: int, n_steps: int, dt: float) -> int:
        """Advance all drones by ``n_steps`` physics steps of ``dt`` from step ``first_step``.

        Returns how many drones changed status (landed, crashed, …) during the call.
        """
        if self.integrator == "reference":
            before = self.status.code.copy()
            advance_reference(self, first_step, n_steps, dt)
            return int(np.count_nonzero(before != self.status.code))
        feedback = self.feedback if self.feedback is not None else NO_FEEDBACK
        settings = StepSettings(
            self.gravity, self.air_density, INTEGRATORS[self.integrator], dt,
            self.feedback is not None, self.knows_wind, self.controller.scratch_size,
        )  # fmt: skip
        return self._tick(
            self.n, tuple(self.state), tuple(self.status), self.physics, self.rotor_command,
            self.wind_ned, feedback, self.controller.arrays(), tuple(settings), first_step,
            n_steps,
        )  # fmt: skip

    # -- named views ----------------------------------------------------------------

    @property
    def angular_velocity_body(self) -> np.ndarray:
        return self.state.angular_velocity_body

    def update_derived(self) -> None:
        """Refresh the derived arrays (Euler angles) that ``record_fields`` exposes."""
        euler_from_quaternions(self.state.quaternion, out=self._euler)
        self.controller.update_derived()

    def extra_record_fields(self) -> dict[str, np.ndarray]:
        return {
            "quaternion": self.state.quaternion,
            "angular_velocity_body": self.state.angular_velocity_body,
            "rotor_command": self.rotor_command,
            "rotor_speed": self.state.rotor_speed,
            **self.controller.record_fields(),
        }

    @property
    def velocity_response_time(self) -> np.ndarray:
        """How fast the controller follows a velocity command (N,) [s]."""
        return self.controller.velocity_response_time

    def record_attributes(self) -> dict[str, object]:
        return {**super().record_attributes(), "rotor_max_speed": self.physics["rotor_max_speed"]}
