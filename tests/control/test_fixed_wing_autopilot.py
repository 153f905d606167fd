"""The successive-loop-closure autopilot (``fixed_wing_autopilot.longitudinal: slc``):
the book's chapter-6 steps, stated as numbers (total energy control: test_tecs.py).

Altitude 100 → 120 m: within 2 % after 30 s, overshoot ≤ 10 %; airspeed 25 → 28 m/s:
within 2 % after 15 s; course 180° → 225°: within 2° after 20 s, overshoot ≤ 10 %;
roll and pitch commands never beyond their 30° limits, and the aircraft's own roll and
pitch not beyond them by more than 0.1° (the loops track a saturated command).
"""

import math

import numpy as np
import pytest

from aeroswarm import Simulation
from aeroswarm.control.step_response import step_responses
from aeroswarm.vehicles.fixed_wing.fast import FixedWingFastParameters

SLC = {"fixed_wing_autopilot": {"longitudinal": "slc"}}


def _step(axis: str, value: float, seconds: float):
    sim = Simulation.from_scenario(
        "controller", vehicle="fixed-wing", duration=seconds,
        command={axis: {"high": value, "low": value, "half_period": 1000.0}}, **SLC,
    )  # fmt: skip
    sim.run()
    recording = sim.recording
    fields = recording.group()
    roll_c = np.degrees(np.abs(fields["setpoint/roll"][:, 0])).max()
    pitch_c = np.degrees(np.abs(fields["setpoint/pitch"][:, 0])).max()
    attitude = np.degrees(np.abs(fields["attitude_euler"][:, 0, :2])).max(axis=0)
    assert roll_c <= 30.0 + 1e-9 and pitch_c <= 30.0 + 1e-9
    assert attitude[0] <= 30.1 and attitude[1] <= 30.1
    return recording.time, fields


def test_altitude_step():
    time, fields = _step("altitude", 120.0, 40.0)
    altitude = -fields["position_ned"][:, 0, 2]
    assert np.abs(altitude[time >= 30.0] - 120.0).max() <= 0.02 * 20.0
    (step,) = step_responses(time, np.full_like(altitude, 120.0), altitude)
    assert step.overshoot_pct <= 10.0


def test_airspeed_step():
    time, fields = _step("airspeed", 28.0, 20.0)
    airspeed = fields["airspeed"][:, 0]
    assert np.abs(airspeed[time >= 15.0] - 28.0).max() <= 0.02 * 28.0


def test_course_step():
    time, fields = _step("course_deg", 225.0, 30.0)
    course = np.degrees(np.unwrap(fields["course"][:, 0]))
    assert course[0] == pytest.approx(180.0, abs=0.1)
    assert np.abs(course[time >= 20.0] - 225.0).max() <= 2.0
    (step,) = step_responses(time, np.full_like(course, 225.0), course)
    assert step.overshoot_pct <= 10.0


def test_the_chapter_6_scenario_reports_airspeed_altitude_and_course():
    from aeroswarm.scenarios import controller

    sim = Simulation.from_scenario("controller", vehicle="fixed-wing", **SLC)
    sim.run()
    tracking = controller.summarize(sim, sim.config, sim.recording)["tracking"]
    assert set(tracking) == {"airspeed", "altitude", "course"}
    assert tracking["course"]["unit"] == "deg" and tracking["course"]["steps"] == 4
    assert tracking["altitude"]["overshoot_pct"] <= 10.0
    assert sim.status_counts()["flying"] == 1


@pytest.mark.slow
def test_fast_model_follows_the_6dof_track_on_the_chapter_6_commands():
    def fly(fidelity):
        sim = Simulation.from_scenario("controller", vehicle="fixed-wing", fidelity=fidelity, **SLC)
        sim.run()
        return sim.recording.group()

    full, fast = fly("realistic"), fly("fast")
    distance = np.linalg.norm(
        full["position_ned"][:, 0, :2] - fast["position_ned"][:, 0, :2], axis=1
    )
    path = np.sum(np.linalg.norm(np.diff(full["position_ned"][:, 0, :2], axis=0), axis=1))
    assert distance.max() < 0.02 * path  # within 2 % of the 3 km flown
    course_error = np.degrees(np.unwrap(full["course"][:, 0]) - np.unwrap(fast["course"][:, 0]))
    assert np.sqrt(np.mean(course_error**2)) < 5.0
    airspeed_error = full["airspeed"][:, 0] - fast["airspeed"][:, 0]
    assert np.sqrt(np.mean(airspeed_error**2)) < 1.5
    altitude_error = full["position_ned"][:, 0, 2] - fast["position_ned"][:, 0, 2]
    assert np.sqrt(np.mean(altitude_error**2)) < 8.0


@pytest.mark.slow
def test_the_fast_model_defaults_are_the_fit_to_the_6dof_aircraft():
    from aeroswarm.control.fixed_wing.fit import fit_fast_model

    fitted = fit_fast_model()
    defaults = FixedWingFastParameters()
    for name in ("airspeed_gain", "course_gain", "altitude_gain", "climb_rate_gain",
                 "climb_angle_max_deg"):  # fmt: skip
        assert getattr(defaults, name) == pytest.approx(getattr(fitted, name), rel=0.02), name
    assert math.isclose(defaults.bank_max_deg, 30.0)
