"""The swarm tick: limits and command forms, 2D, the radio, user rules, live steering."""

import math

import numpy as np
import pytest

from aeroswarm.errors import ConfigError
from aeroswarm.swarm.communication import Communication
from aeroswarm.swarm.controller import SwarmController, lead_command, limit_command
from aeroswarm.swarm.neighbors import find_neighbors
from aeroswarm.swarm.olfati_saber import OlfatiSaber
from aeroswarm.swarm.rule import SwarmRule
from aeroswarm.swarm.vasarhelyi import Vasarhelyi


def test_acceleration_then_speed_limits_by_hand():
    v = np.array([[1.0, 0, 0], [6.0, 0, 0], [0.0, 0, 0]])
    a = np.array([[0.0, 30.0, 40.0], [10.0, 0, 0], [0.0, 0, 1.0]])
    out = limit_command(a, v, False, 0.1, speed_max=6.5, acceleration_max=10.0)
    np.testing.assert_allclose(out.acceleration_ned[0], [0.0, 6.0, 8.0])  # ‖a‖ cut to 10
    np.testing.assert_allclose(out.velocity_ned[0], [1.0, 0.6, 0.8])
    np.testing.assert_allclose(out.velocity_ned[1], [6.5, 0, 0])  # 7 m/s cut to 6.5
    np.testing.assert_allclose(out.acceleration_ned[1], [5.0, 0, 0])  # recomputed from it
    np.testing.assert_allclose(out.velocity_ned, v + 0.1 * out.acceleration_ned, atol=1e-15)


def test_velocity_output_and_2d_mode():
    v = np.array([[1.0, 2.0, 0.5]])
    out = limit_command(np.array([[3.0, 2.0, 4.0]]), v, True, 0.5, dims=2)
    np.testing.assert_allclose(out.velocity_ned, [[3.0, 2.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(out.acceleration_ned, [[4.0, 0.0, -1.0]])


class Recorder:
    """A rule of one's own, in NumPy: no command, but it keeps what it was given."""

    output = "velocity"
    neighbor_radius = 5.0
    max_neighbors = None

    def command(self, positions, velocities, neighbors, context):
        self.seen = context.seen(positions, velocities)
        self.neighbors = neighbors
        return velocities.copy()


def test_user_rule_follows_the_protocol_and_sees_delayed_states():
    rule = Recorder()
    assert isinstance(rule, SwarmRule)
    controller = SwarmController(rule, dt=0.1, communication=Communication(delay_steps=2))
    offsets = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    history = [np.full((3, 3), float(t)) + offsets for t in range(5)]
    for t, positions in enumerate(history):
        command = controller.step(positions, np.zeros((3, 3)))
        np.testing.assert_array_equal(rule.seen[0], history[max(t - 2, 0)])
        np.testing.assert_array_equal(command.velocity_ned, 0.0)


def test_packet_loss_rate_nearest_survivors_and_reproducibility():
    rng = np.random.default_rng(0)
    positions = rng.uniform(0.0, 20.0, (400, 3))
    complete = find_neighbors(positions, 5.0)

    def links(seed, cap=None):
        rule = Recorder()
        rule.max_neighbors = cap
        controller = SwarmController(
            rule,
            dt=0.1,
            communication=Communication(packet_loss=0.3),
            rng=np.random.default_rng(seed),
        )
        controller.step(positions, np.zeros_like(positions))
        return rule.neighbors

    lossy = links(1)
    assert lossy.indices.shape[0] / complete.indices.shape[0] == pytest.approx(0.7, abs=0.02)
    np.testing.assert_array_equal(lossy.indices, links(1).indices)  # same seed, same losses
    capped = links(1, cap=3)
    for i in range(400):  # the 3 nearest of the messages that arrived
        arrived = lossy.distances[lossy.offsets[i] : lossy.offsets[i + 1]]
        np.testing.assert_allclose(
            capped.distances[capped.offsets[i] : capped.offsets[i + 1]], np.sort(arrived)[:3]
        )


def test_radio_range_limits_the_neighbourhood():
    positions = np.array([[0.0, 0, 0], [3.0, 0, 0], [6.0, 0, 0]])
    rule = Recorder()
    SwarmController(rule, dt=0.1, communication=Communication(radio_range=4.0)).step(
        positions, np.zeros((3, 3))
    )
    assert rule.neighbors.counts.tolist() == [1, 2, 1]


def test_live_steering_turns_the_flock_and_changes_the_spacing():
    rng = np.random.default_rng(1)
    positions = rng.uniform(0.0, 50.0, (10, 3))
    velocities = np.tile([6.0, 0.0, 0.0], (10, 1))
    controller = SwarmController(Vasarhelyi(), dt=0.05)
    controller.objective.set_migration(math.radians(90.0), 6.0)  # east
    east = controller.step(positions, velocities).velocity_ned.mean(axis=0)
    controller.objective.set_migration(math.radians(180.0), 6.0)  # south
    south = controller.step(positions, velocities).velocity_ned.mean(axis=0)
    assert east[1] > 5.0 and south[0] < -5.0
    controller.rule.spacing = 40.0
    assert controller.rule.repulsion_radius == 40.0


def test_wrong_output_shape_and_bad_settings():
    class Broken(Recorder):
        def command(self, positions, velocities, neighbors, context):
            return velocities[:1]

    with pytest.raises(ValueError, match="shape"):
        SwarmController(Broken(), dt=0.1).step(np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(ConfigError):
        SwarmController(OlfatiSaber(), dt=0.1, dims=1)
    with pytest.raises(ConfigError):
        SwarmController(OlfatiSaber(), dt=0.1, speed_max=0.0)
    with pytest.raises(ConfigError, match="packet_loss"):
        SwarmController(OlfatiSaber(), dt=0.1, communication=Communication(packet_loss=0.1))


class InOrder:
    """Olfati-Saber without the order-independence flag: the controller keeps the order."""

    output = "acceleration"
    max_neighbors = None

    def __init__(self):
        self.rule = OlfatiSaber()
        self.neighbor_radius = self.rule.neighbor_radius

    def command(self, positions, velocities, neighbors, context):
        return self.rule.command(positions, velocities, neighbors, context)


def test_spatial_sorting_changes_nothing_but_the_speed():
    """5,000 agents (sorted path) against the same rule run in the agents' order."""
    rng = np.random.default_rng(8)
    positions = rng.uniform(0.0, 120.0, (5_000, 3))
    velocities = rng.normal(0.0, 1.0, (5_000, 3))
    sorted_run = SwarmController(OlfatiSaber(), dt=0.05, speed_max=5.0, acceleration_max=8.0)
    plain_run = SwarmController(InOrder(), dt=0.05, speed_max=5.0, acceleration_max=8.0)
    fast, plain = sorted_run.step(positions, velocities), plain_run.step(positions, velocities)
    for a, b in zip(fast, plain, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    found, expected = sorted_run.neighbors, find_neighbors(positions, 8.4)
    np.testing.assert_array_equal(found.offsets, expected.offsets)
    for i in rng.choice(5_000, 50, replace=False):
        assert set(found.of(i)) == set(expected.of(i))


class Cohesion:
    """The example of aeroswarm.swarm.rule's docstring, verbatim."""

    output = "acceleration"  # or "velocity"
    neighbor_radius = 20.0  # m: the search radius the rule needs
    max_neighbors = None  # or k: only the k nearest

    def command(self, positions, velocities, neighbors, context):
        seen_positions, _ = context.seen(positions, velocities)
        centre = np.zeros_like(positions)
        np.add.at(centre, neighbors.sources(), seen_positions[neighbors.indices])
        counts = np.maximum(neighbors.counts, 1)[:, None]
        return 0.5 * (centre / counts - positions) * (neighbors.counts > 0)[:, None]


def test_the_documented_numpy_rule_pulls_agents_to_their_neighbours_centre():
    positions = np.array([[0.0, 0, 0], [10.0, 0, 0], [0.0, 10.0, 0], [100.0, 0, 0]])
    command = SwarmController(Cohesion(), dt=0.1).step(positions, np.zeros((4, 3)))
    np.testing.assert_allclose(command.acceleration_ned[0], [2.5, 2.5, 0.0])  # ½ (5, 5, 0)
    np.testing.assert_allclose(command.acceleration_ned[3], 0.0)  # alone
    np.testing.assert_allclose(command.velocity_ned, 0.1 * command.acceleration_ned)


@pytest.mark.parametrize("n", [5, 3000])  # the serial and the parallel loop
def test_lead_command_is_v_plus_a_times_the_lead_then_the_speed_limit(n):
    rng = np.random.default_rng(n)
    velocities, acceleration = rng.normal(0.0, 3.0, (2, n, 3))
    leads = rng.uniform(0.05, 0.5, n)
    expected = velocities + acceleration * leads[:, None]
    speed = np.linalg.norm(expected, axis=1, keepdims=True)
    expected *= np.minimum(1.0, 4.0 / np.maximum(speed, 1e-12))
    np.testing.assert_array_equal(lead_command(velocities, acceleration, leads, 4.0), expected)
    assert np.linalg.norm(expected, axis=1).max() <= 4.0 * (1 + 1e-12)
