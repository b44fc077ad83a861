"""Environment registry: one typed description (``irlbench.envs.base.EnvInfo``) per env.

Keys of ``ENVS`` are the names of the Hydra ``env`` group (``conf/env/<name>.yaml``). Each gym id
is registered here with its ``TimeLimit`` from the description's horizon. ``TiagoReachInfo`` and
``TiagoPushInfo`` import their modules (and so MuJoCo) only inside their methods, so that Pendulum runs
never import MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch

from irlbench.envs.base import EnvInfo, Expert, Landscape, OptionRule
from irlbench.envs.pendulum import PendulumInfo
from irlbench.envs.perturbations import NOISE_OPTION_RULES, with_noise
from irlbench.envs.tiago_features import TiagoTaskFeatures  # torch only: no MuJoCo
from irlbench.envs.tiago_push_features import TiagoPushTaskFeatures  # torch only: no MuJoCo

__all__ = ["ENVS", "EnvInfo", "Landscape", "PendulumInfo", "TiagoPushInfo", "TiagoReachInfo"]


@dataclass(frozen=True)
class TiagoReachInfo(EnvInfo):
    name: str = "tiago_reach"
    gym_id: str = "irlbench/TiagoReach-v0"
    horizon: int = 100  # 4 s of 40 ms control steps
    picture_kwargs: dict | None = None

    def __post_init__(self):
        if self.picture_kwargs is None:  # a dict default cannot be a dataclass field's default
            object.__setattr__(self, "picture_kwargs", {"render_mode": "rgb_array", "render_size": (360, 480)})

    def make_env(self, *, obs_noise_std: float = 0.0, action_noise_std: float = 0.0, **kwargs) -> gym.Env:
        from irlbench.envs.tiago_reach import OBSERVATION_SPREAD, TiagoReachEnv

        return with_noise(
            TiagoReachEnv(**kwargs),
            self.name,
            OBSERVATION_SPREAD,
            obs_noise_std=obs_noise_std,
            action_noise_std=action_noise_std,
        )

    def option_rules(self) -> dict[str, OptionRule]:
        from irlbench.envs.tiago_reach import OPTION_RULES

        return {**OPTION_RULES, **NOISE_OPTION_RULES}  # the env's own, then the noise wrappers'

    def make_expert(self, env: gym.Env) -> Expert:
        from irlbench.envs.tiago_reach import TiagoReachExpert

        return TiagoReachExpert.for_env(env.unwrapped)

    def state_reward(self, obs: torch.Tensor) -> torch.Tensor:
        from irlbench.envs.tiago_reach import tiago_state_reward

        return tiago_state_reward(obs)

    def task_features(self) -> torch.nn.Module:
        return TiagoTaskFeatures()

    def coverage_states(self, n: int, rng: np.random.Generator) -> np.ndarray:
        from irlbench.envs.tiago_reach import tiago_coverage_states

        return tiago_coverage_states(n, rng)

    def coverage_description(self) -> str:
        from irlbench.envs.tiago_reach import TIAGO_COVERAGE_DESCRIPTION

        return TIAGO_COVERAGE_DESCRIPTION


@dataclass(frozen=True)
class TiagoPushInfo(EnvInfo):
    name: str = "tiago_push"
    gym_id: str = "irlbench/TiagoPush-v0"
    horizon: int = 200  # 8 s of 40 ms control steps
    picture_kwargs: dict | None = None

    def __post_init__(self):
        if self.picture_kwargs is None:  # a dict default cannot be a dataclass field's default
            object.__setattr__(self, "picture_kwargs", {"render_mode": "rgb_array", "render_size": (360, 480)})

    def make_env(self, *, obs_noise_std: float = 0.0, action_noise_std: float = 0.0, **kwargs) -> gym.Env:
        from irlbench.envs.tiago_push import OBSERVATION_SPREAD, TiagoPushEnv

        return with_noise(
            TiagoPushEnv(**kwargs),
            self.name,
            OBSERVATION_SPREAD,
            obs_noise_std=obs_noise_std,
            action_noise_std=action_noise_std,
        )

    def option_rules(self) -> dict[str, OptionRule]:
        from irlbench.envs.tiago_push import OPTION_RULES

        return {**OPTION_RULES, **NOISE_OPTION_RULES}  # the env's own, then the noise wrappers'

    def check_options(self, kwargs) -> None:
        from irlbench.envs.tiago_push import check_options

        check_options(dict(kwargs), self.option_rules())  # one rule per option, then region against distance

    def make_expert(self, env: gym.Env) -> Expert:
        from irlbench.envs.tiago_push import TiagoPushExpert

        return TiagoPushExpert.for_env(env.unwrapped)

    def state_reward(self, obs: torch.Tensor) -> torch.Tensor:
        from irlbench.envs.tiago_push import push_state_reward

        return push_state_reward(obs)

    def task_features(self) -> torch.nn.Module:
        return TiagoPushTaskFeatures()

    def coverage_states(self, n: int, rng: np.random.Generator) -> np.ndarray:
        from irlbench.envs.tiago_push import push_coverage_states

        return push_coverage_states(n, rng)

    def coverage_description(self) -> str:
        from irlbench.envs.tiago_push import PUSH_COVERAGE_DESCRIPTION

        return PUSH_COVERAGE_DESCRIPTION


ENVS: dict[str, EnvInfo] = {info.name: info for info in (PendulumInfo(), TiagoReachInfo(), TiagoPushInfo())}

for _info in ENVS.values():
    if _info.gym_id not in gym.registry:
        gym.register(id=_info.gym_id, entry_point=_info.make_env, max_episode_steps=_info.horizon)
