"""City configuration: buildings listed one by one, presets of generated blocks, and the
generation of those blocks.

Generated maps follow Beard & McLain (2012), ch. 12 (the ``createWorld`` city: blocks
on a square map, street fraction, random heights) and SwarmLab (Soria et al. 2020,
staggered cylinders).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.world.city_kernels import BOX, BUILDING_DTYPE, CYLINDER


class BoxBuilding(StrictModel):
    """A box building given by its footprint centre, extents and roof altitude."""

    north: float = quantity(..., "m", "north of the footprint's centre")
    east: float = quantity(..., "m", "east of the footprint's centre")
    length: float = quantity(..., "m", "north–south extent of the footprint", gt=0)
    width: float = quantity(..., "m", "east–west extent of the footprint", gt=0)
    height: float = quantity(..., "m", "roof altitude above the ground", ge=0)


class CylinderBuilding(StrictModel):
    """A vertical cylinder building (SwarmLab's round towers)."""

    north: float = quantity(..., "m", "north of the axis")
    east: float = quantity(..., "m", "east of the axis")
    radius: float = quantity(..., "m", "radius", gt=0)
    height: float = quantity(..., "m", "roof altitude above the ground", ge=0)


CITY_PRESETS: dict[str, dict[str, Any]] = {
    # Beard & McLain (2012) ch. 12: 2000 m city, 5 × 5 blocks, street 0.8 of a block
    # (so buildings 80 m wide), heights U(0, 300 m).
    "book": dict(
        width=2000.0,
        blocks_per_row=5,
        street_fraction=0.8,
        height_min=0.0,
        height_max=300.0,
        shape="box",
        staggered=False,
    ),
    # SwarmLab (quadcopter map): 300 m, 4 blocks per row, 50 % street, heights up to
    # 100 m; set shape=cylinder, staggered=true for its shifted round towers (r = 18.75 m).
    "swarmlab": dict(
        width=300.0,
        blocks_per_row=4,
        street_fraction=0.5,
        height_min=0.0,
        height_max=100.0,
        shape="box",
        staggered=False,
    ),
    # No generated blocks: only the buildings listed one by one.
    "empty": dict(
        width=1000.0,
        blocks_per_row=0,
        street_fraction=0.5,
        height_min=0.0,
        height_max=0.0,
        shape="box",
        staggered=False,
    ),
}


class CityConfig(StrictModel):
    """A city: generated blocks (from a preset, any key overridden) plus listed buildings.

    The map is the square [origin_north, origin_north + width] × [origin_east,
    origin_east + width]. Each of the ``blocks_per_row``² blocks holds one building of
    side (1 − street_fraction) · width / blocks_per_row at its centre, with a roof
    altitude drawn from U(height_min, height_max). ``staggered`` shifts every other
    row (north index 1, 3, …) east by half a block; buildings pushed off the map are
    dropped. Listed ``buildings`` and ``cylinders`` are added to the generated ones.
    """

    preset: Literal["book", "swarmlab", "empty"] = Field(
        "empty", description="generated blocks: book | swarmlab | empty (listed buildings only)"
    )
    width: float = quantity(1000.0, "m", "side of the square map", gt=0)
    origin_north: float = quantity(0.0, "m", "south-west corner of the map, north")
    origin_east: float = quantity(0.0, "m", "south-west corner of the map, east")
    blocks_per_row: int = quantity(0, "-", "generated blocks per row (0: none)", ge=0, le=1000)
    street_fraction: float = quantity(
        0.5, "-", "fraction of a block taken by the street", ge=0, lt=1
    )
    height_min: float = quantity(0.0, "m", "lowest generated roof altitude", ge=0)
    height_max: float = quantity(0.0, "m", "highest generated roof altitude", ge=0)
    shape: Literal["box", "cylinder"] = Field(
        "box", description="generated buildings: box | cylinder"
    )
    staggered: bool = Field(False, description="shift every other row east by half a block")
    buildings: list[BoxBuilding] = Field(default_factory=list, description="boxes, one by one")
    cylinders: list[CylinderBuilding] = Field(
        default_factory=list, description="cylinders, one by one"
    )

    @model_validator(mode="before")
    @classmethod
    def _apply_preset(cls, data: Any) -> Any:
        """Fill the generation keys from the preset; given keys win."""
        preset = data.get("preset", "empty") if isinstance(data, dict) else None
        if not isinstance(preset, str) or preset not in CITY_PRESETS:
            return data  # the Literal check reports an unknown preset (or not a name)
        return {**CITY_PRESETS[preset], **data}

    @model_validator(mode="after")
    def _height_range(self) -> CityConfig:
        if self.height_max < self.height_min:
            raise ValueError(
                f"height_max must be ≥ height_min ({self.height_min:g} m), "
                f"got {self.height_max:g} m"
            )
        return self


def generate_blocks(config: CityConfig, rng: np.random.Generator) -> np.ndarray:
    """The generated buildings of ``config`` as a :data:`BUILDING_DTYPE` record array.

    Beard & McLain (2012) ch. 12: block k of a row has its centre at
    (k + ½)·width/blocks; the building side is (1 − street_fraction)·width/blocks.
    Heights are drawn row by row (north index, then east) from U(height_min, height_max).
    """
    count = config.blocks_per_row
    block = config.width / count if count else 0.0
    side = (1.0 - config.street_fraction) * block
    rows, cols = np.meshgrid(np.arange(count), np.arange(count), indexing="ij")
    north = config.origin_north + (rows.ravel() + 0.5) * block
    east = (
        config.origin_east
        + (cols.ravel() + 0.5 + 0.5 * (rows.ravel() % 2) * config.staggered) * block
    )
    keep = east + 0.5 * side <= config.origin_east + config.width + 1e-9 * max(config.width, 1.0)
    heights = rng.uniform(config.height_min, config.height_max, size=north.size)
    buildings = np.zeros(int(keep.sum()), BUILDING_DTYPE)
    buildings["shape"] = CYLINDER if config.shape == "cylinder" else BOX
    buildings["north"], buildings["east"] = north[keep], east[keep]
    buildings["half_length"] = buildings["half_width"] = 0.5 * side
    buildings["radius"] = 0.5 * side if config.shape == "cylinder" else 0.0
    buildings["height"] = heights[keep]
    return buildings
