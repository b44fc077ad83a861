"""Environment registry: the gymnasium ids, horizons, option checks, scripted experts and true state rewards.

The one source of truth for each env's gym id and horizon (the registration below sets the
``TimeLimit`` from it).

Keys of ``ENVS`` are the names of the Hydra ``env`` group (``conf/env/<name>.yaml``).
Modules are imported lazily so that Pendulum runs never import MuJoCo.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch

Expert = Callable[[np.ndarray], np.ndarray]


def _resolve(path: str):
    module, attr = path.split(":")
    return getattr(importlib.import_module(module), attr)


@dataclass(frozen=True)
class Landscape:
    """A 2-D slice of an env's observation space on which the report draws reward landscapes."""

    x_label: str  # axis labels, matplotlib mathtext allowed
    y_label: str
    x_range: tuple[float, float]
    y_range: tuple[float, float]
    observations: Callable[[np.ndarray, np.ndarray], np.ndarray]  # x [m], y [m] -> float32 [m, obs_dim]
    to_axes: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]  # [m, obs_dim] -> (x [m], y [m]), for markers
    description: str  # one line for the report: what the slice shows
    resolution: int = 101  # grid points per axis

    def grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Meshgrids x, y [resolution, resolution] and their observations [resolution**2, obs_dim]."""
        x, y = np.meshgrid(np.linspace(*self.x_range, self.resolution), np.linspace(*self.y_range, self.resolution))
        return x, y, self.observations(x.ravel(), y.ravel())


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
    # Reward recovery scores every job of the env on these states, so the set must depend on the env alone.
    coverage_fn: str  # "module:function" (n, rng) -> float32 [m, obs_dim]; m = n unless the set is a fixed grid
    coverage_description_ref: str  # "module:NAME" of a one-line description of that set, for the report
    landscape_fn: str | None = None  # "module:function" () -> Landscape; None: the env has no landscape figure
    picture_kwargs: dict | None = None  # gym.make kwargs that render rgb_array frames offscreen; None: no pictures

    def check_options(self, kwargs: dict) -> None:
        _resolve(self.options_check)(kwargs)

    def make_expert(self, env: gym.Env) -> Expert:
        return _resolve(self.expert_class).for_env(env.unwrapped)

    def state_reward(self, obs: torch.Tensor) -> torch.Tensor:
        """The env's reward as a function of the observation alone (for analysis, never PPO)."""
        return _resolve(self.state_reward_fn)(obs)

    def coverage_states(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """The env's reward-recovery coverage states, float32 [m, obs_dim], drawn from ``rng`` alone."""
        return _resolve(self.coverage_fn)(n, rng)

    def coverage_description(self) -> str:
        return _resolve(self.coverage_description_ref)

    def landscape(self) -> Landscape | None:
        return _resolve(self.landscape_fn)() if self.landscape_fn else None


ENVS: dict[str, EnvInfo] = {
    "pendulum": EnvInfo(
        name="pendulum",
        gym_id="irlbench/Pendulum-v1",
        entry_point="irlbench.envs.pendulum:make_pendulum",
        horizon=200,
        expert_class="irlbench.envs.pendulum:PendulumExpert",
        state_reward_fn="irlbench.envs.pendulum:pendulum_state_reward",
        options_check="irlbench.envs.pendulum:check_options",
        coverage_fn="irlbench.envs.pendulum:pendulum_coverage_states",
        coverage_description_ref="irlbench.envs.pendulum:PENDULUM_COVERAGE_DESCRIPTION",
        landscape_fn="irlbench.envs.pendulum:pendulum_landscape",
    ),
    "tiago_reach": EnvInfo(
        name="tiago_reach",
        gym_id="irlbench/TiagoReach-v0",
        entry_point="irlbench.envs.tiago_reach:TiagoReachEnv",
        horizon=100,
        expert_class="irlbench.envs.tiago_reach:TiagoReachExpert",
        state_reward_fn="irlbench.envs.tiago_reach:tiago_state_reward",
        options_check="irlbench.envs.tiago_reach:check_options",
        coverage_fn="irlbench.envs.tiago_reach:tiago_coverage_states",
        coverage_description_ref="irlbench.envs.tiago_reach:TIAGO_COVERAGE_DESCRIPTION",
        picture_kwargs={"render_mode": "rgb_array", "render_size": (360, 480)},
    ),
}


for _info in ENVS.values():
    if _info.gym_id not in gym.registry:
        gym.register(id=_info.gym_id, entry_point=_info.entry_point, max_episode_steps=_info.horizon)
