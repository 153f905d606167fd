"""One environment of a vector environment (what ``gymnasium.make(id)`` returns), and the
vector environments' same-step autoreset."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv


class SingleEnv(gym.Env):
    """The vector environment ``vector_class`` with one env, as a :class:`gymnasium.Env`.

    The drone is the same kernel's, one row; an episode's last observation is returned
    as it is (the vector env's own same-step reset is hidden: call :meth:`reset` next).
    ``kwargs`` are the vector environment's keyword arguments.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(self, vector_class: type[VectorEnv], **kwargs: Any) -> None:
        self.vector = vector_class(1, **kwargs)
        self.observation_space = self.vector.single_observation_space
        self.action_space = self.vector.single_action_space
        self.render_mode = kwargs.get("render_mode")

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.vector._np_random = self.np_random  # one stream: the env's
        observation, _ = self.vector.reset(options=options)
        return observation[0], {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        observation, reward, terminated, truncated, info = self.vector.step(
            np.asarray(action)[None]
        )
        if "final_obs" in info:
            observation = info["final_obs"]
        return observation[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), {}

    def close(self) -> None:
        self.vector.close()


def same_step_reset(
    observation: np.ndarray, done: np.ndarray, reset_rows: Callable[[np.ndarray], None],
    observe: Callable[[], np.ndarray],
) -> dict[str, Any]:  # fmt: skip
    """Reset the envs where ``done`` (N,) in place (Gymnasium's ``SAME_STEP`` autoreset):
    ``reset_rows(rows)``, then their rows of ``observation`` become ``observe()``'s. The
    info: ``final_obs`` (N, …), the observations before, where ``_final_obs`` is True."""
    if not done.any():
        return {}
    rows = np.flatnonzero(done)
    info = {"final_obs": observation.copy(), "_final_obs": done}
    reset_rows(rows)
    observation[rows] = observe()[rows]
    return info
