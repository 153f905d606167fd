"""Verlet lists and the pairwise rule run on them: the same neighbours, commands and
collisions as a fresh search at every tick, and lists kept while the flock translates."""

import numpy as np

from aeroswarm.swarm.collisions import find_collisions
from aeroswarm.swarm.controller import SwarmController
from aeroswarm.swarm.neighbors import find_neighbors
from aeroswarm.swarm.objective import Objective
from aeroswarm.swarm.olfati_saber import OlfatiSaber
from aeroswarm.swarm.verlet import VerletLists


class SearchedEveryTick(OlfatiSaber):
    """Olfati-Saber on a fresh neighbour search at every tick (not ``pairwise``)."""

    @property
    def pairwise(self) -> bool:
        return False


def _flock(n, dims, rng):
    side = (n * 250.0) ** (1 / dims)
    positions = np.zeros((n, 3))
    positions[:, :dims] = rng.uniform(0.0, side, (n, dims))
    positions[:, 2] -= 30.0
    positions[: n // 50] = positions[n // 50 : 2 * (n // 50)] + 0.3  # some close pairs
    velocities = rng.normal(0.0, 0.5, (n, 3))
    if dims == 2:
        velocities[:, 2] = 0.0
    return positions, velocities


def _controller(rule, dims):
    objective = Objective(migration_velocity=(3.0, 1.0, 0.0))
    return SwarmController(
        rule, dt=0.05, dims=dims, speed_max=8.0, acceleration_max=8.0, objective=objective
    )


def test_pairwise_ticks_equal_a_fresh_search_tick_after_tick():
    rng = np.random.default_rng(3)
    for dims in (3, 2):
        positions, velocities = _flock(4_000, dims, rng)
        fast = _controller(OlfatiSaber(), dims)
        fresh = _controller(SearchedEveryTick(), dims)
        for _ in range(8):
            command = fast.step(positions, velocities)
            close, labels = fast.close_links(1.0)  # before the full lists are asked for
            expected = fresh.step(positions, velocities)
            for a, b in zip(command, expected, strict=True):
                np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11)
            found = find_collisions(positions, 0.5, dims=dims, neighbors=close, labels=labels)
            truth = find_collisions(positions, 0.5, dims=dims)
            assert truth.drone_pairs.shape[0] > 0
            np.testing.assert_array_equal(found.drone_pairs, truth.drone_pairs)
            lists, searched = fast.neighbors, find_neighbors(positions, 8.4, dims=dims)
            np.testing.assert_array_equal(lists.offsets, searched.offsets)
            for i in rng.choice(positions.shape[0], 40, replace=False):
                assert set(lists.of(i)) == set(searched.of(i))
            velocities = 0.8 * velocities + 0.2 * command.velocity_ned
            positions = positions + 0.05 * velocities
        assert fast._lists.rebuilds < 8  # kept for some ticks


def test_lists_survive_a_translation_and_rebuild_when_an_agent_drifts():
    rng = np.random.default_rng(4)
    positions = rng.uniform(0.0, 60.0, (3_000, 3))
    lists = VerletLists(skin_ratio=0.1)
    lists.update(positions, 5.0, 3)
    moved = positions + np.array([40.0, -25.0, 3.0])  # the whole flock, beyond the skin
    current = lists.update(moved, 5.0, 3)
    assert lists.rebuilds == 1
    links, searched = lists.links(current, 5.0), find_neighbors(current, 5.0)
    np.testing.assert_array_equal(links.counts, searched.counts)
    moved[7] += [0.0, 0.6, 0.0]  # one agent alone, more than the 0.5 m skin
    lists.update(moved, 5.0, 3)
    assert lists.rebuilds == 2
    lists.update(moved, 6.0, 3)  # another radius: new lists
    assert lists.rebuilds == 3
