"""The downwash stage: the jet below each quadcopter, felt by the drones beneath it.

With ``aero.downwash`` on, each call finds every drone's neighbours within
``aero.downwash_range`` (the swarm's cell-list search, :mod:`aeroswarm.swarm.neighbors`:
N · k work, not N²), sums the jets of those above it
(:func:`~aeroswarm.vehicles.quadcopter.aero.jet_velocity`, the thrust of each from its
rotor speeds) and writes the result as a downward velocity into the drone's physics
record (``physics["downwash_ned"]``), which its derivative adds to the wind it flies in.
The drones of all such groups see each other's jets. Each group records
``aero/downwash_d`` [m/s].
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from aeroswarm.swarm.neighbors import find_neighbors
from aeroswarm.vehicles.quadcopter.aero import downwash_loop
from aeroswarm.vehicles.quadcopter.group import QuadcopterGroup

if TYPE_CHECKING:
    from aeroswarm.core.simulation import Simulation
    from aeroswarm.vehicles.group import VehicleGroup


def downwash_groups(groups: list[VehicleGroup]) -> list[QuadcopterGroup]:
    """The groups of ``groups`` that fly with ``aero.downwash`` on."""
    return [g for g in groups if isinstance(g, QuadcopterGroup) and g.aero.downwash]


class DownwashStage:
    """The downwash among the drones of ``groups`` (quadcopters with it on), at ``rate_hz``."""

    name = "downwash"

    def __init__(self, groups: list[QuadcopterGroup], rate_hz: float, air_density: float) -> None:
        self.groups = groups
        self.rate_hz = rate_hz
        self.air_density = air_density
        self.range = max(group.aero.downwash_range for group in groups)
        self.downwash = np.zeros(sum(group.n for group in groups))  # m/s, down
        self.largest = 0.0
        start = 0
        for group in groups:
            group.add_record_field("aero/downwash_d", self.downwash[start : start + group.n])
            start += group.n

    def __call__(self, sim: Simulation) -> None:
        position = np.concatenate([group.state.position_ned for group in self.groups])
        thrust = np.concatenate([
            group.physics["thrust_coefficient"] * np.sum(group.state.rotor_speed**2, axis=1)
            for group in self.groups
        ])  # fmt: skip
        radius = np.concatenate([group.physics["rotor_radius"] for group in self.groups])
        neighbors = find_neighbors(position, self.range)
        downwash_loop(position, thrust, radius, self.air_density, neighbors.offsets,
                      neighbors.indices, self.downwash)  # fmt: skip
        self.largest = max(self.largest, float(self.downwash.max(initial=0.0)))
        start = 0
        for group in self.groups:
            group.physics["downwash_ned"][:, 2] = self.downwash[start : start + group.n]
            start += group.n

    def summary(self) -> dict[str, Any]:
        return {"largest_m_s": self.largest}
