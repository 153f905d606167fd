"""Collisions of a swarm at one instant: drone–drone, drone–obstacle and drone–ground.

Drones are spheres of radius r_c: two collide when their centres are closer than
2 r_c (found with the neighbour search, O(N)), a drone and an obstacle when the
drone's centre is nearer than r_c to the obstacle (or inside it), a drone and the
ground when p_d ≥ 0.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from aeroswarm.core.kernel import kernel
from aeroswarm.errors import ConfigError
from aeroswarm.swarm.neighbors import Neighbors, find_neighbors
from aeroswarm.swarm.obstacles import Obstacles


class Collisions(NamedTuple):
    """Who collides with what at one instant."""

    drone_pairs: np.ndarray  # (P, 2) int64, i < j, centres closer than 2 r_c
    obstacle_hits: np.ndarray  # (Q, 2) int64, (drone, its nearest obstacle) nearer than r_c
    ground: np.ndarray  # (G,) int64, drones with p_d ≥ 0

    @property
    def drones(self) -> np.ndarray:
        """Every drone involved in at least one collision, sorted."""
        return np.unique(
            np.concatenate([self.drone_pairs.ravel(), self.obstacle_hits[:, 0], self.ground])
        )


def find_collisions(
    positions: np.ndarray,
    collision_radius: float = 0.5,
    obstacles: Obstacles | None = None,
    dims: int = 3,
    neighbors: Neighbors | None = None,
    labels: np.ndarray | None = None,
) -> Collisions:
    """Collisions of drones of radius ``collision_radius`` [m] at ``positions`` ((N, 3) NED).

    dims = 2 compares horizontal distances between drones (agents confined to a plane).
    neighbors: lists already searched at these positions with these dims holding every
    pair closer than 2 r_c (a radius ≥ 2 r_c, no cap; e.g. a rule's own): reused
    instead of a new search. labels: the agent of each row and index of ``neighbors``
    (lists searched in another order, e.g. a spatial one), None if they are the agents'.
    """
    if not collision_radius > 0:
        raise ConfigError(f"collision_radius: must be > 0 (got {collision_radius!r})")
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    close = neighbors or find_neighbors(positions, 2.0 * collision_radius, dims=dims)
    if labels is None or neighbors is None:
        labels = np.arange(close.n)
    pairs = _close_pairs(
        close.offsets, close.indices, close.distances, 2.0 * collision_radius, labels
    )
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    hits = np.zeros((0, 2), dtype=np.int64)
    if obstacles is not None and len(obstacles):
        distance, nearest = obstacles.nearest(positions)
        hit = np.flatnonzero(distance < collision_radius)
        hits = np.column_stack([hit, nearest[hit]])
    ground = np.flatnonzero(positions[:, 2] >= 0.0)
    return Collisions(pairs, hits, ground)


@kernel
def _close_pairs(offsets, indices, distances, limit, labels):
    """(P, 2) agent pairs (a, b), a < b, of the links shorter than ``limit`` [m], the
    rows and indices renumbered by ``labels``."""
    count = 0
    for i in range(offsets.shape[0] - 1):
        for m in range(offsets[i], offsets[i + 1]):
            count += distances[m] < limit and labels[i] < labels[indices[m]]
    pairs = np.empty((count, 2), dtype=np.int64)
    count = 0
    for i in range(offsets.shape[0] - 1):
        for m in range(offsets[i], offsets[i + 1]):
            a, b = labels[i], labels[indices[m]]
            if distances[m] < limit and a < b:
                pairs[count, 0], pairs[count, 1] = a, b
                count += 1
    return pairs
