"""The PettingZoo swarm: the parallel API and seed tests, and crashed agents leaving."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
flocking = pytest.importorskip("aeroswarm.envs.flocking")

from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402


def test_parallel_api():
    parallel_api_test(flocking.parallel_env(drones=6, max_episode_s=2.0), num_cycles=50)


def test_parallel_seed():
    parallel_seed_test(lambda: flocking.parallel_env(drones=5, max_episode_s=1.0), num_cycles=30)


def test_observation_holds_the_nearest_neighbours_within_radio_range():
    env = flocking.parallel_env(drones=4, neighbors=3, radio_range=8.0, distance=7.0)
    observations, _ = env.reset(seed=0)
    first = observations["drone_0"]
    assert first.shape == (9 + 7 * 3 + 3,)
    slots = first[9 : 9 + 21].reshape(3, 7)
    present = slots[:, 6] == 1
    assert 1 <= present.sum() < 3  # the diagonal neighbour is beyond 8 m
    distances = np.linalg.norm(slots[present, :3], axis=1)
    assert np.all(distances < 8.0) and np.all(np.diff(distances) >= 0)


def test_a_drone_that_collides_leaves_the_agents():
    env = flocking.parallel_env(drones=2, distance=3.0, obstacles=[])
    env.reset(seed=0)
    actions = {"drone_0": np.array([0, 1, 0.0]), "drone_1": np.array([0, -1, 0.0])}
    for _ in range(40):
        _, rewards, terminations, _, _ = env.step({a: actions[a] for a in env.agents})
        if any(terminations.values()):
            break
    assert terminations == {"drone_0": True, "drone_1": True}
    assert env.agents == [] and rewards["drone_0"] < -10.0


def test_the_olfati_saber_policy_beats_random_actions():
    path = Path(__file__).parents[2] / "examples" / "swarm_policy.py"
    spec = importlib.util.spec_from_file_location("swarm_policy", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    rule = example.episode_return("olfati-saber", drones=6, seconds=5.0, seed=1)
    random = example.episode_return("random", drones=6, seconds=5.0, seed=1)
    assert rule > 0.0 > random and rule - random > 200.0
