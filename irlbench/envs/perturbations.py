"""Observation and action noise, the same for every env and method (``env.kwargs.obs_noise_std`` and
``env.kwargs.action_noise_std``).

- Observation noise: each observation returned to the agent (the policy and every learned reward, which
  read what the agent sees) gets independent Gaussian noise of standard deviation
  ``obs_noise_std * spread[d]`` on dimension ``d``, where ``spread`` is the env's observation spread
  (its ``OBSERVATION_SPREAD``: the standard deviation of each dimension over the scripted expert's
  states, ``irlbench.demos.expert_state_spread``). ``obs_noise_std = 0.1`` is thus a tenth of what the expert's states
  vary by, in every dimension alike.
- Action noise: Gaussian noise of standard deviation ``action_noise_std`` on the normalized action (the
  action mapped to [-1, 1] across the action space), added before the action is clipped to the space.

The env computes its reward and ``info`` (``is_success``) from its own, noiseless state: the wrappers
change only what the agent gets and what the env executes. Noise is drawn from the wrappers' own
generators, seeded from the ``reset`` seed (a fixed seed gives the same noise, and the env's own random
draws are those of the noiseless env); a std of 0 adds no wrapper at all.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from irlbench.envs.base import OptionRule, check_options, non_negative

NOISE_OPTION_RULES: dict[str, OptionRule] = {
    "obs_noise_std": (">= 0", non_negative),
    "action_noise_std": (">= 0", non_negative),
}
# Noise streams: the reset seed and one of these make each wrapper's generator, so that observation and
# action noise are independent of each other and of the env's own draws.
OBSERVATION_STREAM = 1
ACTION_STREAM = 2


class _SeededNoise:
    """A generator re-seeded from each ``reset(seed=...)``; unseeded resets keep drawing from it."""

    def __init__(self, stream: int):
        self.stream = stream
        self.rng = np.random.default_rng()

    def reseed(self, seed: int | None) -> None:
        if seed is not None:
            self.rng = np.random.default_rng([self.stream, seed])


class ObservationNoise(gym.ObservationWrapper):
    """Adds N(0, scale[d]^2) to dimension d of every observation (the env's reward and info are untouched).

    The observation space is kept: noisy observations may leave a bounded space's box (Pendulum's).
    """

    def __init__(self, env: gym.Env, scale: np.ndarray):
        super().__init__(env)
        self.scale = np.asarray(scale, dtype=np.float64)
        if self.scale.shape != env.observation_space.shape:
            raise ValueError(f"noise scale shape {self.scale.shape} != observation shape {env.observation_space.shape}")
        self._noise = _SeededNoise(OBSERVATION_STREAM)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._noise.reseed(seed)
        return super().reset(seed=seed, options=options)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        noisy = observation + self._noise.rng.normal(0.0, self.scale)
        return noisy.astype(self.observation_space.dtype)


class ActionNoise(gym.ActionWrapper):
    """Executes clip(a + std * half_width * N(0, 1), low, high): noise of ``std`` on the normalized action."""

    def __init__(self, env: gym.Env, std: float):
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box) or not space.is_bounded():
            raise ValueError(f"action noise needs a bounded Box action space, got {space}")
        self.scale = std * (space.high.astype(np.float64) - space.low) / 2
        self._noise = _SeededNoise(ACTION_STREAM)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._noise.reseed(seed)
        return super().reset(seed=seed, options=options)

    def action(self, action: np.ndarray) -> np.ndarray:
        space = self.action_space
        noisy = np.asarray(action, dtype=np.float64) + self._noise.rng.normal(0.0, self.scale)
        return np.clip(noisy, space.low, space.high).astype(space.dtype)


def with_noise(
    env: gym.Env,
    env_name: str,
    observation_spread: np.ndarray,
    *,
    obs_noise_std: float = 0.0,
    action_noise_std: float = 0.0,
) -> gym.Env:
    """``env`` with the noise options applied (a one-line ConfigError for a bad value); the env entry
    points call it on their noiseless env."""
    check_options(env_name, NOISE_OPTION_RULES, {"obs_noise_std": obs_noise_std, "action_noise_std": action_noise_std})
    if action_noise_std > 0:
        env = ActionNoise(env, float(action_noise_std))
    if obs_noise_std > 0:
        env = ObservationNoise(env, float(obs_noise_std) * np.asarray(observation_spread))
    return env
