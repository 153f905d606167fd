"""Dryden turbulence: spectra, variance, exact discretisation, correlation between drones."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal, special

from aeroswarm.world.turbulence import _lower_gamma_123, low_altitude_parameters
from aeroswarm.world.wind import (
    TURBULENCE_PARAMETERS,
    Wind,
    WindConfig,
    dryden_psd,
    gust_correlation,
)

AIRSPEED = 25.0


def fly_straight(config, altitudes, east_offsets, steps, dt, course_deg=0.0, seed=1):
    """Gusts (steps, N, 3) NED of drones flying level at AIRSPEED on one course, in calm air."""
    n = len(east_offsets)
    wind = Wind(config, n, np.random.default_rng(seed))
    position = np.zeros((n, 3))
    position[:, 1] = east_offsets
    position[:, 2] = -np.asarray(altitudes, dtype=float)
    course = math.radians(course_deg)
    velocity = np.tile([AIRSPEED * math.cos(course), AIRSPEED * math.sin(course), 0.0], (n, 1))
    record = np.empty((steps, n, 3))
    for k in range(steps):
        record[k] = wind.update(k * dt, position, velocity)
        position += velocity * dt
    return record


def test_incomplete_gamma_helper_matches_scipy_down_to_tiny_arguments():
    for x in np.logspace(-9, 2, 45):
        np.testing.assert_allclose(
            _lower_gamma_123(x), special.gammainc([1, 2, 3], x), rtol=1e-12, atol=1e-300
        )


@pytest.mark.parametrize("band, altitude", [("low", 50.0), ("medium", 700.0)])
@pytest.mark.parametrize("correlation_length", [0.0, 200.0])
def test_spectrum_and_variance_match_dryden(band, altitude, correlation_length):
    """10⁶ samples (50 drones × 20,000 steps of 0.1 s) on a 30° course: in path axes
    (u along the course) each component's Welch PSD is within ±1.5 dB of the analytic
    Dryden spectrum from 4 frequency bins up to fs/10, and its variance within 10 % of σ²."""
    dt, steps, n = 0.1, 20_000, 50
    config = WindConfig(
        turbulence="light", turbulence_model="book", correlation_length=correlation_length
    )
    offsets = 20_000.0 * np.arange(n)  # far apart: 100 correlation lengths
    record = fly_straight(config, [altitude] * n, offsets, steps, dt, course_deg=30.0)
    course = math.radians(30.0)
    along = record[..., 0] * math.cos(course) + record[..., 1] * math.sin(course)
    across = -record[..., 0] * math.sin(course) + record[..., 1] * math.cos(course)
    sigma_and_length = TURBULENCE_PARAMETERS["light"][0 if band == "low" else 1]
    for index, (name, gust) in enumerate(zip("uvw", (along, across, record[..., 2]), strict=True)):
        sigma, length = sigma_and_length[index], sigma_and_length[3 + index]
        assert gust.var() == pytest.approx(sigma**2, rel=0.10)
        frequency, psd = signal.welch(gust.T, fs=1.0 / dt, nperseg=4096, axis=-1)
        psd = psd.mean(axis=0)  # per Hz
        analytic = (
            2.0 * math.pi * dryden_psd(name, 2.0 * math.pi * frequency, sigma, length, AIRSPEED)
        )
        band_mask = (frequency >= 4 * frequency[1]) & (frequency <= 0.1 / dt)
        error_db = 10.0 * np.log10(psd[band_mask] / analytic[band_mask])
        assert np.abs(error_db).max() < 1.5, (name, np.abs(error_db).max())


@pytest.mark.parametrize("dt", [0.002, 0.05, 0.5])
def test_variance_does_not_depend_on_the_step(dt):
    """The book's code drives its filters with unit-variance samples whatever the step,
    so its variance scales with 1/T; the exact discretisation keeps σ² at any step.
    Ensemble of 20,000 independent drones after 40 steps (and at the first sample)."""
    n = 20_000
    config = WindConfig(turbulence="moderate", turbulence_model="book", correlation_length=0.0)
    record = fly_straight(config, [50.0] * n, np.zeros(n), 40, dt)
    sigma = np.array(TURBULENCE_PARAMETERS["moderate"][0][:3])
    for k in (0, 39):
        np.testing.assert_allclose(record[k].std(axis=0), sigma, rtol=0.03)


def test_gusts_of_neighbours_are_correlated_as_exp_minus_r_over_l():
    """Drones side by side (east of each other) flying north: the correlation of their
    gusts over 10⁴ s, averaged over u, v and w, follows ρ(r) = exp(−r/ℓ) within the
    record's statistical error (±0.035 over ten seeds)."""
    separations = np.array([0.0, 10.0, 30.0, 100.0, 200.0, 400.0, 1000.0, 3000.0])
    config = WindConfig(turbulence="light", correlation_length=200.0)
    record = fly_straight(config, [50.0] * separations.size, separations, 50_000, 0.2)
    measured = np.mean([np.corrcoef(record[:, :, c].T)[0] for c in range(3)], axis=0)
    np.testing.assert_allclose(measured, gust_correlation(separations, 200.0), atol=0.05)
    assert measured[1] > 0.9 > 0.1 > measured[-1]  # neighbours alike, distant drones not
    assert gust_correlation(np.array([0.0, 50.0]), 0.0).tolist() == [1.0, 0.0]


def test_independent_drones_are_uncorrelated():
    config = WindConfig(turbulence="light", correlation_length=0.0)
    record = fly_straight(config, [50.0, 50.0], [0.0, 5.0], 20_000, 0.2)
    assert abs(np.corrcoef(record[:, :, 2].T)[0, 1]) < 0.08


def test_same_seed_gives_bit_identical_wind():
    config = WindConfig(speed=5.0, turbulence="severe", gusts=[{"start_time": 0.5}])
    runs = [
        fly_straight(config, [40.0] * 5, 7.0 * np.arange(5), 50, 0.02, seed=s) for s in (3, 3, 4)
    ]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_turbulence_level_can_change_during_a_run():
    wind = Wind(
        WindConfig(turbulence="light", turbulence_model="book", correlation_length=0.0),
        4000,
        np.random.default_rng(0),
    )
    position = np.zeros((4000, 3))
    position[:, 2] = -50.0
    velocity = np.tile([AIRSPEED, 0.0, 0.0], (4000, 1))
    wind.update(0.0, position, velocity)
    wind.turbulence = "severe"  # the filters' scaled states carry over: σ changes at once
    gusts = wind.update(0.05, position, velocity)
    np.testing.assert_allclose(gusts.std(axis=0), [3.18, 3.18, 2.1], rtol=0.05)
    wind.turbulence = "none"
    np.testing.assert_array_equal(wind.update(0.1, position, velocity), 0.0)


def test_mil_f_8785c_low_altitude_check_values():
    """Moderate (W₂₀ = 30 kt): σ_u 2.77 m/s, L_u 116 m, L_w 20 m at 20 m; σ_u 1.55 m/s at
    300 m; σ_w = 0.1 W₂₀ at every low altitude; held below 10 ft."""
    sigma_w = 0.1 * 30.0 * 0.514444
    s_u, s_v, s_w, l_u, l_v, l_w = low_altitude_parameters(sigma_w, 20.0)
    assert (s_u, l_u, l_w) == (pytest.approx(2.77, abs=0.01), pytest.approx(116.0, abs=0.5), 20.0)
    assert s_v == s_u and l_v == l_u and s_w == pytest.approx(1.543, abs=1e-3)
    assert low_altitude_parameters(sigma_w, 300.0)[0] == pytest.approx(1.55, abs=0.01)
    assert low_altitude_parameters(sigma_w, 1.0) == low_altitude_parameters(sigma_w, 3.048)


@pytest.mark.parametrize("altitude", [20.0, 300.0])
def test_mil_f_8785c_is_the_default_and_its_variance_follows_altitude(altitude):
    """An ensemble of 20,000 independent drones has σ of the low-altitude model at its
    altitude, not the book's constant row."""
    n = 20_000
    config = WindConfig(turbulence="moderate", correlation_length=0.0)
    assert config.turbulence_model == "mil-f-8785c"
    record = fly_straight(config, [altitude] * n, np.zeros(n), 20, 0.05)
    sigma = np.array(low_altitude_parameters(0.1 * 30.0 * 0.514444, altitude)[:3])
    np.testing.assert_allclose(record[-1].std(axis=0), sigma, rtol=0.03)
    # Between 1000 and 2000 ft both models blend into the same medium-altitude row.
    high = fly_straight(config, [700.0] * n, np.zeros(n), 2, 0.05)
    np.testing.assert_allclose(high[-1].std(axis=0), 3.0, rtol=0.03)
