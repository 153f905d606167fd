"""aeroswarm: a vectorized simulator for one drone up to swarms of a million.

Quick start::

    from aeroswarm import Simulation
    sim = Simulation.from_scenario("controller", drones=10)
    sim.run()
    print(sim.group.position_ned)

The names below (``__version__`` too: ``importlib.metadata`` takes a tenth of a second)
are imported on first use, so that ``aeroswarm`` on the command line starts, and
answers Ctrl-C, before Numba and the scenarios are loaded.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from aeroswarm.errors import ConfigError

if TYPE_CHECKING:
    from aeroswarm.core.views import Drone, Swarm
    from aeroswarm.scenarios.loading import load_scenario
    from aeroswarm.scenarios.simulation import Simulation

_LAZY = {
    "Drone": "aeroswarm.core.views",
    "Swarm": "aeroswarm.core.views",
    "load_scenario": "aeroswarm.scenarios.loading",
    "Simulation": "aeroswarm.scenarios.simulation",
    "__version__": "aeroswarm.version",
}

__all__ = ["ConfigError", "Drone", "Simulation", "Swarm", "__version__", "load_scenario"]


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'aeroswarm' has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value
