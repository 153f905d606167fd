"""Scenario types: each names the module that builds, summarizes and plots it.

A builder module provides ``build(config) -> Assembly`` (the groups, stages and static
geometry of the run), ``summarize(sim, config, recording) -> dict`` (its part of
``summary.json``) and ``plot(recording, config, folder) -> list[Path]``, and may provide
``files(sim, config, recording, folder)`` (tables beside the summary). A scenario type of your own
is one more entry: ``SCENARIO_TYPES.register("my-scenario", "my_package.my_scenario")``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import import_module
from types import ModuleType
from typing import Any

import numpy as np

from aeroswarm.core.registry import Registry


@dataclass
class Assembly:
    """What a builder makes of a configuration: the groups, the stages (each with the
    configuration key of its rate, for errors), and the static geometry to record."""

    groups: list[Any]
    stages: list[tuple[Any, str]] = field(default_factory=list)
    static: dict[str, np.ndarray] = field(default_factory=dict)

    def add(self, stage: Any, rate_field: str) -> Any:
        self.stages.append((stage, rate_field))
        return stage


SCENARIO_TYPES: Registry[str] = Registry("scenario")
for _name, _module in (
    ("controller", "aeroswarm.scenarios.controller"),
    ("path-follower", "aeroswarm.scenarios.guidance"),
    ("path-manager", "aeroswarm.scenarios.guidance"),
    ("path-planner", "aeroswarm.scenarios.guidance"),
    ("flocking", "aeroswarm.scenarios.flocking"),
    ("wind-robustness", "aeroswarm.scenarios.wind_robustness"),
    ("downwash", "aeroswarm.scenarios.aero"),
    ("ground-effect", "aeroswarm.scenarios.aero"),
):
    SCENARIO_TYPES.register(_name, _module)


def scenario_builder(scenario: str) -> ModuleType:
    """The builder module of a scenario type."""
    return import_module(SCENARIO_TYPES[scenario])
