"""Scenario builders: each scenario type turns a validated config into a Simulation.

A builder module provides ``build(config) -> Simulation``, ``summarize(sim, recording)
-> dict`` (the scenario's part of ``summary.json``) and ``plot(recording, config,
folder) -> list[Path]``, and may provide ``files(sim, folder)`` (tables beside the
summary).
"""

from __future__ import annotations

from importlib import import_module
from types import ModuleType

from aeroswarm.errors import ConfigError

SCENARIO_TYPES = {
    "controller": "aeroswarm.scenarios.controller",
    "path-follower": "aeroswarm.scenarios.guidance",
    "path-manager": "aeroswarm.scenarios.guidance",
    "path-planner": "aeroswarm.scenarios.guidance",
    "flocking": "aeroswarm.scenarios.flocking",
    "wind-robustness": "aeroswarm.scenarios.wind_robustness",
}


def scenario_builder(scenario: str) -> ModuleType:
    """The builder module of a scenario type."""
    if scenario not in SCENARIO_TYPES:
        raise ConfigError(
            f"scenario: must be one of {', '.join(SCENARIO_TYPES)} (got {scenario!r})"
        )
    return import_module(SCENARIO_TYPES[scenario])
