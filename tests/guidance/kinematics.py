"""Kinematic vehicles for the guidance tests: the simplest models a follower must fly.

* :class:`Multirotor`: a point whose velocity follows the velocity command through a
  first-order lag, v̇ = (v_c − v)/τ; its heading is the commanded course.
* :class:`FixedWing`: a coordinated-turn unicycle at constant airspeed V (no wind): the
  course follows a first-order response plus the roll feed-forward of the lateral
  autopilot, χ̇ = (χ_c − χ)/τ_χ + (g/V) tan φ_ff, bounded by the turn rate of the
  largest bank angle, (g/V) tan φ_max (the coordinated-turn model of Beard & McLain 2012, ch. 9);
  altitude ḣ = (h_c − h)/τ_h, bounded climb rate. With a steady ``wind_ne`` the state
  is the heading ψ, the course over ground χ = ∠(V (cos ψ, sin ψ) + w) is what the
  follower sees, and the lag acts on χ_c − χ. A command with ``course_loop`` False
  (the l1 law) holds the course loop, as the aircraft's adapter does.
"""

from __future__ import annotations

import math

import numpy as np

from aeroswarm.guidance.path_follower import COMMAND_DTYPE, PathFollowerParameters, follow_paths

GRAVITY = 9.81


class Multirotor:
    def __init__(self, position_ned, time_constant: float = 0.3):
        self.position_ned = np.array(position_ned, dtype=np.float64).reshape(-1, 3)
        self.velocity_ned = np.zeros_like(self.position_ned)
        self.course = np.zeros(len(self.position_ned))
        self.time_constant = time_constant

    def step(self, command: np.ndarray, dt: float) -> None:
        self.velocity_ned += (command["velocity_ned"] - self.velocity_ned) * (
            dt / self.time_constant
        )
        self.position_ned += self.velocity_ned * dt
        self.course[:] = command["course"]


class FixedWing:
    def __init__(
        self,
        position_ned,
        course,
        airspeed: float = 25.0,
        course_time_constant: float = 1.0,
        altitude_time_constant: float = 2.0,
        bank_max_deg: float = 45.0,
        climb_max: float = 5.0,
        wind_ne: tuple[float, float] = (0.0, 0.0),
    ):
        self.position_ned = np.array(position_ned, dtype=np.float64).reshape(-1, 3)
        self.heading = np.broadcast_to(
            np.asarray(course, np.float64), len(self.position_ned)
        ).copy()
        self.wind_ne = np.asarray(wind_ne, np.float64)
        self.airspeed = airspeed
        self.course_time_constant = course_time_constant
        self.altitude_time_constant = altitude_time_constant
        self.turn_rate_max = GRAVITY / airspeed * math.tan(math.radians(bank_max_deg))
        self.climb_max = climb_max

    @property
    def ground_velocity(self) -> np.ndarray:
        """(N, 2) north and east speed over ground [m/s]."""
        air = self.airspeed * np.column_stack([np.cos(self.heading), np.sin(self.heading)])
        return air + self.wind_ne

    @property
    def course(self) -> np.ndarray:
        """Course over ground χ (N,) [rad], unwrapped next to the heading."""
        if not self.wind_ne.any():
            return self.heading
        velocity = self.ground_velocity
        track = np.arctan2(velocity[:, 1], velocity[:, 0])
        return track + 2 * np.pi * np.round((self.heading - track) / (2 * np.pi))

    def step(self, command: np.ndarray, dt: float) -> None:
        course = self.course
        course_c = np.where(command["course_loop"], command["course"], course)
        rate = (course_c - course) / self.course_time_constant
        rate += GRAVITY / self.airspeed * np.tan(command["roll_feedforward"])
        self.heading += np.clip(rate, -self.turn_rate_max, self.turn_rate_max) * dt
        altitude = -self.position_ned[:, 2]
        climb = (command["altitude"] - altitude) / self.altitude_time_constant
        climb = np.clip(climb, -self.climb_max, self.climb_max)
        self.position_ned[:, :2] += self.ground_velocity * dt
        self.position_ned[:, 2] -= climb * dt


def fly(vehicle, paths_of, seconds: float, dt: float = 0.02, parameters=None):
    """Fly ``vehicle`` for ``seconds``; ``paths_of(position_ned)`` gives the paths each
    tick (a constant path or a manager's update). Returns the positions (T, N, 3) and
    the cross-track errors (T, N) after each tick."""
    n = len(vehicle.position_ned)
    records = (parameters or PathFollowerParameters()).records(n)
    records["velocity_time_constant"] = getattr(vehicle, "time_constant", 0.0)
    command = np.zeros(n, COMMAND_DTYPE)
    track, errors = [], []
    for _ in range(round(seconds / dt)):
        paths = paths_of(vehicle.position_ned)
        moving = (
            vehicle.velocity_ned if isinstance(vehicle, Multirotor) else vehicle.ground_velocity
        )
        follow_paths(paths, vehicle.position_ned, vehicle.course, records, out=command,
                     ground_velocity=moving)  # fmt: skip
        vehicle.step(command, dt)
        track.append(vehicle.position_ned.copy())
        errors.append(command["cross_track_error"].copy())
    return np.array(track), np.array(errors)
