"""The swarm section of a scenario: which rule, its parameters, limits, objective, radio.

Each rule keeps its own sub-section (its parameters are the rule object itself), so
``--set swarm.algorithm=vicsek`` switches rule without losing the others' settings::

    swarm:
      algorithm: olfati-saber      # olfati-saber | vasarhelyi | vicsek | reynolds
      dims: 2
      speed_max: 7.0
      objective: {migration_velocity: [6.0, 0.0, 0.0]}
      olfati_saber: {distance: 10.0}

The rules are registered (:func:`register_rule`): a rule of your own, a pydantic model
with the :class:`~aeroswarm.swarm.rule.SwarmRule` protocol, becomes ``algorithm:
<its name>`` with its section ``swarm.<section>`` once registered.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, Field, field_validator

from aeroswarm.config.base import AssembledModel, Limit, assemble, quantity
from aeroswarm.core.registry import Registry, one_of
from aeroswarm.swarm.communication import Communication
from aeroswarm.swarm.controller import SwarmController
from aeroswarm.swarm.objective import Objective
from aeroswarm.swarm.obstacles import Obstacles
from aeroswarm.swarm.olfati_saber import OlfatiSaber
from aeroswarm.swarm.reynolds import Reynolds
from aeroswarm.swarm.rule import SwarmRule
from aeroswarm.swarm.vasarhelyi import Vasarhelyi
from aeroswarm.swarm.vicsek import Vicsek


@dataclass(frozen=True)
class Rule:
    """A flocking rule: its ``algorithm`` name, its sub-section of ``swarm`` and its model
    (a pydantic model that is also a :class:`~aeroswarm.swarm.rule.SwarmRule`)."""

    name: str
    section: str
    model: type[BaseModel]


RULES: Registry[Rule] = Registry("algorithm")


def register_rule(rule: Rule, *, replace: bool = False) -> Rule:
    """Make ``rule`` a value of ``algorithm``, with its section ``swarm.<rule.section>``."""
    return RULES.register(rule.name, rule, replace=replace)


for _rule in (
    Rule("olfati-saber", "olfati_saber", OlfatiSaber),
    Rule("vasarhelyi", "vasarhelyi", Vasarhelyi),
    Rule("vicsek", "vicsek", Vicsek),
    Rule("reynolds", "reynolds", Reynolds),
):
    register_rule(_rule)


def check_algorithm(name: str) -> str:
    """``name`` if it is a registered rule (a ValueError listing them if not)."""
    if name not in RULES:
        raise ValueError(f"must be one of {one_of(RULES.names())}")
    return name


class SwarmConfig(AssembledModel):
    """Flocking of a group: the rule and everything the controller needs."""

    algorithm: str = quantity("olfati-saber", "", "the flocking rule")
    dims: Literal[2, 3] = quantity(3, "", "3, or 2 to keep the agents in the horizontal plane")
    speed_max: Limit = quantity(math.inf, "m/s", "speed limit of every command", gt=0)
    acceleration_max: Limit = quantity(
        math.inf, "m/s^2", "acceleration limit of every command", gt=0
    )
    collision_radius: float = quantity(0.5, "m", "agent radius r_c for collisions and safety", gt=0)
    objective: Objective = Field(default_factory=Objective)
    communication: Communication = Field(default_factory=Communication)

    @field_validator("algorithm")
    @classmethod
    def _known_algorithm(cls, name: str) -> str:
        return check_algorithm(name)

    @classmethod
    def complete(cls) -> type[SwarmConfig]:
        return _complete(RULES.version)

    def rule(self) -> SwarmRule:
        """The selected rule (the sub-section object itself: live changes reach it)."""
        return getattr(self, RULES[self.algorithm].section)

    def controller(
        self,
        dt: float,
        *,
        obstacles: Obstacles | None = None,
        rng: np.random.Generator | None = None,
        box_size: float | None = None,
    ) -> SwarmController:
        """A controller for one group, ticking every ``dt`` [s]."""
        return SwarmController(
            self.rule(),
            dt=dt,
            dims=self.dims,
            speed_max=self.speed_max,
            acceleration_max=self.acceleration_max,
            obstacles=obstacles,
            objective=self.objective,
            communication=self.communication,
            box_size=box_size,
            rng=rng,
        )


@functools.cache
def _complete(version: int) -> type[SwarmConfig]:
    """SwarmConfig with a sub-section per registered rule (``version``: of the registry)."""
    fields = {
        rule.section: (rule.model, Field(default_factory=rule.model)) for rule in RULES.values()
    }
    return assemble(SwarmConfig, fields)
