"""Oracle: PPO on the env's true reward; the upper bound every comparison shows."""

from __future__ import annotations

from dataclasses import dataclass

from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from irlbench.algos.base import Method
from irlbench.config import MethodConfig
from irlbench.rewards import StateRewardFunction


@dataclass
class OracleConfig(MethodConfig):
    name: str = "oracle"


class Oracle(Method):
    config_class = OracleConfig

    def reward_module(self) -> nn.Module:
        # Exported for the landscapes; PPO itself gets the env's reward (actions cost included).
        return StateRewardFunction(self.context.env_info.state_reward)

    def wrap_env(self, venv: VecEnv) -> VecEnv:
        return venv
