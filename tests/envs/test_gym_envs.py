"""The Gymnasium environments: the checker, spaces, autoreset and bit-identical seeding."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
envs = pytest.importorskip("aeroswarm.envs")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import aeroswarm.errors as envs_errors  # noqa: E402


@pytest.mark.parametrize("env_id", sorted(envs.VECTOR_ENVS))
def test_check_env_passes(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("action", ["rotor_speeds", "thrust_body_rates", "attitude", "velocity"])
def test_vector_env_spaces_and_hover_at_zero_action(action):
    env = gym.make_vec(
        "aeroswarm/Hover-v0", num_envs=3, vectorization_mode="vector_entry_point", action=action
    )
    assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    observation, _ = env.reset(seed=0)
    assert observation.shape == (3, *env.single_observation_space.shape)
    start = observation[:, :3].copy()
    for _ in range(50):  # 0.5 s; a zero action is hover at every level
        observation, reward, terminated, truncated, _ = env.step(
            np.zeros((3, *env.single_action_space.shape), dtype=np.float32)
        )
    assert reward.shape == (3,) and not terminated.any() and not truncated.any()
    np.testing.assert_allclose(observation[:, :3], start, atol=0.05)


def _rollout(seed, steps=40, n=4, **kw):
    env = gym.make_vec("aeroswarm/ReachPosition-v0", num_envs=n,
                       vectorization_mode="vector_entry_point", **kw)  # fmt: skip
    observations = [env.reset(seed=seed)[0]]
    actions = np.random.default_rng(5).uniform(-1, 1, (steps, n, 4)).astype(np.float32)
    for a in actions:
        observations.append(env.step(a)[0])
    return np.array(observations)


def test_seeding_is_bit_identical_and_seeds_differ():
    ranges = {"mass": 0.2, "inertia": 0.2, "thrust_coefficient": 0.1, "wind": 2.0}
    first = _rollout(3, domain_randomization=ranges, wind={"turbulence": "light"})
    again = _rollout(3, domain_randomization=ranges, wind={"turbulence": "light"})
    other = _rollout(4, domain_randomization=ranges, wind={"turbulence": "light"})
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)


def test_a_crash_terminates_that_env_only_and_it_is_reset():
    env = gym.make_vec("aeroswarm/Hover-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       action="rotor_speeds")  # fmt: skip
    env.reset(seed=1)
    action = np.zeros((3, 4), dtype=np.float32)
    action[1] = -1.0  # rotors off: it falls
    for _ in range(200):
        observation, reward, terminated, _, info = env.step(action)
        if terminated.any():
            break
    assert terminated.tolist() == [False, True, False]
    assert reward[1] == -1.0 and info["_final_obs"].tolist() == [False, True, False]
    assert np.abs(observation[1, :3]).max() <= 1.0  # reset within 1 m of its target…
    assert info["final_obs"][1, 2] < -2.0  # …its last observation far below it


def test_episodes_truncate_at_max_episode_s():
    env = gym.make_vec("aeroswarm/VelocityTracking-v0", num_envs=2,
                       vectorization_mode="vector_entry_point", max_episode_s=0.1)  # fmt: skip
    env.reset(seed=0)
    flags = [env.step(np.zeros((2, 4), dtype=np.float32))[3] for _ in range(10)]
    assert [bool(f.all()) for f in flags] == [False] * 9 + [True]


def test_body_frame_and_rotor_speed_observations():
    env = gym.make("aeroswarm/Hover-v0", observation={"frame": "body", "rotor_speeds": True})
    observation, _ = env.reset(seed=0)
    assert observation.shape == (17,) and 0.5 < observation[-1] < 0.7  # hover Ω/Ω_max


def test_a_proportional_policy_holds_the_hover_target_and_beats_random():
    env = gym.make_vec("aeroswarm/Hover-v0", num_envs=32, vectorization_mode="vector_entry_point",
                       action="velocity")  # fmt: skip
    returns = {}
    for policy in ("proportional", "random"):
        observation, _ = env.reset(seed=2)
        rng, total = np.random.default_rng(0), 0.0
        for _ in range(400):  # 4 s of the 5 s episode
            if policy == "random":
                action = rng.uniform(-1, 1, (32, 3))
            else:  # v = 1.5 e, in units of the speed limits (10 and 5 m/s: swarmlab's)
                action = np.clip(1.5 * observation[:, :3] / [10.0, 10.0, 5.0], -1, 1)
            observation, reward, *_ = env.step(action.astype(np.float32))
            total += reward.mean()
        returns[policy] = total
        if policy == "proportional":
            assert np.linalg.norm(observation[:, :3], axis=1).max() < 0.1
    assert returns["proportional"] > 2 * returns["random"]


def test_record_path_writes_a_run_folder_that_replay_opens(tmp_path):
    from aeroswarm.gui.replay import load_run

    env = gym.make_vec("aeroswarm/Hover-v0", num_envs=20, vectorization_mode="vector_entry_point",
                       record_path=tmp_path / "episode", max_episode_s=0.5)  # fmt: skip
    env.reset(seed=0)
    for _ in range(100):  # 1 s: two episodes
        env.step(np.zeros((20, 4), dtype=np.float32))
    env.close()
    recording = load_run(tmp_path / "episode")
    positions = next(iter(recording.groups.values()))["position_ned"]
    assert positions.shape == (51, 16, 3) and recording.time[-1] == pytest.approx(1.0)


def test_aero_effects_change_the_flight_and_the_refused_ones_say_why():
    """Rotor drag changes a flight under random actions; off, the flight is the default's
    bit for bit; downwash and battery sag have no place in a one-drone env."""
    default = _rollout(2)
    off = _rollout(2, aero={"rotor_drag": False})
    drag = _rollout(2, aero={"rotor_drag": True, "ground_effect": True})
    assert np.array_equal(default, off)
    assert not np.array_equal(default, drag)
    assert np.all(np.isfinite(drag))
    for refused in ("all", {"downwash": True}, {"battery_sag": True}):
        with pytest.raises(envs_errors.ConfigError, match="cannot act in an env"):
            gym.make_vec("aeroswarm/Hover-v0", num_envs=2, vectorization_mode="vector_entry_point",
                         aero=refused)  # fmt: skip
