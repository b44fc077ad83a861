"""Pendulum-v1 with a success signal, its true state reward and a scripted expert.

Dynamics and reward are gymnasium's Pendulum-v1, unchanged. Angles follow gymnasium:
theta = 0 is upright; observations are (cos theta, sin theta, theta_dot).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from gymnasium.envs.classic_control.pendulum import PendulumEnv

from irlbench.errors import ConfigError

# Success: upright within UPRIGHT_ANGLE rad and slower than UPRIGHT_SPEED rad/s for the last
# UPRIGHT_STEPS steps (1 s at dt = 0.05). The expert reaches it within ~4 s of a 10 s episode.
UPRIGHT_ANGLE = 0.2
UPRIGHT_SPEED = 1.0
UPRIGHT_STEPS = 20


class PendulumWithSuccess(gym.Wrapper):
    """Adds ``info["is_success"]`` (held upright over the last UPRIGHT_STEPS steps)."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self._upright_steps = 0

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._upright_steps = 0
        info["is_success"] = False
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        theta = np.arctan2(obs[1], obs[0])
        upright = abs(theta) < UPRIGHT_ANGLE and abs(obs[2]) < UPRIGHT_SPEED
        self._upright_steps = self._upright_steps + 1 if upright else 0
        info["is_success"] = self._upright_steps >= UPRIGHT_STEPS
        return obs, reward, terminated, truncated, info


def make_pendulum(**kwargs) -> gym.Env:
    """Entry point of ``irlbench/Pendulum-v1`` (TimeLimit is added by the registration)."""
    return PendulumWithSuccess(PendulumEnv(**kwargs))


PENDULUM_OPTIONS = ("g", "render_mode")  # gymnasium PendulumEnv's keyword arguments


def check_options(kwargs: dict) -> None:
    """Raise a one-line ConfigError for the first unknown or invalid ``env.kwargs`` entry."""
    for key in kwargs:
        if key not in PENDULUM_OPTIONS:
            accepted = ", ".join(PENDULUM_OPTIONS)
            raise ConfigError(f"invalid config: env.kwargs.{key} is not an option of pendulum (accepted: {accepted})")
    g = kwargs.get("g", 10.0)
    is_number = isinstance(g, (int, float)) and not isinstance(g, bool)
    if not (is_number and np.isfinite(g) and g > 0):
        raise ConfigError(f"invalid config: env.kwargs.g must be > 0 (got {float(g) if is_number else g!r})")
    render_mode = kwargs.get("render_mode")
    if render_mode not in (None, "human", "rgb_array"):
        rule = "null, 'human' or 'rgb_array'"
        raise ConfigError(f"invalid config: env.kwargs.render_mode must be {rule} (got {render_mode!r})")


def pendulum_state_reward(obs: torch.Tensor) -> torch.Tensor:
    """Pendulum's reward without the action cost: -(theta^2 + 0.1 theta_dot^2), shape [B]."""
    theta = torch.atan2(obs[:, 1], obs[:, 0])
    return -(theta**2 + 0.1 * obs[:, 2] ** 2)


class PendulumExpert:
    """Energy-based swing-up, switching to a PD controller once within ``catch_angle`` of upright.

    Contract (tests/test_pendulum.py): mean return > -200 and success >= 95 % over the episodes seeded
    0-99; the measured values are in docs/pendulum.md.
    """

    def __init__(self, energy_gain: float = 1.0, catch_angle: float = 0.5, kp: float = 10.0, kd: float = 2.0):
        self.energy_gain, self.catch_angle, self.kp, self.kd = energy_gain, catch_angle, kp, kd

    @classmethod
    def for_env(cls, env: gym.Env) -> PendulumExpert:
        return cls()

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        cos_theta, sin_theta, theta_dot = (float(x) for x in obs)
        if cos_theta > np.cos(self.catch_angle):
            torque = -(self.kp * np.arctan2(sin_theta, cos_theta) + self.kd * theta_dot)
        else:
            # Energy (0 when at rest upright) of theta_dd = 15 sin(theta) + 3 u; pumping with
            # u ~ -E * theta_dot raises it monotonically. A resting pendulum gets a first kick.
            energy = 0.5 * theta_dot**2 + 15.0 * (cos_theta - 1.0)
            torque = self.energy_gain * -energy * theta_dot if abs(theta_dot) > 1e-3 else 1.0
        return np.clip([torque], -2.0, 2.0).astype(np.float32)


# -- analysis support: the report's reward landscape and reward-recovery coverage set ------------------
THETA_DOT_MAX = 8.0  # rad/s: gymnasium's max_speed, the bound of the theta_dot observation
LANDSCAPE_RESOLUTION = 101  # grid points per axis
PENDULUM_COVERAGE_DESCRIPTION = (
    f"the reward landscape's {LANDSCAPE_RESOLUTION} x {LANDSCAPE_RESOLUTION} grid, uniform over theta in [-pi, pi] "
    f"x theta_dot in [-{THETA_DOT_MAX:g}, {THETA_DOT_MAX:g}] rad/s"
)


def pendulum_obs(theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
    """Pendulum observations (cos theta, sin theta, theta_dot), float32 [B, 3]."""
    return np.stack([np.cos(theta), np.sin(theta), theta_dot], axis=-1).astype(np.float32)


def obs_to_theta(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of ``pendulum_obs``: (theta = atan2(sin, cos), theta_dot)."""
    return np.arctan2(obs[..., 1], obs[..., 0]), obs[..., 2]


def pendulum_landscape():
    """The whole state space: theta in [-pi, pi] x theta_dot in [-THETA_DOT_MAX, THETA_DOT_MAX]."""
    from irlbench.envs import Landscape  # the registry imports this module lazily, never the other way round

    return Landscape(
        x_label=r"$\theta$ (rad)",
        y_label=r"$\dot\theta$ (rad/s)",
        x_range=(-np.pi, np.pi),
        y_range=(-THETA_DOT_MAX, THETA_DOT_MAX),
        observations=pendulum_obs,
        to_axes=obs_to_theta,
        description=f"a {LANDSCAPE_RESOLUTION} x {LANDSCAPE_RESOLUTION} grid of theta in [-pi, pi] x theta_dot in "
        f"[-{THETA_DOT_MAX:g}, {THETA_DOT_MAX:g}] rad/s (the whole state space)",
        resolution=LANDSCAPE_RESOLUTION,
    )


def pendulum_coverage_states(n: int, rng: np.random.Generator) -> np.ndarray:
    """The landscape's grid (the state space is 2-D and bounded: a grid covers it evenly); ``n`` and
    ``rng`` are unused."""
    return pendulum_landscape().grid()[2]
