"""The fused tick of a fixed-wing group: its autopilot and its 6-DOF dynamics in one kernel.

As for quadcopters (:mod:`aeroswarm.vehicles.quadcopter.step`): one kernel call
advances every aircraft through a whole tick, the autopilot's step at every physics
step (it runs the loops that are due) and the dynamics with the surfaces and throttle
held between its updates. The autopilot is a pair of Numba functions with the
signatures of :func:`controller_bind` (once per aircraft and kernel call: it hands the
step the aircraft's records, see rule 5 of :mod:`aeroswarm.core.kernel`) and
:func:`controller_step`; :func:`tick_kernel` compiles the loop once per pair.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import prange

from aeroswarm.core.kernel import PARALLEL_FROM_HEAVY, DroneLoop, kernel, kernel_name, twin
from aeroswarm.core.status import StatusArrays
from aeroswarm.vehicles.fixed_wing.dynamics import (
    STATE_SIZE,
    VELOCITY,
    FixedWingState,
    air_data,
    finish_step,
    integrate,
    load_state,
    store_state,
)

WORK_ROWS = 7  # the integrator's five rows, the state and the state before the step


class StepSettings(NamedTuple):
    """Scalars of a kernel call (passed to Numba as a plain tuple)."""

    gravity: float  # m/s²
    air_density: float  # kg/m³
    method: int  # RK4 or EULER
    dt: float  # physics step [s]


@kernel(inline="always")
def controller_bind(i, arrays):
    """The contract of a fixed-wing autopilot's binding (this one passes ``arrays`` on).

    Called once per aircraft ``i`` and kernel call, before its physics steps:
    ``arrays`` is the autopilot's own flat tuple of arrays (a nested tuple cannot enter
    a parallel loop); what it returns (aircraft ``i``'s records, settings as scalars) is
    what every :func:`controller_step` of the call receives as ``bound``."""
    return arrays


@kernel(inline="always")
def controller_step(i, step, x, wind, params, bound, controls) -> None:
    """The contract of a fixed-wing autopilot's kernel step (this one holds the controls).

    Called for aircraft ``i`` at every physics step ``step``, before the dynamics
    advance: ``x`` its state (layout of :mod:`~aeroswarm.vehicles.fixed_wing.dynamics`),
    ``wind`` the NED wind (3-tuple) [m/s], ``params`` its physics record, ``bound`` what
    :func:`controller_bind` returned for it. When a loop is due it writes δe, δa, δr [rad] and δt
    into ``controls`` (4,). Compile both with ``@kernel(inline="always")``. The loops
    below call these names; :func:`tick_kernel` compiles copies of them in which they are
    the autopilot's.
    """


def _advance_aircraft(
    i, state, status, physics, controls, wind_ned, arrays, gravity, air_density, method, dt,
    first_step, n_steps,
):  # fmt: skip
    """Advance aircraft ``i`` by ``n_steps``; returns 1 if its status changed."""
    if status.code[i] >= 2:
        return 0
    initial_status = status.code[i]
    params = physics[i]
    work = np.empty((WORK_ROWS, STATE_SIZE))
    x, x_previous = work[5], work[6]
    load_state(state, i, x)
    surfaces = controls[i]
    wind_n, wind_e, wind_d = wind_ned[i, 0], wind_ned[i, 1], wind_ned[i, 2]
    wind = (wind_n, wind_e, wind_d)
    inverse_dt = 1.0 / dt
    bound = controller_bind(i, arrays)
    for k in range(n_steps):
        step = first_step + k
        controller_step(i, step, x, wind, params, bound, surfaces)
        for j in range(STATE_SIZE):
            x_previous[j] = x[j]
        integrate(
            x, surfaces, params, gravity, air_density, wind_n, wind_e, wind_d, dt, method, work
        )
        alive = finish_step(
            x, x_previous, params, i, status.code, status.time, status.cause, status.value,
            (step + 1) * dt, dt,
        )  # fmt: skip
        if not alive:
            break
    if n_steps > 0:  # the mean acceleration over the last step
        for j in range(3):
            state.acceleration_ned[i, j] = (x[VELOCITY + j] - x_previous[VELOCITY + j]) * inverse_dt
    _, _, _, airspeed, alpha, beta = air_data(x, wind_n, wind_e, wind_d)
    state.air_data[i, 0], state.air_data[i, 1], state.air_data[i, 2] = airspeed, alpha, beta
    store_state(state, i, x)
    return 1 if status.code[i] != initial_status else 0


def _advance_all(state, status, physics, controls, wind_ned, arrays, settings, first_step,
                 n_steps):  # fmt: skip
    state = FixedWingState(*state)
    status = StatusArrays(*status)
    gravity, air_density, method, dt = settings
    changed = 0
    for i in prange(controls.shape[0]):
        changed += _advance_aircraft(
            i, state, status, physics, controls, wind_ned, arrays, gravity, air_density,
            method, dt, first_step, n_steps,
        )  # fmt: skip
    return changed


@functools.cache
def tick_kernel(bind: Callable, step: Callable) -> DroneLoop:
    """The tick loop of aircraft flown by the autopilot ``bind`` and ``step`` (see
    :func:`controller_bind`, :func:`controller_step`), compiled for them.

    ``loop(n, state, status, physics, controls, wind_ned, arrays, settings, first_step,
    n_steps)`` returns how many aircraft changed status.
    """
    name = kernel_name(step, bind)
    aircraft = kernel(twin(_advance_aircraft, name, controller_bind=bind, controller_step=step))
    return DroneLoop(twin(_advance_all, name, _advance_aircraft=aircraft), PARALLEL_FROM_HEAVY)
