"""The fused tick of a quadcopter group: its autopilot and its 6-DOF dynamics in one kernel.

One kernel call advances every drone by a whole simulation tick: for each drone (in
parallel for large groups) the autopilot's step runs at every physics step (it decides
itself which of its loops are due) and the dynamics are integrated with the rotor
command held between the autopilot's updates (zero-order hold). Drones do not interact
inside a tick, so looping over drones outside and time inside is exact, and keeps one
drone's state in cache.

The autopilot is a pair of Numba functions with the signatures of :func:`controller_bind`
and :func:`controller_step` (those of :mod:`aeroswarm.control.quadcopter`, or your own):
:func:`tick_kernel` compiles the loop once per pair, with both inlined, and caches it.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import prange

from aeroswarm.core.kernel import PARALLEL_FROM_HEAVY, DroneLoop, kernel, kernel_name, twin
from aeroswarm.core.status import StatusArrays
from aeroswarm.vehicles.quadcopter.dynamics import (
    ROTOR_SPEED,
    STATE_SIZE,
    VELOCITY,
    QuadcopterState,
    finish_step,
    integrate,
    load_state,
    store_state,
)

FEEDBACK_SIZE = STATE_SIZE + 3  # the state's layout, then the wind estimate (NED)
NO_FEEDBACK = np.zeros((1, FEEDBACK_SIZE))
WORK_ROWS = 7  # the integrator's five rows, the state and the state before the step


class StepSettings(NamedTuple):
    """Scalars of a kernel call (passed to Numba as a plain tuple)."""

    gravity: float  # m/s²
    air_density: float  # kg/m³
    method: int  # RK4 or EULER
    dt: float  # physics step [s]
    fly_on_feedback: bool  # the autopilot reads the feedback rows, not the true state
    knows_wind: bool  # on the truth, the autopilot is told the true wind (else none)
    scratch_size: int  # floats of work space the autopilot's step needs


@kernel(inline="always")
def controller_bind(i, arrays):
    """The contract of a quadcopter autopilot's binding (this one passes ``arrays`` on).

    Called once per drone ``i`` and kernel call, before its physics steps: ``arrays`` is
    the autopilot's own flat tuple of arrays (its settings, command, gains, states…: a
    nested tuple cannot enter a parallel loop); what it returns (named tuples of those
    arrays, drone ``i``'s gain records, settings as scalars) is what every
    :func:`controller_step` of the call receives as ``bound``. Unpacking once per drone,
    not once per step, keeps the step as fast as a hand-written loop."""
    return arrays


@kernel(inline="always")
def controller_step(i, step, x, wind, params, bound, rotor_command, scratch) -> bool:
    """The contract of a quadcopter autopilot's kernel step (this one holds the rotors).

    Called for drone ``i`` at every physics step ``step`` (the step's index since the
    start), before the dynamics advance. ``x`` is the state the autopilot sees, in the
    layout of :mod:`~aeroswarm.vehicles.quadcopter.dynamics` (the truth or an estimate);
    ``wind`` the NED wind (3-tuple) [m/s] it knows; ``params`` the drone's physics
    record; ``bound`` what :func:`controller_bind` returned for the drone; ``scratch``
    ``scratch_size`` floats of work space. When one of its loops is due it writes the
    normalised rotor commands (4,) into ``rotor_command`` and returns True. Compile both
    with ``@kernel(inline="always")``. The loops below call these names;
    :func:`tick_kernel` compiles copies of them in which they are the autopilot's.
    """
    return False


def _advance_drone(
    i, state, status, physics, rotor_command, wind_ned, feedback, arrays, gravity, air_density,
    method, dt, fly_on_feedback, knows_wind, scratch_size, first_step, n_steps,
):  # fmt: skip
    """Advance drone ``i`` by ``n_steps``; returns 1 if its status changed.

    With ``fly_on_feedback`` the autopilot reads row i of ``feedback`` (N, FEEDBACK_SIZE),
    an estimate of the state and the wind held over the call, instead of the true state
    and wind; the rotor speeds it reads stay the true ones (the speed controllers measure
    them).
    """
    if status.code[i] >= 2:  # crashed or diverged: frozen
        return 0
    initial_status = status.code[i]
    params = physics[i]
    # One allocation per drone and call: the integrator's rows, then the autopilot's.
    extra = (scratch_size + STATE_SIZE - 1) // STATE_SIZE
    work = np.empty((WORK_ROWS + extra, STATE_SIZE))
    x, x_previous = work[5], work[6]
    scratch = work[WORK_ROWS:].reshape(-1)
    load_state(state, i, x)
    seen = x  # what the autopilot sees
    if fly_on_feedback:
        seen = np.empty(STATE_SIZE)
        for j in range(STATE_SIZE):
            seen[j] = feedback[i, j]
    max_speed = params.rotor_max_speed
    instant_rotors = params.rotor_time_constant <= 0.0
    commands = rotor_command[i]
    speed_command = np.empty(4)
    for j in range(4):
        speed_command[j] = commands[j] * max_speed
    wind_n, wind_e, wind_d = wind_ned[i, 0], wind_ned[i, 1], wind_ned[i, 2]
    known_wind = (wind_n, wind_e, wind_d)
    if fly_on_feedback:
        known_wind = (feedback[i, STATE_SIZE], feedback[i, STATE_SIZE + 1],
                      feedback[i, STATE_SIZE + 2])  # fmt: skip
    elif not knows_wind:
        known_wind = (0.0, 0.0, 0.0)
    inverse_dt = 1.0 / dt
    bound = controller_bind(i, arrays)
    for k in range(n_steps):
        step = first_step + k
        if fly_on_feedback:
            for j in range(4):
                seen[ROTOR_SPEED + j] = x[ROTOR_SPEED + j]
        if controller_step(i, step, seen, known_wind, params, bound, commands, scratch):
            for j in range(4):
                speed_command[j] = commands[j] * max_speed
        if instant_rotors:
            for j in range(4):
                x[ROTOR_SPEED + j] = speed_command[j]
        for j in range(STATE_SIZE):
            x_previous[j] = x[j]
        integrate(
            x, speed_command, params, gravity, air_density, wind_n, wind_e, wind_d, dt, method, work
        )
        alive = finish_step(
            x, x_previous, params, i, status.code, status.time, status.cause, status.value,
            (step + 1) * dt,
        )  # fmt: skip
        if not alive:
            break
    if n_steps > 0:  # the mean acceleration over the last step
        for j in range(3):
            state.acceleration_ned[i, j] = (x[VELOCITY + j] - x_previous[VELOCITY + j]) * inverse_dt
    store_state(state, i, x)
    return 1 if status.code[i] != initial_status else 0


def _advance_all(
    state, status, physics, rotor_command, wind_ned, feedback, arrays, settings, first_step,
    n_steps,
):  # fmt: skip
    state = QuadcopterState(*state)
    status = StatusArrays(*status)
    gravity, air_density, method, dt, on_feedback, knows_wind, scratch_size = settings
    changed = 0
    for i in prange(rotor_command.shape[0]):
        changed += _advance_drone(
            i, state, status, physics, rotor_command, wind_ned, feedback, arrays, gravity,
            air_density, method, dt, on_feedback, knows_wind, scratch_size, first_step, n_steps,
        )  # fmt: skip
    return changed


@functools.cache
def tick_kernel(bind: Callable, step: Callable) -> DroneLoop:
    """The tick loop of quadcopters flown by the autopilot ``bind`` and ``step`` (see
    :func:`controller_bind`, :func:`controller_step`), compiled for them and cached on
    disk under their names.

    ``loop(n, state, status, physics, rotor_command, wind_ned, feedback, arrays,
    settings, first_step, n_steps)`` returns how many drones changed status.
    """
    name = kernel_name(step, bind)
    drone = kernel(twin(_advance_drone, name, controller_bind=bind, controller_step=step))
    return DroneLoop(twin(_advance_all, name, _advance_drone=drone), PARALLEL_FROM_HEAVY)
