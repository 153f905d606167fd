"""Neighbour search against brute force, in 2D and 3D, open space and periodic box."""

import numpy as np
import pytest

from aeroswarm.errors import ConfigError
from aeroswarm.swarm.collisions import find_collisions
from aeroswarm.swarm.neighbors import find_neighbors, sort_into_cells, sort_spatially

from .double_integrators import pair_distances


def _brute_force(positions, radius, cap, dims, box=None, sources=None):
    """Rows sorted by (distance, index), the k first kept."""
    sources = positions if sources is None else sources
    difference = sources[None, :, :dims] - positions[:, None, :dims]
    if box:
        difference -= box * np.round(difference / box)
    distances = np.sqrt((difference**2).sum(axis=-1))
    np.fill_diagonal(distances, np.inf)
    rows = []
    for i in range(len(positions)):
        j = np.flatnonzero(distances[i] < radius)
        j = j[np.lexsort((j, distances[i, j]))]
        rows.append((j[:cap], distances[i, j[:cap]]) if cap else (j, distances[i, j]))
    return rows


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("cap", [None, 1, 6])
@pytest.mark.parametrize("box", [None, 10.0])
def test_equals_brute_force(dims, cap, box):
    rng = np.random.default_rng(dims * 100 + (cap or 0) + int(box or 0))
    positions = rng.uniform(0.0, 10.0, (600, 3))
    neighbors = find_neighbors(positions, 1.3, max_neighbors=cap, dims=dims, box_size=box)
    expected = _brute_force(positions, 1.3, cap, dims, box)
    for i, (indices, distances) in enumerate(expected):
        row = slice(neighbors.offsets[i], neighbors.offsets[i + 1])
        found = neighbors.indices[row]
        if cap:  # same set, same order (nearest first)
            np.testing.assert_array_equal(found, indices)
            np.testing.assert_allclose(neighbors.distances[row], distances, rtol=1e-12)
        else:
            order = np.argsort(found)
            np.testing.assert_array_equal(found[order], np.sort(indices))
            np.testing.assert_allclose(
                neighbors.distances[row][order], distances[np.argsort(indices)], rtol=1e-12
            )


def test_large_group_parallel_search_and_a_far_straggler():
    """10,000 agents (parallel kernels) plus one 100 km away: the grid stays bounded."""
    rng = np.random.default_rng(7)
    positions = rng.uniform(0.0, 60.0, (10_000, 3))
    positions[-1] = (1e5, -3e4, 50.0)
    positions[-2] = positions[-1] + (0.5, 0.0, 0.0)  # the straggler has a companion
    neighbors = find_neighbors(positions, 3.0, max_neighbors=8)
    sample = rng.choice(9_998, 200, replace=False)
    distances = np.linalg.norm(positions[None] - positions[sample, None], axis=-1)
    distances[np.arange(200), sample] = np.inf
    for row, i in enumerate(sample):
        j = np.flatnonzero(distances[row] < 3.0)
        j = j[np.lexsort((j, distances[row, j]))][:8]
        np.testing.assert_array_equal(neighbors.of(i), j)
    assert list(neighbors.of(9_999)) == [9_998]
    assert list(neighbors.of(9_998)) == [9_999]


def test_sources_seen_elsewhere():
    """With delayed sources, agent i's neighbours are the j ≠ i whose *seen* position is near."""
    rng = np.random.default_rng(3)
    positions = rng.uniform(0.0, 8.0, (300, 3))
    sources = positions + rng.normal(0.0, 0.5, positions.shape)
    neighbors = find_neighbors(positions, 1.5, max_neighbors=5, sources=sources)
    for i, (indices, _) in enumerate(_brute_force(positions, 1.5, 5, 3, sources=sources)):
        np.testing.assert_array_equal(neighbors.of(i), indices)


def test_select_drops_links_and_keeps_the_nearest():
    rng = np.random.default_rng(4)
    positions = rng.uniform(0.0, 5.0, (200, 3))
    neighbors = find_neighbors(positions, 2.0)
    keep = rng.random(neighbors.indices.shape[0]) < 0.5
    selected = neighbors.select(keep, max_neighbors=3)
    sources = neighbors.sources()
    for i in range(200):
        mask = (sources == i) & keep
        j, d = neighbors.indices[mask], neighbors.distances[mask]
        np.testing.assert_array_equal(selected.of(i), j[np.lexsort((j, d))][:3])


def test_small_cases_by_hand():
    positions = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.5, 0, 0], [0.0, 0, -0.9]])
    neighbors = find_neighbors(positions, 1.2)
    assert sorted(neighbors.of(0)) == [1, 3]
    assert list(neighbors.of(2)) == []
    assert list(find_neighbors(positions, 1.2, max_neighbors=1).of(0)) == [3]  # 0.9 < 1.0
    horizontal = find_neighbors(positions, 0.5, dims=2)  # agent 3 is straight above agent 0
    assert list(horizontal.of(0)) == [3] and horizontal.distances[0] == 0.0
    assert find_neighbors(np.zeros((1, 3)), 1.0).counts.tolist() == [0]
    assert find_neighbors(np.zeros((0, 3)), 1.0).n == 0


def test_pair_distances_helper_agrees():
    positions = np.random.default_rng(0).uniform(0, 3, (50, 3))
    neighbors = find_neighbors(positions, 1.0)
    assert neighbors.indices.shape[0] == np.sum(pair_distances(positions) < 1.0)


@pytest.mark.parametrize(
    "arguments",
    [{"radius": 0.0}, {"radius": np.inf}, {"max_neighbors": 0}, {"dims": 4}, {"box_size": -1.0}],
)
def test_bad_parameters_are_config_errors(arguments):
    call = {"radius": 1.0} | arguments
    with pytest.raises(ConfigError):
        find_neighbors(np.zeros((3, 3)), **call)


def test_spatial_sort_and_relabel_round_trip():
    rng = np.random.default_rng(9)
    positions = rng.uniform(0.0, 30.0, (3_000, 3))
    order, sorted_positions = sort_spatially(positions, 2.0)
    np.testing.assert_array_equal(np.sort(order), np.arange(3_000))
    np.testing.assert_array_equal(sorted_positions, positions[order])
    back = find_neighbors(sorted_positions, 2.0, max_neighbors=4).relabel(order)
    direct = find_neighbors(positions, 2.0, max_neighbors=4)
    np.testing.assert_array_equal(back.offsets, direct.offsets)
    np.testing.assert_array_equal(back.indices, direct.indices)
    np.testing.assert_allclose(back.distances, direct.distances)


def test_a_search_in_the_sorting_grid_equals_a_fresh_search():
    """Positions sorted into cells and searched in that grid give the lists a search of
    the sorted positions finds by itself (the grid is the same, nothing is filed twice)."""
    positions = np.random.default_rng(3).uniform(0.0, 40.0, (5_000, 3))
    order, sorted_positions, grid = sort_into_cells(positions, 2.0)
    np.testing.assert_array_equal(sorted_positions, positions[order])
    reused = find_neighbors(sorted_positions, 2.0, grid=grid)
    fresh = find_neighbors(sorted_positions, 2.0)
    np.testing.assert_array_equal(reused.offsets, fresh.offsets)
    np.testing.assert_array_equal(reused.indices, fresh.indices)
    np.testing.assert_array_equal(reused.distances, fresh.distances)
    with pytest.raises(ValueError, match="grid"):
        find_neighbors(sorted_positions, 2.0, grid=grid, sources=sorted_positions + 0.1)


def test_collisions_from_lists_in_another_numbering():
    """Close pairs found from spatially sorted lists, given the agents of their rows,
    are the pairs of a search in the agents' own numbering."""
    positions = np.random.default_rng(4).uniform(0.0, 12.0, (3_000, 3))
    order, sorted_positions = sort_spatially(positions, 1.5)
    in_cells = find_neighbors(sorted_positions, 1.5)
    found = find_collisions(positions, 0.5, neighbors=in_cells, labels=order)
    direct = find_collisions(positions, 0.5)
    assert direct.drone_pairs.shape[0] > 10
    np.testing.assert_array_equal(found.drone_pairs, direct.drone_pairs)
