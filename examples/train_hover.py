"""PPO (stable-baselines3) learns to hover and hold a position on the batched vector env.

Trains on ``aeroswarm/Hover-v0`` (velocity actions, ``num_envs`` drones of one group, one
kernel call per step), saves the policy and a learning-curve PNG, then evaluates the
mean position error over the last second of 100 episodes beside a random policy's.
Needs ``pip install torch stable-baselines3`` (CPU torch is enough)::

    python examples/train_hover.py [--minutes 10] [--envs 64] [--out runs/train_hover]
    python examples/train_hover.py --steps 2000   # a smoke test
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv

import aeroswarm.envs  # noqa: F401 (registers the ids)

ENV_ID = "aeroswarm/Hover-v0"
OPTIONS = {"action": "velocity", "control_hz": 50.0, "max_episode_s": 5.0}


class Sb3VecEnv(VecEnv):
    """A Gymnasium 1.x vector env (same-step autoreset) behind stable-baselines3's VecEnv."""

    def __init__(self, env: gym.vector.VectorEnv) -> None:
        self.env = env
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self._actions = None
        self._seed: int | None = None

    def reset(self) -> np.ndarray:
        observation, _ = self.env.reset(seed=self._seed)
        self._seed = None
        return observation

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        observation, reward, terminated, truncated, info = self.env.step(self._actions)
        done = terminated | truncated
        infos = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(done):
            infos[i] = {"terminal_observation": info["final_obs"][i],
                        "TimeLimit.truncated": bool(truncated[i])}  # fmt: skip
        return observation, reward, done, infos

    def seed(self, seed: int | None = None):
        self._seed = seed
        return [seed] * self.num_envs

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.env, attr_name)] * self.num_envs

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [getattr(self.env, method_name)(*args, **kwargs)] * self.num_envs

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * self.num_envs


class Curve(BaseCallback):
    """Mean episode return against env steps; stops at the wall-time budget."""

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.deadline = time.perf_counter() + seconds
        self.points: list[tuple[int, float]] = []
        self._returns: np.ndarray | None = None
        self._finished: list[float] = []

    def _on_step(self) -> bool:
        rewards, dones = self.locals["rewards"], self.locals["dones"]
        if self._returns is None:
            self._returns = np.zeros_like(rewards, dtype=np.float64)
        self._returns += rewards
        self._finished += self._returns[dones].tolist()
        self._returns[dones] = 0.0
        if len(self._finished) >= 50:
            self.points.append((self.num_timesteps, float(np.mean(self._finished))))
            self._finished = []
        return time.perf_counter() < self.deadline


def position_error(policy, episodes: int = 100, seed: int = 123) -> float:
    """Mean ‖p − target‖ [m] over the last second of ``episodes`` episodes (one batch); an
    episode that crashed or left the bound counts as the bound (5 m)."""
    env = gym.make_vec(ENV_ID, num_envs=episodes, vectorization_mode="vector_entry_point",
                       **OPTIONS)  # fmt: skip
    observation, _ = env.reset(seed=seed)
    steps = int(OPTIONS["max_episode_s"] * OPTIONS["control_hz"])
    last_second = int(OPTIONS["control_hz"])
    errors, alive = [], np.ones(episodes, dtype=bool)
    for k in range(steps - 1):  # the last step would autoreset
        observation, _, terminated, _, _ = env.step(policy(observation))
        alive &= ~terminated
        if k >= steps - 1 - last_second:
            errors.append(np.where(alive, np.linalg.norm(observation[:, :3], axis=1), np.nan))
    per_episode = np.where(alive, np.vstack(errors).mean(axis=0), env.bound)
    return float(per_episode.mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0, help="wall-time budget")
    parser.add_argument("--steps", type=int, default=3_000_000, help="env-step budget")
    parser.add_argument("--envs", type=int, default=64)
    parser.add_argument("--out", type=Path, default=Path("runs/train_hover"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    env = Sb3VecEnv(gym.make_vec(ENV_ID, num_envs=args.envs,
                                 vectorization_mode="vector_entry_point", **OPTIONS))  # fmt: skip
    env.seed(0)
    n_steps = max(8, min(256, args.steps // args.envs))
    model = PPO("MlpPolicy", env, n_steps=n_steps, batch_size=min(4096, n_steps * args.envs),
                learning_rate=1e-3, gamma=0.98, seed=0, verbose=0, device="cpu")  # fmt: skip
    curve = Curve(60.0 * args.minutes)
    started = time.perf_counter()
    model.learn(total_timesteps=args.steps, callback=curve)
    minutes = (time.perf_counter() - started) / 60.0
    model.save(args.out / "policy")
    _plot(curve.points, args.out / "learning_curve.png")
    trained = position_error(lambda o: model.predict(o, deterministic=True)[0])
    rng = np.random.default_rng(0)
    random = position_error(lambda o: rng.uniform(-1, 1, (o.shape[0], 3)).astype(np.float32))
    print(f"trained {model.num_timesteps:,} env steps in {minutes:.1f} min on {args.envs} envs")
    print(f"mean position error over the last second: PPO {trained:.3f} m, random {random:.3f} m")
    print(f"wrote {args.out / 'policy.zip'} and {args.out / 'learning_curve.png'}")


def _plot(points: list[tuple[int, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(6, 3.5))
    if points:
        steps, returns = zip(*points, strict=True)
        axes.plot(steps, returns)
    axes.set_xlabel("env steps")
    axes.set_ylabel("mean episode return")
    axes.set_title("PPO on aeroswarm/Hover-v0")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


if __name__ == "__main__":
    main()
