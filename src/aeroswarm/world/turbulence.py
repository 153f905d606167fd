"""Dryden turbulence and the wind's kernels: the exactly discretised shaping filters, the
random noise field that correlates them between drones, and :func:`wind_loop`, the loop
over drones that adds them to the steady wind's altitude profile and the 1-cosine gusts
(the whole model, its configuration and the :class:`~aeroswarm.world.wind.Wind` that
calls the loop are in :mod:`aeroswarm.world.wind`).

**Turbulence** (Beard & McLain 2012 §4.4, MIL-F-8785C). Each drone carries three Dryden
shaping filters driven by unit white noise, with a = V_a/L:

    H_u(s) = σ_u √(2a) / (s + a),     H_v,w(s) = σ √(3a) (s + a/√3) / (s + a)²

The book writes √(2V/(πL)) and √(3V/(πL)): that normalisation gives the MIL-F-8785C
spectra for white noise of intensity π; with unit intensity the factor √π moves into
the filters, as here, and each component's variance is exactly σ². Output spectra
(one-sided, ∫₀^∞ Φ dω = σ², :func:`dryden_psd`):

    Φ_u(ω) = σ_u² (2L/(πV)) / (1 + (Lω/V)²),
    Φ_v,w(ω) = σ² (L/(πV)) (1 + 3(Lω/V)²) / (1 + (Lω/V)²)²

The filters are discretised exactly (zero-order hold of the state transition and the
exact covariance of the integrated white noise, Van Loan's method in closed form), in
states scaled to unit variance: with θ = aT and P(n, x) the regularised lower incomplete
gamma function, H_u is the AR(1) process ξ ← e^(−θ) ξ + √P(1, 2θ) n, and H_v is

    ξ ← e^(−θ) [[1, 0], [√2 θ, 1]] ξ + chol([[P(1,2θ), P(2,2θ)/√2], [P(2,2θ)/√2, P(3,2θ)]]) n,
    gust = σ (√(3/2) ξ₁ − ((√3 − 1)/2) ξ₂),

so the sampled gusts have the continuous process's covariance at any step T and any
airspeed (the book's code omits the 1/√T scaling of the white noise). V_a is each
drone's speed relative to the steady wind, floored at ``airspeed_floor`` for hovering
quadcopters. The gust axes are the turbulence axes of MIL-HDBK-1797's low-altitude
model: u along the horizontal air-relative flight path, v horizontal to its right, w
down; they are rotated into NED for the output.

**σ and L** (``wind.turbulence_model``). ``mil-f-8785c`` (the default): below 1000 ft
(304.8 m) MIL-F-8785C's low-altitude model, with h the altitude in feet (floored at
10 ft, 3.05 m, where the model ends) and W₂₀ the wind at 20 ft (15, 30, 45 kt for
light, moderate, severe):

    σ_w = 0.1 W₂₀,   σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4,
    L_w = h,          L_u = L_v = h / (0.177 + 0.000823 h)^1.2

(moderate at 20 m: σ_u = 2.77 m/s, σ_w = 1.54 m/s, L_u = 116 m, L_w = 20 m; at 300 m:
σ_u = 1.55 m/s). ``book``: the constant low-altitude rows of Beard & McLain's Table 4.1
(σ_u 2.12, σ_w 1.4 m/s, L_u 200, L_w 50 m for moderate) at every altitude below 1000 ft,
as before this switch existed. Both use the medium/high-altitude row above 2000 ft
(609.6 m: σ 1.5, 3.0, 4.5 m/s, L 533 m) and interpolate linearly between 1000 and
2000 ft as MIL-F-8785C prescribes. The book has no ``severe`` row: it is 3 × light, the
ratio of MIL-F-8785C's severe and light W₂₀ at low altitude and of the 10⁻⁵ and 10⁻²
exceedance intensities at 2000 ft in MIL-HDBK-1797 (15 and 5 ft/s).

**Correlation in space.** Neighbouring drones feel similar gusts: the white noise that
drives the filters is a Gaussian field in space, fresh at every step, with covariance

    E[n(x) n(y)] = ρ(|x − y|) = exp(−|x − y|/ℓ),

the longitudinal correlation of Dryden turbulence with scale ℓ (``correlation_length``;
0 makes every drone independent). It is a randomised spectral field (Kramer,
Kurbanmuradov & Sabelfeld, J. Comput. Phys. 2007): n(x) = Σ_m (a_m cos k_m·x +
b_m sin k_m·x)/√M with a_m, b_m ~ N(0, 1) and wavevectors k_m drawn from the Fourier
transform of ρ, the 3-D Cauchy distribution k = z/(ℓ|g|), z ~ N(0, I₃), g ~ N(0, 1).
All of it is redrawn each step, so each drone's noise is exactly N(0, 1) and white, and
the covariance between drones is exactly ρ on average over the modes; the filters
average it over their memory (L/(V_a T) steps), so a few modes per step suffice. For
drones with equal airspeeds at a fixed separation r the gusts have the space-time
covariance C(r, τ) = ρ(r) R_Dryden(τ), the same correlation ρ(r) as their noise. Unlike
a frozen field (Taylor's hypothesis) this gives the exact Dryden spectrum to every drone
at any airspeed, hovering included, costs O(N M) per step and needs no set-up.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import prange

from aeroswarm.core.kernel import PARALLEL_FROM_LIGHT, drone_loop, kernel

LOW_ALTITUDE_MAX = 304.8  # m (1000 ft): MIL-F-8785C low-altitude model below
MEDIUM_ALTITUDE_MIN = 609.6  # m (2000 ft): medium/high-altitude model above

TURBULENCE_PARAMETERS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    # (σ_u, σ_v, σ_w [m/s], L_u, L_v, L_w [m]) at low altitude, then at medium altitude.
    "light": ((1.06, 1.06, 0.7, 200.0, 200.0, 50.0), (1.5, 1.5, 1.5, 533.0, 533.0, 533.0)),
    "moderate": ((2.12, 2.12, 1.4, 200.0, 200.0, 50.0), (3.0, 3.0, 3.0, 533.0, 533.0, 533.0)),
    "severe": ((3.18, 3.18, 2.1, 200.0, 200.0, 50.0), (4.5, 4.5, 4.5, 533.0, 533.0, 533.0)),
}
"""Dryden σ and L: Beard & McLain (2012) Table 4.1; ``severe`` = 3 × light (see above)."""

KNOT = 0.514444  # m/s
WIND_AT_20_FT = {"light": 15.0 * KNOT, "moderate": 30.0 * KNOT, "severe": 45.0 * KNOT}
"""MIL-F-8785C's W₂₀ [m/s] of each turbulence level (low-altitude model)."""

TURBULENCE_MODELS = ("mil-f-8785c", "book")


def turbulence_table(level: str, model: str) -> np.ndarray:
    """The table :func:`wind_loop` takes for ``level`` and ``model``: the book's low and
    medium rows, and for ``mil-f-8785c`` a third row whose first entry is σ_w = 0.1 W₂₀."""
    if model not in TURBULENCE_MODELS:
        raise ValueError(f"turbulence model must be one of {', '.join(TURBULENCE_MODELS)}")
    rows = [*TURBULENCE_PARAMETERS[level]]
    if model == "mil-f-8785c":
        rows.append((0.1 * WIND_AT_20_FT[level], 0.0, 0.0, 0.0, 0.0, 0.0))
    return np.array(rows, dtype=np.float64)


PROFILE_KINDS = {"uniform": 0, "power": 1, "log": 2}
"""The altitude profiles' codes in :func:`profile_factor`."""

_SQRT2 = math.sqrt(2.0)
_V_FROM_XI1 = math.sqrt(1.5)
_V_FROM_XI2 = 0.5 * (math.sqrt(3.0) - 1.0)


def dryden_psd(
    component: Literal["u", "v", "w"],
    angular_frequency: np.ndarray,
    sigma: float,
    length: float,
    airspeed: float,
) -> np.ndarray:
    """One-sided Dryden spectrum Φ(ω) [(m/s)²/(rad/s)], ∫₀^∞ Φ dω = σ² (MIL-F-8785C)."""
    x = (length * np.asarray(angular_frequency, dtype=np.float64) / airspeed) ** 2
    if component == "u":
        return sigma**2 * 2.0 * length / (math.pi * airspeed) / (1.0 + x)
    return sigma**2 * length / (math.pi * airspeed) * (1.0 + 3.0 * x) / (1.0 + x) ** 2


def gust_correlation(separation: np.ndarray, correlation_length: float) -> np.ndarray:
    """Correlation ρ(r) = exp(−r/ℓ) of two drones' gusts at separation r [m] (same airspeed)."""
    r = np.asarray(separation, dtype=np.float64)
    if correlation_length == 0.0:
        return np.where(r == 0.0, 1.0, 0.0)
    return np.exp(-r / correlation_length)


@kernel(inline="always")
def profile_factor(
    altitude: float, kind: int, reference_height: float, exponent: float, roughness_length: float
) -> float:
    """Factor of the reference steady wind at altitude h = −p_d [m] for the profile of code
    ``kind`` (:data:`PROFILE_KINDS`), reference height [m], exponent and roughness [m]."""
    if kind == 0:
        return 1.0
    if kind == 1:
        return (altitude / reference_height) ** exponent if altitude > 0.0 else 0.0
    if altitude <= roughness_length:
        return 0.0
    return math.log(altitude / roughness_length) / math.log(reference_height / roughness_length)


@kernel(inline="always")
def _lower_gamma_123(x):
    """Regularised lower incomplete gamma P(1, x), P(2, x), P(3, x), accurate for small x."""
    if x >= 1.0:
        decay = math.exp(-x)
        return -math.expm1(-x), 1.0 - decay * (1.0 + x), 1.0 - decay * (1.0 + x + 0.5 * x * x)
    term = x * x * x / 6.0  # the series e^(−x) Σ_{j≥n} x^j/j! has no cancellation
    tail = 0.0
    j = 3
    while term > 1e-18 * (tail + 1e-300):
        tail += term
        j += 1
        term *= x / j
    decay = math.exp(-x)
    tail_2 = tail + 0.5 * x * x
    return decay * (tail_2 + x), decay * tail_2, decay * tail


@kernel(inline="always")
def low_altitude_parameters(sigma_w: float, altitude: float):
    """MIL-F-8785C's low-altitude σ_u, σ_v, σ_w [m/s], L_u, L_v, L_w [m] at ``altitude`` [m]
    (held between 10 and 1000 ft) for σ_w = 0.1 W₂₀ [m/s]."""
    h = min(max(altitude, 3.048), LOW_ALTITUDE_MAX)
    d = 0.177 + 0.000823 * (h / 0.3048)
    s_u = sigma_w / d**0.4
    l_u = h / d**1.2
    return s_u, s_u, sigma_w, l_u, l_u, h


@kernel(inline="always")
def _band_parameters(table, altitude):
    """σ_u, σ_v, σ_w, L_u, L_v, L_w at ``altitude``: low band, medium band, linear between."""
    weight = (altitude - LOW_ALTITUDE_MAX) / (MEDIUM_ALTITUDE_MIN - LOW_ALTITUDE_MAX)
    weight = min(1.0, max(0.0, weight))
    if table.shape[0] > 2:
        low = low_altitude_parameters(table[2, 0], altitude)
    else:
        low = (table[0, 0], table[0, 1], table[0, 2], table[0, 3], table[0, 4], table[0, 5])
    s_u = low[0] + weight * (table[1, 0] - low[0])
    s_v = low[1] + weight * (table[1, 1] - low[1])
    s_w = low[2] + weight * (table[1, 2] - low[2])
    l_u = low[3] + weight * (table[1, 3] - low[3])
    l_v = low[4] + weight * (table[1, 4] - low[4])
    l_w = low[5] + weight * (table[1, 5] - low[5])
    return s_u, s_v, s_w, l_u, l_v, l_w


@kernel(inline="always")
def _second_order_step(xi, first, theta, n1, n2):
    """Exact step of a scaled H_v / H_w filter whose states are xi[first], xi[first + 1]."""
    decay = math.exp(-theta)
    p1, p2, p3 = _lower_gamma_123(2.0 * theta)
    l11 = math.sqrt(p1)
    l21 = p2 / (_SQRT2 * l11) if l11 > 0.0 else 0.0
    l22 = math.sqrt(max(p3 - l21 * l21, 0.0))
    x1 = xi[first]
    x2 = xi[first + 1]
    xi[first] = decay * x1 + l11 * n1
    xi[first + 1] = decay * (_SQRT2 * theta * x1 + x2) + l21 * n1 + l22 * n2
    return _V_FROM_XI1 * xi[first] - _V_FROM_XI2 * xi[first + 1]


@kernel(inline="always")
def _noise(i, position, normals, modes, amplitudes):
    """The five unit noises of drone i: its row of ``normals`` or the correlated field."""
    if modes.shape[0] == 0:
        return normals[i, 0], normals[i, 1], normals[i, 2], normals[i, 3], normals[i, 4]
    n0 = n1 = n2 = n3 = n4 = 0.0
    x, y, z = position[i, 0], position[i, 1], position[i, 2]
    for m in range(modes.shape[0]):
        phase = modes[m, 0] * x + modes[m, 1] * y + modes[m, 2] * z
        c = math.cos(phase)
        s = math.sin(phase)
        n0 += amplitudes[0, m, 0] * c + amplitudes[0, m, 1] * s
        n1 += amplitudes[1, m, 0] * c + amplitudes[1, m, 1] * s
        n2 += amplitudes[2, m, 0] * c + amplitudes[2, m, 1] * s
        n3 += amplitudes[3, m, 0] * c + amplitudes[3, m, 1] * s
        n4 += amplitudes[4, m, 0] * c + amplitudes[4, m, 1] * s
    return n0, n1, n2, n3, n4


@kernel(inline="always")
def _turbulence(i, position, air_n, air_e, airspeed, table, xi, dt, start, random):
    """Drone i's Dryden gust, NED; advances (or, at ``start``, draws) its filter states.

    ``random`` is (normals, modes, amplitudes), see :func:`_noise`.
    """
    normals, modes, amplitudes = random
    n0, n1, n2, n3, n4 = _noise(i, position, normals, modes, amplitudes)
    s_u, s_v, s_w, l_u, l_v, l_w = _band_parameters(table, -position[i, 2])
    if start:  # stationary: unit variances, corr(ξ₁, ξ₂) = 1/√2
        xi[i, 0] = n0
        xi[i, 1] = n1
        xi[i, 2] = (n1 + n2) / _SQRT2
        xi[i, 3] = n3
        xi[i, 4] = (n3 + n4) / _SQRT2
        g_u = s_u * xi[i, 0]
        g_v = s_v * (_V_FROM_XI1 * xi[i, 1] - _V_FROM_XI2 * xi[i, 2])
        g_w = s_w * (_V_FROM_XI1 * xi[i, 3] - _V_FROM_XI2 * xi[i, 4])
    else:
        theta_u = airspeed * dt / l_u  # AR(1): P(1, 2θ) = 1 − e^(−2θ)
        xi[i, 0] = math.exp(-theta_u) * xi[i, 0] + math.sqrt(-math.expm1(-2.0 * theta_u)) * n0
        g_u = s_u * xi[i, 0]
        g_v = s_v * _second_order_step(xi[i], 1, airspeed * dt / l_v, n1, n2)
        g_w = s_w * _second_order_step(xi[i], 3, airspeed * dt / l_w, n3, n4)
    horizontal = math.sqrt(air_n * air_n + air_e * air_e)
    cos_path, sin_path = 1.0, 0.0  # u along the horizontal flight path through the air
    if horizontal > 1e-9:
        cos_path, sin_path = air_n / horizontal, air_e / horizontal
    return g_u * cos_path - g_v * sin_path, g_u * sin_path + g_v * cos_path, g_w


@kernel(inline="always")
def _discrete_gusts(i, airspeed, gusts, progress, time_before, time_now):
    """Sum of drone i's 1-cosine gusts, NED; advances its distance into each gust.

    ``gusts`` rows: amplitude, length, unit direction n, e, d, start time.
    """
    g_n = g_e = g_d = 0.0
    for k in range(gusts.shape[0]):
        entered = time_now - max(time_before, gusts[k, 5])
        if entered > 0.0:
            progress[i, k] += airspeed * entered
        s = progress[i, k]
        if 0.0 < s <= gusts[k, 1]:
            value = 0.5 * gusts[k, 0] * (1.0 - math.cos(2.0 * math.pi * s / gusts[k, 1]))
            g_n += value * gusts[k, 2]
            g_e += value * gusts[k, 3]
            g_d += value * gusts[k, 4]
    return g_n, g_e, g_d


@drone_loop(PARALLEL_FROM_LIGHT)
def wind_loop(
    position: np.ndarray,
    velocity: np.ndarray,
    out: np.ndarray,
    steady: tuple[float, float, float],
    profile: tuple[int, float, float, float],
    levels: tuple[float, float],
    table: np.ndarray,
    airspeed_floor: float,
    xi: np.ndarray,
    dt: float,
    start: bool,
    normals: np.ndarray,
    modes: np.ndarray,
    amplitudes: np.ndarray,
    gusts: np.ndarray,
    progress: np.ndarray,
    time_before: float,
    time_now: float,
) -> None:
    """Wind of every drone at ``time_now`` [s] into ``out`` (N, 3) NED [m/s]; advances the
    turbulence states ``xi`` (N, 5) and the gusts' ``progress`` (N, G) [m] over ``dt`` [s].

    ``position``, ``velocity``: (N, 3) NED [m], [m/s] over the ground; ``steady``: the
    reference steady wind NED [m/s]; ``profile``: (code, reference height [m], exponent,
    roughness [m]), see :func:`profile_factor`; ``levels``: steady and gust scales (1 =
    100 %); ``table``: :func:`turbulence_table` ((2, 6) or (3, 6)), (0, 6) without
    turbulence; ``start``: draw ``xi`` from the stationary distribution; ``normals``,
    ``modes``, ``amplitudes``: this step's noise (see :func:`_noise`); ``gusts``: one row
    per gust (see :func:`_discrete_gusts`).
    """
    kind, reference_height, exponent, roughness = profile
    steady_n, steady_e, steady_d = steady
    level, gust_level = levels
    turbulent = table.shape[0] > 0
    for i in prange(position.shape[0]):
        factor = level * profile_factor(
            -position[i, 2], kind, reference_height, exponent, roughness
        )
        w_n = factor * steady_n
        w_e = factor * steady_e
        w_d = factor * steady_d
        air_n = velocity[i, 0] - w_n
        air_e = velocity[i, 1] - w_e
        air_d = velocity[i, 2] - w_d
        airspeed = max(math.sqrt(air_n * air_n + air_e * air_e + air_d * air_d), airspeed_floor)
        t_n = t_e = t_d = 0.0
        if turbulent:
            random = (normals, modes, amplitudes)
            t_n, t_e, t_d = _turbulence(
                i, position, air_n, air_e, airspeed, table, xi, dt, start, random
            )
        g_n, g_e, g_d = _discrete_gusts(i, airspeed, gusts, progress, time_before, time_now)
        out[i, 0] = w_n + gust_level * (t_n + g_n)
        out[i, 1] = w_e + gust_level * (t_e + g_e)
        out[i, 2] = w_d + gust_level * (t_d + g_d)
