"""The fixed-wing 6-DOF model: propeller, trim, linearisation, vectorization, ground."""

import functools
import math

import numpy as np
import pytest

from aeroswarm.control.autopilots import flown_group
from aeroswarm.core.status import Cause, Status
from aeroswarm.vehicles.fixed_wing.dynamics import (
    STATE_SIZE,
    aircraft_records,
    derivative,
    propeller,
)
from aeroswarm.vehicles.fixed_wing.parameters import FixedWingParameters
from aeroswarm.vehicles.fixed_wing.trim import (
    LATERAL,
    LONGITUDINAL,
    linearize,
    transfer_function_constants,
    trim,
)

AEROSONDE = FixedWingParameters()
G, RHO = 9.81, 1.2682


@pytest.fixture(scope="module")
def level_trim():
    return trim(AEROSONDE, 25.0)


@pytest.mark.parametrize(
    ("airspeed", "throttle", "thrust", "torque"),
    [(25.0, 0.5, -12.43, -0.4988), (25.0, 1.0, 37.78, None), (0.0, 1.0, 84.57, None)],
)
def test_propeller_matches_the_reference_values(airspeed, throttle, thrust, torque):
    record = aircraft_records(AEROSONDE, 1)[0]
    t, q, _ = propeller(record, airspeed, throttle, RHO)
    assert t == pytest.approx(thrust, abs=0.01)
    if torque is not None:
        assert q == pytest.approx(torque, abs=1e-4)


def _derivative(x, controls):
    dx = np.zeros(STATE_SIZE)
    derivative(x, controls, aircraft_records(AEROSONDE, 1)[0], G, RHO, 0.0, 0.0, 0.0, dx)
    return dx


def test_level_trim_is_an_equilibrium(level_trim):
    dx = _derivative(level_trim.state(), level_trim.controls)
    assert dx[0] == pytest.approx(25.0, rel=1e-9)  # ṗ_n: flying north at V_a
    assert np.abs(dx[1:]).max() < 1e-6
    assert level_trim.alpha == pytest.approx(0.050, abs=0.003)
    assert level_trim.elevator == pytest.approx(-0.125, abs=0.003)
    assert level_trim.throttle == pytest.approx(0.68, abs=0.01)


def test_climb_and_turn_trims():
    gamma = math.radians(5.0)
    climb = trim(AEROSONDE, 25.0, flight_path_angle=gamma)
    dx = _derivative(climb.state(), climb.controls)
    assert -dx[2] == pytest.approx(25.0 * math.sin(gamma), rel=1e-9)  # ḣ = V_a sin γ
    assert climb.residual < 1e-9 and climb.throttle > trim(AEROSONDE, 25.0).throttle
    turn = trim(AEROSONDE, 25.0, turn_radius=150.0)
    assert turn.residual < 1e-9
    # A coordinated turn banks by about atan(V²/(g R)).
    assert turn.roll == pytest.approx(math.atan(25.0**2 / (G * 150.0)), abs=math.radians(1.0))
    assert turn.body_rates[2] > 0  # turning right


def test_sixty_seconds_from_trim_with_fixed_controls():
    group = flown_group("fixed-wing", 1, autopilot="surfaces", name="a")
    group.place(np.array([[0.0, 0.0, -100.0]]), 0.0)
    altitudes, airspeeds = [], []
    for tick in range(3000):
        group.advance(tick * 10, 10, 0.002)
        altitudes.append(-group.position_ned[0, 2])
        airspeeds.append(group.state.air_data[0, 0])
    assert np.abs(np.array(altitudes) - 100.0).max() < 1.0
    assert np.abs(np.array(airspeeds) - 25.0).max() < 0.1
    assert group.position_ned[0, 0] == pytest.approx(25.0 * 60.0, rel=1e-6)


def test_transfer_function_constants(level_trim):
    k = transfer_function_constants(AEROSONDE, level_trim)
    reference = {"a_phi2": 130.88, "a_theta1": 5.29, "a_theta2": 99.95, "a_theta3": -36.11,
                 "a_v1": 0.2817, "a_v3": 9.81}  # fmt: skip
    for name, value in reference.items():
        assert getattr(k, name) == pytest.approx(value, rel=5e-3), name
    # The reference's a_φ1 = 22.63 is the book's formula with C_np = +0.069 (the companion
    # code's sign; the preset keeps −0.069, docs/models.md), its a_V2 = 8.207 a forward
    # difference of the thrust with a throttle step of 0.01: both reproduced here.
    assert k.a_phi1 == pytest.approx(23.05, abs=0.01)
    positive = AEROSONDE.model_copy(
        update={"yaw_moment": AEROSONDE.yaw_moment.model_copy(update={"p": 0.069})}
    )
    assert transfer_function_constants(positive, level_trim).a_phi1 == pytest.approx(
        22.63, abs=0.01
    )
    assert k.a_v2 == pytest.approx(8.1375, abs=1e-3)
    record = aircraft_records(AEROSONDE, 1)[0]
    thrust = functools.partial(propeller, record, 25.0, air_density=1.2682)
    forward = (thrust(level_trim.throttle + 0.01)[0] - thrust(level_trim.throttle)[0]) / 0.01
    assert forward / AEROSONDE.mass == pytest.approx(8.207, abs=2e-3)


def test_linear_model_agrees_with_the_transfer_function_constants(level_trim):
    """Two independent computations: numerical Jacobians and the book's formulas."""
    a, b = linearize(AEROSONDE, level_trim)
    k = transfer_function_constants(AEROSONDE, level_trim)
    va = level_trim.airspeed
    assert a[10, 10] == pytest.approx(-k.a_theta1, rel=1e-3)  # M_q
    assert a[10, 5] == pytest.approx(-k.a_theta2 / va, rel=5e-3)  # M_w = M_α / V_a
    assert b[10, 0] == pytest.approx(k.a_theta3, rel=1e-3)  # M_δe
    assert b[9, 1] == pytest.approx(k.a_phi2, rel=1e-3)  # L_δa
    assert a[9, 9] == pytest.approx(-k.a_phi1, rel=1e-3)  # L_p
    longitudinal = np.linalg.eigvals(a[np.ix_(LONGITUDINAL, LONGITUDINAL)])
    oscillatory = sorted((e for e in longitudinal if e.imag > 0), key=lambda e: abs(e))
    phugoid, short_period = oscillatory
    assert phugoid.real < 0 and short_period.real < 0
    assert abs(short_period) > 5 * abs(phugoid)
    lateral = np.linalg.eigvals(a[np.ix_(LATERAL, LATERAL)])
    assert min(lateral.real) < -10  # roll subsidence
    assert any(e.imag > 1 and e.real < 0 for e in lateral)  # damped dutch roll


def _fly(group, seconds):
    step = 0
    for _ in range(round(seconds / 0.02)):
        group.advance(step, 10, 0.002)
        step += 10
    return group


def test_each_row_of_a_thousand_aircraft_equals_that_aircraft_alone():
    n = 1000
    rng = np.random.default_rng(3)
    start = np.column_stack([np.zeros(n), 100.0 * np.arange(n), np.full(n, -100.0)])
    courses = rng.uniform(-math.pi, math.pi, n)
    altitudes = rng.uniform(80, 130, n)
    group = flown_group("fixed-wing", n, name="a")
    group.place(start, 0.0)
    group.command.course[:] = courses
    group.command.altitude[:] = altitudes
    together = _fly(group, 4.0).position_ned.copy()
    for i in range(n):
        single = flown_group("fixed-wing", 1, name="a")
        single.place(start[i : i + 1], 0.0)
        single.command.course[:] = courses[i]
        single.command.altitude[:] = altitudes[i]
        assert np.abs(_fly(single, 4.0).position_ned[0] - together[i]).max() <= 1e-9
    headings = np.arctan2(group.velocity_ned[:, 1], group.velocity_ned[:, 0])
    assert np.ptp(headings) > 1.0  # the commands differ


@pytest.mark.parametrize(
    ("pitch_down", "throttle", "expected"),
    [(0.0, 0.6, Status.LANDED), (0.5, 0.0, Status.CRASHED)],
)
def test_ground_contact(pitch_down, throttle, expected):
    """A shallow descent (1.7 m/s) lands on the gear; a dive (elevator down) crashes."""
    group = flown_group("fixed-wing", 1, autopilot="surfaces", name="a")
    group.place(np.array([[0.0, 0.0, -3.0]]), 0.0)
    surfaces = group.trim.controls.copy()
    surfaces[0] += pitch_down
    surfaces[3] = throttle
    group.command.surfaces[:] = surfaces
    altitudes = []
    for tick in range(1500):
        group.advance(tick * 10, 10, 0.002)
        altitudes.append(-group.position_ned[0, 2])
    assert min(altitudes) >= 0.0
    assert group.status.code[0] == expected
    cause = Cause.TOUCHDOWN if expected == Status.LANDED else Cause.GROUND_IMPACT
    assert group.status.cause[0] == cause
    if expected == Status.LANDED:  # rolling on its gear, wings level
        assert group.position_ned[0, 2] == 0.0 and group.velocity_ned[0, 0] > 10.0
        assert abs(group.attitude_euler[0, 0]) < 1e-12
