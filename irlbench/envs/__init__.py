"""Environment registry: the gymnasium ids, horizons, option checks, scripted experts and true state rewards.

The one source of truth for each env's gym id and horizon (the registration below sets the
``TimeLimit`` from it).

Keys of ``ENVS`` are the names of the Hydra ``env`` group (``conf/env/<name>.yaml``).
Modules are imported lazily so that Pendulum runs never import MuJoCo.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

import gymnasium as gym
import numpy as np
import torch

Expert = Callable[[np.ndarray], np.ndarray]


def _resolve(path: str):
    module, attr = path.split(":")
    return getattr(importlib.import_module(module), attr)


@dataclass(frozen=True)
class EnvInfo:
    """What the benchmark knows about one task beyond its gymnasium id."""

    name: str
    gym_id: str
    entry_point: str
    horizon: int
    expert_class: str  # "module:Class" with a ``for_env(env)`` constructor
    state_reward_fn: str  # "module:function" mapping a torch batch [B, obs_dim] to [B]
    options_check: str  # "module:function" raising a one-line ConfigError for bad ``env.kwargs``

    def check_options(self, kwargs: dict) -> None:
        _resolve(self.options_check)(kwargs)

    def make_expert(self, env: gym.Env) -> Expert:
        return _resolve(self.expert_class).for_env(env.unwrapped)

    def state_reward(self, obs: torch.Tensor) -> torch.Tensor:
        """The env's reward as a function of the observation alone (for analysis, never PPO)."""
        return _resolve(self.state_reward_fn)(obs)


ENVS: dict[str, EnvInfo] = {
    "pendulum": EnvInfo(
        name="pendulum",
        gym_id="irlbench/Pendulum-v1",
        entry_point="irlbench.envs.pendulum:make_pendulum",
        horizon=200,
        expert_class="irlbench.envs.pendulum:PendulumExpert",
        state_reward_fn="irlbench.envs.pendulum:pendulum_state_reward",
        options_check="irlbench.envs.pendulum:check_options",
    ),
    "tiago_reach": EnvInfo(
        name="tiago_reach",
        gym_id="irlbench/TiagoReach-v0",
        entry_point="irlbench.envs.tiago_reach:TiagoReachEnv",
        horizon=100,
        expert_class="irlbench.envs.tiago_reach:TiagoReachExpert",
        state_reward_fn="irlbench.envs.tiago_reach:tiago_state_reward",
        options_check="irlbench.envs.tiago_reach:check_options",
    ),
}


for _info in ENVS.values():
    if _info.gym_id not in gym.registry:
        gym.register(id=_info.gym_id, entry_point=_info.entry_point, max_episode_steps=_info.horizon)
