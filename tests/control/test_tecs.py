"""Total energy control (TECS) of the aircraft's altitude and airspeed: the coupled
chapter-6 run within its overshoot specs, the single-axis steps, and the decoupling
that total energy control is for (an airspeed step barely moves the altitude, an
altitude step barely moves the airspeed)."""

import numpy as np
import pytest

from aeroswarm import Simulation
from aeroswarm.control.step_response import step_responses
from aeroswarm.scenarios import controller


def _fly(longitudinal: str, seconds: float | None = None, **command):
    overrides = {"fixed_wing_autopilot": {"longitudinal": longitudinal}}
    if seconds is not None:
        overrides["duration"] = seconds
    if command:
        overrides["command"] = {
            axis: {"high": value, "low": value, "half_period": 1000.0}
            for axis, value in command.items()
        }
    sim = Simulation.from_scenario("controller", vehicle="fixed-wing", **overrides)
    sim.run()
    return sim


@pytest.mark.slow
def test_the_coupled_chapter_6_run_meets_the_overshoot_specs():
    """All commands switching together: TECS keeps every overshoot ≤ 10 %, where the
    book's successive loop closure overshoots the airspeed while the climb runs at
    full throttle."""
    results = {}
    for law in ("tecs", "slc"):
        sim = _fly(law)
        results[law] = controller.summarize(sim, sim.config, sim.recording)["tracking"]
    for axis in ("airspeed", "altitude", "course"):
        assert results["tecs"][axis]["overshoot_pct"] <= 10.0, axis
    assert results["slc"]["airspeed"]["overshoot_pct"] > 10.0


def test_altitude_step_holds_the_airspeed():
    sim = _fly("tecs", 40.0, altitude=120.0)
    time, fields = sim.recording.time, sim.recording.group()
    altitude = -fields["position_ned"][:, 0, 2]
    assert np.abs(altitude[time >= 30.0] - 120.0).max() <= 0.02 * 20.0
    (step,) = step_responses(time, np.full_like(altitude, 120.0), altitude)
    assert step.overshoot_pct <= 10.0
    assert np.abs(fields["airspeed"][:, 0] - 25.0).max() < 1.0  # energy traded, not lost


def test_airspeed_step_holds_the_altitude():
    sim = _fly("tecs", 20.0, airspeed=28.0)
    time, fields = sim.recording.time, sim.recording.group()
    airspeed = fields["airspeed"][:, 0]
    assert np.abs(airspeed[time >= 15.0] - 28.0).max() <= 0.02 * 28.0
    (step,) = step_responses(time, np.full_like(airspeed, 28.0), airspeed)
    assert step.overshoot_pct <= 10.0
    assert np.abs(-fields["position_ned"][:, 0, 2] - 100.0).max() < 2.0
