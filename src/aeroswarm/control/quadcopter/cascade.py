"""The cascaded quadcopter autopilot (PID): its kernel step, over an outer and an inner loop.

The *outer loop* (:mod:`~aeroswarm.control.quadcopter.outer_loop`, ``rates.outer_loop_hz``)
turns the mode's command into a thrust vector and a desired attitude; the *inner loop*
(:mod:`~aeroswarm.control.quadcopter.inner_loop`, ``rates.autopilot_hz``) turns those into
rotor commands. The modes and their commands are those of
:mod:`aeroswarm.vehicles.quadcopter.commands`. Every internal set-point is written to
``setpoint`` so that the state plot can show it beside the true value (the seed's
figure 6).
"""

from __future__ import annotations

from aeroswarm.control.quadcopter.inner_loop import inner_loop
from aeroswarm.control.quadcopter.outer_loop import outer_loop
from aeroswarm.core.kernel import kernel

# The flat tuple the kernel step receives: (loop settings, scalars, command records,
# set-point records, state records, gains, limits), one record per drone in the last five.
LOOP_SETTINGS = ("mode", "inner_period", "outer_period")  # int64: the mode, periods in steps
SCALARS = ("gravity", "air_density", "dt")  # float64: m/s², kg/m³, s


@kernel(inline="always")
def cascade_bind(i, arrays):
    """Drone ``i``'s view of the cascade's flat tuple ``(loop settings, scalars, command,
    setpoint, state, gains, limits)`` (the contract of
    :func:`aeroswarm.vehicles.quadcopter.step.controller_bind`): the integer array of
    :data:`LOOP_SETTINGS` (integers, so that the loops' ``step % period`` stays an
    integer test), the float array of :data:`SCALARS`, and drone ``i``'s records of the
    other five (records, not rows of arrays: rule 5 of :mod:`aeroswarm.core.kernel`)."""
    loops, scalars = arrays[0], arrays[1]
    return (
        (loops[0], loops[1], loops[2], scalars[0], scalars[1], scalars[2]),
        arrays[2][i], arrays[3][i], arrays[4][i], arrays[5][i], arrays[6][i],
    )  # fmt: skip


@kernel(inline="always")
def cascade_step(i, step, x, wind, params, bound, rotor_command, scratch) -> bool:
    """The cascade at physics step ``step`` (the contract of
    :func:`aeroswarm.vehicles.quadcopter.step.controller_step`): the outer loop every
    ``outer_period`` steps, the inner loop every ``inner_period``."""
    scalars, command, setpoint, state, gain, limit = bound
    mode, inner_period, outer_period, gravity, air_density, dt = scalars
    if step % outer_period == 0:
        outer_loop(
            x, mode, command, params, gain, limit, state, setpoint, gravity, air_density, wind,
            outer_period * dt,
        )  # fmt: skip
    if step % inner_period != 0:
        return False
    inner_loop(
        x, mode, command, params, gain, limit, state, setpoint, inner_period * dt,
        rotor_command, scratch,
    )  # fmt: skip
    return True
