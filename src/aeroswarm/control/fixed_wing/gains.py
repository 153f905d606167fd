"""Gains of the fixed-wing autopilot, designed from the trim (Beard & McLain 2012, §6.3).

Each loop is placed at a stated natural frequency ω and damping ζ using the
transfer-function constants at trim (:func:`transfer_function_constants`):

* roll:      k_pφ = ω_φ²/a_φ2,            k_dφ = (2ζ_φ ω_φ − a_φ1)/a_φ2
* course:    k_pχ = 2ζ_χ ω_χ V_g/g,        k_iχ = ω_χ² V_g/g
* pitch:     k_pθ = (ω_θ² − a_θ2)/a_θ3,     k_dθ = (2ζ_θ ω_θ − a_θ1)/a_θ3,
             DC gain K_θ = k_pθ a_θ3/(a_θ2 + k_pθ a_θ3)
* altitude:  k_ph = 2ζ_h ω_h/(K_θ V_a),    k_ih = ω_h²/(K_θ V_a)
* airspeed from throttle: k_pV = (2ζ_V ω_V − a_V1)/a_V2,   k_iV = ω_V²/a_V2
* airspeed from pitch:    k_pV2 = (a_V1 − 2ζ_V2 ω_V2)/(K_θ g),   k_iV2 = −ω_V2²/(K_θ g)

The defaults are the book's working set (Beard & McLain 2012 ch. 6) with the
airspeed-from-pitch loop at 0.5 rad/s.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.control.fixed_wing.autopilot import FIXED_WING_GAINS_DTYPE
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles.fixed_wing.parameters import FixedWingParameters
from aeroswarm.vehicles.fixed_wing.trim import Trim, transfer_function_constants


class FixedWingAutopilotDesign(StrictModel):
    """Natural frequencies, dampings and limits of the fixed-wing autopilot loops."""

    trim_airspeed: float = quantity(
        25.0, "m/s", "airspeed of the trim the gains are designed at (and the cruise)", gt=0
    )
    roll_frequency: float = quantity(20.0, "rad/s", "roll loop natural frequency ω_φ", gt=0)
    roll_damping: float = quantity(0.707, "-", "roll loop damping ζ_φ", gt=0)
    course_frequency: float = quantity(1.0, "rad/s", "course loop natural frequency ω_χ", gt=0)
    course_damping: float = quantity(1.0, "-", "course loop damping ζ_χ", gt=0)
    pitch_frequency: float = quantity(24.0, "rad/s", "pitch loop natural frequency ω_θ", gt=0)
    pitch_damping: float = quantity(0.707, "-", "pitch loop damping ζ_θ", gt=0)
    altitude_frequency: float = quantity(0.8, "rad/s", "altitude loop natural frequency ω_h", gt=0)
    altitude_damping: float = quantity(1.0, "-", "altitude loop damping ζ_h", gt=0)
    airspeed_frequency: float = quantity(
        3.0, "rad/s", "airspeed-from-throttle natural frequency ω_V", gt=0
    )
    airspeed_damping: float = quantity(2.0, "-", "airspeed-from-throttle damping ζ_V", gt=0)
    airspeed_pitch_frequency: float = quantity(
        0.5, "rad/s", "airspeed-from-pitch natural frequency ω_V2", gt=0
    )
    airspeed_pitch_damping: float = quantity(1.0, "-", "airspeed-from-pitch damping ζ_V2", gt=0)
    yaw_damper_gain: float = quantity(0.2, "s", "yaw damper gain k_r", ge=0)
    yaw_damper_pole: float = quantity(0.45, "1/s", "yaw damper washout pole p_wo", gt=0)
    bank_max_deg: float = quantity(30.0, "deg", "limit of the roll command φ_c", gt=0, le=80)
    pitch_max_deg: float = quantity(30.0, "deg", "limit of the pitch command θ_c", gt=0, le=80)
    altitude_zone: float = quantity(
        10.0, "m", "half-width of the altitude hold zone of the state machine", gt=0
    )
    takeoff_altitude: float = quantity(5.0, "m", "below it: take-off zone", ge=0)
    takeoff_pitch_deg: float = quantity(15.0, "deg", "pitch command during take-off", ge=0)
    longitudinal: Literal["slc", "tecs"] = Field(
        "tecs", description="altitude and airspeed: tecs (total energy control) | slc (the "
        "book's loops and altitude state machine)",
    )  # fmt: skip
    tecs_altitude_time_constant: float = quantity(
        2.5, "s", "tecs: time constant of the climb-rate command ḣ_c = Δh/τ", gt=0
    )
    tecs_airspeed_time_constant: float = quantity(
        1.0, "s", "tecs: time constant of the acceleration command V̇_c = ΔV/τ", gt=0
    )
    tecs_climb_rate_max: float = quantity(5.0, "m/s", "tecs: largest climb or sink rate", gt=0)
    tecs_acceleration_max: float = quantity(
        3.0, "m/s^2", "tecs: largest commanded airspeed change rate", gt=0
    )
    tecs_throttle_gain: float = quantity(
        0.5, "-", "tecs: loop gain of the energy rate error, in units of the feed-forward", ge=0
    )
    tecs_pitch_gain: float = quantity(1.0, "rad", "tecs: pitch per unit balance rate error", ge=0)
    tecs_integral_rate: float = quantity(
        0.3, "1/s", "tecs: integral gains as a share of the proportional ones", ge=0
    )


def design_gains(
    parameters: FixedWingParameters,
    trim_point: Trim,
    design: FixedWingAutopilotDesign,
    n: int,
    gravity: float = 9.81,
    air_density: float = 1.2682,
) -> np.ndarray:
    """Gain records (one per aircraft) of the design at ``trim_point``."""
    k = transfer_function_constants(parameters, trim_point, gravity, air_density)
    d = design
    if 2.0 * d.roll_damping * d.roll_frequency <= k.a_phi1:
        raise ConfigError(
            f"fixed_wing_autopilot.roll_frequency: must exceed a_φ1/(2ζ) = "
            f"{k.a_phi1 / (2 * d.roll_damping):.1f} rad/s for a positive roll damping gain "
            f"(got {d.roll_frequency:g})"
        )
    va = trim_point.airspeed
    records = np.zeros(n, dtype=FIXED_WING_GAINS_DTYPE)
    records["roll_p"] = d.roll_frequency**2 / k.a_phi2
    records["roll_d"] = (2.0 * d.roll_damping * d.roll_frequency - k.a_phi1) / k.a_phi2
    records["course_p"] = 2.0 * d.course_damping * d.course_frequency * va / gravity
    records["course_i"] = d.course_frequency**2 * va / gravity
    pitch_p = (d.pitch_frequency**2 - k.a_theta2) / k.a_theta3
    records["pitch_p"] = pitch_p
    records["pitch_d"] = (2.0 * d.pitch_damping * d.pitch_frequency - k.a_theta1) / k.a_theta3
    pitch_dc_gain = pitch_p * k.a_theta3 / (k.a_theta2 + pitch_p * k.a_theta3)
    records["altitude_p"] = 2.0 * d.altitude_damping * d.altitude_frequency / (pitch_dc_gain * va)
    records["altitude_i"] = d.altitude_frequency**2 / (pitch_dc_gain * va)
    records["airspeed_throttle_p"] = (
        2.0 * d.airspeed_damping * d.airspeed_frequency - k.a_v1
    ) / k.a_v2
    records["airspeed_throttle_i"] = d.airspeed_frequency**2 / k.a_v2
    records["airspeed_pitch_p"] = (
        k.a_v1 - 2.0 * d.airspeed_pitch_damping * d.airspeed_pitch_frequency
    ) / (pitch_dc_gain * gravity)
    records["airspeed_pitch_i"] = -(d.airspeed_pitch_frequency**2) / (pitch_dc_gain * gravity)
    records["yaw_damper_gain"] = d.yaw_damper_gain
    records["yaw_damper_pole"] = d.yaw_damper_pole
    records["trim_elevator"] = trim_point.elevator
    records["trim_aileron"] = trim_point.aileron
    records["trim_rudder"] = trim_point.rudder
    records["trim_throttle"] = trim_point.throttle
    records["trim_pitch"] = trim_point.pitch
    records["bank_max"] = math.radians(d.bank_max_deg)
    records["pitch_max"] = math.radians(d.pitch_max_deg)
    records["surface_max"] = parameters.surface_max
    records["altitude_zone"] = d.altitude_zone
    records["takeoff_altitude"] = d.takeoff_altitude
    records["takeoff_pitch"] = math.radians(d.takeoff_pitch_deg)
    records["tecs"] = float(d.longitudinal == "tecs")
    records["tecs_gravity"] = gravity
    records["tecs_altitude_gain"] = 1.0 / d.tecs_altitude_time_constant
    records["tecs_airspeed_gain"] = 1.0 / d.tecs_airspeed_time_constant
    records["tecs_climb_max"] = d.tecs_climb_rate_max
    records["tecs_acceleration_max"] = d.tecs_acceleration_max
    throttle_per_energy = gravity / k.a_v2
    records["tecs_throttle_per_energy"] = throttle_per_energy
    records["tecs_throttle_p"] = d.tecs_throttle_gain * throttle_per_energy
    records["tecs_throttle_i"] = d.tecs_integral_rate * d.tecs_throttle_gain * throttle_per_energy
    records["tecs_pitch_p"] = d.tecs_pitch_gain
    records["tecs_pitch_i"] = d.tecs_integral_rate * d.tecs_pitch_gain
    return records
