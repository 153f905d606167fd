"""A group of fixed-wing aircraft: named arrays (one row per aircraft), flown by an autopilot.

The plant is the 6-DOF model of :mod:`~aeroswarm.vehicles.fixed_wing.dynamics`; the
autopilot (a *controller*: the successive-loop-closure autopilot of
:mod:`aeroswarm.control.fixed_wing`, or one of your own) brings its command arrays, its
set-points and states, the trim it was designed at (where the aircraft start), and the
Numba step that the fused tick kernel (:mod:`~aeroswarm.vehicles.fixed_wing.step`)
inlines. A controller provides ``name``, ``mode``, ``command`` (a
:class:`~aeroswarm.vehicles.fixed_wing.commands.FixedWingCommand`), ``trim`` (a
:class:`~aeroswarm.vehicles.fixed_wing.trim.Trim`), ``bind`` and ``step`` (see
:func:`~aeroswarm.vehicles.fixed_wing.step.controller_bind` and
:func:`~aeroswarm.vehicles.fixed_wing.step.controller_step`), ``arrays()``,
``reset(controls, angular_velocity_body)``, ``record_fields()`` and
``velocity_response_time``.
"""

from __future__ import annotations

import numpy as np

from aeroswarm.core.integrators import EULER, RK4
from aeroswarm.core.status import Status
from aeroswarm.vehicles.fixed_wing.dynamics import FixedWingState, aircraft_records
from aeroswarm.vehicles.fixed_wing.parameters import FixedWingParameters
from aeroswarm.vehicles.fixed_wing.step import StepSettings, tick_kernel
from aeroswarm.vehicles.group import ControlledGroup
from aeroswarm.vehicles.rotation import euler_from_quaternions

INTEGRATORS = {"rk4": RK4, "euler": EULER}


class FixedWingGroup(ControlledGroup):
    """N fixed-wing aircraft flown by one controller, stepped together.

    Arrays (one row per aircraft): ``state.position_ned``, ``velocity_ned``,
    ``quaternion``, ``angular_velocity_body``, ``air_data`` (V_a, α, β),
    ``controls`` (δe, δa, δr [rad], δt), ``command.<field>``, ``setpoint.<field>``.
    """

    kind = "fixed-wing"
    shape = "aircraft"

    integrators = tuple(INTEGRATORS)
    parameters: FixedWingParameters

    def _build(self) -> None:
        n, parameters, controller = self.n, self.parameters, self.controller
        self.trim = controller.trim
        self.cruise_airspeed = self.trim.airspeed
        self.physics = aircraft_records(parameters, n)
        self.state = FixedWingState(
            position_ned=np.zeros((n, 3)),
            velocity_ned=np.zeros((n, 3)),
            quaternion=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
            angular_velocity_body=np.zeros((n, 3)),
            acceleration_ned=np.zeros((n, 3)),
            air_data=np.zeros((n, 3)),
        )
        self.controls = np.tile(self.trim.controls, (n, 1))
        self._course = np.zeros(n)
        self._tick = tick_kernel(controller.bind, controller.step)

    # -- set-up ---------------------------------------------------------------------

    def place(self, position_ned: np.ndarray, yaw: np.ndarray | float = 0.0) -> None:
        """Aircraft in the air fly trimmed straight and level along course ``yaw`` [rad];
        aircraft on the ground (p_d ≥ 0) are landed at rest with the throttle closed."""
        position = np.asarray(position_ned, dtype=np.float64).reshape(self.n, 3)
        course = np.broadcast_to(np.asarray(yaw, dtype=np.float64), (self.n,))
        airborne = position[:, 2] < 0.0
        # The trim along course 0, turned about the vertical by each aircraft's course.
        x = self.trim.state((0.0, 0.0, 0.0), 0.0)
        cos, sin = np.cos(course), np.sin(course)
        half_cos, half_sin = np.cos(course / 2), np.sin(course / 2)
        velocity = np.column_stack([cos * x[3] - sin * x[4], sin * x[3] + cos * x[4],
                                    np.full(self.n, x[5])])  # fmt: skip
        qw, qx, qy, qz = x[6:10]
        quaternion = np.column_stack([  # (cos χ/2, 0, 0, sin χ/2) ⊗ q_trim
            half_cos * qw - half_sin * qz, half_cos * qx - half_sin * qy,
            half_cos * qy + half_sin * qx, half_cos * qz + half_sin * qw,
        ])  # fmt: skip
        on_ground = np.column_stack([half_cos, 0 * course, 0 * course, half_sin])
        self.state.position_ned[:] = position
        self.state.position_ned[~airborne, 2] = 0.0
        self.state.velocity_ned[:] = np.where(airborne[:, None], velocity, 0.0)
        self.state.quaternion[:] = np.where(airborne[:, None], quaternion, on_ground)
        self.state.angular_velocity_body[:] = np.where(airborne[:, None], x[10:13], 0.0)
        self.status.code[:] = np.where(airborne, int(Status.FLYING), int(Status.LANDED))
        self.state.acceleration_ned[:] = 0.0
        self.state.air_data[:] = [self.trim.airspeed, self.trim.alpha, self.trim.beta]
        self.state.air_data[~airborne] = 0.0
        self.controls[:] = self.trim.controls
        self.controls[~airborne, 3] = 0.0
        self.command.airspeed[:] = self.trim.airspeed
        self.command.altitude[:] = -self.state.position_ned[:, 2]
        self.command.course[:] = course
        self.command.roll_feedforward[:] = 0.0
        self.command.surfaces[:] = self.controls
        self.controller.reset(self.controls, self.state.angular_velocity_body)

    def enter_wind(self, wind_ned: np.ndarray) -> None:
        """Aircraft start trimmed in the air mass: the wind adds to their ground velocity."""
        flying = self.status.code == int(Status.FLYING)
        self.state.velocity_ned[flying] += wind_ned[flying]

    # -- stepping -------------------------------------------------------------------

    def advance(self, first_step: int, n_steps: int, dt: float) -> int:
        """Advance all aircraft by ``n_steps`` physics steps; returns how many changed status."""
        settings = StepSettings(self.gravity, self.air_density, INTEGRATORS[self.integrator], dt)
        return self._tick(
            self.n, tuple(self.state), tuple(self.status), self.physics, self.controls,
            self.wind_ned, self.controller.arrays(), tuple(settings), first_step, n_steps,
        )  # fmt: skip

    # -- views ----------------------------------------------------------------------

    @property
    def angular_velocity_body(self) -> np.ndarray:
        return self.state.angular_velocity_body

    @property
    def course(self) -> np.ndarray:
        """Course over ground χ (N,) [rad] from the NED velocity."""
        return np.arctan2(self.state.velocity_ned[:, 1], self.state.velocity_ned[:, 0])

    def update_derived(self) -> None:
        euler_from_quaternions(self.state.quaternion, out=self._euler)
        np.arctan2(self.state.velocity_ned[:, 1], self.state.velocity_ned[:, 0], out=self._course)

    def extra_record_fields(self) -> dict[str, np.ndarray]:
        return {
            "quaternion": self.state.quaternion,
            "angular_velocity_body": self.state.angular_velocity_body,
            "air_data": self.state.air_data,
            "airspeed": self.state.air_data[:, 0],
            "course": self._course,
            "controls": self.controls,
            **self.controller.record_fields(),
        }

    @property
    def velocity_response_time(self) -> np.ndarray:
        """How fast the controller turns the velocity to a command (N,) [s]."""
        return self.controller.velocity_response_time

    def record_attributes(self) -> dict[str, object]:
        return {
            **super().record_attributes(),
            "trim_airspeed": self.trim.airspeed,
            "controls": "elevator, aileron, rudder [rad], throttle [0-1]",
            "air_data": "airspeed [m/s], alpha [rad], beta [rad]",
        }
