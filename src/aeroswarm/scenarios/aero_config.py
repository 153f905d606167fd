"""Keys of the ``downwash`` and ``ground-effect`` scenarios (:mod:`aeroswarm.scenarios.aero`)."""

from __future__ import annotations

from pydantic import Field

from aeroswarm.config.base import StrictModel, quantity


class DownwashScenario(StrictModel):
    """Two drones: one crosses ``separation_m`` above the other, which holds its position."""

    separation_m: float = quantity(0.3, "m", "height of the crossing drone above the other", gt=0)
    crossing_speed: float = quantity(0.5, "m/s", "speed of the crossing drone", gt=0)
    half_length: float = quantity(2.0, "m", "it crosses from this far south to as far north", gt=0)
    start_time: float = quantity(1.0, "s", "when the crossing starts", ge=0)


class GroundEffectScenario(StrictModel):
    """One hovering drone per height; rotor speeds against the out-of-ground-effect hover."""

    heights_m: list[float] | None = Field(
        None,
        description="hover heights [m]; unset: 1, 2, 4 and 8 rotor radii of the preset and 1 m",
        min_length=1,
    )
    average_s: float = quantity(1.0, "s", "rotor speeds averaged over the run's last seconds", gt=0)
