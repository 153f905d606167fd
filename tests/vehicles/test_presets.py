"""The airframe presets against their sources: hover speeds, levers, packs, endurance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroswarm import Simulation
from aeroswarm.scenarios.environment import environment_summary
from aeroswarm.scenarios.loading import load_scenario
from aeroswarm.sensing.battery import BATTERY_PACKS, BatteryParameters
from aeroswarm.vehicles.quadcopter.parameters import QUADCOPTER_PRESETS, physics_records

G = 9.81


def test_crazyflie_hovers_near_1700_rad_s_with_foersters_mass_and_bitcrazes_k_t():
    p = QUADCOPTER_PRESETS["crazyflie"]
    assert p.mass == 0.027
    hover = math.sqrt(p.mass * G / (4.0 * p.thrust_coefficient))
    assert p.hover_rotor_speed == pytest.approx(hover, rel=1e-12)
    assert 1600.0 < hover < 1900.0
    assert p.max_thrust > 1.5 * p.mass * G  # room to climb and to steer


def test_crazyflie_motors_sit_46_mm_out_so_the_roll_lever_is_32_5_mm():
    records = physics_records(QUADCOPTER_PRESETS["crazyflie"], 1)
    radius = np.hypot(records["rotor_x"][0], records["rotor_y"][0])
    np.testing.assert_allclose(radius, 0.046, rtol=1e-12)
    np.testing.assert_allclose(np.abs(records["rotor_y"][0]), 0.046 / math.sqrt(2.0))
    assert np.abs(records["rotor_y"][0]) == pytest.approx(0.0325, abs=3e-5)


def test_hummingbird_is_rotors_airframe():
    p = QUADCOPTER_PRESETS["hummingbird"]
    assert (p.layout, p.arm_length, p.rotor_max_speed) == ("+", 0.17, 838.0)
    assert 400.0 < p.hover_rotor_speed < 500.0


@pytest.mark.parametrize("preset", ["swarmlab", "crazyflie", "hummingbird"])
def test_battery_true_picks_the_presets_pack(preset):
    config = load_scenario("controller", sets=[f"preset={preset}", "battery=true"])
    pack = BATTERY_PACKS[preset]
    assert config.battery.capacity == pack.capacity and config.battery.e0 == pack.e0
    # Keys of the user's still win over the preset's pack.
    config = load_scenario(
        "controller", sets=[f"preset={preset}", "battery=true", "battery.capacity=0.1"]
    )
    assert config.battery.capacity == 0.1 and config.battery.e0 == pack.e0


def test_packs_are_swarmlabs_curve_scaled_per_cell():
    assert BATTERY_PACKS["swarmlab"] == BatteryParameters()
    cell = BATTERY_PACKS["crazyflie"]
    assert (cell.capacity, cell.e0) == (0.25, pytest.approx(4.23))
    assert cell.cutoff_voltage == pytest.approx(3.0)
    three = BATTERY_PACKS["hummingbird"]
    assert three.e0 == pytest.approx(12.69) and three.capacity == 2.1
    # The end-of-discharge drop falls off over the same share of the capacity.
    assert cell.exponential_rate * cell.capacity == pytest.approx(29.89 * 1.2)


def test_a_crazyflie_on_its_own_pack_hovers_for_five_to_eight_minutes():
    sim = Simulation.from_scenario(
        "controller",
        sets=["preset=crazyflie", "autopilot=position", "command.position_e=0", "battery=true",
              "duration=2", "plots=false"],
    )  # fmt: skip
    sim.run()
    battery = environment_summary(sim)["battery"]["quadcopters"]
    assert 5 * 60.0 < battery["endurance_s"] < 8 * 60.0
    assert 7.0 < battery["mean_power_w"] < 10.0
