"""Environment registry: one typed description (``irlbench.envs.base.EnvInfo``) per env.

Keys of ``ENVS`` are the names of the Hydra ``env`` group (``conf/env/<name>.yaml``). Each gym id
is registered here with its ``TimeLimit`` from the description's horizon. The TIAGo++ tasks
(``TiagoTaskInfo``) import their modules (and so MuJoCo) only inside their methods, so that Pendulum runs
never import MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import import_module

import gymnasium as gym
import numpy as np
import torch

from irlbench.envs.base import EnvInfo, Expert, Landscape, OptionRule
from irlbench.envs.pendulum import PendulumInfo
from irlbench.envs.perturbations import NOISE_OPTION_RULES, with_noise
from irlbench.envs.tiago_features import TiagoTaskFeatures  # torch only: no MuJoCo
from irlbench.envs.tiago_push_features import TiagoPushTaskFeatures  # torch only: no MuJoCo

__all__ = ["ENVS", "EnvInfo", "Landscape", "PendulumInfo", "TiagoTaskInfo"]


@dataclass(frozen=True)
class TiagoTaskInfo(EnvInfo):
    """A TIAGo++ task, described by its module ``irlbench.envs.<module>``, imported (with MuJoCo) only when a
    method here is called: it exports ``TASK``, a ``tiago_scene.TaskExports``."""

    module: str = ""
    features: type[torch.nn.Module] | None = None  # the task features (torch only: importable without MuJoCo)
    picture_kwargs: dict | None = field(default_factory=lambda: {"render_mode": "rgb_array", "render_size": (360, 480)})

    def _task(self):
        return import_module(f"irlbench.envs.{self.module}").TASK

    def make_env(self, *, obs_noise_std: float = 0.0, action_noise_std: float = 0.0, **kwargs) -> gym.Env:
        task = self._task()
        return with_noise(
            task.env(**kwargs),
            self.name,
            task.observation_spread,
            obs_noise_std=obs_noise_std,
            action_noise_std=action_noise_std,
        )

    def option_rules(self) -> dict[str, OptionRule]:
        return {**self._task().option_rules, **NOISE_OPTION_RULES}  # the env's own, then the noise wrappers'

    def check_options(self, kwargs) -> None:
        task = self._task()
        if task.check_options is None:
            super().check_options(kwargs)
        else:  # rules across options too (push: the goal region against the goal distance)
            task.check_options(dict(kwargs), self.option_rules())

    def make_expert(self, env: gym.Env) -> Expert:
        return self._task().expert.for_env(env.unwrapped)

    def state_reward(self, obs: torch.Tensor) -> torch.Tensor:
        return self._task().state_reward(obs)

    def task_features(self) -> torch.nn.Module | None:
        return self.features() if self.features else None

    def coverage_states(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self._task().coverage_states(n, rng)

    def coverage_description(self) -> str:
        return self._task().coverage_description


TIAGO_REACH = TiagoTaskInfo(
    name="tiago_reach",
    gym_id="irlbench/TiagoReach-v0",
    horizon=100,  # 4 s of 40 ms control steps
    module="tiago_reach",
    features=TiagoTaskFeatures,
)
TIAGO_PUSH = TiagoTaskInfo(
    name="tiago_push",
    gym_id="irlbench/TiagoPush-v0",
    horizon=200,  # 8 s of 40 ms control steps
    module="tiago_push",
    features=TiagoPushTaskFeatures,
)

ENVS: dict[str, EnvInfo] = {info.name: info for info in (PendulumInfo(), TIAGO_REACH, TIAGO_PUSH)}

for _info in ENVS.values():
    if _info.gym_id not in gym.registry:
        gym.register(id=_info.gym_id, entry_point=_info.make_env, max_episode_steps=_info.horizon)
