"""A pairwise rule run straight on candidate lists: no neighbour lists in between.

A rule whose action on an agent is a sum over its neighbours of one pair's term, plus
a term of the agent's own (Olfati-Saber's α-agents, then its γ- and β-agents), can be
run on lists of candidates that hold every neighbour and a few more (the Verlet lists
of :mod:`~aeroswarm.swarm.verlet`): each candidate closer than r adds its pair's term at
once. The neighbours are the search's, so the command is the same rule; the sums run
in the lists' order, so it agrees with the rule on a fresh search to rounding. Each
agent's nearest neighbour distance comes out too, so that a caller looking for close
pairs (collisions) looks only at the few agents that have one.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import prange

from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, DroneLoop, drone_loop, kernel_name, twin

BLOCK = 512
"""Agents per block of the parallel loop (each block has its work space)."""


def fused_rule_loop(pair_term: Callable, agent_term: Callable) -> DroneLoop:
    """The loop of a pairwise rule over agents with candidate lists, called as
    ``loop(n, positions, velocities, candidates, radius, obstacles, objective, dims,
    parameters, out, nearest)``.

    ``pair_term(z0, z1, z2, squared, w0, w1, w2, parameters)``: the pair's term (three
    floats, NED) for a neighbour at q_j − q_i = z [m] (‖z‖² = ``squared``, no down
    component in 2D) moving at p_j − p_i = w [m/s]. ``agent_term(u0, u1, u2, q0, q1,
    q2, v0, v1, v2, obstacles, objective, dims, parameters)``: the command from the sum
    u of the pair terms and the agent's own state. Both are ``@kernel(inline="always")``;
    ``pair_term`` is evaluated for every candidate (its value is dropped beyond r), so
    it had better have no branches.
    ``candidates`` is (offsets, indices) of lists in CSR form holding at least every
    agent closer than the strict neighbour ``radius`` r [m]. The loop writes the
    commands to ``out`` (N, 3; no down component in 2D) and each agent's squared
    distance to its nearest candidate [m²] (inf: none; that of its nearest
    neighbour when it has one) to ``nearest`` (N,).
    """
    suffix = kernel_name(pair_term, agent_term)
    return drone_loop(PARALLEL_FROM_LIGHT)(
        twin(_fused_loop, suffix, pair_term=pair_term, agent_term=agent_term)
    )


def _fused_loop(
    positions, velocities, candidates, radius, obstacles, objective, dims, parameters, out, nearest
):
    """See :func:`fused_rule_loop`, which binds ``pair_term`` and ``agent_term``."""
    offsets, indices = candidates
    n = positions.shape[0]
    width = 0  # the longest list
    for p in range(n):
        width = max(width, offsets[p + 1] - offsets[p])
    r2 = radius * radius
    for block in prange((n + BLOCK - 1) // BLOCK):
        # Each candidate's relative state, then its term, then the sums: the loop of
        # the terms has neither branches nor a running value, so the compiler
        # vectorises it (twice as fast as one loop over the links).
        work = np.empty((9, width))
        for p in range(block * BLOCK, min(n, (block + 1) * BLOCK)):
            q0, q1, q2 = positions[p, 0], positions[p, 1], positions[p, 2]
            v0, v1, v2 = velocities[p, 0], velocities[p, 1], velocities[p, 2]
            first, count = offsets[p], offsets[p + 1] - offsets[p]
            for k in range(count):
                s = indices[first + k]
                work[0, k] = positions[s, 0] - q0
                work[1, k] = positions[s, 1] - q1
                work[2, k] = positions[s, 2] - q2 if dims == 3 else 0.0
                work[3, k] = velocities[s, 0] - v0
                work[4, k] = velocities[s, 1] - v1
                work[5, k] = velocities[s, 2] - v2
            for k in range(count):
                z0, z1, z2 = work[0, k], work[1, k], work[2, k]
                squared = z0 * z0 + z1 * z1 + z2 * z2
                a0, a1, a2 = pair_term(  # noqa: F821 (bound by fused_rule_loop)
                    z0, z1, z2, squared, work[3, k], work[4, k], work[5, k], parameters
                )
                link = squared < r2
                work[6, k] = a0 if link else 0.0
                work[7, k] = a1 if link else 0.0
                work[8, k] = a2 if link else 0.0
            u0 = u1 = u2 = 0.0
            closest = math.inf  # the nearest candidate's ‖z‖²
            for k in range(count):
                z0, z1, z2 = work[0, k], work[1, k], work[2, k]
                closest = min(closest, z0 * z0 + z1 * z1 + z2 * z2)
                u0 += work[6, k]
                u1 += work[7, k]
                u2 += work[8, k]
            u0, u1, u2 = agent_term(  # noqa: F821 (bound by fused_rule_loop)
                u0, u1, u2, q0, q1, q2, v0, v1, v2, obstacles, objective, dims, parameters
            )
            out[p, 0] = u0
            out[p, 1] = u1
            out[p, 2] = u2 if dims == 3 else 0.0
            nearest[p] = closest
