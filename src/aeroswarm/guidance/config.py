"""Configuration of the guidance scenarios: paths, waypoints, goals and guidance gains.

Positions are given as north, east and altitude [m] (h = −p_d) and courses in degrees
from north, clockwise. Waypoint lists are relative to each drone's start offset (drone
k flies the list shifted by its place on the start grid); a planner's start is the
drone's start.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.guidance.path_follower import PathFollowerParameters
from aeroswarm.guidance.planners import PlannerConfig


class PathSpec(StrictModel):
    """A fixed path for the path-follower scenario: a straight line or an orbit."""

    kind: Literal["line", "orbit"] = Field("line", description="line | orbit")
    north: float = quantity(0.0, "m", "a point of the line / the orbit's centre, north")
    east: float = quantity(0.0, "m", "a point of the line / the orbit's centre, east")
    altitude: float = quantity(20.0, "m", "altitude of the point / the orbit", ge=0)
    course_deg: float = quantity(26.565, "deg", "line: its direction (the seed's [2, 1, 0])")
    flight_path_angle_deg: float = quantity(0.0, "deg", "line: its climb angle", ge=-45, le=45)
    radius: float = quantity(60.0, "m", "orbit radius", gt=0)
    direction: Literal["clockwise", "counter-clockwise"] = Field(
        "clockwise", description="orbit direction seen from above"
    )


class Waypoint(StrictModel):
    north: float = quantity(..., "m", "north")
    east: float = quantity(..., "m", "east")
    altitude: float = quantity(..., "m", "altitude h = −p_d", ge=0)
    course_deg: float = quantity(0.0, "deg", "course at the waypoint (Dubins paths)")


class RandomWaypoints(StrictModel):
    """Every drone its own list: ``count`` waypoints drawn around its start (seeded)."""

    count: int = quantity(5, "-", "waypoints per drone", ge=2, le=1000)
    spread: float = quantity(100.0, "m", "half-width of the square they are drawn in", gt=0)
    altitude_spread: float = quantity(0.0, "m", "± altitude variation", ge=0)


class Goal(StrictModel):
    north: float = quantity(..., "m", "north")
    east: float = quantity(..., "m", "east")
    altitude: float = quantity(..., "m", "altitude", ge=0)
    course_deg: float = quantity(45.0, "deg", "course on arrival (Dubins planner)")


class GuidanceConfig(StrictModel):
    """How drones fly their paths (defaults by vehicle: a quadcopter at 5 m/s, an
    aircraft at its cruise airspeed with its turn radius)."""

    speed: float = quantity(5.0, "m/s", "speed along the path", gt=0)
    turn_radius: float = quantity(10.0, "m", "radius of fillets and Dubins turns", gt=0)
    dubins_words: Literal["all", "csc"] = Field(
        "all", description="Dubins paths of all six words (RLR, LRL too), or csc: the book's four"
    )
    end: Literal["hold", "loop", "continue"] = Field(
        "hold", description="after the last waypoint: hold | loop | continue (the seed's)"
    )
    hold_radius: float = quantity(
        0.0, "m", "hold: 0 hovers over the last waypoint, > 0 orbits it (aircraft)", ge=0
    )
    goal_radius: float = quantity(
        5.0, "m", "a drone within this distance of its last waypoint has reached it", gt=0
    )
    stop_at_goal: bool = Field(
        True, description="end the run when every drone has flown its route (not its hold)"
    )
    follower: PathFollowerParameters = Field(default_factory=PathFollowerParameters)
    planning: PlannerConfig = Field(default_factory=PlannerConfig)
