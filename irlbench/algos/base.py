"""The one interface every method implements.

A method turns demonstrations into a state-only reward that PPO trains on. The trainer owns
everything shared (envs, PPO settings, evaluation on the true reward, artifacts); a method owns
only how its reward is produced and updated:

- ``reward_module()``: the current reward r(s) as a torch module [B, obs_dim] -> [B]
  (exported as ``reward.pt`` and drawn as a landscape);
- ``wrap_env(venv)``: the training env PPO sees (by default: rewards relabelled by r(s_t));
- ``callbacks()``: SB3 callbacks that update the reward from PPO's rollouts;
- ``learn(ppo, total_timesteps, on_rollout_end)``: the training loop; the default is PPO's own
  ``learn`` with those callbacks. ``on_rollout_end(ppo)`` must be called once per rollout.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, ClassVar

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from irlbench.config import MethodConfig, RunConfig
from irlbench.demos import Demonstrations
from irlbench.envs import EnvInfo
from irlbench.rewards import RelabelRewardVecEnv, numpy_reward

RolloutEndHook = Callable[[PPO], None]


@dataclass
class MethodContext:
    """What a method may use. The true reward is deliberately absent."""

    demos: Demonstrations
    observation_space: gym.spaces.Box
    action_space: gym.spaces.Box
    env_info: EnvInfo
    run: RunConfig
    out_dir: Path
    seed: int

    @property
    def obs_dim(self) -> int:
        return int(self.observation_space.shape[0])


class Method(ABC):
    config_class: ClassVar[type[MethodConfig]]

    def __init__(self, config: MethodConfig, context: MethodContext):
        self.config = config
        self.context = context
        self.rng = np.random.default_rng(context.seed)
        self.latest_losses: dict[str, float] = {}

    @abstractmethod
    def reward_module(self) -> nn.Module:
        """The reward PPO currently trains on, as a module mapping [B, obs_dim] to [B]."""

    def wrap_env(self, venv: VecEnv) -> VecEnv:
        return RelabelRewardVecEnv(venv, numpy_reward(self.reward_module()))

    def callbacks(self) -> list[BaseCallback]:
        return []

    def learn(self, ppo: PPO, total_timesteps: int, on_rollout_end: RolloutEndHook) -> None:
        ppo.learn(total_timesteps, callback=CallbackList([*self.callbacks(), OnRolloutEnd(on_rollout_end)]))


class OnRolloutEnd(BaseCallback):
    """Calls ``hook(model)`` at the end of every PPO rollout."""

    def __init__(self, hook: RolloutEndHook):
        super().__init__()
        self.hook = hook

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        self.hook(self.model)
