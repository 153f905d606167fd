"""Total energy control of an aircraft's altitude and airspeed (TECS), in Numba.

Lambregts (1983): throttle changes the aircraft's total energy, the elevator trades
potential for kinetic energy, so the two are commanded from the rates of the
specific total energy and of the energy balance (normalised by the weight and the
airspeed V; γ = ḣ/V the flight-path angle):

    Ė = γ + V̇/g            (total energy rate)
    Ḃ = γ − V̇/g            (balance rate)

From the commands: ḣ_c = k_h (h_c − h) within ±``climb_rate_max`` and
V̇_c = k_V (V_c − V) within ±``acceleration_max`` (k = 1/τ of the two time constants),
so γ_c = ḣ_c/V. With the errors e_E = Ė_c − Ė and e_B = Ḃ_c − Ḃ:

    δt = δt* + (g/a_V2) Ė_c + k_T e_E + k_Ti ∫e_E       (clipped to [0, 1])
    θ_c = θ* + γ_c + k_θ e_B + k_θi ∫e_B               (clipped to ±``pitch_max``)

where g/a_V2 is the throttle that buys a unit of Ė (a_V2 the airspeed-from-throttle
constant of Beard & McLain 2012, §5.4), so the feed-forward does most of the work and
the integrators take out the drag's change with speed. V̇ is the measured airspeed's
dirty derivative. Below the take-off altitude the book's take-off zone still applies
(full throttle, fixed pitch).
"""

from __future__ import annotations

from aeroswarm.control.pid import clip, dirty_derivative, integrate_with_antiwindup, saturate
from aeroswarm.core.kernel import kernel
from aeroswarm.vehicles.fixed_wing.dynamics import VELOCITY

AIRSPEED_RATE_TIME_CONSTANT = 0.2  # s, the dirty derivative's filter on V̇


@kernel(inline="always")
def tecs(x, altitude: float, airspeed: float, command, gain, state, dt: float):
    """Pitch command [rad] and throttle of aircraft state ``x`` at ``altitude`` [m] and
    ``airspeed`` [m/s]; ``gain`` and ``state`` its records, ``dt`` the loop's period."""
    g = gain.tecs_gravity
    speed = max(airspeed, 1.0)
    if not state.tecs_started:
        state.previous_airspeed = airspeed
        state.airspeed_rate = 0.0
        state.tecs_started = True
    state.airspeed_rate = dirty_derivative(
        airspeed, state.previous_airspeed, state.airspeed_rate, AIRSPEED_RATE_TIME_CONSTANT, dt
    )
    state.previous_airspeed = airspeed
    climb_c = clip(gain.tecs_altitude_gain * (command.altitude - altitude), gain.tecs_climb_max)
    acceleration_c = clip(
        gain.tecs_airspeed_gain * (command.airspeed - airspeed), gain.tecs_acceleration_max
    )
    gamma_c = climb_c / speed
    gamma_error = gamma_c - (-x[VELOCITY + 2]) / speed
    acceleration_error = (acceleration_c - state.airspeed_rate) / g
    energy_error = gamma_error + acceleration_error
    balance_error = gamma_error - acceleration_error

    raw = gain.trim_throttle + gain.tecs_throttle_per_energy * (gamma_c + acceleration_c / g)
    raw += gain.tecs_throttle_p * energy_error + gain.tecs_throttle_i * state.energy_integral
    throttle, saturation = saturate(raw, 0.0, 1.0)
    state.energy_integral = integrate_with_antiwindup(
        state.energy_integral, energy_error, dt, saturation,
        1.0 / max(gain.tecs_throttle_i, 1e-9),
    )  # fmt: skip
    pitch_max = gain.pitch_max
    raw = (gain.trim_pitch + gamma_c + gain.tecs_pitch_p * balance_error
           + gain.tecs_pitch_i * state.balance_integral)  # fmt: skip
    pitch_c, saturation = saturate(raw, -pitch_max, pitch_max)
    state.balance_integral = integrate_with_antiwindup(
        state.balance_integral, balance_error, dt, saturation,
        pitch_max / max(gain.tecs_pitch_i, 1e-9),
    )  # fmt: skip
    return pitch_c, throttle
