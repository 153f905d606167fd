"""Scenarios ``path-follower``, ``path-manager`` and ``path-planner`` (book ch. 10–12).

The seed's three guidance mains (its sections 4.5.2–4.5.4), for quadcopters (velocity
autopilot) and aircraft (course autopilot), any number of drones, each its own path:

* ``path-follower``: every drone follows one fixed line or orbit (``path``);
* ``path-manager``: every drone flies a waypoint list (``waypoints``, shifted by the
  drone's start offset, or ``random_waypoints``) as lines, fillets or Dubins paths
  (``path_type``), then holds, loops or flies on (``guidance.end``);
* ``path-planner``: every drone plans its way to ``goal`` among the buildings of
  ``city`` with RRT or RRT-Dubins (``planner``) and flies the plan.

A guidance stage at ``rates.command_hz`` (:mod:`aeroswarm.stages.guidance`) runs manager
and follower and commands each group through its kind's adapter; a building stage
crashes a drone that enters a building (:mod:`aeroswarm.stages.buildings`). The
recording holds the geometry under ``static/`` (buildings, waypoints, the plan and the
RRT tree) and each drone's ``guidance/cross_track_error``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from aeroswarm.core.rng import RandomStreams
from aeroswarm.core.simulation import Simulation
from aeroswarm.core.status import Cause
from aeroswarm.errors import ConfigError
from aeroswarm.guidance import (
    PathKind,
    PathManager,
    PathManagerConfig,
    dubins_paths,
    empty_paths,
    pad_waypoints,
    plan_dubins_path,
    plan_path,
)
from aeroswarm.io.recorder import Recording
from aeroswarm.scenarios.groups import placed_group
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.scenarios.types import Assembly
from aeroswarm.stages.buildings import BuildingContact
from aeroswarm.stages.guidance import GuidanceStage, Route
from aeroswarm.world.city import CityMap, build_city

MANAGER_MODES = {"lines": "lines", "fillet": "fillets", "dubins": "dubins"}


def _line_paths(config: ScenarioConfig, n: int) -> np.ndarray:
    spec, paths = config.path, empty_paths(n)
    paths["speed"] = config.guidance.speed
    if spec.kind == "orbit":
        paths["kind"] = int(PathKind.ORBIT)
        paths["orbit_center"] = [spec.north, spec.east, -spec.altitude]
        paths["orbit_radius"] = spec.radius
        paths["orbit_direction"] = 1.0 if spec.direction == "clockwise" else -1.0
        return paths
    course, climb = math.radians(spec.course_deg), math.radians(spec.flight_path_angle_deg)
    paths["line_origin"] = [spec.north, spec.east, -spec.altitude]
    paths["line_direction"] = [
        math.cos(climb) * math.cos(course),
        math.cos(climb) * math.sin(course),
        -math.sin(climb),
    ]
    return paths


def _waypoint_lists(config: ScenarioConfig, starts: np.ndarray, rng) -> tuple[list, list]:
    """Each drone's waypoints (W, 3) NED and courses (W,) [rad]."""
    if config.random_waypoints is not None:
        spec = config.random_waypoints
        lists, courses = [], []
        for start in starts:
            offsets = rng.uniform(-spec.spread, spec.spread, (spec.count, 3))
            offsets[:, 2] = rng.uniform(-spec.altitude_spread, spec.altitude_spread, spec.count)
            points = start + offsets
            points[:, 2] = np.minimum(points[:, 2], -1.0)  # never at or below the ground
            points[0] = start
            lists.append(points)
            legs = np.diff(points[:, :2], axis=0)  # each waypoint's course: its outgoing leg
            legs = np.vstack([legs, legs[-1:]])
            courses.append(np.arctan2(legs[:, 1], legs[:, 0]))
        return lists, courses
    if not config.waypoints:
        raise ConfigError(
            "waypoints: the path-manager scenario needs waypoints or random_waypoints"
        )
    base = np.array([[w.north, w.east, -w.altitude] for w in config.waypoints])
    course = np.radians([w.course_deg for w in config.waypoints])
    centre = np.array([config.start.north, config.start.east, 0.0])
    offsets = starts - centre
    offsets[:, 2] = 0.0
    return [base + offset for offset in offsets], [course] * len(starts)


def _plans(config: ScenarioConfig, city: CityMap, starts: np.ndarray, rng):
    goal = config.goal
    if goal is None:
        raise ConfigError("goal: the path-planner scenario needs a goal {north, east, altitude}")
    goal_ned = np.array([goal.north, goal.east, -goal.altitude])
    plans = []
    for start in starts:
        if config.planner == "rrt-dubins":
            plan = plan_dubins_path(
                city,
                start,
                math.radians(config.start.yaw_deg),
                goal_ned,
                math.radians(goal.course_deg),
                config.guidance.turn_radius,
                config.guidance.planning,
                rng,
                config.guidance.dubins_words,
            )
        else:
            plan = plan_path(city, start, goal_ned, config.guidance.planning, rng)
        if not plan.found:
            raise ConfigError(f"planner: {plan.message}")
        plans.append(plan)
    return plans


def build(config: ScenarioConfig) -> Assembly:
    """Groups on their start grids, each with its route; the city if any."""
    streams = RandomStreams(config.seed)
    city = build_city(config.city, streams.generator("city")) if config.city else None
    if config.scenario == "path-planner" and city is None:
        raise ConfigError("city: the path-planner scenario needs a city (e.g. city.preset=book)")
    assembly = Assembly(groups=[])
    routes = []
    for name, group_config in config.group_configs():
        group, starts = placed_group(name, group_config, "guidance", city)
        if config.scenario == "path-follower":
            if group_config.path is None:
                raise ConfigError("path: the path-follower scenario needs a path (line or orbit)")
            route = Route(group, group_config.guidance, paths=_line_paths(group_config, group.n))
        else:
            manager = _manager(name, group_config, city, starts, streams, assembly.static)
            route = Route(group, group_config.guidance, manager=manager)
        assembly.groups.append(group)
        routes.append(route)
    gravity = config.environment.gravity
    assembly.add(GuidanceStage(routes, config.rates.command_hz, gravity), "rates.command_hz")
    if city is not None:
        contact = BuildingContact(assembly.groups, city, config.rates.command_hz)
        assembly.add(contact, "rates.command_hz")
        assembly.static["buildings"] = city.buildings
        assembly.static["map_extent"] = np.asarray(city.extent, dtype=np.float64)
    return assembly


def _manager(
    name: str, config: ScenarioConfig, city: CityMap | None, starts: np.ndarray,
    streams: RandomStreams, static: dict[str, np.ndarray],
) -> PathManager:  # fmt: skip
    """The path manager of one group: its planned or listed waypoints (recorded in
    ``static``) flown as lines, fillets or Dubins paths."""
    if config.scenario == "path-planner":
        plans = _plans(config, city, starts, streams.generator(f"planner/{name}"))
        lists = [plan.waypoints_ned for plan in plans]
        courses = [
            plan.courses if plan.courses is not None else np.zeros(len(plan.waypoints_ned))
            for plan in plans
        ]
        mode = "dubins" if config.planner == "rrt-dubins" else "lines"
        static[f"{name}/tree_ned"] = plans[0].tree_ned
        static[f"{name}/tree_parent"] = plans[0].tree_parent
    else:
        lists, courses = _waypoint_lists(config, starts, streams.generator(f"waypoints/{name}"))
        mode = MANAGER_MODES[config.path_type]
    waypoints, counts = pad_waypoints(lists)
    course_array, _ = pad_waypoints([np.asarray(c)[:, None] for c in courses])
    guidance = config.guidance
    manager = PathManager(
        waypoints,
        PathManagerConfig(
            mode=mode, radius=guidance.turn_radius, end=guidance.end,
            hold_radius=guidance.hold_radius, dubins_words=guidance.dubins_words,
        ),
        guidance.speed,
        counts,
        course_array[:, :, 0] if mode == "dubins" else None,
    )  # fmt: skip
    static[f"{name}/waypoints_ned"] = manager.waypoints_ned
    static[f"{name}/waypoint_counts"] = manager.counts
    static[f"{name}/waypoint_courses"] = manager.courses
    static[f"{name}/path_mode"] = np.bytes_(mode)
    static[f"{name}/turn_radius"] = np.array(guidance.turn_radius)
    static[f"{name}/dubins_words"] = np.bytes_(guidance.dubins_words)
    return manager


def _path_length(points: np.ndarray) -> float:
    points = points[np.isfinite(points).all(axis=1)]
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def _planned_length(manager: PathManager, drone: int = 0) -> float:
    """Length of the route the manager makes of a drone's waypoints [m].

    Lines: the polyline. Fillets: each turn by Δ saves 2R tan(Δ/2) − RΔ of it. Dubins:
    the sum of the Dubins paths between consecutive waypoints (horizontal).
    """
    count = manager.counts[drone]
    points = manager.waypoints_ned[drone, :count]
    radius = manager.config.radius
    if manager.config.mode == "dubins":
        courses = manager.courses[drone, :count]
        paths = dubins_paths(
            points[:-1], courses[:-1], points[1:], courses[1:], radius,
            manager.config.dubins_words,
        )  # fmt: skip
        return float(paths["length"].sum())
    length = _path_length(points)
    if manager.config.mode == "fillets":
        legs = np.diff(points[:, :2], axis=0)
        headings = np.arctan2(legs[:, 1], legs[:, 0])
        turns = np.abs((np.diff(headings) + np.pi) % (2 * np.pi) - np.pi)
        length -= float(np.sum(2 * radius * np.tan(turns / 2) - radius * turns))
    return length


def summarize(sim: Simulation, config: ScenarioConfig, recording: Recording) -> dict:
    """reached_goal, time_to_goal_s, cross_track_error_m, path_length_m, collisions."""
    routes = sim.stage("guidance").routes
    on_route, finals = [], []
    for route in routes:  # each drone until it has flown its route
        error = np.abs(recording.group(route.group.name)["guidance/cross_track_error"])
        until = np.where(np.isfinite(route.reached_time), route.reached_time, np.inf)
        flying = recording.time[:, None] < until[None, :]
        on_route.append(error[flying])
        last = np.maximum(flying.sum(axis=0) - 1, 0)
        finals.append(error[last, np.arange(error.shape[1])])
    errors, finals = np.concatenate(on_route), np.concatenate(finals)
    first = routes[0]
    track = recording.group(first.group.name)["position_ned"][:, 0]
    if first.manager is not None:
        reached = all(route.finished for route in routes) and all(
            bool(np.all(group.status.active())) for group in sim.groups.values()
        )
        times = np.concatenate([route.reached_time for route in routes])
        time_to_goal = float(np.max(times)) if reached else None
        planned = _planned_length(first.manager)
        if not math.isnan(first.reached_time[0]):
            track = track[recording.time <= first.reached_time[0]]
    else:  # a fixed path has no end: "reached" means on it at the end
        flying = all(bool(np.all(group.status.active())) for group in sim.groups.values())
        reached, time_to_goal, planned = bool(np.all(finals < 1.0)) and flying, None, None
    buildings = sum(
        int(np.count_nonzero(group.status.cause == int(Cause.BUILDING_IMPACT)))
        for group in sim.groups.values()
    )
    return {
        "reached_goal": reached,
        "time_to_goal_s": time_to_goal,
        "cross_track_error_m": {
            "mean": float(np.mean(errors)),
            "max": float(np.max(errors)),
            "final": float(np.max(finals)),
        },
        "path_length_m": {"planned": planned, "flown": _path_length(track)},
        "collisions": {"building": buildings},
    }


def plot(recording: Recording, config: ScenarioConfig, folder: Path) -> list[Path]:
    """Top-down and 3D maps (buildings, waypoints, plan, tree, tracks) and the state plot."""
    from aeroswarm.io.maps import map_plots
    from aeroswarm.io.plots import state_plot

    title = f"{config.scenario} — {config.vehicle}"
    paths = map_plots(recording, folder, title=title)
    paths.append(state_plot(recording, folder / "states.png", title=title))
    return paths
