"""Path follower (Beard & McLain 2012 ch. 10): hand-computed commands, and convergence of
the kinematic multirotor and fixed-wing models onto lines and orbits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroswarm.guidance.path_follower import PathFollowerParameters, follow_paths
from aeroswarm.guidance.paths import PathKind, empty_paths
from tests.guidance.kinematics import GRAVITY, FixedWing, Multirotor, fly

PARAMETERS = PathFollowerParameters()
CHI_INF = math.radians(PARAMETERS.course_at_infinity_deg)


def _line(n, origin, direction, speed):
    paths = empty_paths(n)
    paths["line_origin"][:] = origin
    paths["line_direction"][:] = np.asarray(direction, float) / np.linalg.norm(direction)
    paths["speed"][:] = speed
    return paths


def _orbit(n, centre, radius, direction, speed):
    paths = empty_paths(n)
    paths["kind"][:] = PathKind.ORBIT
    paths["orbit_center"][:] = centre
    paths["orbit_radius"][:] = radius
    paths["orbit_direction"][:] = direction
    paths["speed"][:] = speed
    return paths


def _command(paths, position, course=0.0):
    position = np.atleast_2d(np.asarray(position, float))
    course = np.full(len(position), course)
    return follow_paths(paths, position, course, PARAMETERS.records(len(position)))


def test_line_commands_by_hand():
    paths = _line(1, [0, 0, -100], [1, 0, 0], 20.0)
    c = _command(paths, [30, 50, -90])  # 50 m right of a north-bound line, 10 m low
    assert c["cross_track_error"][0] == pytest.approx(50.0)
    assert c["course"][0] == pytest.approx(-CHI_INF * 2 / math.pi * math.atan(0.05 * 50))
    assert c["altitude"][0] == pytest.approx(100.0)
    assert c["roll_feedforward"][0] == 0.0
    v = c["velocity_ned"][0]
    assert math.hypot(v[0], v[1]) == pytest.approx(20.0)
    assert v[2] == pytest.approx(-3.0)  # 10 m low: k_h · 10 = 10 m/s, clipped to 3 m/s up
    # Course unwrapped next to the drone's: flying at 350°, the north line is 360°.
    c = _command(paths, [0, 0, -100], course=math.radians(350))
    assert c["course"][0] == pytest.approx(2 * math.pi)


def test_sloped_line_altitude_and_climb_feed_forward():
    q = np.array([3.0, 4.0, -1.0])  # climbs 1 m per 5 m along the ground
    paths = _line(1, [0, 0, -10], q, 10.0)
    behind = _command(paths, [-3, -4, -9])  # 5 m before r: the line is 1 m lower there
    assert behind["altitude"][0] == pytest.approx(9.0)  # (the book's √ would say 11 m)
    c = _command(paths, [6, 8, -12])  # 10 m along, exactly on the line
    assert c["cross_track_error"][0] == pytest.approx(0.0, abs=1e-12)
    assert c["altitude"][0] == pytest.approx(12.0)
    np.testing.assert_allclose(c["velocity_ned"][0], 10.0 * q / np.linalg.norm(q))


def test_orbit_commands_by_hand():
    paths = _orbit(2, [0, 0, -50], 100.0, [1.0, -1.0], 25.0)
    c = _command(paths, [[0, 100, -50], [0, 150, -50]])
    # On the circle due east of the centre: clockwise flies south (course π), and
    # 50 m outside the counter-clockwise orbit turns in by atan(k_orbit · 0.5).
    assert c["course"][0] == pytest.approx(math.pi)
    assert c["course"][1] == pytest.approx(math.pi / 2 - (math.pi / 2 + math.atan(2 * 0.5)))
    assert c["cross_track_error"].tolist() == pytest.approx([0.0, 50.0])
    np.testing.assert_allclose(
        c["roll_feedforward"], np.array([1, -1]) * math.atan(25**2 / (GRAVITY * 100))
    )
    assert c["altitude"].tolist() == [50.0, 50.0]


def test_hover_and_vertical_line():
    paths = empty_paths(2)
    paths["kind"][0] = PathKind.HOVER
    paths["orbit_center"][0] = [10, 0, -20]
    paths["line_direction"][0] = [0, 1, 0]  # hold a heading east
    paths["line_direction"][1] = [0, 0, -1]  # straight up through (0, 0)
    paths["speed"][:] = 4.0
    c = _command(paths, [[0, 0, -20], [0, 2, -30]])
    np.testing.assert_allclose(c["velocity_ned"][0], [4, 0, 0])  # 10 m away: full speed
    assert c["course"][0] == pytest.approx(math.pi / 2)
    np.testing.assert_allclose(c["velocity_ned"][1], [0, -1.0, -3.0], atol=1e-12)  # k_hover · 2 m
    assert c["cross_track_error"].tolist() == pytest.approx([10.0, 2.0])
    near = _command(paths, [[9.5, 0, -20], [0, 0, -30]])
    np.testing.assert_allclose(near["velocity_ned"][0], [0.25, 0, 0])  # k_hover · 0.5 m


@pytest.mark.parametrize("vehicle", ["multirotor", "fixed-wing"])
def test_converges_onto_a_line_from_50_m_away(vehicle):
    direction = [2.0, 1.0, 0.0]  # the seed's path-follower example
    if vehicle == "multirotor":
        drone, speed, altitude, settle = Multirotor([[0, 50, -20]]), 5.0, 20.0, 60.0
    else:
        drone, speed, altitude, settle = FixedWing([[0, 50, -90]], 0.0), 25.0, 100.0, 20.0
    paths = _line(1, [0, 0, -altitude], direction, speed)
    track, error = fly(drone, lambda position: paths, 120.0)
    assert abs(error[0, 0]) > 40
    after = np.arange(1, len(error) + 1) * 0.02 >= settle
    assert np.abs(error[after, 0]).max() < 1.0
    assert np.abs(error[-1, 0]) < 1e-3
    assert track[-1, 0, 2] == pytest.approx(-altitude, abs=1e-3)


@pytest.mark.parametrize(
    ("vehicle", "radius", "speed"), [("multirotor", 30.0, 5.0), ("fixed-wing", 100.0, 25.0)]
)
def test_orbit_radius_error_at_steady_state(vehicle, radius, speed):
    start = [[10.0, 0.0, -90.0]]  # near the centre, 10 m low
    drone = Multirotor(start) if vehicle == "multirotor" else FixedWing(start, 0.0, speed)
    paths = _orbit(1, [0, 0, -100], radius, 1.0, speed)
    track, error = fly(drone, lambda position: paths, 200.0)
    last_50_s = error[-2500:, 0]
    assert np.abs(last_50_s).max() < 2.0
    distance = np.hypot(track[-2500:, 0, 0], track[-2500:, 0, 1])
    np.testing.assert_allclose(distance - radius, last_50_s, atol=1e-9)
    angle = np.unwrap(np.arctan2(track[-2500:, 0, 1], track[-2500:, 0, 0]))
    assert angle[-1] > angle[0]  # clockwise seen from above: north → east


def test_a_swarm_gives_the_same_commands_as_single_drones():
    rng = np.random.default_rng(0)
    n = 5000  # the parallel kernel
    paths = _line(n, rng.normal(0, 100, (n, 3)), rng.normal(0, 1, (n, 3)), rng.uniform(1, 30, n))
    paths["kind"][::3] = PathKind.ORBIT
    paths["orbit_center"][:] = rng.normal(0, 100, (n, 3))
    paths["orbit_radius"][:] = rng.uniform(10, 200, n)
    paths["orbit_direction"][:] = rng.choice([-1.0, 1.0], n)
    paths["kind"][1::7] = PathKind.HOVER
    position, course = rng.normal(0, 200, (n, 3)), rng.uniform(-10, 10, n)
    together = follow_paths(paths, position, course, PARAMETERS.records(n))
    for i in rng.choice(n, 30, replace=False):
        rows = slice(i, i + 1)
        alone = follow_paths(paths[rows], position[rows], course[rows], PARAMETERS.records(1))
        assert alone.tobytes() == together[rows].tobytes()


L1 = PathFollowerParameters(law="l1", l1_period=17.0)


def _l1_command(paths, position, course, ground_speed):
    position = np.atleast_2d(np.asarray(position, float))
    n = len(position)
    velocity = ground_speed * np.array([[math.cos(course), math.sin(course)]] * n)
    return follow_paths(paths, position, np.full(n, course), L1.records(n),
                        ground_velocity=velocity)  # fmt: skip


def test_l1_commands_by_hand():
    """Park, Deyst & How (2004): the point L1 = ζ T V / π ahead on the path, the angle η
    to it from the course, a = 4ζ² V_g² sin η / L1 and the bank atan(a/g)."""
    zeta, period, speed = L1.l1_damping, L1.l1_period, 20.0
    l1 = zeta * period * speed / math.pi
    paths = _line(1, [0, 0, -100], [1, 0, 0], speed)
    c = _l1_command(paths, [0, 5, -100], 0.0, 18.0)  # 5 m right of a north line
    eta = -math.asin(5 / l1)
    assert not c["course_loop"][0]
    assert c["roll_feedforward"][0] == pytest.approx(
        math.atan(4 * zeta**2 * 18.0**2 * math.sin(eta) / l1 / GRAVITY)
    )
    assert c["course"][0] == pytest.approx(0.0)  # no velocity lag (τ = 0): the course
    assert c["cross_track_error"][0] == pytest.approx(5.0)
    # Farther off than L1: straight at the line (η = −90°), full bank.
    c = _l1_command(paths, [0, 2 * l1, -100], 0.0, 18.0)
    assert c["roll_feedforward"][0] == pytest.approx(
        math.atan(-4 * zeta**2 * 18.0**2 / l1 / GRAVITY)
    )
    # On an orbit along its tangent: exactly the turn's bank at the ground speed.
    rho = 150.0
    orbit = _orbit(1, [0, 0, -100], rho, 1.0, speed)
    c = _l1_command(orbit, [0, -rho, -100], 0.0, 23.0)  # west of the centre, flying north
    assert c["roll_feedforward"][0] == pytest.approx(math.atan(23.0**2 / (rho * GRAVITY)), rel=1e-4)
    # A multirotor whose velocity lags by τ = 0.4 s leads it by atan(τ V / ρ).
    records = L1.records(1)
    records["velocity_time_constant"] = 0.4
    c = follow_paths(orbit, np.array([[0, -rho, -100.0]]), np.zeros(1), records,
                     ground_velocity=np.array([[speed, 0.0]]))  # fmt: skip
    assert c["course"][0] == pytest.approx(math.atan(0.4 * speed / rho), rel=1e-4)
    # The book's law keeps its course loop.
    assert _command(paths, [0, 5, -100])["course_loop"][0]


def _radial_error(track, centre, radius):
    return np.linalg.norm(track[..., :2] - centre[:2], axis=-1) - radius


@pytest.mark.parametrize("wind", [(0.0, 0.0), (0.0, 6.0)])
def test_l1_holds_an_orbit_in_wind_far_closer_than_the_book(wind):
    """A 25 m/s aircraft on a 150 m orbit, in still air and in a 6 m/s wind: the book's
    still-air bank feed-forward leaves the radius error its course loop must work off;
    the L1 law banks for the ground speed it sees."""
    centre, rho = np.array([0.0, 0.0, -100.0]), 150.0
    orbit = _orbit(1, centre, rho, 1.0, 25.0)
    errors = {}
    for law, parameters in (("book", PARAMETERS), ("l1", L1)):
        vehicle = FixedWing([[0, -rho, -100]], 0.0, airspeed=25.0, wind_ne=wind)
        track, _ = fly(vehicle, lambda _: orbit, 200.0, parameters=parameters)
        errors[law] = np.abs(_radial_error(track[-5000:, 0], centre, rho)).mean()
    assert errors["l1"] <= 0.5 * errors["book"] or errors["l1"] < 0.5
    assert errors["l1"] < 2.0


def test_l1_captures_a_line_without_overshoot():
    paths = _line(1, [0, 0, -100], [1, 0, 0], 25.0)
    vehicle = FixedWing([[0, 100, -100]], 0.0, airspeed=25.0)
    _, errors = fly(vehicle, lambda _: paths, 120.0, parameters=L1)
    assert errors[:, 0].min() > -5.0  # overshoot under 5 % of the 100 m offset
    assert np.abs(errors[-500:, 0]).max() < 0.1


def test_l1_multirotor_flies_the_orbit_radius():
    centre, rho = np.array([0.0, 0.0, -20.0]), 5.0
    orbit = _orbit(1, centre, rho, -1.0, 5.0)
    multirotor = PathFollowerParameters(law="l1", l1_period=2.0)
    errors = {}
    for law, parameters in (("book", PARAMETERS), ("l1", multirotor)):
        track, _ = fly(Multirotor([[0, -rho, -20]]), lambda _: orbit, 60.0, parameters=parameters)
        errors[law] = np.abs(_radial_error(track[-1500:, 0], centre, rho)).mean()
    assert errors["l1"] < 0.5 * errors["book"]
