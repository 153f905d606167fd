"""What a swarm rule is: arrays in, one commanded acceleration or velocity per agent out.

Every built-in rule (:mod:`~aeroswarm.swarm.olfati_saber`, ``vasarhelyi``, ``vicsek``,
``reynolds``) follows this protocol, and so can a rule of your own, written in NumPy::

    class Cohesion:
        output = "acceleration"          # or "velocity"
        neighbor_radius = 20.0           # m: the search radius the rule needs
        max_neighbors = None             # or k: only the k nearest

        def command(self, positions, velocities, neighbors, context):
            seen_positions, _ = context.seen(positions, velocities)
            centre = np.zeros_like(positions)
            np.add.at(centre, neighbors.sources(), seen_positions[neighbors.indices])
            counts = np.maximum(neighbors.counts, 1)[:, None]
            return 0.5 * (centre / counts - positions) * (neighbors.counts > 0)[:, None]

``positions`` and ``velocities`` are (N, 3) NED arrays [m, m/s], ``neighbors`` a
:class:`~aeroswarm.swarm.neighbors.Neighbors`, ``context`` a :class:`SwarmContext`. A
rule that treats every agent alike (no per-agent data of its own) may declare
``order_independent = True``: the controller then hands it the agents in a
cache-friendly order, which is faster for large groups. The
:class:`~aeroswarm.swarm.controller.SwarmController` runs any such rule the same way:
it finds the neighbours, calls ``command``, then applies the 2D mode and the speed and
acceleration limits and converts the output into both command forms.

The built-in rules are :class:`KernelRule` models: ``command`` runs one Numba loop over
the agents (:func:`~aeroswarm.swarm.rule_kernel.rule_loop`) around the rule's command
for one agent.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar, Literal, Protocol, runtime_checkable

import numpy as np

from aeroswarm.config.base import StrictModel
from aeroswarm.core.kernel import DroneLoop
from aeroswarm.swarm.neighbors import Neighbors
from aeroswarm.swarm.objective import Objective
from aeroswarm.swarm.obstacles import Obstacles

Output = Literal["acceleration", "velocity"]


@dataclass
class SwarmContext:
    """What a rule may use besides the states and the neighbours, for one tick.

    dt: the swarm period Δt [s]. dims: 3, or 2 for agents confined to the horizontal
    plane (relative vectors and outputs have no down component). neighbor_positions and
    neighbor_velocities: the (N, 3) states at which the agents see each other (a
    communication delay makes them old), None for the current ones. rng: the rule's
    random stream (noise-driven rules such as Vicsek's need one).
    """

    dt: float
    dims: int = 3
    obstacles: Obstacles = field(default_factory=Obstacles)
    objective: Objective = field(default_factory=Objective)
    rng: np.random.Generator | None = None
    neighbor_positions: np.ndarray | None = None
    neighbor_velocities: np.ndarray | None = None

    def seen(self, positions: np.ndarray, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The positions and velocities at which agents see their neighbours."""
        seen_positions = positions if self.neighbor_positions is None else self.neighbor_positions
        seen_velocities = (
            velocities if self.neighbor_velocities is None else self.neighbor_velocities
        )
        return seen_positions, seen_velocities


@runtime_checkable
class SwarmRule(Protocol):
    """A flocking rule: see the module docstring."""

    output: Output
    neighbor_radius: float
    max_neighbors: int | None

    def command(
        self, positions: np.ndarray, velocities: np.ndarray, neighbors: Neighbors,
        context: SwarmContext,
    ) -> np.ndarray: ...  # fmt: skip


class KernelRule(StrictModel):
    """A rule whose command is one Numba loop over the agents, as the built-in ones are.

    A subclass gives :meth:`kernel_loop`: its loop, made by
    :func:`~aeroswarm.swarm.rule_kernel.rule_loop` from its command for one agent, and
    the rule's parameters for it.
    """

    output: ClassVar[Output]
    order_independent: ClassVar[bool] = True

    @abstractmethod
    def kernel_loop(self, agents: int, context: SwarmContext) -> tuple[DroneLoop, tuple]:
        """The rule's loop over ``agents`` agents and its ``parameters`` for this tick."""

    @property
    def pairwise(self) -> bool:
        """Whether the rule is a sum of pair terms that runs straight on candidate lists
        (:meth:`fused_command`)."""
        return False

    def fused_kernel_loop(self, agents: int, context: SwarmContext) -> tuple[DroneLoop, tuple]:
        """A ``pairwise`` rule's loop on candidate lists
        (:func:`~aeroswarm.swarm.fused.fused_rule_loop`) and its parameters."""
        raise NotImplementedError(f"{type(self).__name__} is not pairwise")

    def fused_command(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        candidates: tuple[np.ndarray, np.ndarray],
        radius: float,
        context: SwarmContext,
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`command` of a ``pairwise`` rule, the neighbours within ``radius`` [m]
        found on the way among ``candidates`` ((offsets, indices) in CSR form, holding
        every neighbour; the current states seen), positions and velocities (N, 3) NED:
        the command and each agent's squared distance to its nearest candidate [m²]
        (its nearest neighbour's if it has one; inf: no candidate)."""
        loop, parameters = self.fused_kernel_loop(positions.shape[0], context)
        out = np.empty_like(positions)
        nearest = np.empty(positions.shape[0])
        loop(
            positions.shape[0],
            positions,
            velocities,
            candidates,
            radius,
            (context.obstacles.kinds, context.obstacles.geometry),
            context.objective.kernel_tuple(),
            context.dims,
            parameters,
            out,
            nearest,
        )
        return out, nearest

    def command(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        neighbors: Neighbors,
        context: SwarmContext,
    ) -> np.ndarray:
        """The command of every agent, (N, 3) NED: an acceleration [m/s²] or a desired
        velocity [m/s], as ``output`` says."""
        loop, parameters = self.kernel_loop(positions.shape[0], context)
        links = (neighbors.offsets, neighbors.indices, *context.seen(positions, velocities))
        obstacles = (context.obstacles.kinds, context.obstacles.geometry)
        objective = context.objective.kernel_tuple()
        out = np.empty_like(positions)
        loop(
            positions.shape[0],
            positions,
            velocities,
            links,
            obstacles,
            objective,
            context.dims,
            parameters,
            out,
        )
        return out


def spacing_alias(field_name: str, doc: str) -> property:
    """A rule's ``spacing``, the inter-agent distance [m] that the GUI's slider sets:
    reads and writes its field ``field_name``."""

    def get(rule: StrictModel) -> float:
        return getattr(rule, field_name)

    def set_(rule: StrictModel, value: float) -> None:
        setattr(rule, field_name, value)

    return property(get, set_, doc=doc)
