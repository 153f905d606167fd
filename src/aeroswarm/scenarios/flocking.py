"""Scenario ``flocking``: a swarm flocks with a decentralized rule (the seed's main_flocking).

Every group's drones (quadcopters on their velocity autopilot, point masses, aircraft on
their course autopilot, or a kind of your own) share one flock: the flocking stage
(:mod:`aeroswarm.stages.flocking`) at ``rates.swarm_hz`` runs the rule on all of them and
commands each group through its kind's adapter. By default the flock migrates north
behind a moving γ-agent through the gap between two spheres, the seed's "squeeze".

Live steering: ``flock(sim)`` is the flocking stage (``sim.stage("flocking")``)::

    stage = flock(sim)
    stage.steer(heading_deg=45.0, speed=4.0)    # migration heading and speed
    stage.spacing = 9.0                          # inter-agent distance [m]
    stage.go_to(north=200.0, east=50.0, altitude=40.0)   # goal mode

A collision stage counts drone–drone (closer than two collision radii), drone–obstacle
(nearer than a radius) and drone–ground contacts; buildings crash the drone that enters
them. Metrics (order, safety, union, connectivity, distances, speeds…) are sampled at
``rates.metrics_hz`` into ``metrics.csv``, the connectivity λ₂ at ``rates.connectivity_hz``.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from aeroswarm.core.rng import RandomStreams
from aeroswarm.core.simulation import Simulation
from aeroswarm.core.status import Cause
from aeroswarm.errors import ConfigError
from aeroswarm.io.recorder import Recording
from aeroswarm.scenarios.groups import placed_group
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.scenarios.types import Assembly
from aeroswarm.stages.buildings import BuildingContact
from aeroswarm.stages.flocking import CollisionWatch, FlockingStage, MetricsProbe
from aeroswarm.swarm.obstacle_spec import obstacle_set
from aeroswarm.world.city import build_city

MAP_TRACKS = 100  # tracks drawn on the maps


def build(config: ScenarioConfig) -> Assembly:
    """The flock on its start grids, the flocking, collision and metrics stages."""
    if config.swarm is None:
        raise ConfigError("swarm: the flocking scenario needs a swarm section (swarm: {})")
    streams = RandomStreams(config.seed)
    city = build_city(config.city, streams.generator("city")) if config.city else None
    scatter = streams.generator("start")
    groups = [
        placed_group(name, group_config, "a flock", city, scatter)[0]
        for name, group_config in config.group_configs()
    ]
    assembly = Assembly(groups=groups)
    rates = config.rates
    buildings = city.buildings if city is not None else None
    obstacles = obstacle_set(config.obstacles, buildings)
    # The rule also keeps off the ground (in 3D), which the collision count keeps apart.
    avoided = obstacle_set(config.obstacles, buildings, floor=config.dims == 3)
    stage = FlockingStage(groups, config.swarm, rates.swarm_hz, avoided, streams.generator("swarm"))
    assembly.add(stage, "rates.swarm_hz")
    watch = CollisionWatch(stage, obstacles, rates.swarm_hz, config.stop_at_first_collision)
    assembly.add(watch, "rates.swarm_hz")
    probe = MetricsProbe(
        stage, obstacles, rates.metrics_hz, streams.generator("metrics"), rates.connectivity_hz
    )
    assembly.add(probe, "rates.metrics_hz")
    static = assembly.static
    if city is not None:
        assembly.add(BuildingContact(groups, city, rates.swarm_hz), "rates.swarm_hz")
        static["buildings"] = city.buildings
        static["map_extent"] = np.asarray(city.extent, dtype=np.float64)
    if config.obstacles is not None and config.obstacles.spheres:
        static["spheres"] = np.array(
            [[s.north, s.east, s.altitude, s.radius] for s in config.obstacles.spheres]
        )
    if config.obstacles is not None and config.obstacles.cylinders:
        static["cylinders"] = np.array(
            [[c.north, c.east, c.radius, c.height or np.inf] for c in config.obstacles.cylinders]
        )
    static["collision_radius"] = np.array(config.swarm.collision_radius)
    return assembly


def flock(sim: Simulation) -> FlockingStage:
    """The flocking stage of a flocking simulation (to steer it live)."""
    if not sim.has_stage("flocking"):
        raise ValueError("this simulation is not a flocking scenario")
    return sim.stage("flocking")


def summarize(sim: Simulation, config: ScenarioConfig, recording: Recording) -> dict:
    """``collisions`` and ``final_metrics`` (with the metrics of the last instant)."""
    watch, probe = sim.stage("collisions"), sim.stage("metrics")
    if not probe.rows or probe.rows[-1]["time_s"] < sim.time:
        probe.sample(sim.time, fresh=True)
    final = probe.rows[-1]
    buildings = sum(
        int(np.count_nonzero(group.status.cause == int(Cause.BUILDING_IMPACT)))
        for group in sim.groups.values()
    )
    stage = flock(sim)
    return {
        "algorithm": config.algorithm,
        "collisions": {
            "drone_drone": len(watch.pairs),
            "obstacle": len(watch.obstacle_drones),
            "building": buildings,
            "ground": len(watch.ground_drones),
            "first": watch.first,
        },
        "final_metrics": {
            "order": final["order"],
            "safety": final["safety"],
            "union": final["union"],
            "connectivity": final["connectivity"],
            "min_distance_m": final["distance_min"],
            "mean_distance_m": final["distance_mean"],
            "speed_mean_m_s": final["speed_mean"],
        },
        "migration": {
            "heading_deg": stage.heading_deg,
            "speed_m_s": stage.speed,
            "spacing_m": stage.spacing if hasattr(type(stage.rule), "spacing") else None,
        },
    }


def files(
    sim: Simulation, config: ScenarioConfig, recording: Recording, folder: Path
) -> list[Path]:
    """``metrics.csv``: one row per metrics sample."""
    rows = sim.stage("metrics").rows
    path = folder / "metrics.csv"
    if rows:
        with path.open("w", newline="") as file:
            writer = csv.DictWriter(file, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return [path]


def plot(recording: Recording, config: ScenarioConfig, folder: Path) -> list[Path]:
    """Maps (top and 3D with obstacles), the swarm's measures over time, and the GIF."""
    from aeroswarm.io.flock_plots import flight_gif, swarm_plot
    from aeroswarm.io.maps import map_plots
    from aeroswarm.io.plots import _matplotlib
    from aeroswarm.io.side_by_side import side_by_side

    agents = config.vehicle_model.label
    title = f"flocking — {config.drones} {agents}, {config.algorithm}, {config.dims}D"
    folder.mkdir(parents=True, exist_ok=True)
    tasks = [lambda: map_plots(recording, folder, title=title, max_tracks=MAP_TRACKS)]
    metrics = folder.parent / "metrics.csv"
    if metrics.exists():
        tasks.append(lambda: [swarm_plot(metrics, recording, folder / "swarm.png", title=title)])
    if config.video:
        tasks.append(lambda: [flight_gif(recording, folder / "flight.gif", title=title)])
    _matplotlib()  # imported once, before the forks: each one draws at once
    # About a second each: drawn side by side, in forked processes.
    return [path for paths in side_by_side(tasks) for path in paths]
