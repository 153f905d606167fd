"""PID building blocks: filtered ("dirty") derivative and anti-windup integration.

Beard & McLain (2012) §6.5: the derivative of a measured signal y is taken through the
band-limited differentiator s / (τ s + 1), discretised with Tustin's rule:

    d[k] = (2τ − T)/(2τ + T) d[k−1] + 2/(2τ + T) (y[k] − y[k−1])

The integrator stops when the loop output saturates and the error would push it
further into saturation (conditional integration), and is clamped to ±limit.

:func:`pid_step` is one complete block for a scalar loop; the autopilots use the two
pieces directly where the saturation is decided on a vector (tilt limit).
"""

from __future__ import annotations

from aeroswarm.core.kernel import kernel


@kernel(inline="always")
def dirty_derivative(
    measurement: float, previous: float, derivative: float, tau: float, dt: float
) -> float:
    """Next value of the band-limited derivative of ``measurement``."""
    if tau <= 0.0:
        return (measurement - previous) / dt
    return ((2.0 * tau - dt) * derivative + 2.0 * (measurement - previous)) / (2.0 * tau + dt)


@kernel(inline="always")
def integrate_with_antiwindup(
    integral: float, error: float, dt: float, saturation: float, limit: float
) -> float:
    """Integrate ``error``, clamped to ±``limit``, except into a saturation.

    ``saturation`` is +1 when the loop output is stuck at its upper limit, −1 at its
    lower limit, 0 when free: the integral is frozen while the error has its sign.
    """
    if saturation * error > 0.0:
        return integral
    integral += error * dt
    if integral > limit:
        return limit
    if integral < -limit:
        return -limit
    return integral


@kernel
def pid_step(
    setpoint: float,
    measurement: float,
    previous_measurement: float,
    integral: float,
    derivative: float,
    kp: float,
    ki: float,
    kd: float,
    tau: float,
    dt: float,
    output_min: float,
    output_max: float,
):
    """One PID update with derivative on the measurement (no kick on setpoint steps).

    Returns ``(output, integral, derivative)``; the caller keeps the last two and the
    measurement for the next call. The output is clipped to [output_min, output_max].
    """
    error = setpoint - measurement
    derivative = dirty_derivative(measurement, previous_measurement, derivative, tau, dt)
    raw = kp * error + ki * integral - kd * derivative
    output = min(output_max, max(output_min, raw))
    saturation = 1.0 if raw > output_max else (-1.0 if raw < output_min else 0.0)
    limit = (output_max - output_min) / ki if ki > 0.0 else 0.0
    integral = integrate_with_antiwindup(integral, error, dt, saturation, limit)
    return output, integral, derivative


@kernel(inline="always")
def clip(value: float, limit: float) -> float:
    """``value`` within ±``limit``."""
    return min(limit, max(-limit, value))


@kernel(inline="always")
def saturate(value: float, low: float, high: float):
    """``value`` clipped to [``low``, ``high``], and the side it saturates on (+1 high,
    −1 low, 0 free), which :func:`integrate_with_antiwindup` takes."""
    if value > high:
        return high, 1.0
    if value < low:
        return low, -1.0
    return value, 0.0


@kernel(inline="always")
def sign(value: float) -> float:
    """+1, −1 or 0: the sign of ``value``."""
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)
