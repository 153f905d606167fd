"""Path following (Beard & McLain 2012, ch. 10): course, altitude and velocity commands.

Each drone follows its own path (a record of :data:`~aeroswarm.guidance.paths.PATH_DTYPE`):

* straight line through r along unit q: χ_q = atan2(q_e, q_n) unwrapped to
  within π of the course χ, cross-track error e_py = −sin χ_q (p_n − r_n) + cos χ_q (p_e − r_e)
  (positive right of the line), χ_c = χ_q − χ_∞ (2/π) atan(k_path e_py), and
  h_c = −r_d − s q_d / √(q_n² + q_e²) with s the horizontal distance travelled
  along the line, signed here so that the command also holds behind r (the book's
  √(s_n² + s_e²) drops the sign);
* orbit with centre c, radius ρ, direction λ: d the horizontal distance to c,
  φ = atan2(p_e − c_e, p_n − c_n) unwrapped to within π of χ,
  χ_c = φ + λ (π/2 + atan(k_orbit (d − ρ)/ρ)), h_c = −c_d, and the roll
  feed-forward of a coordinated turn in still air, φ_ff = λ atan(V²/(g ρ)), with
  V the path's speed; the cross-track error is d − ρ;
* hover (multirotors): hold the point c, heading along q.

Fixed-wing aircraft take (χ_c, h_c, φ_ff) and the path speed as airspeed command. A
multirotor takes the velocity command: horizontal speed V |q_h| along χ_c (V on an
orbit), and a down speed V q_d (the line's climb, fed forward) − k_h (h_c − h), clipped
to ±v_climb. A vertical line or a held point is approached at min(V, k_hover d).

``law: l1`` replaces the course of lines and orbits by the nonlinear guidance law of
Park, Deyst & How (2004), as PX4 and ArduPilot fly it: a reference point on the path
at the distance L1 = ζ T V / π ahead (T ``l1_period``, ζ ``l1_damping``, V the path's
speed; on a line the point √(L1² − e²) ahead of the foot of the perpendicular, or the
foot itself when |e| ≥ L1; on an orbit where the circle of radius L1 about the drone
cuts it, ahead in its direction), η the angle from the course over ground to the
point (within ±90°), and the lateral acceleration a = 4ζ² V_g² sin η / L1 (V_g the
ground speed). With ζ = 1/√2 (the default; Park's gain 4ζ² = 2) the acceleration on a
circle flown along its tangent is V_g²/ρ exactly (another ζ flies it a little off the
radius). An aircraft banks for it, φ_ff = atan(a/g), its course loop held at
its present course so that it adds nothing (``course_loop`` False); on a circle this is
the bank of its turn at the ground speed (so wind is accounted for), where the book
feeds forward the still-air one. A multirotor turns its velocity at the same rate: its
velocity loop, a first-order lag of time constant τ (the autopilot's
``velocity_response_time``), does that when the command leads the velocity by
atan(τ a / V) (from rest, when its velocity has no direction yet, it flies straight
at the point).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import prange
from pydantic import Field

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, drone_loop, kernel
from aeroswarm.guidance.paths import PathKind

_LINE = int(PathKind.LINE)
_ORBIT = int(PathKind.ORBIT)
_TWO_PI = 2.0 * math.pi
LAWS = ("book", "l1")
_L1 = LAWS.index("l1")
_MOVING = 0.1  # l1: below this share of the path speed, the velocity's direction is unknown


class PathFollowerParameters(StrictModel):
    """Gains of the path follower (defaults inside the book's ranges)."""

    course_at_infinity_deg: float = quantity(
        60.0, "deg", "χ∞: approach angle to a line far from it", gt=0, le=90
    )
    line_gain: float = quantity(
        0.05, "1/m", "k_path: how fast the approach angle shrinks near a line", gt=0
    )
    orbit_gain: float = quantity(2.0, "-", "k_orbit: gain on the relative radius error", gt=0)
    altitude_gain: float = quantity(
        1.0, "1/s", "multirotors: climb rate per metre of altitude error", gt=0
    )
    climb_rate_max: float = quantity(3.0, "m/s", "multirotors: largest climb or sink rate", gt=0)
    hover_gain: float = quantity(
        0.5, "1/s", "multirotors: speed per metre towards a held point or vertical line", gt=0
    )
    law: Literal[LAWS] = Field(
        "book", description="book (the vector fields of ch. 10) | l1 (Park, Deyst & How 2004)"
    )
    l1_period: float = quantity(
        2.0, "s", "l1: period T of the approach (L1 = ζ T V / π); aircraft: 6 s", gt=0
    )
    l1_damping: float = quantity(
        0.7071, "-", "l1: damping ζ (1/√2: Park's gain 4ζ² = 2, which flies a circle exactly)",
        gt=0, le=2,
    )  # fmt: skip

    def records(self, n: int) -> np.ndarray:
        """The parameters as ``n`` records of :data:`FOLLOWER_DTYPE` (angles in radians)."""
        records = np.zeros(n, FOLLOWER_DTYPE)
        records["course_at_infinity"] = math.radians(self.course_at_infinity_deg)
        records["law"] = LAWS.index(self.law)
        for name in FOLLOWER_DTYPE.names:
            if name not in ("course_at_infinity", "law", "velocity_time_constant"):
                records[name] = getattr(self, name)
        return records


FOLLOWER_DTYPE = np.dtype(
    [
        ("course_at_infinity", np.float64),  # rad
        ("line_gain", np.float64),  # 1/m
        ("orbit_gain", np.float64),  # -
        ("altitude_gain", np.float64),  # 1/s
        ("climb_rate_max", np.float64),  # m/s
        ("hover_gain", np.float64),  # 1/s
        ("law", np.int64),  # index into LAWS
        ("l1_period", np.float64),  # s
        ("l1_damping", np.float64),  # -
        ("velocity_time_constant", np.float64),  # s, τ of a multirotor's velocity loop (l1)
    ]
)
"""Per-drone follower parameters: one record per drone, so a swarm can be heterogeneous."""


COMMAND_DTYPE = np.dtype(
    [
        ("course", np.float64),  # rad, χ_c, within π of the drone's course (not wrapped)
        ("altitude", np.float64),  # m, h_c
        ("roll_feedforward", np.float64),  # rad, φ_ff (orbits; 0 otherwise)
        ("velocity_ned", np.float64, (3,)),  # m/s, the multirotor velocity command
        ("cross_track_error", np.float64),  # m: e_py (lines), d − ρ (orbits), distance (hover)
        ("course_loop", np.bool_),  # False: φ_ff is the whole lateral command (l1), hold χ
    ]
)
"""What the follower commands, one record per drone (``command["velocity_ned"]`` is (N, 3))."""


@kernel(inline="always")
def _near(angle, reference):
    """``angle`` plus the multiple of 2π that brings it within π of ``reference``."""
    return angle + _TWO_PI * math.floor((reference - angle) / _TWO_PI + 0.5)


@kernel(inline="always")
def _l1(path, n, e, chi, v, v_n, v_e, p, gravity):
    """The L1 law on a line or an orbit (see the module's docstring): the roll
    feed-forward [rad] and the bearing of the multirotor's velocity command [rad]."""
    l1 = max(p.l1_damping * p.l1_period * v / math.pi, 1e-3)
    if path.kind == _LINE:
        q_n, q_e = path.line_direction[0], path.line_direction[1]
        q_h = math.sqrt(q_n * q_n + q_e * q_e)
        q_n, q_e = q_n / q_h, q_e / q_h
        en, ee = n - path.line_origin[0], e - path.line_origin[1]
        error = -q_e * en + q_n * ee  # right of the line
        ahead = math.sqrt(l1 * l1 - error * error) if abs(error) < l1 else 0.0
        target_n = n + q_e * error + ahead * q_n  # foot of the perpendicular, then ahead
        target_e = e - q_n * error + ahead * q_e
    else:
        rho, lam = path.orbit_radius, path.orbit_direction
        dn, de = n - path.orbit_center[0], e - path.orbit_center[1]
        distance = math.sqrt(dn * dn + de * de)
        phi = math.atan2(de, dn)
        if abs(distance - rho) < l1 < distance + rho:  # the two circles cut
            cosine = (distance * distance + rho * rho - l1 * l1) / (2.0 * distance * rho)
            phi += lam * math.acos(min(1.0, max(-1.0, cosine)))
        elif distance + rho <= l1:  # the whole orbit within L1: a quarter turn ahead
            phi += lam * 0.5 * math.pi
        target_n = path.orbit_center[0] + rho * math.cos(phi)
        target_e = path.orbit_center[1] + rho * math.sin(phi)
    bearing = _near(math.atan2(target_e - e, target_n - n), chi)
    ground_speed = math.sqrt(v_n * v_n + v_e * v_e)
    track = _near(math.atan2(v_e, v_n), chi) if ground_speed > _MOVING * v else bearing
    eta = min(0.5 * math.pi, max(-0.5 * math.pi, bearing - track))
    gain = 4.0 * p.l1_damping**2 * math.sin(eta) / l1
    roll = math.atan(gain * ground_speed * ground_speed / gravity)
    # A velocity loop of time constant τ turns the velocity at the L1 rate when its
    # command leads the velocity by atan(τ a / V), a = 4ζ² V² sin η / L1.
    return roll, track + math.atan(p.velocity_time_constant * gain * v)


@kernel(inline="always")
def _follow_one(path, n, e, d, chi, v_n, v_e, p, gravity, out):
    """Commands ``out`` (a record) for one drone at (n, e, d) with course χ [rad] and
    horizontal velocity over ground (v_n, v_e) [m/s] on ``path``."""
    v = path.speed
    q_n, q_e, q_d = path.line_direction[0], path.line_direction[1], path.line_direction[2]
    q_h = math.sqrt(q_n * q_n + q_e * q_e)
    roll = 0.0
    climb_ff = 0.0
    horizontal_speed = v
    if path.kind == _LINE:
        en, ee = n - path.line_origin[0], e - path.line_origin[1]
        climb_ff = v * q_d
        if q_h > 1e-9:
            chi_q = _near(math.atan2(q_e, q_n), chi)
            error = -math.sin(chi_q) * en + math.cos(chi_q) * ee
            chi_c = chi_q - p.course_at_infinity * (2.0 / math.pi) * math.atan(p.line_gain * error)
            along = (en * q_n + ee * q_e) / q_h
            altitude = -path.line_origin[2] - along * q_d / q_h
            horizontal_speed = v * q_h
        else:  # a vertical line: hold its axis, climb along it
            error = math.sqrt(en * en + ee * ee)
            chi_c = _near(math.atan2(-ee, -en), chi) if error > 0.0 else chi
            altitude = -d
            horizontal_speed = min(v, p.hover_gain * error)
        bearing = chi_c
    elif path.kind == _ORBIT:
        rho, lam = path.orbit_radius, path.orbit_direction
        dn, de = n - path.orbit_center[0], e - path.orbit_center[1]
        distance = math.sqrt(dn * dn + de * de)
        phi = _near(math.atan2(de, dn), chi)
        chi_c = phi + lam * (0.5 * math.pi + math.atan(p.orbit_gain * (distance - rho) / rho))
        altitude = -path.orbit_center[2]
        roll = lam * math.atan(v * v / (gravity * rho))
        error = distance - rho
        bearing = chi_c
    else:  # hover over orbit_center
        dn, de = path.orbit_center[0] - n, path.orbit_center[1] - e
        error = math.sqrt(dn * dn + de * de)
        chi_c = _near(math.atan2(q_e, q_n), chi) if q_h > 0.0 else chi
        altitude = -path.orbit_center[2]
        horizontal_speed = min(v, p.hover_gain * error)
        bearing = math.atan2(de, dn)
    course_loop = True
    if p.law == _L1 and (path.kind == _ORBIT or (path.kind == _LINE and q_h > 1e-9)):
        roll, bearing = _l1(path, n, e, chi, v, v_n, v_e, p, gravity)
        chi_c, course_loop = bearing, False
    down = climb_ff - p.altitude_gain * (altitude + d)
    out.course = chi_c
    out.altitude = altitude
    out.roll_feedforward = roll
    out.velocity_ned[0] = horizontal_speed * math.cos(bearing)
    out.velocity_ned[1] = horizontal_speed * math.sin(bearing)
    out.velocity_ned[2] = min(max(down, -p.climb_rate_max), p.climb_rate_max)
    out.cross_track_error = error
    out.course_loop = course_loop


@drone_loop(PARALLEL_FROM_LIGHT)
def _follow_all(paths, position, course, velocity, parameters, gravity, out):
    for i in prange(position.shape[0]):
        _follow_one(
            paths[i], position[i, 0], position[i, 1], position[i, 2], course[i],
            velocity[i, 0], velocity[i, 1], parameters[i], gravity, out[i],
        )  # fmt: skip


def follow_paths(
    paths: np.ndarray,
    position_ned: np.ndarray,
    course: np.ndarray,
    parameters: np.ndarray,
    out: np.ndarray | None = None,
    gravity: float = 9.81,
    ground_velocity: np.ndarray | None = None,
) -> np.ndarray:
    """Commands (N,) records of :data:`COMMAND_DTYPE` for N drones following their paths.

    ``paths`` (N,) records of :data:`~aeroswarm.guidance.paths.PATH_DTYPE`;
    ``position_ned`` (N, 3) [m]; ``course`` (N,) [rad], the course over ground (the
    heading for a multirotor), used to unwrap the commanded course; ``parameters`` (N,)
    records of :data:`FOLLOWER_DTYPE` (:meth:`PathFollowerParameters.records`);
    ``out`` is filled in place if given (no allocation per tick); ``ground_velocity``
    (N, ≥ 2) [m/s] north and east over ground, which the ``l1`` law needs (default:
    each path's speed along ``course``).
    """
    n = len(position_ned)
    out = np.zeros(n, COMMAND_DTYPE) if out is None else out
    if ground_velocity is None:
        speed = paths["speed"]
        ground_velocity = np.column_stack([speed * np.cos(course), speed * np.sin(course)])
    velocity = np.require(np.asarray(ground_velocity)[:, :2], np.float64, ("C", "W"))
    _follow_all(n, paths, position_ned, course, velocity, parameters, float(gravity), out)
    return out
