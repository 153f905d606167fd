"""Dubins paths: the shortest path of bounded curvature between two poses.

From (p_s, χ_s) to (p_e, χ_e) with turn radius R, the shortest path is one of six words
(Dubins 1957): four circle–line–circle (CSC) words RSR, RSL, LSR, LSL and two
circle–circle–circle (CCC) words RLR, LRL, the latter shorter only when the end
circles are less than 4R apart. ``words="all"`` (the default) tries all six,
``words="csc"`` the book's four (Beard & McLain 2012, ch. 11, findDubinsParameters).

Each end has a right (clockwise, λ = +1) and a left (λ = −1) circle,
c = p + R (cos(χ + λπ/2), sin(χ + λπ/2)); a point at polar angle θ about a centre is
flown at course χ = θ + λπ/2. With ℓ and ϑ the distance and the course from c_s to c_e:

* same turn (RSR, LSL): the outer tangent, line course ψ = ϑ, line length ℓ;
* opposite turns (RSL, LSR): the inner tangent, ψ = ϑ + λ_s asin(2R/ℓ), line length
  √(ℓ² − 4R²), possible only if ℓ ≥ 2R;
* CCC (λ_s = λ_e = −λ_m), possible only if 0 < ℓ ≤ 4R: the middle circle touches both
  end circles, its centre c_m = c_s + (ℓ/2) u ± √(4R² − ℓ²/4) u⊥ (u the unit vector
  c_s → c_e; both sides are tried), and the circles touch at z₁ = (c_s + c_m)/2 and
  z₂ = (c_m + c_e)/2.

The arcs sweep ⟨λ (χ_out − χ_in)⟩ on each circle, ⟨·⟩ wrapped to [0, 2π) (an arc within
1e-9 rad of a full turn is a zero arc), which is the book's algorithm rearranged. A
CSC path leaves the start circle at z₁ = c_s + R (cos(ψ − λ_s π/2), sin(ψ − λ_s π/2))
and joins the end circle at z₂ likewise on c_e; z₃ = p_e with q₃ = (cos χ_e, sin χ_e,
0). q₁ and q₂ are the directions of flight at z₁ and z₂ (for CSC both the unit vector
z₁ → z₂), which the path manager's half-planes use.

The geometry is planar. The start circle is flown at the start's altitude and the end
circle at the end's, so a CSC line carries the climb (q₁ has a down component) and a
CCC path climbs where it enters its middle circle, which is flown at the end's
altitude; lengths are horizontal.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import prange

from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, drone_loop, kernel
from aeroswarm.errors import ConfigError

WORDS = ("RSR", "RSL", "LSR", "LSL", "RLR", "LRL")
"""Names of the words, indexed by the ``word`` field of :data:`DUBINS_DTYPE`."""

WORD_SETS = ("all", "csc")
"""``words`` of :func:`dubins_paths` (and ``guidance.dubins_words``): all six, or CSC only."""

CCC_FIRST = 4  # WORDS[4:] are the CCC words

FULL_TURN_TOLERANCE = 1e-9  # rad: an arc this close to 2π is taken as no arc
_TWO_PI = 2.0 * math.pi


DUBINS_DTYPE = np.dtype(
    [
        ("length", np.float64),  # m, horizontal: R·(start_arc + end_arc) + line_length
        ("word", np.int64),  # index into WORDS
        ("radius", np.float64),  # m
        ("start_center", np.float64, (3,)),  # NED, at the start's altitude
        ("start_direction", np.float64),  # +1 clockwise (right), −1 left
        ("start_arc", np.float64),  # rad swept on the start circle, [0, 2π)
        ("end_center", np.float64, (3,)),  # NED, at the end's altitude
        ("end_direction", np.float64),  # ±1
        ("end_arc", np.float64),  # rad swept on the end circle, [0, 2π)
        ("line_length", np.float64),  # m, horizontal (0 for CCC)
        ("z1", np.float64, (3,)),  # leaves the start circle
        ("q1", np.float64, (3,)),  # unit, direction of flight at z1 (CSC: of the line)
        ("z2", np.float64, (3,)),  # joins the end circle
        ("z3", np.float64, (3,)),  # the end point p_e
        ("q3", np.float64, (3,)),  # unit, the end course (cos χ_e, sin χ_e, 0)
        ("q2", np.float64, (3,)),  # unit, direction of flight at z2 (CSC: q1)
        ("middle_center", np.float64, (3,)),  # CCC: NED, at the end's altitude
        ("middle_direction", np.float64),  # CCC: ±1 (−start_direction); CSC: 0
        ("middle_arc", np.float64),  # CCC: rad swept on the middle circle; CSC: 0
    ]
)
"""One Dubins path per record (``paths["z1"]`` is (M, 3))."""


@kernel(inline="always")
def _wrap(angle):
    """Angle wrapped to [0, 2π), with a near-full turn taken as 0."""
    wrapped = angle % _TWO_PI
    return 0.0 if wrapped > _TWO_PI - FULL_TURN_TOLERANCE else wrapped


@kernel(inline="always")
def _circle(p_n, p_e, course, direction, radius):
    """Centre (n, e) of the turn circle of direction ±1 through p at ``course``."""
    return (
        p_n + radius * math.cos(course + direction * 0.5 * math.pi),
        p_e + radius * math.sin(course + direction * 0.5 * math.pi),
    )


@kernel(inline="always")
def _ccc(cs_n, cs_e, ce_n, ce_e, chi_s, chi_e, lam, side, radius):
    """The CCC word turning ``lam`` at both ends (RLR: +1) with its middle circle on
    ``side`` (±1) of c_s → c_e: (length, middle centre n, e, χ at z₁, χ at z₂, the three
    arcs); length inf if the end circles are 4R or more apart."""
    dn, de = ce_n - cs_n, ce_e - cs_e
    distance = math.hypot(dn, de)
    if distance <= 0.0 or distance > 4.0 * radius:
        return math.inf, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    un, ue = dn / distance, de / distance
    offset = side * math.sqrt(max(4.0 * radius * radius - 0.25 * distance * distance, 0.0))
    cm_n = cs_n + 0.5 * distance * un - offset * ue
    cm_e = cs_e + 0.5 * distance * ue + offset * un
    # z1 is the middle of c_s c_m, z2 of c_m c_e; χ = θ + λπ/2 on a circle turning λ.
    chi_1 = math.atan2(cm_e - cs_e, cm_n - cs_n) + lam * 0.5 * math.pi
    chi_2 = math.atan2(ce_e - cm_e, ce_n - cm_n) - lam * 0.5 * math.pi
    arc_s = _wrap(lam * (chi_1 - chi_s))
    arc_m = _wrap(-lam * (chi_2 - chi_1))
    arc_e = _wrap(lam * (chi_e - chi_2))
    length = radius * (arc_s + arc_m + arc_e)
    return length, cm_n, cm_e, chi_1, chi_2, arc_s, arc_m, arc_e


@kernel(inline="always")
def _write_ccc(path, ps_d, pe_d, word, lam, cs, ce, cm_n, cm_e, chi_1, chi_2, arcs, radius):
    """Store the CCC word's geometry in the record ``path``."""
    path.word, path.start_direction, path.end_direction, path.middle_direction = (
        word,
        lam,
        lam,
        -lam,
    )
    path.start_arc, path.middle_arc, path.end_arc = arcs
    path.line_length = 0.0
    path.start_center[0], path.start_center[1], path.start_center[2] = cs[0], cs[1], ps_d
    path.end_center[0], path.end_center[1], path.end_center[2] = ce[0], ce[1], pe_d
    path.middle_center[0], path.middle_center[1], path.middle_center[2] = cm_n, cm_e, pe_d
    path.z1[0], path.z1[1], path.z1[2] = 0.5 * (cs[0] + cm_n), 0.5 * (cs[1] + cm_e), ps_d
    path.z2[0], path.z2[1], path.z2[2] = 0.5 * (cm_n + ce[0]), 0.5 * (cm_e + ce[1]), pe_d
    path.q1[0], path.q1[1], path.q1[2] = math.cos(chi_1), math.sin(chi_1), 0.0
    path.q2[0], path.q2[1], path.q2[2] = math.cos(chi_2), math.sin(chi_2), 0.0


@kernel(inline="always")
def solve_dubins(path, ps_n, ps_e, ps_d, chi_s, pe_n, pe_e, pe_d, chi_e, radius, all_words):
    """Write the shortest Dubins path from (p_s, χ_s) to (p_e, χ_e) into the record
    ``path`` (of :data:`DUBINS_DTYPE`): of the six words, or of the four CSC words
    unless ``all_words``."""
    best, best_word, best_psi = math.inf, 0, 0.0
    for word in range(4):
        lam_s = 1.0 if word < 2 else -1.0  # RSR, RSL, LSR, LSL
        lam_e = 1.0 if word % 2 == 0 else -1.0
        cs_n, cs_e = _circle(ps_n, ps_e, chi_s, lam_s, radius)
        ce_n, ce_e = _circle(pe_n, pe_e, chi_e, lam_e, radius)
        distance = math.hypot(ce_n - cs_n, ce_e - cs_e)
        theta = math.atan2(ce_e - cs_e, ce_n - cs_n) if distance > 0.0 else chi_s
        if lam_s == lam_e:
            psi, line = theta, distance
        elif distance >= 2.0 * radius:
            psi = theta + lam_s * math.asin(2.0 * radius / distance)
            line = math.sqrt(max(distance * distance - 4.0 * radius * radius, 0.0))
        else:
            continue
        arc_s = _wrap(lam_s * (psi - chi_s))
        arc_e = _wrap(lam_e * (chi_e - psi))
        length = radius * (arc_s + arc_e) + line
        if length < best:
            best, best_word, best_psi = length, word, psi
            path.start_arc, path.end_arc, path.line_length = arc_s, arc_e, line
            path.start_direction, path.end_direction = lam_s, lam_e
    path.length, path.radius, path.word = best, radius, best_word
    if all_words:
        for word in range(CCC_FIRST, len(WORDS)):
            lam = 1.0 if word == CCC_FIRST else -1.0  # RLR, LRL
            cs = _circle(ps_n, ps_e, chi_s, lam, radius)
            ce = _circle(pe_n, pe_e, chi_e, lam, radius)
            for side in (1.0, -1.0):
                length, cm_n, cm_e, chi_1, chi_2, arc_s, arc_m, arc_e = _ccc(
                    cs[0], cs[1], ce[0], ce[1], chi_s, chi_e, lam, side, radius
                )
                if length < path.length:
                    path.length = length
                    _write_ccc(path, ps_d, pe_d, word, lam, cs, ce, cm_n, cm_e, chi_1, chi_2,
                               (arc_s, arc_m, arc_e), radius)  # fmt: skip
        if path.word >= CCC_FIRST:
            path.z3[0], path.z3[1], path.z3[2] = pe_n, pe_e, pe_d
            path.q3[0], path.q3[1], path.q3[2] = math.cos(chi_e), math.sin(chi_e), 0.0
            return
    _write_csc(path, ps_n, ps_e, ps_d, chi_s, pe_n, pe_e, pe_d, chi_e, radius, best_word,
               best_psi)  # fmt: skip


@kernel(inline="always")
def _write_csc(path, ps_n, ps_e, ps_d, chi_s, pe_n, pe_e, pe_d, chi_e, radius, word, psi):
    """Store the geometry of the CSC ``word`` with line course ``psi`` in ``path`` (its
    arcs, line length and directions are written already)."""
    path.word = word
    path.middle_direction, path.middle_arc = 0.0, 0.0
    lam_s, lam_e = path.start_direction, path.end_direction
    c_s = path.start_center
    c_e = path.end_center
    c_s[0], c_s[1] = _circle(ps_n, ps_e, chi_s, lam_s, radius)
    c_e[0], c_e[1] = _circle(pe_n, pe_e, chi_e, lam_e, radius)
    c_s[2], c_e[2] = ps_d, pe_d
    z1 = path.z1
    z2 = path.z2
    q1 = path.q1
    z1[0] = c_s[0] + radius * math.cos(psi - lam_s * 0.5 * math.pi)
    z1[1] = c_s[1] + radius * math.sin(psi - lam_s * 0.5 * math.pi)
    z1[2] = ps_d
    z2[0] = c_e[0] + radius * math.cos(psi - lam_e * 0.5 * math.pi)
    z2[1] = c_e[1] + radius * math.sin(psi - lam_e * 0.5 * math.pi)
    z2[2] = pe_d
    dn, de, dd = z2[0] - z1[0], z2[1] - z1[1], z2[2] - z1[2]
    norm = math.sqrt(dn * dn + de * de + dd * dd)
    if norm > 0.0:
        q1[0], q1[1], q1[2] = dn / norm, de / norm, dd / norm
    else:
        q1[0], q1[1], q1[2] = math.cos(psi), math.sin(psi), 0.0
    path.q2[0], path.q2[1], path.q2[2] = q1[0], q1[1], q1[2]
    path.middle_center[0], path.middle_center[1], path.middle_center[2] = z1[0], z1[1], z1[2]
    path.z3[0], path.z3[1], path.z3[2] = pe_n, pe_e, pe_d
    path.q3[0], path.q3[1], path.q3[2] = math.cos(chi_e), math.sin(chi_e), 0.0


@drone_loop(PARALLEL_FROM_LIGHT)
def _solve_all(start, start_course, end, end_course, radius, all_words, out):
    for i in prange(start.shape[0]):
        solve_dubins(
            out[i], start[i, 0], start[i, 1], start[i, 2], start_course[i], end[i, 0],
            end[i, 1], end[i, 2], end_course[i], radius[i], all_words,
        )  # fmt: skip


def check_words(words: str, field: str = "words") -> bool:
    """Whether ``words`` (one of :data:`WORD_SETS`) asks for all six words."""
    if words not in WORD_SETS:
        raise ConfigError(f"{field}: must be 'all' or 'csc' (got {words!r})")
    return words == "all"


def dubins_paths(
    start_ned: Any,
    start_course: Any,
    end_ned: Any,
    end_course: Any,
    radius: Any,
    words: str = "all",
) -> np.ndarray:
    """Shortest Dubins paths for M start/end pairs: positions (M, 3) NED [m], courses
    (M,) [rad] from north towards east, radius scalar or (M,) [m] (all broadcast), of
    all six words or (``words="csc"``) the four CSC words. Returns (M,) records of
    :data:`DUBINS_DTYPE`."""
    all_words = check_words(words)
    start, end = np.asarray(start_ned, np.float64), np.asarray(end_ned, np.float64)
    shape = np.broadcast_shapes(
        start.shape[:-1], end.shape[:-1], *(np.shape(a) for a in (start_course, end_course, radius))
    )

    def column(array: Any, tail: tuple[int, ...]) -> np.ndarray:
        # writable, so that every call meets the same compiled kernel
        flat = np.broadcast_to(np.asarray(array, np.float64), (*shape, *tail))
        return np.require(flat, requirements=("C", "W")).reshape(-1, *tail)

    columns = [column(a, (3,)) for a in (start, end)]
    scalars = [column(a, ()) for a in (start_course, end_course, radius)]
    m = len(scalars[0])
    if not (np.all(np.isfinite(scalars[2])) and np.all(scalars[2] > 0)):
        raise ConfigError("radius: the Dubins turn radius must be a positive number")
    out = np.zeros(m, DUBINS_DTYPE)
    _solve_all(m, columns[0], scalars[0], columns[1], scalars[1], scalars[2], all_words, out)
    return out


def _arc_points(centre, radius, first, direction, sweep, fraction) -> np.ndarray:
    """Points (M, K, 3) at angles first + direction·sweep·fraction on horizontal circles."""
    angle = first[:, None] + (direction * sweep)[:, None] * fraction
    points = np.empty((*angle.shape, 3))
    points[..., 0] = centre[:, None, 0] + radius[:, None] * np.cos(angle)
    points[..., 1] = centre[:, None, 1] + radius[:, None] * np.sin(angle)
    points[..., 2] = centre[:, None, 2]
    return points


def dubins_points(paths: np.ndarray, points_per_arc: int = 16) -> np.ndarray:
    """Vertices (M, 3K + 3, 3) NED of each path as a polyline, K = ``points_per_arc``:
    K chords of equal angle on the start arc (p_s … z₁), then the middle segment z₁ → z₂
    (a CSC line: K equal pieces of it, exact; a CCC middle arc: K chords), then K chords
    on the end arc (z₂ … p_e). Every point of an arc of sweep α lies within
    R (1 − cos(α/2K)) of its chords, which a collision check adds to its margin."""
    fraction = np.linspace(0.0, 1.0, points_per_arc + 1)
    radius = paths["radius"]

    def arc(centre: str, direction: np.ndarray, sweep: np.ndarray, start: np.ndarray):
        to_start = start - paths[centre]
        first = np.arctan2(to_start[:, 1], to_start[:, 0])
        return _arc_points(paths[centre], radius, first, direction, sweep, fraction)

    to_z1 = paths["z1"] - paths["start_center"]
    at_z1 = np.arctan2(to_z1[:, 1], to_z1[:, 0])
    direction = paths["start_direction"]
    start = _arc_points(
        paths["start_center"], radius, at_z1 - direction * paths["start_arc"], direction,
        paths["start_arc"], fraction,
    )  # fmt: skip
    line = paths["z1"][:, None] + (paths["z2"] - paths["z1"])[:, None] * fraction[:, None]
    ccc = (paths["word"] >= CCC_FIRST)[:, None, None]
    middle = arc("middle_center", paths["middle_direction"], paths["middle_arc"], paths["z1"])
    end = arc("end_center", paths["end_direction"], paths["end_arc"], paths["z2"])
    return np.concatenate([start, np.where(ccc, middle, line), end], axis=1)
