"""Oracle: PPO on the env's true reward; the upper bound every comparison shows."""

from __future__ import annotations

from dataclasses import dataclass

from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from irlbench.algos.base import Method, TrainingStats
from irlbench.config import MethodConfig
from irlbench.rewards import StateRewardFunction
from irlbench.rollouts import Rollout


@dataclass
class OracleConfig(MethodConfig):
    name: str = "oracle"


class Oracle(Method):
    config_class = OracleConfig
    uses_true_reward = True

    def reward_module(self) -> nn.Module:
        # Exported for the landscapes; PPO itself gets the env's reward (actions cost included).
        return StateRewardFunction(self.context.true_state_reward)

    def reward_env(self, venv: VecEnv) -> VecEnv:
        return venv

    def on_rollout_end(self, rollout: Rollout) -> TrainingStats:
        return {}
