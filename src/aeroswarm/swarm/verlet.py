"""Verlet lists: candidate neighbours within r + skin, kept over several swarm ticks.

Verlet's device (Phys. Rev. 159, 98, 1967; Allen & Tildesley, *Computer Simulation of
Liquids*, 2nd ed. 2017, §5.3): the pairs closer than r + s (s the skin) at one instant,
searched with the cell list, hold every pair closer than r as long as no two agents
have moved by more than s relative to each other. Distances do not change when the
whole flock translates, so the displacements are measured from the flock's mean
displacement: with D_i the displacement of agent i since the lists were built and c
the mean of the D_i, ‖q_i − q_j‖ < r implies ‖q⁰_i − q⁰_j‖ < r + ‖D_i − c‖ + ‖D_j − c‖,
so the lists stay complete while the two largest ‖D_i − c‖ add up to less than s. A
migrating flock keeps its lists for many ticks; the agents are also re-sorted cell by
cell only when the lists are rebuilt. Positions NED [m], open space.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, drone_loop, kernel
from aeroswarm.swarm.csr import row_offsets
from aeroswarm.swarm.neighbors import Neighbors, find_neighbors, sort_into_cells

SKIN_RATIO = 0.15
"""Skin s of the lists, relative to the neighbour radius r."""


class VerletLists:
    """Candidate neighbours of one group's agents, rebuilt only when they may miss a pair.

    :meth:`update` takes the agents' positions (N, 3) at each tick and returns them in
    the lists' order (cell by cell, as of the last rebuild) with the lists: row p holds
    every agent (in that order) that was within r + s of agent p at the rebuild.
    """

    def __init__(self, skin_ratio: float = SKIN_RATIO) -> None:
        self.skin_ratio = skin_ratio
        self.order: np.ndarray | None = None  # (N,) agent of each slot
        self.offsets: np.ndarray | None = None  # (N + 1,) rows of the lists
        self.indices: np.ndarray | None = None  # (M,) int32, slots
        self._built_at: np.ndarray | None = None  # (N, 3) sorted positions at the rebuild
        self._key: tuple | None = None  # (N, r, dims) the lists are for
        self.rebuilds = 0

    def update(self, positions: np.ndarray, radius: float, dims: int) -> np.ndarray:
        """The positions in the lists' order, after rebuilding the lists if needed."""
        key = (positions.shape[0], radius, dims)
        if self._key == key:
            current = np.take(positions, self.order, axis=0)
            if _drift(current, self._built_at) < self.skin_ratio * radius:
                return current
        reach = radius * (1.0 + self.skin_ratio)
        order, current, grid = sort_into_cells(positions, reach, dims)
        lists = find_neighbors(current, reach, dims=dims, grid=grid)
        self.order, self.offsets, self.indices = order, lists.offsets, lists.indices
        self._built_at, self._key = current, key
        self.rebuilds += 1
        return current

    def links(
        self, positions: np.ndarray, limit: float, rows: np.ndarray | None = None
    ) -> Neighbors:
        """The links shorter than ``limit`` [m] (≤ r) at ``positions`` (N, 3, the lists'
        order and dims as at the last :meth:`update`) of the slots ``rows`` (ascending;
        None: all), the other rows empty: lists in the slots' numbering."""
        n = positions.shape[0]
        rows = np.arange(n) if rows is None else np.ascontiguousarray(rows, dtype=np.int64)
        dims = self._key[2]
        counts = np.empty(rows.shape[0], dtype=np.int64)
        lists = (self.offsets, self.indices, positions, rows, limit, dims)
        _count_within(rows.shape[0], *lists, counts)
        every = np.zeros(n, dtype=np.int64)
        every[rows] = counts
        offsets = row_offsets(every)
        indices = np.empty(offsets[-1], dtype=np.int32)
        distances = np.empty(offsets[-1])
        _fill_within(rows.shape[0], *lists, offsets, indices, distances)
        return Neighbors(offsets, indices, distances)


@kernel
def _drift(current, built_at):
    """‖D_i − c‖ + ‖D_j − c‖ of the two agents that drifted most from the mean
    displacement c since the rebuild [m] (module docstring)."""
    n = current.shape[0]
    c0 = c1 = c2 = 0.0
    for i in range(n):
        c0 += current[i, 0] - built_at[i, 0]
        c1 += current[i, 1] - built_at[i, 1]
        c2 += current[i, 2] - built_at[i, 2]
    c0, c1, c2 = c0 / max(n, 1), c1 / max(n, 1), c2 / max(n, 1)
    first = second = 0.0
    for i in range(n):
        d0 = current[i, 0] - built_at[i, 0] - c0
        d1 = current[i, 1] - built_at[i, 1] - c1
        d2 = current[i, 2] - built_at[i, 2] - c2
        squared = d0 * d0 + d1 * d1 + d2 * d2
        if squared > first:
            first, second = squared, first
        elif squared > second:
            second = squared
    # Rounding of the sums and roots: a relative margin, far below any skin.
    return (math.sqrt(first) + math.sqrt(second)) * (1.0 + 1e-9) + 1e-9


@drone_loop(PARALLEL_FROM_LIGHT)
def _count_within(offsets, indices, positions, rows, limit, dims, counts):
    """counts[k]: the links of slot rows[k] shorter than ``limit``."""
    for k in prange(rows.shape[0]):
        p = rows[k]
        found = 0
        for m in range(offsets[p], offsets[p + 1]):
            s = indices[m]
            found += _distance2(positions, p, s, dims) < limit * limit
        counts[k] = found


@drone_loop(PARALLEL_FROM_LIGHT)
def _fill_within(
    offsets, indices, positions, rows, limit, dims, new_offsets, new_indices, distances
):
    """The links of slot rows[k] shorter than ``limit`` into row rows[k] of the new lists."""
    for k in prange(rows.shape[0]):
        p = rows[k]
        used = new_offsets[p]
        for m in range(offsets[p], offsets[p + 1]):
            s = indices[m]
            squared = _distance2(positions, p, s, dims)
            if squared < limit * limit:
                new_indices[used] = s
                distances[used] = math.sqrt(squared)
                used += 1


@kernel(inline="always")
def _distance2(positions, p, s, dims):
    """‖q_s − q_p‖² [m²], horizontal in 2D."""
    d0 = positions[s, 0] - positions[p, 0]
    d1 = positions[s, 1] - positions[p, 1]
    d2 = positions[s, 2] - positions[p, 2] if dims == 3 else 0.0
    return d0 * d0 + d1 * d1 + d2 * d2
