"""Dubins paths against an independent computation and against their own geometry.

The PyPI package ``dubins`` (1.0.1) does not build on Python 3.11 (its generated C uses
a header CPython removed), so the reference is written here from the normalised
formulas of Shkel & Lumelsky (2001) / LaValle, *Planning Algorithms* (2006) §15.3.1:
distance d and angles α, β relative to the line between the end points, scaled by R.
Those formulas measure angles counter-clockwise in an x–y plane; in the (north, east)
plane a counter-clockwise "L" there is a right (clockwise) turn seen from above, so the
words swap letters. Every CCC candidate of the reference is checked by flying its three
arcs to the end pose. The module's default searches all six words; ``words="csc"``
the book's four.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroswarm.errors import ConfigError
from aeroswarm.guidance.dubins import WORDS, dubins_paths, dubins_points

TAU = 2 * math.pi


def _csc_reference(start, chi_s, end, chi_e, radius) -> dict[str, float]:
    """Lengths of the feasible CSC words (ours: R = clockwise), Shkel & Lumelsky (2001)."""
    dx, dy = (end[0] - start[0]) / radius, (end[1] - start[1]) / radius
    d, phi = math.hypot(dx, dy), math.atan2(dy, dx)
    a, b = (chi_s - phi) % TAU, (chi_e - phi) % TAU
    sa, sb, ca, cb = math.sin(a), math.sin(b), math.cos(a), math.cos(b)
    lengths = {}
    p2 = 2 + d * d - 2 * math.cos(a - b) + 2 * d * (sa - sb)  # their LSL
    if p2 >= 0:
        t = math.atan2(cb - ca, d + sa - sb)
        lengths["RSR"] = (-a + t) % TAU + math.sqrt(p2) + (b - t) % TAU
    p2 = 2 + d * d - 2 * math.cos(a - b) + 2 * d * (sb - sa)  # their RSR
    if p2 >= 0:
        t = math.atan2(ca - cb, d - sa + sb)
        lengths["LSL"] = (a - t) % TAU + math.sqrt(p2) + (t - b) % TAU
    p2 = -2 + d * d + 2 * math.cos(a - b) + 2 * d * (sa + sb)  # their LSR
    if p2 >= 0:
        p = math.sqrt(p2)
        t = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        lengths["RSL"] = (t - a) % TAU + p + (t - b) % TAU
    p2 = d * d - 2 + 2 * math.cos(a - b) - 2 * d * (sa + sb)  # their RSL
    if p2 >= 0:
        p = math.sqrt(p2)
        t = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        lengths["LSR"] = (a - t) % TAU + p + (b - t) % TAU
    return {word: radius * length for word, length in lengths.items()}


def _turn(north, east, course, direction, angle, radius):
    """Pose after turning ``angle`` ≥ 0 on a circle (+1 clockwise, −1 counter-clockwise)."""
    centre_n = north + radius * math.cos(course + direction * math.pi / 2)
    centre_e = east + radius * math.sin(course + direction * math.pi / 2)
    course += direction * angle
    north = centre_n - radius * math.cos(course + direction * math.pi / 2)
    east = centre_e - radius * math.sin(course + direction * math.pi / 2)
    return north, east, course


def _ccc_reference(start, chi_s, end, chi_e, radius) -> float:
    """Shortest CCC word, same source (their RLR is our LRL and vice versa), each
    candidate checked by flying its three arcs to the end pose; inf if none exists."""
    dx, dy = (end[0] - start[0]) / radius, (end[1] - start[1]) / radius
    d, phi = math.hypot(dx, dy), math.atan2(dy, dx)
    a, b = (chi_s - phi) % TAU, (chi_e - phi) % TAU
    sa, sb, ca, cb = math.sin(a), math.sin(b), math.cos(a), math.cos(b)
    best = math.inf
    c = (6 - d * d + 2 * math.cos(a - b) + 2 * d * (sa - sb)) / 8  # their RLR
    if abs(c) <= 1:
        p = (TAU - math.acos(c)) % TAU
        t = (a - math.atan2(ca - cb, d - sa + sb) + p / 2) % TAU
        candidate = ((-1, 1, -1), (t, p, (a - b - t + p) % TAU))
        best = min(best, _checked(candidate, start, chi_s, end, chi_e, radius))
    c = (6 - d * d + 2 * math.cos(a - b) + 2 * d * (sb - sa)) / 8  # their LRL
    if abs(c) <= 1:
        p = (TAU - math.acos(c)) % TAU
        t = (-a - math.atan2(ca - cb, d + sa - sb) + p / 2) % TAU
        candidate = ((1, -1, 1), (t, p, (b - a - t + p) % TAU))
        best = min(best, _checked(candidate, start, chi_s, end, chi_e, radius))
    return best


def _checked(candidate, start, chi_s, end, chi_e, radius) -> float:
    pose = (start[0], start[1], chi_s)
    for direction, angle in zip(*candidate, strict=True):
        pose = _turn(*pose, direction, angle, radius)
    assert math.hypot(pose[0] - end[0], pose[1] - end[1]) < 1e-6 * radius
    assert abs((pose[2] - chi_e + math.pi) % TAU - math.pi) < 1e-9
    return radius * sum(candidate[1])


@pytest.fixture(scope="module")
def configurations():
    rng = np.random.default_rng(2012)
    m = 1000
    start = np.column_stack([rng.uniform(-300, 300, (m, 2)), rng.uniform(-120, -80, m)])
    end = np.column_stack([rng.uniform(-300, 300, (m, 2)), rng.uniform(-120, -80, m)])
    chi_s, chi_e = rng.uniform(-math.pi, math.pi, (2, m))
    radius = rng.uniform(10, 80, m)
    return start, chi_s, end, chi_e, radius


def test_csc_lengths_match_the_independent_formulas(configurations):
    start, chi_s, end, chi_e, radius = configurations
    paths = dubins_paths(start, chi_s, end, chi_e, radius, words="csc")
    for i in range(len(radius)):
        reference = _csc_reference(start[i], chi_s[i], end[i], chi_e[i], radius[i])
        word = min(reference, key=reference.get)
        assert paths["length"][i] == pytest.approx(reference[word], abs=1e-6), i
        assert WORDS[paths["word"][i]] == word, i


def _close_configurations(m=1000):
    """End poses within 2R of the start: where CCC words win most often."""
    rng = np.random.default_rng(1957)
    radius = rng.uniform(5, 50, m)
    start = np.column_stack([rng.uniform(-100, 100, (m, 2)), rng.uniform(-120, -80, m)])
    offset = rng.uniform(-2, 2, (m, 2)) * radius[:, None]
    end = np.column_stack([start[:, :2] + offset, start[:, 2]])
    chi_s, chi_e = rng.uniform(-math.pi, math.pi, (2, m))
    return start, chi_s, end, chi_e, radius


@pytest.mark.parametrize("kind", ["random", "close"])
def test_all_six_words_match_the_independent_search(configurations, kind):
    """The default (all six words) is the shortest of the reference's six words (CSC
    closed forms, CCC closed forms each flown to the end pose), to 1e-6 m."""
    cases = configurations if kind == "random" else _close_configurations()
    paths = dubins_paths(*cases)
    for i, case in enumerate(zip(*cases, strict=True)):
        csc = _csc_reference(*case)
        shortest = min(min(csc.values()), _ccc_reference(*case))
        assert paths["length"][i] == pytest.approx(shortest, abs=1e-6), i


def test_ccc_words_win_only_for_close_end_circles(configurations):
    """All six words are never longer than CSC alone, shorter in some cases, and only
    when the end points are close for their radius (end circles < 4R apart)."""
    start, chi_s, end, chi_e, radius = _close_configurations()
    csc = dubins_paths(start, chi_s, end, chi_e, radius, words="csc")
    full = dubins_paths(start, chi_s, end, chi_e, radius)
    assert np.all(full["length"] <= csc["length"] + 1e-12)
    shorter = full["length"] < csc["length"] - 1e-9
    assert 0.1 * len(radius) < shorter.sum() < len(radius)
    np.testing.assert_array_equal(shorter, full["word"] >= 4)
    gap = np.linalg.norm((end - start)[:, :2], axis=1)
    assert np.all(gap[shorter] < 6 * radius[shorter])
    few = dubins_paths(*configurations)["word"] >= 4  # far-apart poses: rarely CCC
    assert 0 < few.sum() < 0.1 * len(few)


def test_ccc_circles_touch_and_the_course_is_continuous():
    start, chi_s, end, chi_e, radius = _close_configurations()
    p = dubins_paths(start, chi_s, end, chi_e, radius)
    ccc = p["word"] >= 4
    p, r = p[ccc], radius[ccc]
    h = slice(0, 2)
    np.testing.assert_allclose(p["middle_direction"], -p["start_direction"])
    np.testing.assert_allclose(p["end_direction"], p["start_direction"])
    for z, first, second in (("z1", "start_center", "middle_center"),
                             ("z2", "middle_center", "end_center")):  # fmt: skip
        for centre in (first, second):
            np.testing.assert_allclose(np.linalg.norm((p[z] - p[centre])[:, h], axis=1), r)
        np.testing.assert_allclose(np.linalg.norm((p[first] - p[second])[:, h], axis=1), 2 * r)
    # q1 and q2: the velocity of both circles where they touch (λ e_d × radius).
    for z, q, circles in (
        ("z1", "q1", (("start_center", "start_direction"), ("middle_center", "middle_direction"))),
        ("z2", "q2", (("middle_center", "middle_direction"), ("end_center", "end_direction"))),
    ):
        for centre, direction in circles:
            radial = (p[z] - p[centre])[:, h] / r[:, None]
            velocity = p[direction][:, None] * np.column_stack([-radial[:, 1], radial[:, 0]])
            np.testing.assert_allclose(velocity, p[q][:, h], atol=1e-9)
    np.testing.assert_allclose(p["length"], r * (p["start_arc"] + p["middle_arc"] + p["end_arc"]))
    assert np.all(p["middle_arc"] > math.pi)  # an optimal CCC word's middle arc exceeds π
    assert np.all(p["line_length"] == 0.0)


def test_words_must_be_all_or_csc():
    with pytest.raises(ConfigError, match=r"words: must be 'all' or 'csc' \(got 'ccc'\)"):
        dubins_paths([[0, 0, 0]], [0.0], [[1, 0, 0]], [0.0], 1.0, words="ccc")


def test_switching_points_lie_on_the_circles_and_the_line_is_tangent(configurations):
    start, chi_s, end, chi_e, radius = configurations
    p = dubins_paths(start, chi_s, end, chi_e, radius, words="csc")
    horizontal = slice(0, 2)
    for z, centre in (
        (p["z1"], p["start_center"]),
        (p["z2"], p["end_center"]),
        (start, p["start_center"]),
    ):
        np.testing.assert_allclose(np.linalg.norm((z - centre)[:, horizontal], axis=1), radius)
    np.testing.assert_allclose(
        np.linalg.norm((end - p["end_center"])[:, horizontal], axis=1), radius
    )
    q1 = p["q1"][:, horizontal] / np.linalg.norm(p["q1"][:, horizontal], axis=1, keepdims=True)
    for z, centre in ((p["z1"], p["start_center"]), (p["z2"], p["end_center"])):
        radial = (z - centre)[:, horizontal] / radius[:, None]
        np.testing.assert_allclose(np.einsum("ij,ij->i", radial, q1), 0.0, atol=1e-9)
    # Tangent in the direction of travel: q1 is the velocity of the turn at z1 and z2,
    # λ e_d × r (clockwise: +90° from the radius vector).
    for z, centre, lam in (
        (p["z1"], p["start_center"], p["start_direction"]),
        (p["z2"], p["end_center"], p["end_direction"]),
    ):
        radial = (z - centre)[:, horizontal] / radius[:, None]
        velocity = lam[:, None] * np.column_stack([-radial[:, 1], radial[:, 0]])
        np.testing.assert_allclose(velocity, q1, atol=1e-9)
    line = p["line_length"] > 0
    chord = (p["z2"] - p["z1"])[line]
    np.testing.assert_allclose(p["q1"][line], chord / np.linalg.norm(chord, axis=1, keepdims=True))
    np.testing.assert_allclose(
        np.hypot(*(p["z2"] - p["z1"])[:, horizontal].T), p["line_length"], atol=1e-9
    )
    np.testing.assert_allclose(p["q3"][:, 0], np.cos(chi_e))
    np.testing.assert_allclose(p["z3"], end)
    np.testing.assert_allclose(
        p["length"], radius * (p["start_arc"] + p["end_arc"]) + p["line_length"]
    )


@pytest.mark.parametrize("kind", ["random", "close"])
def test_polyline_runs_from_start_to_end_with_the_right_length(configurations, kind):
    start, chi_s, end, chi_e, radius = (
        configurations if kind == "random" else _close_configurations()
    )
    p = dubins_paths(start, chi_s, end, chi_e, radius)
    k = 200
    points = dubins_points(p, k)
    assert points.shape == (len(radius), 3 * k + 3, 3)
    np.testing.assert_allclose(points[:, 0], start, atol=1e-9)
    np.testing.assert_allclose(points[:, -1], end, atol=1e-9)
    for index, z in ((k, "z1"), (k + 1, "z1"), (2 * k + 1, "z2"), (2 * k + 2, "z2")):
        # (a CCC middle circle is flown at the end's altitude: compared horizontally)
        np.testing.assert_allclose(points[:, index, :2], p[z][:, :2], atol=1e-9)
    np.testing.assert_allclose(points[:, [k, 2 * k + 2]], p[["z1", "z2"]].tolist(), atol=1e-9)
    chords = np.linalg.norm(np.diff(points[..., :2], axis=1), axis=2).sum(axis=1)
    # K chords of an arc α have total length 2RK sin(α/2K) ≤ Rα.
    arcs = sum(np.sin(p[arc] / (2 * k)) for arc in ("start_arc", "middle_arc", "end_arc"))
    expected = p["line_length"] + 2 * radius * k * arcs
    np.testing.assert_allclose(chords, expected, rtol=1e-9)
    assert np.all(np.abs(chords - p["length"]) < 1e-4 * p["length"])


def test_hand_computed_paths():
    # Same course, straight ahead: a line of 100 m, no arcs.
    p = dubins_paths([[0, 0, -50]], [0.0], [[100, 0, -50]], [0.0], 20.0)
    assert p["length"][0] == pytest.approx(100.0) and p["start_arc"][0] == p["end_arc"][0] == 0.0
    # A U-turn onto the parallel lane 2R to the east: half a right circle.
    p = dubins_paths([[0, 0, -50]], [0.0], [[0, 40, -50]], [math.pi], 20.0)
    assert p["length"][0] == pytest.approx(math.pi * 20.0)
    assert WORDS[p["word"][0]] in ("RSR", "RSL") and p["start_direction"][0] == 1.0
    # A quarter right turn then 50 m east: RSR with R·π/2 + 50.
    p = dubins_paths([[0, 0, 0]], [0.0], [[20, 70, 0]], [math.pi / 2], 20.0)
    assert p["length"][0] == pytest.approx(20 * math.pi / 2 + 50)
    # Climbing 30 m: the start circle at the start's altitude, the line carries the climb.
    p = dubins_paths([[0, 0, -50]], [0.0], [[20, 70, -80]], [math.pi / 2], 20.0)
    assert p["start_center"][0, 2] == -50 and p["end_center"][0, 2] == -80
    np.testing.assert_allclose(p["q1"][0], np.array([0, 50, -30]) / math.hypot(50, 30))
    # Back to the start point, heading the other way: RLR whose circles form an
    # equilateral triangle of side 2R, arcs 60° + 300° + 60° = 7π/3 R (CSC: 3π R + 2R).
    p = dubins_paths([[0, 0, 0]], [0.0], [[0, 0, 0]], [math.pi], 1.0)
    assert WORDS[p["word"][0]] == "RLR" and p["length"][0] == pytest.approx(7 * math.pi / 3)
    np.testing.assert_allclose(p["middle_center"][0], [math.sqrt(3), 0, 0], atol=1e-12)
    p = dubins_paths([[0, 0, 0]], [0.0], [[0, 0, 0]], [math.pi], 1.0, words="csc")
    assert p["length"][0] == pytest.approx(3 * math.pi + 2)


def test_radius_must_be_positive():
    with pytest.raises(ConfigError, match="radius"):
        dubins_paths([[0, 0, 0]], [0.0], [[1, 0, 0]], [0.0], 0.0)


def test_parallel_kernel_matches_serial():
    rng = np.random.default_rng(9)
    m = 6000  # ≥ PARALLEL_FROM_LIGHT: the parallel kernel; chunks of 1000: the serial one
    start, end = rng.uniform(-500, 500, (2, m, 3))
    chi_s, chi_e = rng.uniform(-4, 4, (2, m))
    whole = dubins_paths(start, chi_s, end, chi_e, 30.0)
    chunks = [
        dubins_paths(
            start[k : k + 1000], chi_s[k : k + 1000], end[k : k + 1000], chi_e[k : k + 1000], 30.0
        )
        for k in range(0, m, 1000)
    ]
    assert whole.tobytes() == np.concatenate(chunks).tobytes()
