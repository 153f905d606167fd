"""Swarm metrics at one instant, as SwarmLab defines them (Soria et al. 2020).

:func:`swarm_metrics` returns every metric as a dict of floats (one row of
metrics.csv); the pieces are public too. The neighbourhood graph is the one given
(usually the rule's: radius r, maybe capped), taken as undirected.

* order: mean over agents of the mean cosine between its velocity and its neighbours'
  (1 = aligned; agents without a moving neighbour are left out);
* polarization: Vicsek's order parameter v_a = ‖Σ v_i/‖v_i‖‖/N;
* safety: 1 − (pairs closer than 2 r_c)/(N(N − 1)/2);
* union: (N − N_cc)/(N − 1), N_cc the number of connected components;
* connectivity: λ₂/N, λ₂ the algebraic connectivity (second-smallest eigenvalue of
  the graph Laplacian L = D − A, Fiedler 1973), 0 for a disconnected graph, on a
  breadth-first patch of the graph beyond ``connectivity_max_agents`` agents
  (:mod:`~aeroswarm.swarm.graph`);
* distance_min, distance_mean, distance_max: over the neighbour pairs (the global
  minimum whenever it is below the neighbourhood radius);
* speed_mean, speed_std, neighbors_mean;
* obstacle_safety: share of agents not touching an obstacle (nearer than r_c);
  obstacle_distance_min: least signed distance of an agent to an obstacle.
"""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.core.kernel import kernel
from aeroswarm.swarm.collisions import find_collisions
from aeroswarm.swarm.graph import component_labels, connectivity
from aeroswarm.swarm.neighbors import Neighbors
from aeroswarm.swarm.obstacles import Obstacles

__all__ = ["component_labels", "connectivity", "order", "polarization", "swarm_metrics"]


def swarm_metrics(
    positions: np.ndarray,
    velocities: np.ndarray,
    neighbors: Neighbors,
    *,
    collision_radius: float = 0.5,
    obstacles: Obstacles | None = None,
    dims: int = 3,
    connectivity_max_agents: int = 2000,
    rng: np.random.Generator | None = None,
    complete: bool = False,
    with_connectivity: bool = True,
) -> dict[str, float]:
    """All metrics of the module docstring for one instant, keyed by name.

    complete: ``neighbors`` hold every pair within a radius ≥ 2 r_c (no cap), so the
    collisions are counted from them instead of a new search. with_connectivity: false
    leaves the eigen-solve out (``connectivity`` is then NaN).
    """
    n = positions.shape[0]
    speeds = np.linalg.norm(velocities, axis=1)
    components = component_labels(neighbors)[0]
    close = neighbors if complete else None
    pairs = find_collisions(positions, collision_radius, dims=dims, neighbors=close).drone_pairs
    pairs = pairs.shape[0]
    distances = neighbors.distances
    has_links = distances.shape[0] > 0
    metrics = {
        "agents": float(n),
        "order": order(velocities, neighbors),
        "polarization": polarization(velocities),
        "safety": 1.0 - pairs / (n * (n - 1) / 2) if n > 1 else 1.0,
        "collisions": float(pairs),
        "union": (n - components) / (n - 1) if n > 1 else 1.0,
        "components": float(components),
        "connectivity": (
            connectivity(neighbors, connectivity_max_agents, rng, components)
            if with_connectivity
            else math.nan
        ),
        "distance_min": float(distances.min()) if has_links else math.nan,
        "distance_mean": float(distances.mean()) if has_links else math.nan,
        "distance_max": float(distances.max()) if has_links else math.nan,
        "speed_mean": float(speeds.mean()) if n else math.nan,
        "speed_std": float(speeds.std()) if n else math.nan,
        "neighbors_mean": float(neighbors.counts.mean()) if n else math.nan,
        "obstacle_safety": 1.0,
        "obstacle_distance_min": math.inf,
    }
    if obstacles is not None and len(obstacles) and n:
        distance = obstacles.nearest(positions)[0]
        metrics["obstacle_safety"] = float(np.mean(distance >= collision_radius))
        metrics["obstacle_distance_min"] = float(distance.min())
    return metrics


def polarization(velocities: np.ndarray) -> float:
    """Vicsek's order parameter ‖Σ v_i/‖v_i‖‖/N (agents at rest count as 0)."""
    speeds = np.linalg.norm(velocities, axis=1, keepdims=True)
    headings = np.divide(velocities, speeds, out=np.zeros_like(velocities), where=speeds > 0)
    return float(np.linalg.norm(headings.sum(axis=0)) / max(velocities.shape[0], 1))


def order(velocities: np.ndarray, neighbors: Neighbors) -> float:
    """SwarmLab's order: mean over agents of the mean cosine with the neighbours' velocities."""
    return _order(
        np.ascontiguousarray(velocities, dtype=np.float64), neighbors.offsets, neighbors.indices
    )


@kernel
def _order(velocities, offsets, indices):
    total = 0.0
    agents = 0
    for i in range(offsets.shape[0] - 1):
        vi = velocities[i]
        speed_i = math.sqrt(vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2])
        if speed_i == 0.0:
            continue
        cosines = 0.0
        pairs = 0
        for m in range(offsets[i], offsets[i + 1]):
            vj = velocities[indices[m]]
            speed_j = math.sqrt(vj[0] * vj[0] + vj[1] * vj[1] + vj[2] * vj[2])
            if speed_j > 0.0:
                cosines += (vi[0] * vj[0] + vi[1] * vj[1] + vi[2] * vj[2]) / (speed_i * speed_j)
                pairs += 1
        if pairs > 0:
            total += cosines / pairs
            agents += 1
    return total / agents if agents > 0 else math.nan
