"""The algebraic connectivity of the fast solver against a dense eigen-solve."""

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from aeroswarm.swarm.graph import DENSE_EIGEN_MAX_AGENTS, component_labels, connectivity
from aeroswarm.swarm.neighbors import find_neighbors


def _dense_connectivity(neighbors):
    """λ₂/N from the full spectrum of the dense Laplacian of the undirected graph."""
    n = neighbors.n
    adjacency = np.zeros((n, n))
    adjacency[neighbors.sources(), neighbors.indices] = 1.0
    adjacency = np.maximum(adjacency, adjacency.T)
    laplacian = np.diag(adjacency.sum(axis=1)) - adjacency
    return scipy.linalg.eigvalsh(laplacian)[1] / n


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(2, 400),
    density=st.floats(0.5, 6.0),
    cap=st.one_of(st.none(), st.integers(1, 6)),
    seed=st.integers(0, 2**32 - 1),
)
def test_random_geometric_graphs_agree_with_a_dense_solve(n, density, cap, seed):
    """Random geometric graphs in a cube, sparse and dense, capped or not, connected or
    not (λ₂ = 0 exactly when disconnected), tiny and beyond the dense solver's size."""
    rng = np.random.default_rng(seed)
    side = (n / density) ** (1 / 3) * 2.0
    positions = rng.uniform(0.0, side, (n, 3))
    neighbors = find_neighbors(positions, 2.0, max_neighbors=cap)
    value = connectivity(neighbors, max_agents=n)
    if component_labels(neighbors)[0] > 1:
        assert value == 0.0
    else:
        assert value == pytest.approx(_dense_connectivity(neighbors), rel=1e-8, abs=1e-14)


@pytest.mark.parametrize("n", [2, 3, DENSE_EIGEN_MAX_AGENTS + 1, 700])
def test_complete_graphs(n):
    """λ₂ of the complete graph K_n is n: the connectivity is 1."""
    positions = np.random.default_rng(n).uniform(0.0, 1.0, (n, 3))
    assert connectivity(find_neighbors(positions, 2.0), max_agents=n) == pytest.approx(1.0)


def test_one_agent_and_a_lonely_pair():
    assert math.isnan(connectivity(find_neighbors(np.zeros((1, 3)), 1.0)))
    apart = np.array([[0.0, 0, 0], [5.0, 0, 0]])
    assert connectivity(find_neighbors(apart, 1.0)) == 0.0


def test_a_long_path_with_a_tiny_gap_to_its_next_eigenvalue():
    """λ₂ of the path P_n is 2(1 − cos(π/n)), here about 1e-6, far below the degrees."""
    n = 3000
    positions = np.zeros((n, 3))
    positions[:, 0] = np.arange(n)
    value = connectivity(find_neighbors(positions, 1.5), max_agents=n)
    assert value == pytest.approx(2.0 * (1.0 - math.cos(math.pi / n)) / n, rel=1e-8)
