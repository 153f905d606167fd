"""Neighbourhoods: each agent's neighbours within a metric radius, optionally the k nearest.

:func:`find_neighbors` searches a cell list (:mod:`~aeroswarm.swarm.cell_list`: O(N)
work at bounded density), blocks of queries on parallel threads. The result is a
:class:`Neighbors` in CSR form (row offsets, column indices, distances), arrays only.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numba
import numpy as np

from aeroswarm.errors import ConfigError
from aeroswarm.swarm.cell_list import file_agents, search_block, search_grid
from aeroswarm.swarm.csr import relabel_loop, row_offsets, select_counts, select_fill


@dataclass(frozen=True)
class Neighbors:
    """Neighbour lists of N agents in CSR form.

    The neighbours of agent ``i`` are ``indices[offsets[i]:offsets[i + 1]]``, at the
    distances ``distances[offsets[i]:offsets[i + 1]]`` [m] (horizontal ones when the
    search was 2D). With a ``max_neighbors`` cap a row is sorted nearest first (ties by
    index); without one its order is unspecified. An agent is never its own neighbour.
    A capped graph need not be symmetric.
    """

    offsets: np.ndarray  # (N + 1,) int64
    indices: np.ndarray  # (M,) int32
    distances: np.ndarray  # (M,) float64, m

    @property
    def n(self) -> int:
        """Number of agents (rows)."""
        return self.offsets.shape[0] - 1

    @property
    def counts(self) -> np.ndarray:
        """Number of neighbours of each agent, (N,)."""
        return np.diff(self.offsets)

    def of(self, agent: int) -> np.ndarray:
        """The neighbours of one agent (a view)."""
        return self.indices[self.offsets[agent] : self.offsets[agent + 1]]

    def sources(self) -> np.ndarray:
        """The agent each link starts from, (M,): link m joins sources()[m] to indices[m]."""
        return np.repeat(np.arange(self.n), self.counts)

    def relabel(self, labels: np.ndarray, indices_too: bool = True) -> Neighbors:
        """The same graph with agent ``labels[p]`` for row p and, if ``indices_too``, for
        index p (e.g. back from a spatial order to the agents' own numbering)."""
        labels = np.ascontiguousarray(labels, dtype=np.int64)
        counts = np.empty(self.n, dtype=np.int64)
        counts[labels] = self.counts
        offsets = row_offsets(counts)
        indices = np.empty_like(self.indices)
        distances = np.empty_like(self.distances)
        relabel_loop(
            self.n,
            self.offsets,
            self.indices,
            self.distances,
            labels,
            indices_too,
            offsets,
            indices,
            distances,
        )
        return Neighbors(offsets, indices, distances)

    def select(self, keep: np.ndarray, max_neighbors: int | None = None) -> Neighbors:
        """The links where ``keep`` (M,) is true, then at most the ``max_neighbors`` nearest."""
        keep = np.ascontiguousarray(keep, dtype=np.bool_)
        if keep.shape != self.indices.shape:
            raise ValueError(f"keep must have one entry per link ({self.indices.shape[0]})")
        cap = _validate_cap(max_neighbors)
        counts = select_counts(self.offsets, keep, cap)
        offsets = row_offsets(counts)
        indices = np.empty(offsets[-1], dtype=np.int32)
        distances = np.empty(offsets[-1])
        select_fill(
            self.offsets, self.indices, self.distances, keep, cap, offsets, indices, distances
        )
        return Neighbors(offsets, indices, distances)


@dataclass(frozen=True)
class CellGrid:
    """The search grid of positions sorted into its cells (:func:`sort_into_cells`):
    origin, cell sides [m] and cells per axis (3,) each, and the slot where each cell's
    agents start ((cells + 1,))."""

    origin: np.ndarray
    cell_size: np.ndarray
    shape: np.ndarray
    start: np.ndarray


def find_neighbors(
    positions: np.ndarray,
    radius: float,
    *,
    max_neighbors: int | None = None,
    dims: int = 3,
    box_size: float | None = None,
    sources: np.ndarray | None = None,
    grid: CellGrid | None = None,
) -> Neighbors:
    """Neighbours of every agent: the others closer than ``radius``, the nearest first if capped.

    positions: (N, 3) NED [m]. radius: r [m], strict (distance < r). max_neighbors:
    keep only the k nearest (None: all). dims: 3, or 2 for horizontal distances (the
    down axis ignored). box_size: side L [m] of a periodic box [0, L)^dims (minimum-image
    distances; Vicsek's classic set-up), None for open space. sources: (N, 3) positions
    at which the agents are *seen* (e.g. delayed broadcasts), None for ``positions``;
    agent i's neighbours are then the j ≠ i with ‖sources[j] − positions[i]‖ < r.
    grid: the positions are already sorted into this grid (:func:`sort_into_cells`,
    same radius, dims and box; no ``sources``), so they are not filed again.
    """
    positions = _as_positions(positions, "positions")
    sources = positions if sources is None else _as_positions(sources, "sources")
    if sources.shape != positions.shape:
        raise ValueError("sources must have the shape of positions")
    if not (math.isfinite(radius) and radius > 0):
        raise ConfigError(f"neighbour radius: must be a finite number > 0 (got {radius!r})")
    if dims not in (2, 3):
        raise ConfigError(f"dims: must be 2 or 3 (got {dims!r})")
    cap = _validate_cap(max_neighbors)
    box = 0.0 if box_size is None else float(box_size)
    if box_size is not None and not (math.isfinite(box) and box > 0):
        raise ConfigError(f"box_size: must be a finite number > 0 (got {box_size!r})")
    n = positions.shape[0]
    if n >= 2**31:
        raise ValueError("at most 2**31 - 1 agents")

    if grid is not None:
        if sources is not positions:
            raise ValueError("a grid is for positions searched among themselves (no sources)")
        origin, cell_size, shape = grid.origin, grid.cell_size, grid.shape
        filed = (positions, np.arange(n), grid.start)
    else:
        origin, cell_size, shape = search_grid(sources, radius, dims, box)
        filed = file_agents(sources, origin, cell_size, shape, box > 0)
    # Queries run cell by cell, so consecutive ones read the same cells from cache.
    queries = (
        filed if sources is positions else file_agents(positions, origin, cell_size, shape, box > 0)
    )
    arguments = (*queries[:2], *filed, origin, cell_size, shape, box, dims, radius, cap)
    blocks = _blocks(n)
    if len(blocks) == 1:
        counts, indices, distances = search_block(0, n, *arguments)
        in_cell_order = Neighbors(row_offsets(counts), indices.copy(), distances.copy())
    else:
        in_cell_order = _join(list(_pool().map(lambda b: search_block(*b, *arguments), blocks)))
    query_index = queries[1]
    if n and np.all(query_index[1:] > query_index[:-1]):  # already in the agents' order
        return in_cell_order
    return in_cell_order.relabel(query_index, indices_too=False)


def _join(results: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> Neighbors:
    """The blocks' rows as one CSR, copied in parallel (NumPy copies release the GIL)."""
    offsets = row_offsets(np.concatenate([counts for counts, _, _ in results]))
    first = np.cumsum([0] + [indices.shape[0] for _, indices, _ in results])
    indices = np.empty(first[-1], dtype=np.int32)
    distances = np.empty(first[-1])

    def copy(block: int) -> None:
        _, block_indices, block_distances = results[block]
        indices[first[block] : first[block + 1]] = block_indices
        distances[first[block] : first[block + 1]] = block_distances

    list(_pool().map(copy, range(len(results))))
    return Neighbors(offsets, indices, distances)


def _blocks(n: int) -> list[tuple[int, int]]:
    """Consecutive blocks of queries for the threads: a few per thread, ≥ 4096 queries each."""
    count = max(1, min(4 * numba.get_num_threads(), n // 4096))
    bounds = [n * b // count for b in range(count + 1)]
    return list(itertools.pairwise(bounds))


def _pool() -> ThreadPoolExecutor:
    """Threads for the search blocks (its kernel releases the GIL), one pool per process:
    a pool inherited through fork has no threads left."""
    return _process_pool(os.getpid())


@functools.cache
def _process_pool(pid: int) -> ThreadPoolExecutor:
    return ThreadPoolExecutor(numba.get_num_threads(), thread_name_prefix="aeroswarm-search")


def sort_spatially(
    positions: np.ndarray, radius: float, dims: int = 3, box_size: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The agents sorted cell by cell as :func:`find_neighbors` visits them: the order
    (N,) and ``positions[order]``.

    Arrays permuted into this order have neighbours close in memory: a rule that treats
    all agents alike runs markedly faster on them (see ``SwarmController``).
    """
    order, sorted_positions, _ = sort_into_cells(positions, radius, dims, box_size)
    return order, sorted_positions


def sort_into_cells(
    positions: np.ndarray, radius: float, dims: int = 3, box_size: float | None = None
) -> tuple[np.ndarray, np.ndarray, CellGrid]:
    """:func:`sort_spatially`, and the grid the sorted positions are filed in: hand it to
    :func:`find_neighbors` (``grid=``) to search them without sorting them again."""
    positions = _as_positions(positions, "positions")
    box = 0.0 if box_size is None else float(box_size)
    origin, cell_size, shape = search_grid(positions, radius, dims, box)
    sorted_positions, order, start = file_agents(positions, origin, cell_size, shape, box > 0)
    return order, sorted_positions, CellGrid(origin, cell_size, shape, start)


def _as_positions(array: np.ndarray, name: str) -> np.ndarray:
    array = np.ascontiguousarray(array, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must be an (N, 3) array (got shape {array.shape})")
    if not np.isfinite(array.sum()):
        raise ValueError(f"{name} contains NaN or infinite values")
    return array


def _validate_cap(max_neighbors: int | None) -> int:
    """0 means no cap."""
    if max_neighbors is None:
        return 0
    if int(max_neighbors) != max_neighbors or max_neighbors < 1:
        raise ConfigError(f"max_neighbors: must be an integer ≥ 1 or None (got {max_neighbors!r})")
    return int(max_neighbors)
