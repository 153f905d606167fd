"""Path manager (Beard & McLain 2012 ch. 11) flown by the kinematic multirotor and
fixed-wing models: the seed's and the book's waypoint sets, fillet geometry, the end
behaviours, 1,000 drones with their own lists, and the input checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroswarm.errors import ConfigError
from aeroswarm.guidance import path_manager as pm
from aeroswarm.guidance.dubins import WORDS, dubins_paths, dubins_points
from aeroswarm.guidance.path_follower import COMMAND_DTYPE, PathFollowerParameters, follow_paths
from aeroswarm.guidance.path_manager import (
    ManagerState,
    PathManager,
    PathManagerConfig,
    pad_waypoints,
)
from aeroswarm.guidance.paths import PathKind
from tests.guidance.kinematics import FixedWing, Multirotor, fly

# The seed's Dubins list (listing 6): north, east, down, course [deg]; flown at 5 m/s.
SEED = np.array(
    [
        [0, 0, -100, 0],
        [30, 0, -100, 45],
        [40, 10, -100, 90],
        [40, 50, -100, 45],
        [50, 60, -100, 0],
        [80, 60, -100, 45],
    ],
    dtype=float,
)
# The book's waypoint set (ch. 11), at 100 m.
BOOK = np.array(
    [[0, 0, -100, 0], [1000, 0, -100, 45], [0, 1000, -100, 45], [1000, 1000, -100, -135]],
    dtype=float,
)
DT = 0.02


def _manager(waypoints, mode, speed, radius=50.0, **config):
    return PathManager(
        waypoints[None, :, :3],
        PathManagerConfig(mode=mode, radius=radius, **config),
        speed=speed,
        courses=np.radians(waypoints[None, :, 3]),
    )


def _fly(manager, vehicle, seconds):
    """Fly with the manager in the loop; returns the track (T, N, 3) and the target
    waypoint and state (T, N) after each tick."""
    targets, states = [], []

    def paths_of(position):
        paths = manager.update(position)
        targets.append(manager.waypoint_index.copy())
        states.append(manager.state.copy())
        return paths

    track, _ = fly(vehicle, paths_of, seconds, DT)
    return track, np.array(targets), np.array(states)


def _distance_to_polyline(points, vertices):
    """Distance from each point (P, 3) to the polyline through ``vertices`` (V, 3)."""
    a, b = vertices[:-1], vertices[1:]
    ab = b - a
    t = np.einsum("pvk,vk->pv", points[:, None] - a, ab) / np.maximum((ab * ab).sum(1), 1e-300)
    nearest = a + np.clip(t, 0.0, 1.0)[..., None] * ab
    return np.linalg.norm(points[:, None] - nearest, axis=2).min(axis=1)


def _switches(targets, drone=0):
    """Ticks where the drone's target waypoint changed, and the waypoint it left."""
    column = targets[:, drone]
    ticks = np.flatnonzero(np.diff(column)) + 1
    return ticks, column[ticks - 1]


@pytest.mark.parametrize(
    ("mode", "vehicle"),
    [
        ("dubins", Multirotor([[0, 0, -100]])),
        ("dubins", FixedWing([[0, 0, -100]], 0.0, airspeed=5.0, course_time_constant=0.2)),
        ("lines", Multirotor([[0, 0, -100]])),
    ],
    ids=["dubins-multirotor", "dubins-fixed-wing", "lines-multirotor"],
)
def test_the_seeds_waypoints_are_flown_in_order(mode, vehicle):
    manager = _manager(SEED, mode, speed=5.0, radius=5.0)
    track, targets, states = _fly(manager, vehicle, 45.0)
    ticks, left = _switches(targets)
    assert left.tolist() == [1, 2, 3, 4]  # one after the other, none skipped
    finished = np.argmax(states[:, 0] == ManagerState.HOLD)
    for tick, waypoint in zip([*ticks, finished], [1, 2, 3, 4, 5], strict=True):
        assert np.linalg.norm(track[tick, 0] - SEED[waypoint, :3]) < 1.0
    if mode == "dubins":  # on the planned Dubins paths throughout
        planned = dubins_points(
            dubins_paths(
                SEED[:-1, :3], np.radians(SEED[:-1, 3]), SEED[1:, :3], np.radians(SEED[1:, 3]), 5.0
            ),
            64,
        ).reshape(-1, 3)
        assert _distance_to_polyline(track[:finished, 0], planned).max() < 1.0


# Two U-turns closer than the turn radius (both RLR), then a straight leg north (LSR).
U_TURNS = np.array(
    [[0, 0, -100, 0], [5, 0, -100, 180], [0, 1, -100, 0], [30, 0, -100, 0]], dtype=float
)


@pytest.mark.parametrize(
    "vehicle",
    [
        Multirotor([[0, 0, -100]]),
        FixedWing([[0, 0, -100]], 0.0, airspeed=5.0, course_time_constant=0.2),
    ],
    ids=["multirotor", "fixed-wing"],
)
def test_circle_circle_circle_paths_are_flown_through_their_middle_circle(vehicle):
    manager = _manager(U_TURNS, "dubins", speed=5.0, radius=5.0)
    courses = np.radians(U_TURNS[:, 3])
    paths = dubins_paths(U_TURNS[:-1, :3], courses[:-1], U_TURNS[1:, :3], courses[1:], 5.0)
    assert [WORDS[word] for word in paths["word"]] == ["RLR", "RLR", "LSR"]
    track, targets, states = _fly(manager, vehicle, 40.0)
    ticks, left = _switches(targets)
    assert left.tolist() == [1, 2]
    assert {ManagerState.MIDDLE_ARC_LONG, ManagerState.MIDDLE_ARC} <= set(states[:, 0].tolist())
    finished = np.argmax(states[:, 0] == ManagerState.HOLD)
    for tick, waypoint in zip([*ticks, finished], [1, 2, 3], strict=True):
        assert np.linalg.norm(track[tick, 0] - U_TURNS[waypoint, :3]) < 0.5
    planned = dubins_points(paths, 64).reshape(-1, 3)
    assert _distance_to_polyline(track[:finished, 0], planned).max() < 1.0
    # The book's four words only: the same waypoints, a longer way round.
    csc = _manager(U_TURNS, "dubins", speed=5.0, radius=5.0, dubins_words="csc")
    assert csc.dubins["word"][0] < 4


@pytest.mark.parametrize("mode", ["lines", "fillets", "dubins"])
def test_the_books_waypoints_are_flown_in_order(mode):
    if mode == "lines":
        vehicle, speed = Multirotor([[0, 0, -100]]), 10.0
    else:
        vehicle, speed = FixedWing([[0, 0, -100]], 0.0, airspeed=25.0), 25.0
    manager = _manager(BOOK, mode, speed, radius=150.0, hold_radius=150.0 * (mode != "lines"))
    track, targets, states = _fly(manager, vehicle, 400.0)
    ticks, left = _switches(targets)
    assert left.tolist() == [1, 2]
    assert states[-1, 0] == ManagerState.HOLD and targets[-1, 0] == 3
    if mode == "dubins":  # Dubins paths run through every waypoint with its course
        for tick, waypoint in zip(ticks, [1, 2], strict=True):
            assert np.linalg.norm(track[tick, 0] - BOOK[waypoint, :3]) < 1.0
    end = track[-2000:, 0]  # the last 40 s: held over or around the last waypoint
    distance = np.linalg.norm(end[:, :2] - BOOK[-1, :2], axis=1)
    if mode == "lines":
        assert distance.max() < 0.1
    else:
        assert np.abs(distance - 150.0).max() < 2.0
    assert np.abs(track[:, 0, 2] + 100.0).max() < 1e-6


def test_fillets_never_cut_inside_the_fillet():
    """Each corner's fillet keeps R/sin(ϱ/2) − R from the waypoint (ϱ the angle between
    the legs); the track must not come closer by more than 2 m, and must fly the fillet
    (not a wider turn)."""
    radius = 150.0
    manager = _manager(BOOK, "fillets", 25.0, radius=radius)
    track, _, _ = _fly(manager, FixedWing([[0, 0, -100]], 0.0, airspeed=25.0), 230.0)
    legs = np.diff(BOOK[:, :2], axis=0)
    legs /= np.linalg.norm(legs, axis=1, keepdims=True)
    for corner in (1, 2):
        rho = math.acos(-legs[corner - 1] @ legs[corner])
        fillet = radius / math.sin(rho / 2) - radius
        closest = np.linalg.norm(track[:, 0, :2] - BOOK[corner, :2], axis=1).min()
        assert fillet - 2.0 <= closest <= fillet + 2.0, corner


def test_loop_starts_over_and_continue_keeps_the_last_heading():
    manager = _manager(BOOK, "dubins", 25.0, radius=150.0, end="loop")
    _, targets, states = _fly(manager, FixedWing([[0, 0, -100]], 0.0), 700.0)
    _, left = _switches(targets)
    assert left.tolist()[:5] == [1, 2, 3, 0, 1]  # 3 → 0: the loop closes
    assert not np.any(states >= ManagerState.HOLD)

    manager = _manager(BOOK, "lines", 10.0, end="continue")
    track, _, states = _fly(manager, Multirotor([[0, 0, -100]]), 500.0)
    after = states[:, 0] == ManagerState.CONTINUE
    assert after[-1] and after.sum() > 1000
    beyond = track[after][-500:, 0]  # on the last leg's line, 1000 m east, going north
    np.testing.assert_allclose(beyond[:, 1], 1000.0, atol=1e-3)
    assert np.all(np.diff(beyond[:, 0]) > 0.19)


def test_hover_hold_for_a_multirotor_and_heading_along_the_last_leg():
    manager = _manager(BOOK, "lines", 10.0)
    track, _, states = _fly(manager, Multirotor([[0, 0, -100]]), 500.0)
    assert states[-1, 0] == ManagerState.HOLD
    np.testing.assert_allclose(track[-1, 0], BOOK[-1, :3], atol=1e-3)
    assert manager.paths["kind"][0] == PathKind.HOVER
    np.testing.assert_allclose(manager.paths["line_direction"][0], [1, 0, 0], atol=1e-12)


def test_zero_length_legs_and_arcs_are_skipped():
    # A repeated waypoint is dropped: three waypoints remain.
    repeated = np.array([[0, 0, -20], [100, 0, -20], [100, 0, -20], [100, 100, -20]], float)
    manager = PathManager(repeated[None], PathManagerConfig(mode="fillets", radius=20), 5.0)
    assert manager.counts.tolist() == [3]
    np.testing.assert_array_equal(manager.waypoints_ned[0, :3], repeated[[0, 1, 3]])
    # Dubins along a straight line, courses pointing at the next: no arcs at all, the
    # drone starts on the line and switches at each waypoint straight onto the next line.
    straight = np.array([[0, 0, -50, 0], [100, 0, -50, 0], [250, 0, -50, 0]], float)
    manager = _manager(straight, "dubins", 10.0, radius=30.0)
    assert manager.state[0] == ManagerState.LINE
    track, _, states = _fly(manager, Multirotor([[0, 0, -50]]), 30.0)
    assert set(states[:, 0]) <= {ManagerState.LINE, ManagerState.HOLD}
    assert np.abs(track[:, 0, 1]).max() < 1e-9
    # A Dubins course change of a full turn at the same spot is one waypoint too.
    again = np.array([[0, 0, -50, 0], [0, 0, -50, 360], [100, 0, -50, 0], [200, 0, -50, 0]])
    assert _manager(again, "dubins", 10.0, radius=30.0).counts.tolist() == [3]


def test_a_thousand_drones_fly_their_own_lists_in_one_run():
    rng = np.random.default_rng(11)
    n, radius, speed = 1000, 80.0, 25.0
    counts = rng.integers(3, 7, n)
    lists = []
    for count in counts:  # legs of 300–600 m in random directions, at one altitude
        steps = rng.uniform(300, 600, count - 1)[:, None] * _unit_vectors(rng, count - 1)
        north_east = np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])
        lists.append(np.column_stack([north_east, np.full(count, rng.uniform(-150, -50))]))
    waypoints, counts = pad_waypoints(lists)
    courses = rng.uniform(-math.pi, math.pi, waypoints.shape[:2])
    manager = PathManager(
        waypoints,
        PathManagerConfig(mode="dubins", radius=radius, hold_radius=radius),
        speed,
        counts=counts,
        courses=courses,
    )
    vehicle = FixedWing(waypoints[:, 0], courses[:, 0], airspeed=speed)
    records, command = PathFollowerParameters().records(n), np.zeros(n, COMMAND_DTYPE)
    left = [[] for _ in range(n)]  # per drone: (waypoint left, distance to it then)
    for _ in range(round(420.0 / 0.05)):
        before = manager.waypoint_index.copy()
        paths = manager.update(vehicle.position_ned)
        for drone in np.flatnonzero(manager.waypoint_index != before):
            gap = np.linalg.norm(vehicle.position_ned[drone] - waypoints[drone, before[drone]])
            left[drone].append((before[drone], gap))
        follow_paths(paths, vehicle.position_ned, vehicle.course, records, out=command)
        vehicle.step(command, 0.05)
    assert np.all(manager.state == ManagerState.HOLD)
    assert np.all(manager.waypoint_index == counts - 1)
    for drone in range(n):
        visited, gaps = zip(*left[drone], strict=True)
        assert list(visited) == list(range(1, counts[drone] - 1)), drone
        assert max(gaps) < 3.0, drone


def _unit_vectors(rng, m):
    angle = rng.uniform(-math.pi, math.pi, m)
    return np.column_stack([np.cos(angle), np.sin(angle)])


@pytest.mark.slow  # compiling the parallel kernels takes most of its 30 s
def test_parallel_kernel_matches_serial():
    rng = np.random.default_rng(5)
    n = 5000
    waypoints = rng.uniform(-500, 500, (n, 6, 3))
    courses = rng.uniform(-4, 4, (n, 6))
    for mode in ("lines", "fillets", "dubins"):
        managers = [
            PathManager(waypoints, PathManagerConfig(mode=mode, radius=40), 10.0, courses=courses)
            for _ in range(2)
        ]
        for _ in range(20):
            position = rng.uniform(-500, 500, (n, 3))
            for manager, run in zip(
                managers, (pm._manage_all.serial, pm._manage_all.parallel), strict=True
            ):
                run(
                    position,
                    manager.waypoints_ned,
                    manager.courses,
                    manager.speeds,
                    manager.counts,
                    manager.waypoint_index,
                    manager.state,
                    manager.dubins,
                    manager.paths,
                    manager._mode,
                    manager._end,
                    40.0,
                    0.0,
                    True,
                )
        assert managers[0].paths.tobytes() == managers[1].paths.tobytes(), mode
        np.testing.assert_array_equal(managers[0].state, managers[1].state)
        assert len(set(managers[0].waypoint_index)) > 3  # the drones are at different stages


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(waypoints=BOOK[:2, :3], mode="fillets"), r"need at least 3 for fillets \(got 2\)$"),
        (dict(waypoints=BOOK[:2, :3], mode="dubins"), r"need at least 3 for dubins \(got 2\)$"),
        (dict(waypoints=BOOK[:1, :3], mode="lines"), r"need at least 2 for lines \(got 1\)$"),
        (dict(waypoints=[[0, 0, 0], [1, 0, 0], [1, 0, 0]], mode="fillets"), "at least 3"),
        (dict(waypoints=[[0, 0, 0], [math.nan, 0, 0], [1, 1, 0]]), "waypoints: waypoint 1"),
        (dict(waypoints=[[0, 0, 0], [9, 0, 0], [2, 0, 0]], mode="fillets"), "turns straight back"),
        (dict(waypoints=BOOK[:, :3], mode="dubins", courses=None), "courses"),
        (dict(waypoints=BOOK[:, :3], speed=-1.0), "speed"),
    ],
)
def test_bad_waypoints_raise_config_error(kwargs, message):
    waypoints = np.asarray(kwargs.pop("waypoints"), float)[None]
    courses = kwargs.pop("courses", np.zeros(waypoints.shape[:2]))
    speed = kwargs.pop("speed", 5.0)
    with pytest.raises(ConfigError, match=message):
        PathManager(waypoints, PathManagerConfig(**kwargs), speed, courses=courses)


def test_the_drone_is_named_when_one_of_many_lists_is_bad():
    waypoints, counts = pad_waypoints([BOOK[:, :3], BOOK[:2, :3], BOOK[:, :3]])
    with pytest.raises(ConfigError, match=r"\(got 2 for drone 1\)"):
        PathManager(waypoints, PathManagerConfig(mode="fillets"), 5.0, counts=counts)
