"""Fit the fast guidance model of an aircraft to its 6-DOF model flown by its autopilot.

Each coefficient of :class:`FixedWingFastParameters` is fitted by least squares to one
isolated step of the 6-DOF aircraft (book ch. 6 steps from trim at 100 m, course
180°): airspeed +3 m/s → b_V; course +45° → b_χ; altitude +20 m → b_h, b_ḣ and the
climb-angle limit. The default coefficients in ``fixed_wing_fast.py`` come from
``fit_fast_model()`` for the Aerosonde; a test checks that they still match.
"""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.control.fixed_wing.autopilots import FixedWingController
from aeroswarm.control.fixed_wing.gains import FixedWingAutopilotDesign
from aeroswarm.vehicles.fixed_wing.commands import COURSE
from aeroswarm.vehicles.fixed_wing.fast import FixedWingFastGroup, FixedWingFastParameters
from aeroswarm.vehicles.fixed_wing.group import FixedWingGroup
from aeroswarm.vehicles.fixed_wing.parameters import FixedWingParameters
from aeroswarm.vehicles.kinds import GroupSetup

START = np.array([[0.0, 0.0, -100.0]])
START_COURSE = math.pi
DT = 0.002
TICK = 10  # physics steps per sample


def _fly(group, command: dict[str, float], seconds: float) -> np.ndarray:
    """Airspeed, course (unwrapped), altitude (T, 3) sampled every TICK steps."""
    group.place(START, START_COURSE)
    for field, value in command.items():
        getattr(group.command, field)[:] = value
    samples, step = [], 0
    for _ in range(round(seconds / (DT * TICK))):
        group.advance(step, TICK, DT)
        step += TICK
        airspeed = np.linalg.norm(group.velocity_ned[0])
        samples.append((airspeed, group.course[0], -group.position_ned[0, 2]))
    samples = np.array(samples)
    samples[:, 1] = np.unwrap(samples[:, 1])
    return samples


STEPS = {
    "airspeed": ({"airspeed": 28.0}, 20.0, 0),
    "course": ({"course": math.radians(225.0)}, 25.0, 1),
    "altitude": ({"altitude": 120.0}, 40.0, 2),
}


def fit_fast_model(
    parameters: FixedWingParameters | None = None,
    design: FixedWingAutopilotDesign | None = None,
) -> FixedWingFastParameters:
    """Guidance-model coefficients that best reproduce the 6-DOF aircraft's steps, flown
    by the book's successive loop closure (the guidance model of its chapter 9 stands
    for that autopilot) unless ``design`` says otherwise."""
    parameters = parameters or FixedWingParameters()
    design = design or FixedWingAutopilotDesign(longitudinal="slc")
    sections = {"fixed_wing": parameters, "fixed_wing_autopilot": design}
    controller = FixedWingController(GroupSetup("fit", 1, "course", sections), COURSE)
    aircraft = FixedWingGroup("fit", 1, parameters, controller)
    truth = {
        name: _fly(aircraft, command, seconds) for name, (command, seconds, _) in STEPS.items()
    }
    fitted = FixedWingFastParameters(bank_max_deg=design.bank_max_deg)

    def residual(values: np.ndarray, names: tuple[str, ...], step: str) -> np.ndarray:
        model = fitted.model_copy(update=dict(zip(names, values, strict=True)))
        fast = FixedWingFastGroup("fit", 1, model, cruise_airspeed=design.trim_airspeed)
        command, seconds, column = STEPS[step]
        return _fly(fast, command, seconds)[:, column] - truth[step][:, column]

    from scipy.optimize import least_squares  # lazily: 0.6 s of start-up

    for step, names, guess in (
        ("airspeed", ("airspeed_gain",), [0.5]),
        ("course", ("course_gain",), [0.5]),
        ("altitude", ("altitude_gain", "climb_rate_gain", "climb_angle_max_deg"), [0.2, 0.8, 15]),
    ):
        solution = least_squares(residual, guess, args=(names, step), bounds=(1e-3, 80.0))
        rounded = {
            name: round(float(value), 3) for name, value in zip(names, solution.x, strict=True)
        }
        fitted = fitted.model_copy(update=rounded)
    return fitted
