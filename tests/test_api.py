"""The Python API: Simulation, the seed-style Drone and Swarm views, examples."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aeroswarm import Drone, Simulation, Swarm

EXAMPLES = sorted(
    path
    for path in (Path(__file__).parents[1] / "examples").glob("*.py")
    if path.name != "train_hover.py"  # minutes of training: tests/envs runs it with a tiny budget
)


def test_drone_views_are_live_rows_of_the_arrays():
    sim = Simulation.from_scenario("controller", drones=3, record=False)
    swarm = sim.swarm
    assert isinstance(swarm, Swarm) and swarm.nb_drones == 3 and len(swarm) == 3
    drone = swarm[1]
    assert isinstance(drone, Drone) and drone.status == "flying"
    sim.run(2.0)
    np.testing.assert_array_equal(drone.pos_ned, sim.group.position_ned[1])
    drone.command["velocity_ned"][:] = [1.0, 0.0, 0.0]
    assert sim.group.command.velocity_ned[1, 0] == 1.0
    assert drone.rates.shape == (3,) and drone.attitude.shape == (3,)
    assert "quadcopters[1]" in repr(drone)


def test_set_pos_like_the_seed_listing_4():
    sim = Simulation.from_scenario("controller", drones=5, record=False)
    rng = np.random.default_rng(5)
    positions = 200.0 * rng.random((3, 5))
    positions[2] = -20.0 - positions[2] * 0.3
    sim.swarm.set_pos(positions)
    np.testing.assert_array_equal(sim.swarm.positions, positions.T)
    with pytest.raises(ValueError, match="positions must be"):
        sim.swarm.set_pos(np.zeros((4, 4)))


def test_stages_can_be_listed_and_removed():
    sim = Simulation.from_scenario("controller")
    assert sim.stages == ["command", "recorder"]
    sim.remove_stage("command")
    sim.group.command.velocity_ned[0] = [0.0, 2.0, 0.0]
    sim.run(3.0)
    assert sim.group.velocity_ned[0, 1] == pytest.approx(2.0, abs=0.05)
    with pytest.raises(KeyError, match="no stage named 'nope'"):
        sim.remove_stage("nope")


def test_from_scenario_accepts_nested_and_set_style_overrides():
    sim = Simulation.from_scenario(
        "controller", sets=["preset=crazyflie"], rates={"record_hz": 50}, duration=1.0
    )
    assert sim.config.preset == "crazyflie" and sim.config.rates.record_hz == 50
    sim.run()
    assert sim.recording.time.size == 51 and sim.time == 1.0


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.stem for e in EXAMPLES])
def test_examples_run(example, tmp_path):
    result = subprocess.run(
        [sys.executable, str(example)], cwd=tmp_path, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip()
