"""The ``aero`` effects against their formulas: rotor drag, ground effect, downwash, sag."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroswarm.config.base import StrictModel
from aeroswarm.scenarios.loading import load_scenario
from aeroswarm.sensing.battery import BATTERY_PACKS
from aeroswarm.sensing.power import POWER_MODELS, GroupBattery
from aeroswarm.vehicles.adapters import HoverAdapter
from aeroswarm.vehicles.quadcopter.aero import (
    AeroConfig,
    downwash_loop,
    ground_effect_ratio,
    jet_velocity,
)
from aeroswarm.vehicles.quadcopter.dynamics import STATE_SIZE, derivative

from ..conftest import make_group

G = 9.81
RHO = 1.2682


def _derivative(group, x, wind=(0.0, 0.0, 0.0)):
    dx = np.zeros(STATE_SIZE)
    derivative(x, x[13:17].copy(), group.physics[0], G, RHO, *wind, dx)
    return dx


def _state(altitude=1.0, velocity=(0.0, 0.0, 0.0), rotor_speed=1800.0, yaw=0.0):
    x = np.zeros(STATE_SIZE)
    x[2] = -altitude
    x[3:6] = velocity
    x[6], x[9] = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    x[13:17] = rotor_speed
    return x


def _group(**aero):
    group = make_group("crazyflie")
    group.use_aero(AeroConfig(**aero))
    return group


def test_aero_all_turns_every_effect_on_and_the_default_none():
    on = load_scenario("controller", sets=["aero=all"]).aero
    assert on.rotor_drag and on.ground_effect and on.downwash and on.battery_sag
    off = load_scenario("controller").aero
    assert not (off.rotor_drag or off.ground_effect or off.downwash or off.battery_sag)
    assert isinstance(off, StrictModel) and off.flags == 0 and on.flags == 7


@pytest.mark.parametrize("height_over_radius", [2.0, 4.0])
def test_ground_effect_ratio_is_cheeseman_bennett(height_over_radius):
    radius = 0.0225
    expected = 1.0 / (1.0 - (1.0 / (4.0 * height_over_radius)) ** 2)
    ratio = ground_effect_ratio(height_over_radius * radius, radius)
    assert ratio == pytest.approx(expected, rel=1e-12)
    assert ground_effect_ratio(1.0, radius) == pytest.approx(1.0 + (radius / 4.0) ** 2, rel=1e-6)
    # Held at its z = R/2 value (4/3) below R/2, also on the ground.
    assert ground_effect_ratio(0.0, radius) == pytest.approx(4.0 / 3.0, rel=1e-12)


def test_ground_effect_raises_every_rotors_thrust_in_the_derivative():
    off, on = _group(), _group(ground_effect=True)
    p = on.physics[0]
    x = _state(altitude=2.0 * p["rotor_radius"])
    thrust = 4.0 * p["thrust_coefficient"] * 1800.0**2
    ratio = 1.0 / (1.0 - (1.0 / 8.0) ** 2)
    assert _derivative(off, x)[5] == pytest.approx(G - thrust / p["mass"], rel=1e-12)
    assert _derivative(on, x)[5] == pytest.approx(G - ratio * thrust / p["mass"], rel=1e-12)
    # Far from the ground the effect is gone.
    assert _derivative(on, _state(altitude=20.0))[5] == pytest.approx(
        _derivative(off, _state(altitude=20.0))[5], abs=1e-5
    )


def test_rotor_drag_is_the_rotor_speed_sum_times_the_body_velocity():
    group = _group(rotor_drag=True)
    p = group.physics[0]
    k_d, k_z = p["rotor_drag"]
    velocity, wind, yaw = np.array([2.0, -1.0, 0.5]), np.array([0.5, 0.0, 0.0]), 0.7
    x = _state(altitude=20.0, velocity=velocity, yaw=yaw)
    air = velocity - wind
    # Yawed but level: body = NED rotated about the vertical.
    c, s = math.cos(yaw), math.sin(yaw)
    body = np.array([c * air[0] + s * air[1], -s * air[0] + c * air[1], air[2]])
    force_body = -4.0 * 1800.0 * np.array([k_d, k_d, k_z]) * body
    force = np.array([c * force_body[0] - s * force_body[1],
                      s * force_body[0] + c * force_body[1], force_body[2]])  # fmt: skip
    plain = _derivative(_group(), x, tuple(wind))
    dx = _derivative(group, x, tuple(wind))
    np.testing.assert_allclose((dx - plain)[3:6] * p["mass"], force, rtol=1e-10, atol=1e-15)


def test_jet_at_its_reference_points():
    thrust, radius = 0.265, 0.0225
    source = 2.0 * math.sqrt(thrust / (2.0 * RHO * 4.0 * math.pi * radius**2))
    diameter = 2.0 * math.sqrt(2.0) * radius
    assert jet_velocity(thrust, radius, RHO, 0.1, 0.0) == pytest.approx(source)  # potential core
    far = 2.0 * 5.8 * diameter  # where B d_J / z = 1/2
    assert jet_velocity(thrust, radius, RHO, far, 0.0) == pytest.approx(0.5 * source)
    half_width = 0.094 * far
    assert jet_velocity(thrust, radius, RHO, far, half_width) == pytest.approx(0.25 * source)
    assert jet_velocity(thrust, radius, RHO, -0.3, 0.0) == 0.0  # nothing above the drone


def test_downwash_loop_reaches_only_the_drones_below():
    position = np.array([[0.0, 0.0, -1.3], [0.0, 0.0, -1.0], [5.0, 0.0, -1.0]])
    thrust, radius = np.full(3, 0.265), np.full(3, 0.0225)
    offsets, indices = np.array([0, 1, 2, 2]), np.array([1, 0], dtype=np.int32)
    out = np.zeros(3)
    downwash_loop(position, thrust, radius, RHO, offsets, indices, out)
    assert out[0] == 0.0 and out[2] == 0.0
    assert out[1] == pytest.approx(jet_velocity(0.265, 0.0225, RHO, 0.3, 0.0))


def test_downwash_is_a_downward_wind_in_the_derivative():
    group = _group(downwash=True)
    group.physics["downwash_ned"][0] = (0.0, 0.0, 3.0)
    x = _state(altitude=20.0)
    np.testing.assert_allclose(_derivative(group, x), _derivative(_group(), x, (0.0, 0.0, 3.0)))


@pytest.mark.parametrize("sag", [False, True])
def test_battery_sag_scales_the_rotor_speed_limit_with_the_voltage(sag):
    group = _group(battery_sag=sag)
    nominal = group.physics["rotor_max_speed"].copy()
    config = load_scenario("controller", sets=["preset=crazyflie", "battery=true"]).battery
    battery = GroupBattery(group, config, HoverAdapter(), POWER_MODELS.lookup(group))
    battery.pack.charge_drawn[:] = 0.2  # 80 % drawn
    battery.discharge(0.0, 0.01)
    share = battery.pack.voltage / BATTERY_PACKS["crazyflie"].e0 if sag else 1.0
    np.testing.assert_allclose(group.physics["rotor_max_speed"], nominal * share, rtol=1e-12)
    assert (group.physics["rotor_max_speed"] < 0.95 * nominal).all() == sag
