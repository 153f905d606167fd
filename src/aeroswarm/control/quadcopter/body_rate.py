"""Collective thrust with body rates, or with an attitude: the low-level autopilot of RL agents.

Two command levels below the cascade's outer loop, for agents (and scripts) that fly
the quadcopter themselves (:mod:`aeroswarm.envs`):

* ``thrust_body_rates``: collective thrust T [N] and body rates (p, q, r) [rad/s];
* ``thrust_attitude``: collective thrust T [N] and roll, pitch, yaw (ZYX) [rad], turned
  into body rates by the attitude law 2·vec(q⁻¹ ⊗ q_d) (PX4's form, as the cascade).

Both then run the rate loop at ``rates.autopilot_hz``: a PID on the rate error (the D
term on the measured, filtered rate), torques J α + ω × Jω with the rotors' gyroscopic
term, and the mixer (:mod:`aeroswarm.control.mixer`). Gains and limits are the cascade's
(derived from the rotor lag, :mod:`aeroswarm.control.quadcopter.gains`). The command,
state, gain and limit arguments of the step are drone ``i``'s records (rule 5 of
:mod:`aeroswarm.core.kernel`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from aeroswarm.control.mixer import mix
from aeroswarm.control.pid import clip, dirty_derivative, integrate_with_antiwindup
from aeroswarm.control.quadcopter.gains import gain_records, limit_records
from aeroswarm.core.clock import Clock
from aeroswarm.core.kernel import kernel
from aeroswarm.core.records import record_views, records_of
from aeroswarm.vehicles.commands import CommandMode
from aeroswarm.vehicles.kinds import GroupSetup
from aeroswarm.vehicles.quadcopter.commands import QuadcopterCommand
from aeroswarm.vehicles.quadcopter.dynamics import ANGULAR_VELOCITY, QUATERNION, ROTOR_SPEED
from aeroswarm.vehicles.rotation import quaternion_from_euler, quaternion_multiply

THRUST_BODY_RATES = CommandMode("thrust_body_rates", ())
THRUST_ATTITUDE = CommandMode("thrust_attitude", ())

BODY_COMMAND_DTYPE = np.dtype(
    [
        ("thrust", np.float64),  # N, collective, along body −z
        ("body_rates", np.float64, (3,)),  # rad/s, (p, q, r)
        ("attitude_euler", np.float64, (3,)),  # rad, roll, pitch, yaw (ZYX)
    ],
    align=True,
)

RATE_STATE_DTYPE = np.dtype(
    [(name, np.float64, (3,)) for name in ("rate_integral", "rate_derivative", "previous_rate")]
    + [("initialized", np.bool_)],
    align=True,
)


class BodyCommand(NamedTuple):
    """The commands of a group (views of a record array of :data:`BODY_COMMAND_DTYPE`)."""

    thrust: np.ndarray  # (N,) N
    body_rates: np.ndarray  # (N, 3) rad/s
    attitude_euler: np.ndarray  # (N, 3) rad


class RateLoopState(NamedTuple):
    """The rate loop's integrators and filters (views of :data:`RATE_STATE_DTYPE` records)."""

    rate_integral: np.ndarray  # (N, 3) rad
    rate_derivative: np.ndarray  # (N, 3) rad/s², filtered
    previous_rate: np.ndarray  # (N, 3) rad/s
    initialized: np.ndarray  # (N,) bool


@kernel(inline="always")
def body_rate_bind(i, arrays):
    """Drone ``i``'s view of ``(settings, scalars, command, state, gains, limits)``: the
    integers (attitude level?, inner period in steps), dt [s], and drone ``i``'s records."""
    settings, scalars = arrays[0], arrays[1]
    return (
        (settings[0], settings[1], scalars[0]),
        arrays[2][i], arrays[3][i], arrays[4][i], arrays[5][i],
    )  # fmt: skip


@kernel(inline="always")
def _commanded_rates(x, command, gain, limit):
    """The body-rate command [rad/s] of the attitude level: P on 2·vec(q⁻¹ ⊗ q_d)."""
    roll = clip(command.attitude_euler[0], limit.tilt_max)
    pitch = clip(command.attitude_euler[1], limit.tilt_max)
    dw, dx, dy, dz = quaternion_from_euler(roll, pitch, command.attitude_euler[2])
    ew, ex, ey, ez = quaternion_multiply(
        x[QUATERNION], -x[QUATERNION + 1], -x[QUATERNION + 2], -x[QUATERNION + 3], dw, dx, dy, dz
    )
    two = 2.0 if ew >= 0.0 else -2.0  # the shorter way round
    rate_max = limit.rate_max_roll_pitch
    return (
        clip(gain.attitude_roll_pitch * two * ex, rate_max),
        clip(gain.attitude_roll_pitch * two * ey, rate_max),
        clip(gain.attitude_yaw * two * ez, limit.rate_max_yaw),
    )


@kernel(inline="always")
def body_rate_step(i, step, x, wind, params, bound, rotor_command, scratch) -> bool:
    """The rate loop every ``inner_period`` steps (the contract of
    :func:`aeroswarm.vehicles.quadcopter.step.controller_step`)."""
    settings, command, state, gain, limit = bound
    attitude_level, period, dt = settings
    if step % period != 0:
        return False
    if attitude_level:
        p_c, q_c, r_c = _commanded_rates(x, command, gain, limit)
    else:
        p_c = clip(command.body_rates[0], limit.rate_max_roll_pitch)
        q_c = clip(command.body_rates[1], limit.rate_max_roll_pitch)
        r_c = clip(command.body_rates[2], limit.rate_max_yaw)
    if not state.initialized:
        for k in range(3):
            state.previous_rate[k] = x[ANGULAR_VELOCITY + k]
        state.initialized = True
    period_s = period * dt
    for k in range(3):
        rate = x[ANGULAR_VELOCITY + k]
        error = (p_c if k == 0 else (q_c if k == 1 else r_c)) - rate
        state.rate_derivative[k] = dirty_derivative(
            rate, state.previous_rate[k], state.rate_derivative[k],
            gain.derivative_time_constant, period_s,
        )  # fmt: skip
        state.previous_rate[k] = rate
        if k < 2:
            kp, ki, kd = (gain.rate_roll_pitch, gain.rate_integral_roll_pitch,
                          gain.rate_derivative_roll_pitch)  # fmt: skip
        else:
            kp, ki, kd = gain.rate_yaw, gain.rate_integral_yaw, 0.0
        scratch[8 + k] = kp * error + ki * state.rate_integral[k] - kd * state.rate_derivative[k]
        state.rate_integral[k] = integrate_with_antiwindup(
            state.rate_integral[k], error, period_s, 0.0, 0.5 * kp / max(ki, 1e-9)
        )
    p, q, r = x[ANGULAR_VELOCITY], x[ANGULAR_VELOCITY + 1], x[ANGULAR_VELOCITY + 2]
    jx, jy, jz = params.inertia[0], params.inertia[1], params.inertia[2]
    momentum = 0.0
    for j in range(4):
        momentum += params.rotor_spin[j] * x[ROTOR_SPEED + j]
    momentum *= params.rotor_inertia
    max_thrust = 4.0 * params.thrust_coefficient * params.rotor_max_speed**2
    mix(
        params, min(max_thrust, max(0.0, command.thrust)),
        jx * scratch[8] + (jz - jy) * q * r + q * momentum,
        jy * scratch[9] + (jx - jz) * p * r - p * momentum,
        jz * scratch[10] + (jy - jx) * p * q, rotor_command, scratch,
    )  # fmt: skip
    return True


class BodyRateController:
    """Collective thrust and body rates (``mode`` :data:`THRUST_BODY_RATES`) or an attitude
    (:data:`THRUST_ATTITUDE`) for a quadcopter group (the controller contract of
    :mod:`aeroswarm.vehicles.quadcopter.group`). The agent writes ``body_command``;
    ``command`` (the cascade's arrays) is kept for :meth:`QuadcopterGroup.place`."""

    bind = staticmethod(body_rate_bind)
    step = staticmethod(body_rate_step)
    scratch_size = 11  # the mixer's 8 floats, then the angular acceleration command

    def __init__(self, setup: GroupSetup, mode: CommandMode) -> None:
        n = setup.drones
        self.mode = mode
        self.name = mode.name
        clock = Clock(setup.physics_hz)
        period = clock.period(setup.autopilot_hz, "rates.autopilot_hz")
        tau = np.full(n, setup.section("quadcopter").rotor_time_constant)
        self.gains = gain_records(tau, setup.autopilot_hz, setup.section("gains"))
        self.limits = limit_records(setup.section("limits"), n, setup.gravity)
        self.command = QuadcopterCommand.create(n)
        self.body_command = record_views(BodyCommand, BODY_COMMAND_DTYPE, n)
        self.state = record_views(RateLoopState, RATE_STATE_DTYPE, n)
        settings = np.array([int(mode is THRUST_ATTITUDE), period], dtype=np.int64)
        self._arrays = (settings, np.array([clock.dt]), records_of(self.body_command),
                        records_of(self.state), self.gains, self.limits)  # fmt: skip

    def arrays(self) -> tuple:
        """The flat tuple of arrays the kernel step receives (the same every call)."""
        return self._arrays

    def reset(self, drones: np.ndarray | slice = slice(None)) -> None:
        """Clear the integrators and filters of ``drones`` (all by default)."""
        records_of(self.state)[drones] = np.zeros((), dtype=RATE_STATE_DTYPE)

    def update_derived(self) -> None:
        """Nothing is derived (the contract asks for it)."""

    def record_fields(self) -> dict[str, np.ndarray]:
        return {f"command/{name}": getattr(self.body_command, name) for name in BodyCommand._fields}

    @property
    def velocity_response_time(self) -> np.ndarray:
        """This level follows no velocity command: infinitely slow (N,) [s]."""
        return np.full(self.gains.shape[0], np.inf)
