"""Path management (Beard & McLain 2012, ch. 11): waypoints in, one path per drone out.

Every drone flies its own waypoint list (a padded array (N, W, 3) NED with a count per
drone); its progress is two integers, the waypoint it flies to and the state of the
manager's state machine. Switching uses half-planes H(r, n) = {p : (p − r)ᵀ n ≥ 0}:

* ``lines``: fly w_{i−1} → w_i until H(w_i, n_i), n_i the unit bisector
  (q_{i−1} + q_i)/‖q_{i−1} + q_i‖;
* ``fillets`` of radius R: with ϱ = acos(−q_{i−1}ᵀ q_i), the line until
  H(w_i − (R/tan(ϱ/2)) q_{i−1}, q_{i−1}), then the orbit about
  c = w_i − (R/sin(ϱ/2)) (q_{i−1} − q_i)/‖q_{i−1} − q_i‖ with
  λ = sign(q_{i−1,n} q_{i,e} − q_{i−1,e} q_{i,n}) until H(w_i + (R/tan(ϱ/2)) q_i, q_i);
* ``dubins``: waypoints with courses, joined by Dubins paths of all six words or the
  four CSC ones (``dubins_words``), flown by :mod:`aeroswarm.guidance.dubins_route`.

Consecutive duplicate waypoints (zero-length legs) are dropped. Past the last waypoint
``end`` decides: ``hold`` (hover over it, or orbit it when ``hold_radius`` > 0, for
aircraft), ``loop`` (fly back to the first and start over) or ``continue`` (keep the
last leg's line, or the last course for Dubins, the seed's behaviour).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from numba import prange
from pydantic import Field

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, drone_loop, kernel
from aeroswarm.errors import ConfigError
from aeroswarm.guidance.dubins import DUBINS_DTYPE, WORD_SETS
from aeroswarm.guidance.dubins_route import start_pair, step_dubins, write_dubins_path
from aeroswarm.guidance.paths import empty_paths
from aeroswarm.guidance.route import (
    ENDS,
    K_ORBIT,
    LOOP_END,
    S_FILLET,
    S_HOLD,
    S_LINE,
    End,
    ManagerState,
    along,
    finish,
    set_line,
    set_orbit,
    unit,
)

Mode = Literal["lines", "fillets", "dubins"]
MODES: tuple[Mode, ...] = ("lines", "fillets", "dubins")
MINIMUM_WAYPOINTS = {"lines": 2, "fillets": 3, "dubins": 3}
DUPLICATE_DISTANCE = 1e-6  # m: consecutive waypoints closer than this are one
__all__ = ["ManagerState", "PathManager", "PathManagerConfig", "pad_waypoints"]


class PathManagerConfig(StrictModel):
    """How waypoints become paths."""

    mode: Mode = Field("lines", description="lines | fillets | dubins")
    radius: float = quantity(
        50.0, "m", "fillet or Dubins turn radius (fixed wing: ≥ V²/(g tan φ_max))", gt=0
    )
    end: End = Field("hold", description="after the last waypoint: hold | loop | continue")
    hold_radius: float = quantity(
        0.0, "m", "hold: 0 hovers over the last waypoint, > 0 orbits it (aircraft)", ge=0
    )
    dubins_words: Literal[WORD_SETS] = Field(
        "all", description="Dubins paths of all six words, or csc: the book's four"
    )


_LINES, _DUBINS = MODES.index("lines"), MODES.index("dubins")


# ---------------------------------------------------------------------------------------
# Kernels


@kernel(inline="always")
def _leg(w, a, b):
    """Unit direction from waypoint a to waypoint b of one drone's list ``w`` (W, 3)."""
    return unit(w[b, 0] - w[a, 0], w[b, 1] - w[a, 1], w[b, 2] - w[a, 2])


@kernel(inline="always")
def _fillet(w, prev, corner, nxt, radius):
    """Fillet at ``corner``: (straight?, switching distance R/tan(ϱ/2), centre, λ)."""
    an, ae, ad = _leg(w, prev, corner)
    bn, be, bd = _leg(w, corner, nxt)
    dn, de, dd = an - bn, ae - be, ad - bd
    gap = math.sqrt(dn * dn + de * de + dd * dd)
    if gap < 1e-9:
        return True, 0.0, 0.0, 0.0, 0.0, 1.0
    turn = math.acos(min(1.0, max(-1.0, -(an * bn + ae * be + ad * bd))))  # ϱ
    to_center = radius / math.sin(0.5 * turn) / gap
    c_n = w[corner, 0] - to_center * dn
    c_e = w[corner, 1] - to_center * de
    c_d = w[corner, 2] - to_center * dd
    direction = 1.0 if an * be - ae * bn >= 0.0 else -1.0
    return False, radius / math.tan(0.5 * turn), c_n, c_e, c_d, direction


@kernel(inline="always")
def _step_legs(p, w, speed, n, target, state, path, mode, end, radius, hold_radius):
    """One tick of the lines or fillets state machine; returns (target, state)."""
    prev = target - 1 if target > 0 else n - 1
    nxt = target + 1 if target + 1 < n else (0 if end == LOOP_END else -1)
    corner = w[target]
    qn, qe, qd = _leg(w, prev, target)
    if nxt < 0:  # the last leg
        if along(p, corner, (qn, qe, qd)) >= 0.0:
            return target, finish(end, corner, qn, qe, qd, speed[target], path, hold_radius)
    elif mode == _LINES:
        bn, be, bd = _leg(w, target, nxt)
        sn, se, sd = qn + bn, qe + be, qd + bd
        if sn * sn + se * se + sd * sd < 1e-18:  # turning straight back: no bisector
            sn, se, sd = qn, qe, qd
        if along(p, corner, (sn, se, sd)) >= 0.0:
            prev, target = target, nxt
    else:
        straight, d, cn, ce, cd, lam = _fillet(w, prev, target, nxt, radius)
        if straight:
            if along(p, corner, (qn, qe, qd)) >= 0.0:
                prev, target = target, nxt
        elif state == S_LINE:
            entry = (corner[0] - d * qn, corner[1] - d * qe, corner[2] - d * qd)
            if along(p, entry, (qn, qe, qd)) >= 0.0:
                state = S_FILLET
        else:
            bn, be, bd = _leg(w, target, nxt)
            exit_ = (corner[0] + d * bn, corner[1] + d * be, corner[2] + d * bd)
            if along(p, exit_, (bn, be, bd)) >= 0.0:
                prev, target, state = target, nxt, S_LINE
        if state == S_FILLET:
            set_orbit(path, K_ORBIT, cn, ce, cd, radius, lam, speed[target])
    if state == S_LINE:
        qn, qe, qd = _leg(w, prev, target)
        set_line(path, w[prev], qn, qe, qd, speed[target])
    return target, state


@drone_loop(PARALLEL_FROM_LIGHT)
def _manage_all(
    position, waypoints, courses, speeds, counts, index, state, dubins, paths, mode, end,
    radius, hold_radius, all_words,
):  # fmt: skip
    for i in prange(position.shape[0]):
        if state[i] >= S_HOLD:  # final
            continue
        if mode == _DUBINS:
            index[i], state[i] = step_dubins(
                position[i], waypoints[i], courses[i], speeds[i], counts[i], index[i],
                state[i], dubins[i], paths[i], end, radius, hold_radius, all_words,
            )  # fmt: skip
        else:
            index[i], state[i] = _step_legs(
                position[i], waypoints[i], speeds[i], counts[i], index[i], state[i], paths[i],
                mode, end, radius, hold_radius,
            )  # fmt: skip


@drone_loop(PARALLEL_FROM_LIGHT)
def _begin_all(waypoints, courses, speeds, index, state, dubins, paths, mode, radius, all_words):
    """Every drone on its first leg (Dubins: its first path w_0 → w_1)."""
    for i in prange(index.shape[0]):
        w = waypoints[i]
        index[i] = 1
        if mode == _DUBINS:
            state[i] = start_pair(w, courses[i], 0, 1, dubins[i], radius, all_words)
            write_dubins_path(state[i], dubins[i], paths[i], speeds[i, 1])
        else:
            state[i] = S_LINE
            qn, qe, qd = _leg(w, 0, 1)
            set_line(paths[i], w[0], qn, qe, qd, speeds[i, 1])


# ---------------------------------------------------------------------------------------
# Python side


def pad_waypoints(lists: list[Any], fill: float = math.nan) -> tuple[np.ndarray, np.ndarray]:
    """Ragged per-drone lists (W_i, ...) as one padded array (N, max W_i, ...) and counts."""
    arrays = [np.asarray(a, np.float64) for a in lists]
    counts = np.array([len(a) for a in arrays], np.int64)
    padded = np.full((len(arrays), max(counts, default=0), *arrays[0].shape[1:]), fill)
    for row, array in zip(padded, arrays, strict=True):
        row[: len(array)] = array
    return padded, counts


def _where(n_drones: int, drone: int) -> str:
    return f" for drone {drone}" if n_drones > 1 else ""


class PathManager:
    """Turns each drone's waypoints into the path it follows now, tick by tick.

    ``waypoints_ned`` (N, W, 3) [m] with ``counts`` (N,) valid rows per drone (default
    W); ``speed`` [m/s] scalar, (N,) or (N, W) per waypoint; ``courses`` (N, W) [rad]
    for ``dubins``. Call :meth:`update` every guidance tick with the positions; it
    returns :attr:`paths` (updated in place) for the path follower.
    """

    def __init__(
        self,
        waypoints_ned: Any,
        config: PathManagerConfig,
        speed: Any,
        counts: Any = None,
        courses: Any = None,
    ) -> None:
        waypoints = np.array(waypoints_ned, dtype=np.float64)
        if waypoints.ndim != 3 or waypoints.shape[2] != 3:
            raise ConfigError(f"waypoints: expected shape (N, W, 3), got {waypoints.shape}")
        n, width = waypoints.shape[:2]
        counts = np.full(n, width, np.int64) if counts is None else np.array(counts, np.int64)
        if counts.shape != (n,) or np.any((counts < 0) | (counts > width)):
            raise ConfigError(f"counts: need {n} numbers in 0…{width}")
        if config.mode == "dubins" and courses is None:
            raise ConfigError("courses: the Dubins mode needs a course at every waypoint")
        courses = np.zeros((n, width)) if courses is None else np.array(courses, np.float64)
        if courses.shape != (n, width):
            raise ConfigError(f"courses: expected shape ({n}, {width}), got {courses.shape}")
        speed = np.asarray(speed, np.float64)
        try:
            speeds = np.array(
                np.broadcast_to(speed[:, None] if speed.ndim == 1 else speed, (n, width))
            )
        except ValueError:
            raise ConfigError(
                f"speed: need one number, {n} (one per drone) or ({n}, {width}), got {speed.shape}"
            ) from None
        valid = np.arange(width) < counts[:, None]
        checked = [("waypoints", waypoints.sum(axis=2)), ("speed", speeds)]
        for name, values in checked + [("courses", courses)] * (config.mode == "dubins"):
            bad = valid & ~np.isfinite(values)
            if bad.any():
                drone, row = np.argwhere(bad)[0]
                raise ConfigError(f"{name}: waypoint {row}{_where(n, drone)} is not finite")
        if np.any(valid & (speeds < 0)):
            raise ConfigError("speed: must be ≥ 0")
        waypoints, courses, speeds, counts = self._drop_duplicates(
            waypoints, courses, speeds, counts, config
        )
        fewest = MINIMUM_WAYPOINTS[config.mode]
        if np.any(counts < fewest):
            drone = int(np.argmin(counts))
            raise ConfigError(
                f"waypoints: need at least {fewest} for {config.mode} "
                f"(got {counts[drone]}{_where(n, drone)})"
            )
        if config.mode == "fillets":
            self._check_turns(waypoints, counts, config.end == "loop")
        self.config = config
        self.waypoints_ned = waypoints  # (N, W, 3) m, each drone's list first, then padding
        self.courses = courses  # (N, W) rad
        self.speeds = speeds  # (N, W) m/s
        self.counts = counts  # (N,) waypoints per drone
        self.waypoint_index = np.ones(n, np.int64)  # (N,) the waypoint each drone flies to
        self.state = np.zeros(n, np.int64)  # (N,) a ManagerState
        self.paths = empty_paths(n)  # (N,) PATH_DTYPE records, the output
        self.dubins = np.zeros(n, DUBINS_DTYPE)  # (N,) each drone's current Dubins path
        self._mode = MODES.index(config.mode)
        self._end = ENDS.index(config.end)
        self.reset()

    @staticmethod
    def _drop_duplicates(waypoints, courses, speeds, counts, config):
        """Drop each waypoint equal to the one before it (Dubins: same course too) and,
        when looping, a last waypoint equal to the first: zero-length legs."""
        n, width = waypoints.shape[:2]

        def same(a, b, course_a, course_b):
            equal = np.linalg.norm(a - b, axis=-1) < DUPLICATE_DISTANCE
            if config.mode == "dubins":
                turn = (course_a - course_b + math.pi) % (2 * math.pi) - math.pi
                equal &= np.abs(turn) < 1e-9
            return equal

        drop = np.zeros((n, width), bool)
        drop[:, 1:] = same(waypoints[:, 1:], waypoints[:, :-1], courses[:, 1:], courses[:, :-1])
        if config.end == "loop":
            rows, last = np.arange(n), np.maximum(counts - 1, 0)
            closes = (counts > 1) & same(
                waypoints[rows, last], waypoints[:, 0], courses[rows, last], courses[:, 0]
            )
            drop[rows[closes], last[closes]] = True
        keep = (np.arange(width) < counts[:, None]) & ~drop
        order = np.argsort(~keep, axis=1, kind="stable")
        waypoints = np.take_along_axis(waypoints, order[:, :, None], axis=1)
        courses = np.take_along_axis(courses, order, axis=1)
        speeds = np.take_along_axis(speeds, order, axis=1)
        return waypoints, courses, speeds, keep.sum(axis=1)

    @staticmethod
    def _check_turns(waypoints, counts, loop):
        """A fillet cannot turn a drone straight back: reject reversals."""
        n, width = waypoints.shape[:2]
        for corner in range(width if loop else width - 1):
            prev = np.where(corner > 0, corner - 1, counts - 1)
            nxt = np.where(corner + 1 < counts, corner + 1, 0)
            inside = (corner < counts) & (loop | ((corner > 0) & (corner + 1 < counts)))
            rows = np.arange(n)
            a = waypoints[rows, corner] - waypoints[rows, prev]
            b = waypoints[rows, nxt] - waypoints[rows, corner]
            with np.errstate(invalid="ignore", divide="ignore"):
                cosine = np.einsum("ij,ij->i", a, b) / (
                    np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
                )
            back = inside & (cosine < -1.0 + 1e-9)
            if back.any():
                drone = int(np.flatnonzero(back)[0])
                raise ConfigError(
                    f"waypoints: waypoint {corner}{_where(n, drone)} turns straight back; "
                    "a fillet needs a turn below 180°"
                )

    @property
    def n(self) -> int:
        return len(self.counts)

    def reset(self) -> None:
        """Every drone back to its first leg."""
        _begin_all(
            self.n,
            self.waypoints_ned,
            self.courses,
            self.speeds,
            self.waypoint_index,
            self.state,
            self.dubins,
            self.paths,
            self._mode,
            self.config.radius,
            self.config.dubins_words == "all",
        )

    def update(self, position_ned: np.ndarray) -> np.ndarray:
        """Advance each drone's route from its position (N, 3) NED; returns :attr:`paths`,
        (N,) records of :data:`~aeroswarm.guidance.paths.PATH_DTYPE`, updated in place."""
        _manage_all(
            self.n,
            np.require(position_ned, np.float64, ("C", "W")),
            self.waypoints_ned,
            self.courses,
            self.speeds,
            self.counts,
            self.waypoint_index,
            self.state,
            self.dubins,
            self.paths,
            self._mode,
            self._end,
            self.config.radius,
            self.config.hold_radius,
            self.config.dubins_words == "all",
        )
        return self.paths
