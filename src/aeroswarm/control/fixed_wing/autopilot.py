"""Fixed-wing autopilot by successive loop closure (Beard & McLain 2012, ch. 6), in Numba.

Commands per aircraft: airspeed V_a,c, altitude h_c, course χ_c and a roll
feed-forward φ_ff (mode ``course``), or the surfaces and throttle directly (mode
``surfaces``).

Outer loop (``rates.outer_loop_hz``):

* course → roll: φ_c = k_pχ (χ_c − χ) + k_iχ ∫ + φ_ff, clipped to ±``bank_max``;
* altitude state machine (book fig. 6.21): *take-off* below ``takeoff_altitude`` (full
  throttle, θ_c = ``takeoff_pitch``); *climb* below h_c − ``altitude_zone`` (full
  throttle, pitch holds the airspeed); *descend* above h_c + ``altitude_zone`` (idle,
  pitch holds the airspeed); *hold* in between (pitch holds the altitude, throttle the
  airspeed). Integrators restart on every change of zone;
* θ_c clipped to ±``pitch_max``; δt = δt* + PI(V_a,c − V_a) clipped to [0, 1].

Inner loop (``rates.autopilot_hz``): δa = δa* + k_pφ (φ_c − φ) − k_dφ p; δe = δe* +
k_pθ (θ_c − θ) − k_dθ q; yaw damper δr = δr* + k_r · washout(r), washout s/(s + p_wo);
surfaces clipped to ±``surface_max``. The trim values (δe*, δa*, δr*, δt*) are
feed-forwards, so an aircraft started at trim with trim commands stays there.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from aeroswarm.control.fixed_wing.tecs import tecs
from aeroswarm.control.pid import integrate_with_antiwindup, saturate
from aeroswarm.core.kernel import kernel
from aeroswarm.core.records import record_views
from aeroswarm.vehicles.fixed_wing.dynamics import (
    ANGULAR_VELOCITY,
    POSITION,
    QUATERNION,
    VELOCITY,
    air_data,
)
from aeroswarm.vehicles.rotation import euler_from_quaternion


class FixedWingMode(IntEnum):
    SURFACES = 0
    COURSE = 1

    @property
    def label(self) -> str:
        return self.name.lower()


class AltitudeZone(IntEnum):
    TAKEOFF = 0
    CLIMB = 1
    HOLD = 2
    DESCEND = 3


_SURFACES = int(FixedWingMode.SURFACES)
_TAKEOFF, _CLIMB, _HOLD, _DESCEND = (int(zone) for zone in AltitudeZone)

FIXED_WING_GAINS_DTYPE = np.dtype(
    [
        ("roll_p", np.float64),  # rad/rad
        ("roll_d", np.float64),  # rad/(rad/s)
        ("course_p", np.float64),  # rad/rad
        ("course_i", np.float64),  # rad/(rad s)
        ("pitch_p", np.float64),  # rad/rad
        ("pitch_d", np.float64),  # rad/(rad/s)
        ("altitude_p", np.float64),  # rad/m
        ("altitude_i", np.float64),  # rad/(m s)
        ("airspeed_throttle_p", np.float64),  # 1/(m/s)
        ("airspeed_throttle_i", np.float64),  # 1/m
        ("airspeed_pitch_p", np.float64),  # rad/(m/s)
        ("airspeed_pitch_i", np.float64),  # rad/m
        ("yaw_damper_gain", np.float64),  # rad/(rad/s)
        ("yaw_damper_pole", np.float64),  # 1/s
        ("trim_elevator", np.float64),  # rad
        ("trim_aileron", np.float64),  # rad
        ("trim_rudder", np.float64),  # rad
        ("trim_throttle", np.float64),  # -
        ("trim_pitch", np.float64),  # rad
        ("bank_max", np.float64),  # rad, limit of φ_c
        ("pitch_max", np.float64),  # rad, limit of θ_c
        ("surface_max", np.float64),  # rad
        ("altitude_zone", np.float64),  # m, half-width of the hold zone
        ("takeoff_altitude", np.float64),  # m
        ("takeoff_pitch", np.float64),  # rad
        ("tecs", np.float64),  # 1: total energy control of altitude and airspeed, 0: the book's
        ("tecs_gravity", np.float64),  # m/s²
        ("tecs_altitude_gain", np.float64),  # 1/s, ḣ_c per metre
        ("tecs_airspeed_gain", np.float64),  # 1/s, V̇_c per m/s
        ("tecs_climb_max", np.float64),  # m/s
        ("tecs_acceleration_max", np.float64),  # m/s²
        ("tecs_throttle_per_energy", np.float64),  # g/a_V2, throttle per unit Ė
        ("tecs_throttle_p", np.float64),  # -
        ("tecs_throttle_i", np.float64),  # 1/s
        ("tecs_pitch_p", np.float64),  # rad
        ("tecs_pitch_i", np.float64),  # rad/s
    ]
)


SETPOINT_DTYPE = np.dtype(
    [("roll", np.float64), ("pitch", np.float64), ("altitude_zone", np.int8)], align=True
)
STATE_DTYPE = np.dtype(
    [(name, np.float64) for name in (
        "course_integral", "altitude_integral", "airspeed_integral", "airspeed_pitch_integral",
        "washout", "throttle", "energy_integral", "balance_integral", "airspeed_rate",
        "previous_airspeed",
    )] + [("tecs_started", np.bool_)],
    align=True,
)  # fmt: skip


class FixedWingSetpoint(NamedTuple):
    """The loops' set-points; views of a record array of :data:`SETPOINT_DTYPE`."""

    roll: np.ndarray  # (N,) rad, φ_c
    pitch: np.ndarray  # (N,) rad, θ_c
    altitude_zone: np.ndarray  # (N,) int8, an AltitudeZone

    @classmethod
    def create(cls, n: int) -> FixedWingSetpoint:
        return record_views(cls, SETPOINT_DTYPE, n)


class FixedWingAutopilotState(NamedTuple):
    """Integrators and filters; views of a record array of :data:`STATE_DTYPE`."""

    course_integral: np.ndarray  # (N,) rad s
    altitude_integral: np.ndarray  # (N,) m s
    airspeed_integral: np.ndarray  # (N,) m (throttle loop)
    airspeed_pitch_integral: np.ndarray  # (N,) m (pitch loop)
    washout: np.ndarray  # (N,) rad, low-passed yaw rate of the yaw damper
    throttle: np.ndarray  # (N,) outer-loop throttle command
    energy_integral: np.ndarray  # (N,) s, TECS: ∫ of the total energy rate error
    balance_integral: np.ndarray  # (N,) s, TECS: ∫ of the balance rate error
    airspeed_rate: np.ndarray  # (N,) m/s², TECS: V̇, filtered
    previous_airspeed: np.ndarray  # (N,) m/s
    tecs_started: np.ndarray  # (N,) bool

    @classmethod
    def create(cls, n: int) -> FixedWingAutopilotState:
        return record_views(cls, STATE_DTYPE, n)


@kernel(inline="always")
def _wrap(angle: float) -> float:
    """Angle wrapped to [−π, π)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@kernel(inline="always")
def outer_loop(x, mode, command, gain, state, setpoint, airspeed, dt) -> None:
    """Course, altitude and airspeed loops → φ_c, θ_c, δt (``dt`` [s] its period)."""
    if mode == _SURFACES:
        return
    course = math.atan2(x[VELOCITY + 1], x[VELOCITY])
    altitude = -x[POSITION + 2]

    # Course → roll (PI) with the roll feed-forward.
    error = _wrap(command.course - course)
    raw = gain.course_p * error + gain.course_i * state.course_integral
    raw += command.roll_feedforward
    roll_c, saturation = saturate(raw, -gain.bank_max, gain.bank_max)
    state.course_integral = integrate_with_antiwindup(
        state.course_integral, error, dt, saturation,
        gain.bank_max / max(gain.course_i, 1e-9),
    )  # fmt: skip
    setpoint.roll = roll_c

    # Altitude state machine.
    zone = setpoint.altitude_zone
    target = command.altitude
    if altitude < gain.takeoff_altitude:
        new_zone = _TAKEOFF
    elif altitude < target - gain.altitude_zone:
        new_zone = _CLIMB
    elif altitude > target + gain.altitude_zone:
        new_zone = _DESCEND
    else:
        new_zone = _HOLD
    if new_zone != zone:  # restart the integrators of the zone's loops
        state.altitude_integral = gain.trim_pitch / max(gain.altitude_i, 1e-9)
        state.airspeed_pitch_integral = gain.trim_pitch / min(gain.airspeed_pitch_i, -1e-9)
        setpoint.altitude_zone = new_zone
    airspeed_error = command.airspeed - airspeed
    pitch_max = gain.pitch_max
    if new_zone == _TAKEOFF:
        pitch_c, throttle = gain.takeoff_pitch, 1.0
    elif gain.tecs > 0.0:
        pitch_c, throttle = tecs(x, altitude, airspeed, command, gain, state, dt)
    elif new_zone == _HOLD:
        error_h = target - altitude
        raw = gain.altitude_p * error_h + gain.altitude_i * state.altitude_integral
        pitch_c, saturation = saturate(raw, -pitch_max, pitch_max)
        state.altitude_integral = integrate_with_antiwindup(
            state.altitude_integral, error_h, dt, saturation,
            pitch_max / max(gain.altitude_i, 1e-9),
        )  # fmt: skip
        raw = (
            gain.trim_throttle
            + gain.airspeed_throttle_p * airspeed_error
            + gain.airspeed_throttle_i * state.airspeed_integral
        )
        throttle, saturation = saturate(raw, 0.0, 1.0)
        state.airspeed_integral = integrate_with_antiwindup(
            state.airspeed_integral, airspeed_error, dt, saturation,
            1.0 / max(gain.airspeed_throttle_i, 1e-9),
        )  # fmt: skip
    else:  # climb or descend: pitch holds the airspeed, throttle full or idle
        raw = (
            gain.airspeed_pitch_p * airspeed_error
            + gain.airspeed_pitch_i * state.airspeed_pitch_integral
        )
        pitch_c, saturation = saturate(raw, -pitch_max, pitch_max)
        # The pitch gains are negative: the output saturates high for a negative error.
        state.airspeed_pitch_integral = integrate_with_antiwindup(
            state.airspeed_pitch_integral, airspeed_error, dt, -saturation,
            pitch_max / max(-gain.airspeed_pitch_i, 1e-9),
        )  # fmt: skip
        throttle = 1.0 if new_zone == _CLIMB else 0.0
    setpoint.pitch = pitch_c
    state.throttle = throttle


@kernel(inline="always")
def inner_loop(x, mode, command, gain, state, setpoint, decay, controls) -> None:
    """Roll, pitch and yaw-damper loops → controls (4,) δe, δa, δr, δt; ``decay`` is
    the washout's e^(−p_wo T) over the loop's period T."""
    if mode == _SURFACES:
        limit = gain.surface_max
        for k in range(3):
            controls[k] = min(limit, max(-limit, command.surfaces[k]))
        controls[3] = min(1.0, max(0.0, command.surfaces[3]))
        return
    roll, pitch, _ = euler_from_quaternion(
        x[QUATERNION], x[QUATERNION + 1], x[QUATERNION + 2], x[QUATERNION + 3]
    )
    p, q, r = x[ANGULAR_VELOCITY], x[ANGULAR_VELOCITY + 1], x[ANGULAR_VELOCITY + 2]
    limit = gain.surface_max
    aileron = gain.trim_aileron + gain.roll_p * (setpoint.roll - roll) - gain.roll_d * p
    elevator = gain.trim_elevator + gain.pitch_p * (setpoint.pitch - pitch) - gain.pitch_d * q
    # Washout s/(s + p_wo): the yaw damper acts on changes of r, not on a steady turn.
    state.washout = decay * state.washout + (1.0 - decay) * r
    rudder = gain.trim_rudder + gain.yaw_damper_gain * (r - state.washout)
    controls[0] = min(limit, max(-limit, elevator))
    controls[1] = min(limit, max(-limit, aileron))
    controls[2] = min(limit, max(-limit, rudder))
    controls[3] = state.throttle


# The flat tuple the kernel receives: (settings, command records, set-point records,
# state records, gains), one record per aircraft in the last four.
SLC_SETTINGS = ("mode", "inner_period", "outer_period", "dt")


@kernel(inline="always")
def slc_bind(i, arrays):
    """Aircraft ``i``'s view of the autopilot's flat tuple ``(settings, command,
    setpoint, state, gains)`` (the contract of
    :func:`aeroswarm.vehicles.fixed_wing.step.controller_bind`): the float array of
    :data:`SLC_SETTINGS` as scalars (the mode and the periods [steps] as integers) and
    aircraft ``i``'s records of the other four (records, not rows of arrays: rule 5 of
    :mod:`aeroswarm.core.kernel`); the washout's decay per inner period is computed
    here, once, not at every step."""
    settings, gain = arrays[0], arrays[4][i]
    inner_period, dt = int(settings[1]), settings[3]
    decay = math.exp(-gain.yaw_damper_pole * (inner_period * dt))  # the washout's, per loop
    return (
        (int(settings[0]), inner_period, int(settings[2]), dt, decay),
        arrays[1][i], arrays[2][i], arrays[3][i], gain,
    )  # fmt: skip


@kernel(inline="always")
def slc_step(i, step, x, wind, params, bound, controls) -> None:
    """The autopilot at physics step ``step`` (the contract of
    :func:`aeroswarm.vehicles.fixed_wing.step.controller_step`): the outer loop every
    ``outer_period`` steps (with the airspeed of the true air data), the inner loop
    every ``inner_period``. ``bound`` is what :func:`slc_bind` returned for aircraft
    ``i``."""
    settings, command, setpoint, state, gain = bound
    mode, inner_period, outer_period, dt, decay = settings
    if step % outer_period == 0:
        airspeed = air_data(x, wind[0], wind[1], wind[2])[3]
        outer_loop(x, mode, command, gain, state, setpoint, airspeed, outer_period * dt)
    if step % inner_period == 0:
        inner_loop(x, mode, command, gain, state, setpoint, decay, controls)
