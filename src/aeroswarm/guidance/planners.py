"""Path planning among buildings: RRT with straight lines or Dubins paths (Beard & McLain
2012, ch. 12; LaValle 1998).

The tree grows from the start in the map's volume: each iteration samples a point
uniformly over the map and an altitude band (the goal itself with probability
``goal_bias``), extends the nearest node towards it by the fixed length L, and keeps the
new edge if it clears every building by the safety margin — tested exactly on the
grown buildings (:meth:`aeroswarm.world.city.CityMap.segment_hits`), not by samples.
After each new node the goal is tried; once ``candidate_paths`` paths reached it, the
cheapest is kept and smoothed greedily (from each kept waypoint, jump to the farthest
later one it can reach without collision). A start that already sees the goal gets the
direct path. Sampling the band between the start's and the goal's altitudes (or a given
one) lets the planner work below the roofs, where the seed's planner failed.

RRT-Dubins (same chapter) uses the same tree with Dubins paths of radius R as edges: a new
node takes the course of its extension, and an edge is checked as a polyline whose arc
chords get the margin plus their sagitta, so the true arcs clear the margin too.

Both stop after ``max_iterations`` samples at most and then say so.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydantic import Field

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.errors import ConfigError
from aeroswarm.guidance.dubins import dubins_paths, dubins_points
from aeroswarm.world.city import CityMap

_POINTS_PER_ARC = 24


class PlannerConfig(StrictModel):
    """Parameters of the RRT planners."""

    segment_length: float | None = quantity(
        None, "m", "extension length L (unset: 0.15 × map width; Dubins: 3.5 R)", gt=0
    )
    goal_bias: float = quantity(0.1, "-", "probability of sampling the goal", ge=0, le=1)
    max_iterations: int = quantity(5000, "-", "samples before giving up", ge=1, le=1_000_000)
    candidate_paths: int = quantity(
        3, "-", "paths that must reach the goal before the cheapest is kept", ge=1, le=100
    )
    safety_margin: float = quantity(5.0, "m", "clearance kept from every building", ge=0)
    altitude_min: float | None = quantity(
        None, "m", "lowest altitude sampled (unset: the lower of start and goal)", ge=0
    )
    altitude_max: float | None = quantity(
        None, "m", "highest altitude sampled (unset: the higher of start and goal)", ge=0
    )
    smooth: bool = Field(True, description="shortcut the path greedily")


@dataclasses.dataclass(frozen=True)
class PlannedPath:
    """A plan, or why there is none; the tree comes along for plots."""

    found: bool
    message: str
    waypoints_ned: np.ndarray  # (K, 3) m, start … goal (empty if not found)
    courses: np.ndarray | None  # (K,) rad at the waypoints (Dubins plans), else None
    length: float  # m, along the path (Dubins plans: horizontal); inf if not found
    iterations: int  # samples drawn
    tree_ned: np.ndarray  # (T, 3) m, the nodes
    tree_parent: np.ndarray  # (T,) int, each node's parent (−1 for the start)


class _StraightEdges:
    """Straight segments, exact collision test."""

    def __init__(self, city: CityMap, margin: float) -> None:
        self.city, self.margin = city, margin

    def connect(self, start, start_course, ends, end_courses):
        """Whether each segment start → ends[k] is clear, and its length."""
        clear = self.city.segments_clear(start, ends, self.margin)
        return clear, np.linalg.norm(ends - start, axis=1)


class _DubinsEdges:
    """Dubins paths of one radius, checked as polylines with sagitta-padded margins."""

    def __init__(self, city: CityMap, margin: float, radius: float, words: str) -> None:
        self.city, self.margin, self.radius, self.words = city, margin, radius, words

    def connect(self, start, start_course, ends, end_courses):
        m = len(ends)
        paths = dubins_paths(
            np.broadcast_to(start, (m, 3)), np.full(m, start_course), ends, end_courses,
            self.radius, self.words,
        )  # fmt: skip
        points = dubins_points(paths, _POINTS_PER_ARC)
        largest_arc = np.max([paths[arc] for arc in ("start_arc", "middle_arc", "end_arc")])
        sagitta = self.radius * (1.0 - math.cos(largest_arc / (2 * _POINTS_PER_ARC)))
        clear = self.city.segments_clear(points[:, :-1], points[:, 1:], self.margin + sagitta)
        n_min, n_max, e_min, e_max = self.city.extent
        inside = (points[..., 0] >= n_min) & (points[..., 0] <= n_max)
        inside &= (points[..., 1] >= e_min) & (points[..., 1] <= e_max)
        return clear.all(axis=1) & inside.all(axis=1), paths["length"]


def _check_endpoint(city: CityMap, name: str, point: np.ndarray, margin: float) -> None:
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise ConfigError(f"{name}: need a finite point (north, east, down), got {point}")
    if not city.on_map(point):
        n_min, n_max, e_min, e_max = city.extent
        raise ConfigError(
            f"{name}: {point.tolist()} is off the map (north {n_min:g}…{n_max:g} m, "
            f"east {e_min:g}…{e_max:g} m, at or above the ground)"
        )
    building = int(city.contains(point, margin))
    if building >= 0:
        raise ConfigError(
            f"{name}: {point.tolist()} is inside building {building} "
            f"(with the {margin:g} m safety margin)"
        )


def _altitude_band(config: PlannerConfig, start: np.ndarray, goal: np.ndarray):
    altitudes = (-start[2], -goal[2])
    low = min(altitudes) if config.altitude_min is None else config.altitude_min
    high = max(altitudes) if config.altitude_max is None else config.altitude_max
    for name, altitude in zip(("start", "goal"), altitudes, strict=True):
        if not low <= altitude <= high:
            raise ConfigError(
                f"{name}: altitude {altitude:g} m is outside the planner's band "
                f"altitude_min…altitude_max ({low:g}…{high:g} m)"
            )
    return low, high


def _shortcut(edges, points: np.ndarray, courses: np.ndarray) -> list[int]:
    """Greedy smoothing: from each kept waypoint, the farthest later one it can reach."""
    kept = [0]
    while kept[-1] < len(points) - 1:
        i = kept[-1]
        clear, _ = edges.connect(points[i], courses[i], points[i + 1 :], courses[i + 1 :])
        clear[0] = True  # the tree edge itself was checked already
        kept.append(i + 1 + int(np.flatnonzero(clear)[-1]))
    return kept


def _rrt(city, start, start_course, goal, goal_course, config, rng, edges, step):
    margin = config.safety_margin
    for name, point in (("start", start), ("goal", goal)):
        _check_endpoint(city, name, point, margin)
    low, high = _altitude_band(config, start, goal)
    courses = np.array([start_course, goal_course])
    clear, length = edges.connect(start, start_course, goal[None], courses[1:])
    if clear[0]:
        return PlannedPath(
            True,
            "direct path",
            np.array([start, goal]),
            courses,
            float(length[0]),
            0,
            start[None].copy(),
            np.array([-1]),
        )
    capacity = config.max_iterations + 1
    nodes, node_course = np.empty((capacity, 3)), np.empty(capacity)
    parent, cost = np.empty(capacity, np.int64), np.empty(capacity)
    nodes[0], node_course[0], parent[0], cost[0] = start, start_course, -1, 0.0
    size, reached, iterations = 1, [], 0
    n_min, n_max, e_min, e_max = city.extent
    low_corner, high_corner = np.array([n_min, e_min, -high]), np.array([n_max, e_max, -low])
    while iterations < config.max_iterations:
        iterations += 1
        sample = goal if rng.random() < config.goal_bias else rng.uniform(low_corner, high_corner)
        near = int(np.argmin(np.sum((nodes[:size] - sample) ** 2, axis=1)))
        delta = sample - nodes[near]
        distance = math.sqrt(delta @ delta)
        if distance < 1e-9:
            continue
        new = nodes[near] + delta * min(1.0, step / distance)
        new_course = math.atan2(delta[1], delta[0])
        clear, length = edges.connect(nodes[near], node_course[near], new[None], [new_course])
        if not clear[0]:
            continue
        nodes[size], node_course[size], parent[size] = new, new_course, near
        cost[size] = cost[near] + length[0]
        size += 1
        clear, length = edges.connect(new, new_course, goal[None], courses[1:])
        if clear[0]:
            reached.append((cost[size - 1] + length[0], size - 1))
            if len(reached) >= config.candidate_paths:
                break
    tree, tree_parent = nodes[:size].copy(), parent[:size].copy()
    if not reached:
        message = f"no path found within {config.max_iterations} iterations"
        return PlannedPath(
            False, message, np.zeros((0, 3)), None, math.inf, iterations, tree, tree_parent
        )
    _, last = min(reached)
    chain = [last]
    while parent[chain[-1]] >= 0:
        chain.append(parent[chain[-1]])
    chain = chain[::-1]
    points = np.vstack([nodes[chain], goal])
    point_courses = np.append(node_course[chain], goal_course)
    if config.smooth:
        kept = _shortcut(edges, points, point_courses)
        points, point_courses = points[kept], point_courses[kept]
    total = 0.0
    for k in range(len(points) - 1):
        ends = slice(k + 1, k + 2)
        total += edges.connect(points[k], point_courses[k], points[ends], point_courses[ends])[1][0]
    message = f"{len(reached)} paths reached the goal; kept the shortest"
    return PlannedPath(
        True, message, points, point_courses, float(total), iterations, tree, tree_parent
    )


def plan_path(
    city: CityMap,
    start_ned: np.ndarray,
    goal_ned: np.ndarray,
    config: PlannerConfig,
    rng: np.random.Generator,
) -> PlannedPath:
    """Straight-line RRT from ``start_ned`` to ``goal_ned`` (NED, m) among the buildings.

    Raises :class:`ConfigError` if start or goal is off the map, inside a building
    (grown by the safety margin) or outside the altitude band.
    """
    start, goal = np.asarray(start_ned, np.float64), np.asarray(goal_ned, np.float64)
    n_min, n_max, e_min, e_max = city.extent
    step = config.segment_length or 0.15 * min(n_max - n_min, e_max - e_min)
    edges = _StraightEdges(city, config.safety_margin)
    plan = _rrt(city, start, 0.0, goal, 0.0, config, rng, edges, step)
    return dataclasses.replace(plan, courses=None)


def plan_dubins_path(
    city: CityMap,
    start_ned: np.ndarray,
    start_course: float,
    goal_ned: np.ndarray,
    goal_course: float,
    radius: float,
    config: PlannerConfig,
    rng: np.random.Generator,
    words: str = "all",
) -> PlannedPath:
    """RRT-Dubins from (start, χ_s) to (goal, χ_g) [m, rad] with turn radius ``radius``
    [m], its edges Dubins paths of ``words`` (``all`` or ``csc``); the plan's courses
    make it a waypoint list for the ``dubins`` path manager."""
    if not (math.isfinite(radius) and radius > 0):
        raise ConfigError(f"radius: the Dubins turn radius must be > 0 m (got {radius})")
    start, goal = np.asarray(start_ned, np.float64), np.asarray(goal_ned, np.float64)
    step = config.segment_length or 3.5 * radius
    edges = _DubinsEdges(city, config.safety_margin, radius, words)
    return _rrt(
        city, start, float(start_course), goal, float(goal_course), config, rng, edges, step
    )
