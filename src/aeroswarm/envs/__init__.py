"""Reinforcement-learning environments on aeroswarm's batched kernels (``pip install
"aeroswarm[rl]"``): Gymnasium vector environments over one vehicle group, and a
PettingZoo swarm (:mod:`aeroswarm.envs.flocking`). Importing the package registers:

=================================  ==========================================================
``aeroswarm/Hover-v0``             hold a position from a random start
``aeroswarm/ReachPosition-v0``     reach a random goal
``aeroswarm/VelocityTracking-v0``  fly at a random velocity
``aeroswarm/FixedWingWaypoint-v0`` the fixed-wing aircraft to a waypoint (course, altitude,
                                   airspeed commands)
=================================  ==========================================================

``gymnasium.make(id, **kw)`` gives one env; ``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point", **kw)`` a native vector env whose step is one
kernel call for all N. The options, spaces and rewards are in docs/rl.md.
"""

from __future__ import annotations

import functools

import gymnasium as gym

from aeroswarm.envs.fixed_wing import FixedWingWaypointVectorEnv
from aeroswarm.envs.quadcopter import (
    HoverVectorEnv,
    QuadcopterVectorEnv,
    ReachPositionVectorEnv,
    VelocityTrackingVectorEnv,
)
from aeroswarm.envs.single import SingleEnv

VECTOR_ENVS = {
    "aeroswarm/Hover-v0": HoverVectorEnv,
    "aeroswarm/ReachPosition-v0": ReachPositionVectorEnv,
    "aeroswarm/VelocityTracking-v0": VelocityTrackingVectorEnv,
    "aeroswarm/FixedWingWaypoint-v0": FixedWingWaypointVectorEnv,
}
"""The registered ids and their vector environment classes."""

for _id, _vector in VECTOR_ENVS.items():
    if _id not in gym.registry:
        gym.register(
            _id,
            entry_point=functools.partial(SingleEnv, _vector),
            vector_entry_point=_vector,
        )

__all__ = [
    "VECTOR_ENVS",
    "FixedWingWaypointVectorEnv",
    "HoverVectorEnv",
    "QuadcopterVectorEnv",
    "ReachPositionVectorEnv",
    "SingleEnv",
    "VelocityTrackingVectorEnv",
]
