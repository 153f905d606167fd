"""How the stages that steer any vehicle command aircraft.

A flock's velocity command becomes an airspeed within a band around the cruise speed,
the course of its horizontal part and an altitude a little ahead of its climb; a path
follower's course, altitude and speed are flown as they are; a low battery glides the
aircraft down along its course.
"""

from __future__ import annotations

import numpy as np

from aeroswarm.vehicles.fixed_wing.commands import COURSE
from aeroswarm.vehicles.group import VehicleGroup

ALTITUDE_LOOKAHEAD = 2.0  # s: a velocity command's climb becomes h_c = h − v_d T
AIRSPEED_BAND = (0.8, 1.25)  # fractions of the cruise airspeed a velocity command may ask


class AircraftAdapter:
    """Aircraft fly a course, an altitude and an airspeed (``cruise_airspeed`` of the group)."""

    mode = "course"

    def fly_velocity(self, group: VehicleGroup, velocity_ned: np.ndarray) -> None:
        cruise = group.cruise_airspeed
        command = group.command
        command.airspeed[:] = np.clip(
            np.linalg.norm(velocity_ned[:, :2], axis=1),
            AIRSPEED_BAND[0] * cruise,
            AIRSPEED_BAND[1] * cruise,
        )
        command.course[:] = np.arctan2(velocity_ned[:, 1], velocity_ned[:, 0])
        command.altitude[:] = -group.position_ned[:, 2] - velocity_ned[:, 2] * ALTITUDE_LOOKAHEAD

    def fly_path(self, group: VehicleGroup, guidance: np.ndarray, speed: np.ndarray) -> None:
        command = group.command
        # The l1 law banks through the feed-forward alone: the course loop holds.
        command.course[:] = np.where(guidance["course_loop"], guidance["course"], group.course)
        command.altitude[:] = guidance["altitude"]
        command.airspeed[:] = speed
        command.roll_feedforward[:] = guidance["roll_feedforward"]

    def descend(
        self, group: VehicleGroup, rows: np.ndarray, target_down: np.ndarray, hold_ne: np.ndarray,
        speed: float,
    ) -> None:  # fmt: skip
        """Glide down along the course (the surfaces mode cannot be commanded down)."""
        if group.mode is COURSE:
            group.command.altitude[rows] = -target_down
