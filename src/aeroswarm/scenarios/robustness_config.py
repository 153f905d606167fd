"""Configuration of the ``wind-robustness`` scenario (:mod:`aeroswarm.scenarios.wind_robustness`).

::

    robustness:
      controllers: [pid, lqr, hinf]
      turbulence: [none, light, moderate, severe]
      drones_per_case: 4
      velocity_step: 2.0        # m/s east, at step_time
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.world.wind import Turbulence, WindConfig

Controller = Literal["pid", "lqr", "hinf"]


class WindRobustnessConfig(StrictModel):
    """Which controllers fly, in which turbulence, and the two tasks they fly."""

    controllers: list[Controller] = Field(
        ["pid", "lqr", "hinf"], description="controllers compared: pid | lqr | hinf", min_length=1
    )
    turbulence: list[Turbulence] = Field(
        ["none", "light", "moderate", "severe"],
        description="Dryden turbulence levels (none | light | moderate | severe)",
        min_length=1,
    )
    wind: WindConfig = Field(
        default_factory=lambda: WindConfig(
            correlation_length=0.0, airspeed_floor=5.0, turbulence_model="book"
        ),
        description="steady wind and gusts of every case; its turbulence is set per level "
        "(default: independent turbulence for every drone, Dryden filters at ≥ 5 m/s, the "
        "book's Table 4.1 that the documented results were run with)",
    )
    drones_per_case: int = quantity(8, "-", "drones per controller, level and task", ge=1, le=1000)
    spacing: float = quantity(10.0, "m", "distance between neighbouring drones", gt=0)
    velocity_step: float = quantity(2.0, "m/s", "east velocity commanded from step_time on")
    step_time: float = quantity(2.0, "s", "when the velocity step is commanded", ge=0)
    settle_time: float = quantity(
        2.0, "s", "errors are measured from this time on (the step: this long after it)", ge=0
    )
    pid_knows_wind: bool = Field(
        False,
        description="the PID cancels the body drag with the true wind (an oracle; the linear "
        "autopilots never know it)",
    )

    @field_validator("controllers", "turbulence")
    @classmethod
    def _unique(cls, values: list[str]) -> list[str]:
        if len(set(values)) != len(values):
            raise ValueError("list each entry once")
        return values
