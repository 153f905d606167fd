"""The flocking stages: a swarm rule over every group's drones, collisions, metrics.

:class:`FlockingStage` runs the rule (:mod:`aeroswarm.swarm`) at the swarm rate on all
the drones of its groups as one flock and hands each group its velocity command
through its kind's adapter (quadcopters and point masses fly it, aircraft turn it into
airspeed, course and altitude). By default the flock migrates behind a moving γ-agent
(Olfati-Saber's group objective: a point that starts at the flock's centre and moves
at the migration velocity). Live steering (the GUI calls these; so can any script)::

    stage = sim.stage("flocking")
    stage.steer(heading_deg=45.0, speed=4.0)    # migration heading and speed
    stage.spacing = 9.0                          # inter-agent distance [m]
    stage.go_to(north=200.0, east=50.0, altitude=40.0)   # goal mode

:class:`CollisionWatch` counts drone–drone (closer than two collision radii),
drone–obstacle (nearer than a radius) and drone–ground contacts; :class:`MetricsProbe`
samples the swarm metrics (order, safety, union, connectivity, distances, speeds…).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from aeroswarm.errors import ConfigError
from aeroswarm.swarm import Obstacles, OlfatiSaber, SwarmConfig, SwarmController, SwarmRule
from aeroswarm.swarm.collisions import find_collisions
from aeroswarm.swarm.controller import lead_command
from aeroswarm.swarm.metrics import swarm_metrics
from aeroswarm.swarm.neighbors import Neighbors, find_neighbors
from aeroswarm.vehicles.kinds import vehicle_kind

if TYPE_CHECKING:
    from aeroswarm.core.simulation import Simulation
    from aeroswarm.vehicles.group import VehicleGroup

PLANE_GAIN = 0.5  # 1/s: 2D flocks hold the plane's altitude with v_d = K (p_d,plane − p_d)


def stacked(groups: list[VehicleGroup], field: str) -> np.ndarray:
    """One (N, 3) array of every group's ``field`` (the group's own array if only one:
    read it, do not write it)."""
    arrays = [getattr(group, field) for group in groups]
    return arrays[0] if len(arrays) == 1 else np.concatenate(arrays)


class FlockingStage:
    """The flocking rule over every group's drones, at the swarm rate; live steering."""

    name = "flocking"

    def __init__(
        self,
        groups: list[VehicleGroup],
        swarm: SwarmConfig,
        rate_hz: float,
        obstacles: Obstacles | None,
        rng: np.random.Generator,
    ) -> None:
        self.groups = groups
        self.swarm = swarm
        self.rate_hz = rate_hz
        self.objective = swarm.objective
        self.controller = swarm.controller(1.0 / rate_hz, obstacles=obstacles, rng=rng)
        self.rule = self.controller.rule
        self.plane = -float(np.mean(stacked(self.groups, "position_ned")[:, 2]))
        # Olfati-Saber's group objective is a γ-agent: a point that starts at the flock's
        # centre and moves at the migration velocity, or toward the goal at goal_speed and
        # stops there. The other rules take the migration velocity or the goal directly.
        self.gamma_agent = isinstance(self.rule, OlfatiSaber)
        self.leader = self._centre()
        self.target: np.ndarray | None = None
        if self.objective.goal_position is not None and self.objective.migration_velocity is None:
            self.target = np.array(self.objective.goal_position, dtype=np.float64)
        self._last_time = 0.0
        self._sensed_at = math.nan
        self.adapters = [vehicle_kind(group.kind).adapter for group in groups]
        period = 1.0 / self.rate_hz
        self.leads = np.concatenate(
            [_command_lead(group.velocity_response_time, period) for group in self.groups]
        ).astype(np.float64)

    def _centre(self) -> np.ndarray:
        return np.mean(stacked(self.groups, "position_ned"), axis=0)

    def neighbors_now(self, time: float) -> Neighbors | None:
        """The rule's neighbour lists if they were searched at ``time`` at the drones' true
        positions (a perfect radio), else None: the other stages reuse them."""
        return self.controller.neighbors if self._fresh(time) else None

    def searched_neighbors_now(self, time: float) -> tuple[Neighbors | None, np.ndarray | None]:
        """:meth:`neighbors_now` as searched, with the agent of each row and index (None:
        the agents' own numbering), not renumbered: (None, None) if not fresh."""
        return self.controller.searched_neighbors() if self._fresh(time) else (None, None)

    def close_links_now(
        self, time: float, distance: float
    ) -> tuple[Neighbors | None, np.ndarray | None]:
        """:meth:`searched_neighbors_now`, or lists holding at least every link shorter
        than ``distance`` [m] (≤ the rule's radius): what a collision count needs."""
        return self.controller.close_links(distance) if self._fresh(time) else (None, None)

    def _fresh(self, time: float) -> bool:
        radio = self.controller.communication
        perfect = (
            radio.packet_loss == 0
            and radio.delay_steps == 0
            and (radio.radio_range >= self.rule.neighbor_radius)
        )
        return perfect and self._sensed_at == time

    @property
    def neighbors_complete(self) -> bool:
        """Whether the rule's lists hold every pair closer than two collision radii."""
        rule = self.rule
        diameter = 2.0 * self.swarm.collision_radius
        return rule.max_neighbors is None and rule.neighbor_radius >= diameter

    def use_rule(self, rule: SwarmRule) -> None:
        """Fly the flock with another rule from the next tick on: a built-in one or your
        own (:class:`~aeroswarm.swarm.rule.SwarmRule`, e.g. written in NumPy)."""
        if not isinstance(rule, SwarmRule):
            raise ConfigError("rule: needs output, neighbor_radius, max_neighbors and command()")
        self.controller = SwarmController(
            rule,
            dt=self.controller.dt,
            dims=self.controller.dims,
            speed_max=self.controller.speed_max,
            acceleration_max=self.controller.acceleration_max,
            obstacles=self.controller.obstacles,
            objective=self.objective,
            communication=self.controller.communication,
            rng=self.controller.rng,
        )
        self.rule = rule
        self.gamma_agent = isinstance(rule, OlfatiSaber)

    # -- live steering ------------------------------------------------------------------

    def steer(self, heading_deg: float | None = None, speed: float | None = None) -> None:
        """Migrate along ``heading_deg`` (from north, clockwise) at ``speed`` [m/s]; either
        left out keeps its value. Ends goal mode."""
        current = np.array(self.objective.migration_velocity or (0.0, 0.0, 0.0))
        heading = math.radians(self.heading_deg if heading_deg is None else heading_deg)
        speed = float(np.linalg.norm(current[:2])) if speed is None else float(speed)
        if not (math.isfinite(speed) and speed >= 0):
            raise ConfigError(f"speed: must be a number ≥ 0 m/s (got {speed!r})")
        if self.target is not None or self.objective.goal_position is None:
            self.leader = self._centre()  # a fresh γ-agent from where the flock is
        self.target = None
        self.objective.set_migration(heading, speed, climb_rate=-current[2])
        self.objective.goal_position = tuple(self.leader) if self.gamma_agent else None

    @property
    def heading_deg(self) -> float:
        """Migration heading, from north clockwise [deg]."""
        velocity = self.objective.migration_velocity or (0.0, 0.0, 0.0)
        return math.degrees(math.atan2(velocity[1], velocity[0])) % 360.0

    @property
    def speed(self) -> float:
        """Migration speed, horizontal [m/s]."""
        velocity = self.objective.migration_velocity or (0.0, 0.0, 0.0)
        return math.hypot(velocity[0], velocity[1])

    @property
    def spacing(self) -> float:
        """The inter-agent distance the rule keeps [m]."""
        return float(self.rule.spacing)

    @spacing.setter
    def spacing(self, distance: float) -> None:
        if not hasattr(type(self.rule), "spacing"):
            raise ConfigError(f"spacing: the {self.swarm.algorithm} rule has no spacing")
        self.rule.spacing = float(distance)

    def go_to(self, north: float, east: float, altitude: float) -> None:
        """Goal mode: the flock travels to a point at ``swarm.objective.goal_speed`` and
        gathers there (the migration stops)."""
        self.target = np.array([north, east, -altitude], dtype=np.float64)
        if not np.isfinite(self.target).all():
            raise ConfigError(f"goal: must be finite numbers (got {north}, {east}, {altitude})")
        if not self.gamma_agent:
            self.objective.migration_velocity = None
            self.objective.goal_position = tuple(self.target)

    # -- the tick -----------------------------------------------------------------------

    def _move_gamma_agent(self, dt: float) -> None:
        objective = self.objective
        if self.target is not None:
            offset = self.target - self.leader
            distance = float(np.linalg.norm(offset))
            step = min(objective.goal_speed * dt, distance)
            velocity = offset / distance * objective.goal_speed if distance > step else 0 * offset
            self.leader += offset / distance * step if distance > 0 else 0.0
            objective.migration_velocity = tuple(velocity)
        elif objective.migration_velocity is not None:
            self.leader += np.array(objective.migration_velocity) * dt
        else:
            return  # free flocking
        objective.goal_position = tuple(self.leader)

    def __call__(self, sim: Simulation) -> None:
        if self.gamma_agent:
            self._move_gamma_agent(sim.time - self._last_time)
        self._last_time = sim.time
        positions = stacked(self.groups, "position_ned")
        velocities = stacked(self.groups, "velocity_ned")
        result = self.controller.step(positions, velocities)
        self._sensed_at = sim.time
        command = result.velocity_ned
        if self.rule.output == "acceleration":
            command = lead_command(
                velocities, result.acceleration_ned, self.leads, self.controller.speed_max
            )
        if self.swarm.dims == 2:
            command[:, 2] = PLANE_GAIN * (-self.plane - positions[:, 2])
        start = 0
        for group, adapter in zip(self.groups, self.adapters, strict=True):
            adapter.fly_velocity(group, command[start : start + group.n])
            start += group.n


def _command_lead(tau: np.ndarray, period: float) -> np.ndarray:
    """How far ahead a rule's acceleration a is put in the velocity command, v_c = v + a T.

    A drone whose velocity follows v_c with a first-order lag τ, v_c held over the swarm
    period Δt, changes its velocity by (v_c − v)(1 − e^(−Δt/τ)): T = Δt/(1 − e^(−Δt/τ))
    makes that a Δt, the change the rule asked for (T = Δt for τ = 0, ≈ τ + Δt/2 for a
    slow drone). Without it a lagging drone gets a fraction of the rule's acceleration.
    """
    ratio = period / np.maximum(tau, 1e-9)
    return np.where(tau > 0, period / -np.expm1(-ratio), period)


class CollisionWatch:
    """Counts drone–drone, drone–obstacle and drone–ground contacts as they happen."""

    name = "collisions"

    def __init__(
        self,
        stage: FlockingStage,
        obstacles: Obstacles | None,
        rate_hz: float,
        stop_at_first: bool = False,
    ) -> None:
        self.stage = stage
        self.groups = stage.groups
        self.rate_hz = rate_hz
        self.radius = stage.swarm.collision_radius
        self.obstacles = obstacles
        self.dims = stage.swarm.dims
        self.stop_at_first = stop_at_first
        self.pairs: set[tuple[int, int]] = set()
        self.obstacle_drones: set[int] = set()
        self.ground_drones: set[int] = set()
        self.first: dict | None = None

    def __call__(self, sim: Simulation) -> None:
        positions = stacked(self.groups, "position_ned")
        close, labels = None, None
        if self.stage.neighbors_complete:
            close, labels = self.stage.close_links_now(sim.time, 2.0 * self.radius)
        found = find_collisions(
            positions, self.radius, self.obstacles, self.dims, neighbors=close, labels=labels
        )
        new = {tuple(pair) for pair in found.drone_pairs.tolist()} - self.pairs
        hit = set(found.obstacle_hits[:, 0].tolist()) - self.obstacle_drones
        ground = set(found.ground.tolist()) - self.ground_drones
        if (new or hit or ground) and self.first is None:
            kind = "drone_drone" if new else ("obstacle" if hit else "ground")
            self.first = {"time": sim.time, "kind": kind}
            if self.stop_at_first:
                sim.request_stop()
        self.pairs |= new
        self.obstacle_drones |= hit
        self.ground_drones |= ground


class MetricsProbe:
    """Samples the swarm metrics into rows (one per sample) for metrics.csv.

    connectivity_hz: rate f of the λ₂ eigen-solve, at the first sample of each period
    k/f ≤ t < (k + 1)/f (None: every sample); the others repeat the last value in their
    ``connectivity`` column.
    """

    name = "metrics"

    def __init__(
        self,
        stage: FlockingStage,
        obstacles: Obstacles | None,
        rate_hz: float,
        rng: np.random.Generator,
        connectivity_hz: float | None = None,
    ) -> None:
        self.stage = stage
        self.obstacles = obstacles
        self.rate_hz = rate_hz
        self.rng = rng
        self.connectivity_hz = connectivity_hz
        self.rows: list[dict[str, float]] = []
        self._connectivity = (-1, math.nan)  # (period index, value) of the last λ₂

    def __call__(self, sim: Simulation) -> None:
        self.sample(sim.time)

    def sample(self, time: float, fresh: bool = False) -> None:
        """One row at ``time`` [s]; ``fresh``: λ₂ computed now whatever its rate."""
        stage = self.stage
        positions = stacked(stage.groups, "position_ned")
        velocities = stacked(stage.groups, "velocity_ned")
        rule, dims = stage.rule, stage.swarm.dims
        neighbors = stage.neighbors_now(time) or find_neighbors(
            positions, rule.neighbor_radius, max_neighbors=rule.max_neighbors, dims=dims
        )
        # λ₂ at the first sample in each period k/f ≤ t < (k + 1)/f; a tolerance of a
        # millionth of a period, as sample times are sums of physics steps.
        hz = self.connectivity_hz
        period = -1 if hz is None else math.floor(time * hz + 1e-6)
        last_period, last_value = self._connectivity
        due = fresh or hz is None or period > last_period
        metrics = swarm_metrics(
            positions,
            velocities,
            neighbors,
            collision_radius=stage.swarm.collision_radius,
            obstacles=self.obstacles,
            dims=dims,
            rng=self.rng,
            complete=stage.neighbors_complete,
            with_connectivity=due,
        )
        if due:
            self._connectivity = (period, metrics["connectivity"])
        else:
            metrics["connectivity"] = last_value
        self.rows.append({"time_s": time, **metrics})
