"""The guidance stage: each group's path manager (optional) and path follower.

Every tick a :class:`Route` (one per group) advances its manager along the waypoints,
follows the current line or orbit (:func:`~aeroswarm.guidance.follow_paths`) and hands
the follower's command to the group through its kind's adapter (hovering vehicles fly
its velocity and face their way; aircraft its course, altitude and airspeed). A drone
has *reached* its goal when its manager has flown the route and it is within
``guidance.goal_radius`` of its last waypoint; with ``guidance.stop_at_goal`` the run
ends when every drone of every route has. Each group records
``guidance/cross_track_error`` [m].
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from aeroswarm.guidance import COMMAND_DTYPE, ManagerState, PathManager, follow_paths
from aeroswarm.guidance.config import GuidanceConfig
from aeroswarm.vehicles.kinds import vehicle_kind

if TYPE_CHECKING:
    from aeroswarm.core.simulation import Simulation
    from aeroswarm.vehicles.group import VehicleGroup

REACHED = int(ManagerState.HOLD)  # this state and those after it: the route is flown


class Route:
    """The paths of one group: fixed ones (``paths``), or those its ``manager`` makes."""

    def __init__(
        self,
        group: VehicleGroup,
        guidance: GuidanceConfig,
        manager: PathManager | None = None,
        paths: np.ndarray | None = None,
    ) -> None:
        self.group = group
        self.guidance = guidance
        self.manager = manager
        self.paths = paths if paths is not None else manager.paths
        self.adapter = vehicle_kind(group.kind).adapter
        self.follower = guidance.follower.records(group.n)
        self.follower["velocity_time_constant"] = group.velocity_response_time
        self.output = np.zeros(group.n, COMMAND_DTYPE)
        self.cross_track_error = np.zeros(group.n)
        self.reached_time = np.full(group.n, np.nan)
        self.reached_distance = np.full(group.n, np.nan)
        group.add_record_field("guidance/cross_track_error", self.cross_track_error)

    def fly(self, time: float, gravity: float) -> bool:
        """One guidance tick at ``time``; True when some drone reached its goal now."""
        group, output = self.group, self.output
        position = group.position_ned
        if self.manager is not None:
            self.manager.update(position)
        follow_paths(self.paths, position, group.course, self.follower, out=output,
                     gravity=gravity, ground_velocity=group.velocity_ned)  # fmt: skip
        self.adapter.fly_path(group, output, self.paths["speed"])
        self.cross_track_error[:] = output["cross_track_error"]
        if self.manager is None:
            return False
        manager = self.manager
        last = manager.waypoints_ned[np.arange(group.n), manager.counts - 1]
        distance = np.linalg.norm(position - last, axis=1)
        done = (manager.state >= REACHED) & (distance <= self.guidance.goal_radius)
        done &= np.isnan(self.reached_time)
        self.reached_time[done] = time
        self.reached_distance[done] = distance[done]
        return bool(done.any())

    @property
    def finished(self) -> bool:
        """Every drone has flown its route (crashed ones never do)."""
        return bool(np.all(np.isfinite(self.reached_time)))


class GuidanceStage:
    """The routes of every group, at ``rate_hz``."""

    name = "guidance"

    def __init__(self, routes: list[Route], rate_hz: float, gravity: float) -> None:
        self.routes = routes
        self.rate_hz = rate_hz
        self.gravity = gravity

    def __call__(self, sim: Simulation) -> None:
        for route in self.routes:
            reached = route.fly(sim.time, self.gravity)
            if reached and route.guidance.stop_at_goal and self.finished:
                sim.request_stop()

    @property
    def finished(self) -> bool:
        """Every route is flown."""
        return all(route.finished for route in self.routes)
