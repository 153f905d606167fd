"""One swarm tick for a group: neighbours (through the radio), the rule, 2D, limits.

:class:`SwarmController` is what a simulation stage calls at the swarm rate::

    controller = SwarmController(OlfatiSaber(), dt=0.05, obstacles=obstacles, rng=rng)
    command = controller.step(group.position_ned, group.velocity_ned)
    group.command.velocity_ned[:] = command.velocity_ned          # velocity autopilot
    # or group.command.acceleration_ned[:] = command.acceleration_ned

Whatever the rule returns, both forms come out consistent: v_cmd = v + a Δt, Δt the
swarm period. Acceleration limit first, ‖a‖ ≤ a_max, then speed limit ‖v_cmd‖ ≤ v_max
(a is then recomputed from v_cmd), for every rule, built-in or not.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import prange

from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, drone_loop
from aeroswarm.errors import ConfigError
from aeroswarm.swarm.communication import Communication, CommunicationChannel
from aeroswarm.swarm.neighbors import Neighbors, find_neighbors, sort_into_cells
from aeroswarm.swarm.objective import Objective
from aeroswarm.swarm.obstacles import Obstacles
from aeroswarm.swarm.rule import SwarmContext, SwarmRule
from aeroswarm.swarm.verlet import VerletLists

SORT_MIN_AGENTS = 2048
"""Groups at least this large are sorted spatially for order-independent rules."""


class SwarmCommand(NamedTuple):
    """The command of every agent in both forms, (N, 3) NED: v_cmd = v + a Δt."""

    acceleration_ned: np.ndarray  # m/s²
    velocity_ned: np.ndarray  # m/s


class SwarmController:
    """Runs a :class:`~aeroswarm.swarm.rule.SwarmRule` for one group, tick after tick.

    rule: any object following the protocol. dt: swarm period Δt [s]. dims: 3, or 2 to
    keep agents in the horizontal plane (horizontal neighbour distances, no vertical
    command). speed_max, acceleration_max: limits of every command [m/s, m/s²].
    obstacles, objective: the world and the group objective (``objective`` can be
    changed between ticks: live steering). communication: range, packet loss and delay
    of the neighbours' states (None: perfect). box_size: periodic box side [m] for the
    neighbour search (None: open space). rng: the random stream of the swarm (noise,
    packet loss).

    State kept between ticks: the communication delay line, the Verlet lists of a
    pairwise rule, and the neighbour lists of the last tick (``neighbors``, for metrics
    and plots).

    A rule that declares ``order_independent = True`` (it treats all agents alike, as
    the built-in ones do) is given the agents sorted cell by cell
    (:func:`~aeroswarm.swarm.neighbors.sort_spatially`), so that neighbours are close in
    memory, and its output is put back in the agents' order: about twice as fast for
    large groups, and the same commands up to rounding. A ``pairwise`` rule (a sum of
    pair terms, as Olfati-Saber's; with a perfect radio in open space) runs straight on
    Verlet lists (:mod:`~aeroswarm.swarm.verlet`) kept between ticks, the agents
    re-sorted only when the lists are rebuilt: the same neighbours, the sums in another
    order (the same commands to rounding), no neighbour lists built unless asked for.
    """

    def __init__(
        self,
        rule: SwarmRule,
        *,
        dt: float,
        dims: int = 3,
        speed_max: float = math.inf,
        acceleration_max: float = math.inf,
        obstacles: Obstacles | None = None,
        objective: Objective | None = None,
        communication: Communication | None = None,
        box_size: float | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        if rule.output not in ("acceleration", "velocity"):
            raise ConfigError(
                f"rule output: must be 'acceleration' or 'velocity' (got {rule.output!r})"
            )
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError(f"swarm dt: must be a finite number > 0 (got {dt!r})")
        if dims not in (2, 3):
            raise ConfigError(f"dims: must be 2 or 3 (got {dims!r})")
        for name, value in (("speed_max", speed_max), ("acceleration_max", acceleration_max)):
            if not value > 0:
                raise ConfigError(f"{name}: must be > 0 (got {value!r})")
        self.rule = rule
        self.dt = float(dt)
        self.dims = dims
        self.speed_max = float(speed_max)
        self.acceleration_max = float(acceleration_max)
        self.obstacles = obstacles if obstacles is not None else Obstacles()
        self.objective = objective if objective is not None else Objective()
        self.communication = communication if communication is not None else Communication()
        self.box_size = box_size
        self.rng = rng
        self.channel = CommunicationChannel(self.communication, rng)
        self._neighbors: Neighbors | None = None
        self._order: np.ndarray | None = None
        self._lists = VerletLists()  # a pairwise rule's candidates, kept between ticks
        self._pairwise: tuple | None = None  # its last tick: (positions, r, nearest²)

    def searched_neighbors(self) -> tuple[Neighbors | None, np.ndarray | None]:
        """The last tick's lists as searched, and the agent of each of their rows and
        indices (None: the agents' own numbering): no renumbering, for a caller that
        needs only a few links. After a tick of a pairwise rule they are taken from its
        Verlet lists now (the same neighbours)."""
        if self._neighbors is None and self._pairwise is not None:
            positions, radius, _ = self._pairwise
            self._neighbors = self._lists.links(positions, radius)
        return self._neighbors, self._order

    def close_links(self, distance: float) -> tuple[Neighbors | None, np.ndarray | None]:
        """:meth:`searched_neighbors`, or lists holding at least every link of the last
        tick shorter than ``distance`` [m] (≤ the search radius; e.g. collisions): after
        a tick of a pairwise rule, only the agents with a neighbour that close."""
        if self._neighbors is not None or self._pairwise is None:
            return self._neighbors, self._order
        positions, radius, nearest = self._pairwise
        if distance > radius:
            raise ValueError(f"distance {distance} m beyond the search radius {radius} m")
        rows = np.flatnonzero(nearest < distance * distance)
        return self._lists.links(positions, distance, rows), self._order

    @property
    def neighbors(self) -> Neighbors | None:
        """The neighbour lists used at the last tick, in the agents' numbering."""
        self.searched_neighbors()
        if self._order is not None:
            self._neighbors = self._neighbors.relabel(self._order)
            self._order = None
        return self._neighbors

    def step(self, positions: np.ndarray, velocities: np.ndarray) -> SwarmCommand:
        """Commands for agents at ``positions`` moving at ``velocities`` ((N, 3) NED)."""
        positions = np.ascontiguousarray(positions, dtype=np.float64)
        velocities = np.ascontiguousarray(velocities, dtype=np.float64)
        seen_positions, seen_velocities = self.channel.broadcast(positions, velocities)
        delayed = seen_positions is not positions
        radius = min(self.rule.neighbor_radius, self.communication.radio_range)
        sorting = getattr(self.rule, "order_independent", False)
        sorting = sorting and len(positions) >= SORT_MIN_AGENTS
        perfect = not (delayed or self.channel.lossy or self.box_size is not None)
        if sorting and perfect and getattr(self.rule, "pairwise", False):
            return self._pairwise_step(positions, velocities, radius)
        order = grid = None
        if sorting:
            order, positions, grid = sort_into_cells(positions, radius, self.dims, self.box_size)
            velocities = _take(velocities, order)
            seen_positions = _take(seen_positions, order) if delayed else positions
            seen_velocities = _take(seen_velocities, order) if delayed else velocities
        neighbors = self.channel.receive(
            find_neighbors(
                positions,
                radius,
                max_neighbors=None if self.channel.lossy else self.rule.max_neighbors,
                dims=self.dims,
                box_size=self.box_size,
                sources=seen_positions if delayed else None,
                grid=None if delayed else grid,
            ),
            self.rule.max_neighbors,
        )
        self._neighbors, self._order, self._pairwise = neighbors, order, None
        context = self._context(seen_positions, seen_velocities)
        raw = self.rule.command(positions, velocities, neighbors, context)
        return self._limit(raw, velocities, order)

    def _pairwise_step(
        self, positions: np.ndarray, velocities: np.ndarray, radius: float
    ) -> SwarmCommand:
        """A pairwise rule (``pairwise``: a perfect radio, open space) run straight on
        the Verlet lists, the agents in the lists' order."""
        lists = self._lists
        positions = lists.update(positions, radius, self.dims)
        velocities = _take(velocities, lists.order)
        raw, nearest = self.rule.fused_command(
            positions,
            velocities,
            (lists.offsets, lists.indices),
            radius,
            self._context(positions, velocities),
        )
        self._neighbors, self._order = None, lists.order
        self._pairwise = (positions, radius, nearest)
        return self._limit(raw, velocities, lists.order)

    def _context(self, seen_positions: np.ndarray, seen_velocities: np.ndarray) -> SwarmContext:
        return SwarmContext(
            dt=self.dt,
            dims=self.dims,
            obstacles=self.obstacles,
            objective=self.objective,
            rng=self.rng,
            neighbor_positions=seen_positions,
            neighbor_velocities=seen_velocities,
        )

    def _limit(
        self, raw: np.ndarray, velocities: np.ndarray, order: np.ndarray | None
    ) -> SwarmCommand:
        raw = np.ascontiguousarray(raw, dtype=np.float64)
        if raw.shape != velocities.shape:
            raise ValueError(f"the rule returned shape {raw.shape}, expected {velocities.shape}")
        return limit_command(
            raw,
            velocities,
            self.rule.output == "velocity",
            self.dt,
            self.dims,
            self.speed_max,
            self.acceleration_max,
            rows=order,
        )


def _take(array: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``array[rows]``, several times faster for (N, 3) arrays."""
    return np.take(array, rows, axis=0)


def limit_command(
    command: np.ndarray,
    velocities: np.ndarray,
    is_velocity: bool,
    dt: float,
    dims: int = 3,
    speed_max: float = math.inf,
    acceleration_max: float = math.inf,
    rows: np.ndarray | None = None,
) -> SwarmCommand:
    """Both forms of a rule's output, limited.

    command: (N, 3) the rule's acceleration [m/s²] (``is_velocity`` false) or desired
    velocity [m/s]; a velocity is first turned into a = (v_des − v)/Δt. Then
    ‖a‖ ≤ a_max, v_cmd = v + a Δt, ‖v_cmd‖ ≤ v_max, and a = (v_cmd − v)/Δt. With dims = 2
    the vertical velocity command is 0 (so a_d = −v_d/Δt). rows: write row p of the
    result to row ``rows[p]`` (back from a spatial order), None to keep the order.
    """
    acceleration = np.empty_like(command)
    velocity = np.empty_like(command)
    rows = np.arange(command.shape[0]) if rows is None else rows
    _limit_loop(
        command.shape[0],
        command,
        velocities,
        is_velocity,
        dt,
        dims,
        speed_max,
        acceleration_max,
        rows,
        acceleration,
        velocity,
    )
    return SwarmCommand(acceleration, velocity)


@drone_loop(PARALLEL_FROM_LIGHT)
def _limit_loop(
    command, velocities, is_velocity, dt, dims, speed_max, acceleration_max, rows, a, v_cmd
):
    for i in prange(command.shape[0]):
        v0, v1, v2 = velocities[i, 0], velocities[i, 1], velocities[i, 2]
        if is_velocity:
            a0, a1, a2 = (
                (command[i, 0] - v0) / dt,
                (command[i, 1] - v1) / dt,
                (command[i, 2] - v2) / dt,
            )
        else:
            a0, a1, a2 = command[i, 0], command[i, 1], command[i, 2]
        if dims == 2:
            a2 = -v2 / dt
        norm = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        if norm > acceleration_max:
            scale = acceleration_max / norm
            a0, a1, a2 = a0 * scale, a1 * scale, a2 * scale
        c0, c1, c2 = v0 + a0 * dt, v1 + a1 * dt, v2 + a2 * dt
        speed = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        if speed > speed_max:
            scale = speed_max / speed
            c0, c1, c2 = c0 * scale, c1 * scale, c2 * scale
        r = rows[i]
        v_cmd[r, 0], v_cmd[r, 1], v_cmd[r, 2] = c0, c1, c2
        a[r, 0], a[r, 1], a[r, 2] = (c0 - v0) / dt, (c1 - v1) / dt, (c2 - v2) / dt


def lead_command(
    velocities: np.ndarray, acceleration: np.ndarray, leads: np.ndarray, speed_max: float
) -> np.ndarray:
    """A velocity command that puts an acceleration ahead, (N, 3) NED [m/s]:
    v_c = v + a T per agent, T = ``leads`` (N,) [s], then ‖v_c‖ ≤ v_max (one pass, no
    temporaries: the flocking stage's conversion for lagging drones)."""
    out = np.empty_like(velocities)
    _lead_loop(velocities.shape[0], velocities, acceleration, leads, speed_max, out)
    return out


@drone_loop(PARALLEL_FROM_LIGHT)
def _lead_loop(velocities, acceleration, leads, speed_max, out):
    for i in prange(velocities.shape[0]):
        lead = leads[i]
        c0 = velocities[i, 0] + acceleration[i, 0] * lead
        c1 = velocities[i, 1] + acceleration[i, 1] * lead
        c2 = velocities[i, 2] + acceleration[i, 2] * lead
        scale = min(1.0, speed_max / max(math.sqrt(c0 * c0 + c1 * c1 + c2 * c2), 1e-12))
        out[i, 0], out[i, 1], out[i, 2] = c0 * scale, c1 * scale, c2 * scale
