"""The radio between agents: range, packet loss and delay.

An agent hears a neighbour only within ``radio_range``; each message (one per link and
tick) is lost with probability ``packet_loss``, drawn from the swarm's random stream; and
what it hears is the neighbour's state ``delay_steps`` swarm ticks old. A rule then
sees its own state now and its neighbours' states as heard (``SwarmContext.seen``).
With a cap on the number of neighbours, an agent keeps the nearest among the
messages that arrived.
"""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.config.base import Limit, StrictModel, quantity
from aeroswarm.errors import ConfigError
from aeroswarm.swarm.neighbors import Neighbors


class Communication(StrictModel):
    """Range, loss and delay of the messages between agents (defaults: a perfect radio)."""

    radio_range: Limit = quantity(math.inf, "m", "no link beyond this distance", gt=0)
    packet_loss: float = quantity(0.0, "", "probability that a message is lost", ge=0, lt=1)
    delay_steps: int = quantity(0, "ticks", "age of the states heard, in swarm ticks", ge=0)


class CommunicationChannel:
    """The state of a :class:`Communication` between ticks: a ring buffer of broadcasts."""

    def __init__(self, model: Communication, rng: np.random.Generator | None = None) -> None:
        if model.packet_loss > 0 and rng is None:
            raise ConfigError("communication.packet_loss: needs the swarm's random generator")
        self.model = model
        self.rng = rng
        self._positions: np.ndarray | None = None  # (delay + 1, N, 3)
        self._velocities: np.ndarray | None = None
        self._tick = 0

    @property
    def lossy(self) -> bool:
        return self.model.packet_loss > 0

    def broadcast(
        self, positions: np.ndarray, velocities: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Send the current states; returns the states heard now ((N, 3) each).

        Before ``delay_steps`` ticks have passed, the first states sent are heard.
        """
        delay = self.model.delay_steps
        if delay == 0:
            return positions, velocities
        if self._positions is None or self._positions.shape[1:] != positions.shape:
            self._positions = np.repeat(positions[None], delay + 1, axis=0)
            self._velocities = np.repeat(velocities[None], delay + 1, axis=0)
            self._tick = 0
        slot = self._tick % (delay + 1)
        self._positions[slot] = positions
        self._velocities[slot] = velocities
        self._tick += 1
        oldest = self._tick % (delay + 1)
        return self._positions[oldest], self._velocities[oldest]

    def receive(self, neighbors: Neighbors, max_neighbors: int | None) -> Neighbors:
        """The links whose message arrived, at most the ``max_neighbors`` nearest."""
        if not self.lossy:
            return neighbors
        arrived = self.rng.random(neighbors.indices.shape[0]) >= self.model.packet_loss
        return neighbors.select(arrived, max_neighbors)
