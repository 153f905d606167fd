"""The path manager's Dubins state machine (Numba): waypoints with courses, joined by
Dubins paths (:mod:`aeroswarm.guidance.dubins`).

A CSC path: start circle until H(z₁, q₁), line until H(z₂, q₂), end circle until
H(z₃, q₃); a CCC path flies its middle circle instead of the line. The book
(Beard & McLain 2012, ch. 11) first waits on each circle for H(z, −q); that is needed
only for an arc of more than half a turn (otherwise the drone starts outside H(z, q)
already), so here it is done only then, and a drone that overshoots a short arc a
little does not fly a whole extra circle. Arcs of zero length are skipped.
"""

from __future__ import annotations

import math

from aeroswarm.core.kernel import kernel
from aeroswarm.guidance.dubins import CCC_FIRST, solve_dubins
from aeroswarm.guidance.route import (
    K_ORBIT,
    LOOP_END,
    S_END_ARC,
    S_END_ARC_LONG,
    S_LINE,
    S_MIDDLE_ARC,
    S_MIDDLE_ARC_LONG,
    S_START_ARC,
    S_START_ARC_LONG,
    along,
    finish,
    set_line,
    set_orbit,
)

ZERO_ARC = 1e-6  # m: an arc shorter than this is skipped


@kernel(inline="always")
def _after_start(dubins, radius):
    """The state after the start circle: the line (CSC) or the middle circle (CCC)."""
    if dubins.word < CCC_FIRST:
        return S_LINE
    return S_MIDDLE_ARC_LONG if dubins.middle_arc > math.pi else S_MIDDLE_ARC


@kernel(inline="always")
def start_pair(w, chi, a, b, dubins, radius, all_words):
    """Solve the Dubins path w_a → w_b into the record ``dubins``; the state to start in."""
    solve_dubins(
        dubins, w[a, 0], w[a, 1], w[a, 2], chi[a], w[b, 0], w[b, 1], w[b, 2], chi[b], radius,
        all_words,
    )  # fmt: skip
    if dubins.start_arc > math.pi:
        return S_START_ARC_LONG
    return S_START_ARC if dubins.start_arc * radius > ZERO_ARC else _after_start(dubins, radius)


@kernel(inline="always")
def write_dubins_path(state, dubins, path, speed):
    """The path a drone in ``state`` follows on its Dubins path ``dubins``."""
    if state == S_LINE:
        q1 = dubins.q1
        set_line(path, dubins.z1, q1[0], q1[1], q1[2], speed)
    elif state in (S_START_ARC_LONG, S_START_ARC):
        c = dubins.start_center
        set_orbit(path, K_ORBIT, c[0], c[1], c[2], dubins.radius, dubins.start_direction, speed)
    elif state in (S_MIDDLE_ARC_LONG, S_MIDDLE_ARC):
        c = dubins.middle_center
        set_orbit(path, K_ORBIT, c[0], c[1], c[2], dubins.radius, dubins.middle_direction, speed)
    else:
        c = dubins.end_center
        set_orbit(path, K_ORBIT, c[0], c[1], c[2], dubins.radius, dubins.end_direction, speed)


@kernel(inline="always")
def step_dubins(
    p, w, chi, speed, n, target, state, dubins, path, end, radius, hold_radius, all_words
):
    """One tick of the Dubins state machine; returns (target, state)."""
    done = False
    to_end = False
    if state == S_START_ARC_LONG:
        if along(p, dubins.z1, dubins.q1) <= 0.0:
            state = S_START_ARC
    elif state == S_START_ARC:
        if along(p, dubins.z1, dubins.q1) >= 0.0:
            state = _after_start(dubins, radius)
            to_end = state == S_MIDDLE_ARC and dubins.middle_arc * radius <= ZERO_ARC
    elif state == S_LINE:
        to_end = along(p, dubins.z2, dubins.q1) >= 0.0
    elif state == S_MIDDLE_ARC_LONG:
        if along(p, dubins.z2, dubins.q2) <= 0.0:
            state = S_MIDDLE_ARC
    elif state == S_MIDDLE_ARC:
        to_end = along(p, dubins.z2, dubins.q2) >= 0.0
    elif state == S_END_ARC_LONG:
        if along(p, dubins.z3, dubins.q3) <= 0.0:
            state = S_END_ARC
    elif along(p, dubins.z3, dubins.q3) >= 0.0:
        done = True
    if to_end:
        state = S_END_ARC_LONG if dubins.end_arc > math.pi else S_END_ARC
        done = dubins.end_arc * radius <= ZERO_ARC
    if done:
        nxt = target + 1 if target + 1 < n else (0 if end == LOOP_END else -1)
        if nxt < 0:
            qn, qe = math.cos(chi[target]), math.sin(chi[target])
            return target, finish(end, w[target], qn, qe, 0.0, speed[target], path, hold_radius)
        state = start_pair(w, chi, target, nxt, dubins, radius, all_words)
        target = nxt
    write_dubins_path(state, dubins, path, speed[target])
    return target, state
