"""Any registered Gymnasium env as an irlbench env: ``env=gym env.id=<Gymnasium id>`` (``GymEnvInfo``).

Its name in ``ENVS`` and in every ``summary.json`` is ``gym:<id>`` (``gym:<id>@<horizon>`` where ``env.horizon``
gives the horizon), so that a fresh process (the report) knows the env from the name alone: ``ENVS`` builds the
description on first look-up (``from_name``) and registers its gym id ``irlbench/gym.<id>`` with its TimeLimit.

Contract:
- actions: a ``Box`` (PPO here is continuous-control, with the protocol's Gaussian action noise); any other
  action space is refused in one line;
- observations: a ``Box``, or a ``Dict`` of ``Box``es flattened by ``gymnasium.wrappers.FlattenObservation``
  (the Dict's keys in sorted order, each subspace flattened row-major, concatenated);
- horizon: the id's own ``max_episode_steps``, else ``env.horizon``; an episode may terminate earlier;
- success: where the env's infos carry ``is_success`` (the goal-env convention of gymnasium-robotics), looked for
  in the infos of a reset and of one step when the description is built (``reports_success``); an env that adds
  it only at an episode's end is not seen as reporting success;
- no other capability beyond the env itself (no scripted expert, state reward, coverage states, task features or
  landscape): demonstrations come from ``demos.path`` or ``demos.expert``.
An id written ``module:Id`` imports ``module`` first (as ``gymnasium.make`` does); an id whose namespace is
not registered imports the module of that name if there is one (``seals/HalfCheetah-v1`` imports seals).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from importlib import import_module
from typing import Any

import gymnasium as gym
from gymnasium.wrappers import FlattenObservation

from irlbench.envs.base import EnvInfo, OptionRule
from irlbench.errors import ConfigError

PREFIX = "gym:"
HORIZON_MARK = "@"


def env_name(gym_id: str, horizon: int | None) -> str:
    """The ``ENVS`` name of ``gym_id`` at ``horizon`` (None: the id's own): conf/env/gym.yaml's ``name``."""
    return f"{PREFIX}{gym_id}" + ("" if horizon is None else f"{HORIZON_MARK}{horizon}")


def find_spec(gym_id: str) -> gym.envs.registration.EnvSpec:
    """The spec of ``gym_id``, importing its module first where the id names one; a one-line ConfigError
    naming the id, and the closest registered id, where there is none."""
    module, _, bare_id = gym_id.rpartition(":")
    if module:
        _import(module, gym_id)
    namespace = bare_id.partition("/")[0] if "/" in bare_id else None
    if bare_id not in gym.registry and namespace and not any(i.startswith(f"{namespace}/") for i in gym.registry):
        try:
            import_module(namespace)  # seals registers its ids on import
        except ImportError:
            pass
    if bare_id in gym.registry:
        return gym.spec(bare_id)
    close = difflib.get_close_matches(bare_id, list(gym.registry), n=1)
    raise ConfigError(
        f"invalid config: env.id {gym_id!r} is not a registered Gymnasium id"
        + (f" (closest: {close[0]!r})" if close else "")
        + "; accepted: any id in gymnasium.registry, or 'module:Id' to import the module that registers it"
    )


def _import(module: str, gym_id: str) -> None:
    try:
        import_module(module)
    except ImportError as exc:
        raise ConfigError(f"invalid config: env.id {gym_id!r}: module {module!r} cannot be imported ({exc})") from None


def check_spaces(env: gym.Env, gym_id: str) -> None:
    """A Box action space and a Box (or Dict of Boxes) observation space, else a one-line ConfigError."""
    if not isinstance(env.action_space, gym.spaces.Box):
        raise ConfigError(
            f"invalid config: env.id {gym_id!r} has a {type(env.action_space).__name__} action space; irlbench's "
            "PPO is continuous-control (the protocol adds Gaussian action noise): accepted: a Box action space"
        )
    obs = env.observation_space
    parts = obs.spaces.values() if isinstance(obs, gym.spaces.Dict) else [obs]
    if not all(isinstance(part, gym.spaces.Box) for part in parts):
        raise ConfigError(
            f"invalid config: env.id {gym_id!r} has observation space {obs}; accepted: a Box, or a Dict of Boxes "
            "(flattened in sorted key order)"
        )


def reports_success(env: gym.Env) -> bool:
    """Whether ``env``'s infos carry ``is_success``: those of a reset (seed 0) and of one step (a sampled action)."""
    _, info = env.reset(seed=0)
    if "is_success" in info:
        return True
    env.action_space.seed(0)
    return "is_success" in env.step(env.action_space.sample())[-1]


@dataclass(frozen=True)
class GymEnvInfo(EnvInfo):
    """A registered Gymnasium env (``source_id``) under the contract of this module."""

    source_id: str = ""  # the Gymnasium id as the user gave it (env.id)

    @classmethod
    def from_name(cls, name: str) -> GymEnvInfo:
        """The description named ``name`` (``env_name``): a ConfigError for an unknown id or a horizon that
        is missing or contradicts the id's own; a KeyError for a name that is no ``gym:`` name."""
        if not name.startswith(PREFIX):
            raise KeyError(name)
        source_id, mark, given = name.removeprefix(PREFIX).partition(HORIZON_MARK)
        own = find_spec(source_id).max_episode_steps
        if mark and (not given.isdigit() or int(given) < 1):
            raise ConfigError(f"invalid config: env.horizon must be an integer >= 1 (got {given!r})")
        if mark and own is not None:
            raise ConfigError(
                f"invalid config: env.horizon must be null for {source_id!r}, whose max_episode_steps is {own} "
                f"(got {given})"
            )
        if own is None and not mark:
            raise ConfigError(
                f"invalid config: env.horizon must be set for {source_id!r}, which has no max_episode_steps "
                "(env steps per episode, >= 1)"
            )
        wrapped = "irlbench/gym." + re.sub(r"[/:]", ".", source_id)
        info = cls(name=name, gym_id=wrapped, horizon=own if own is not None else int(given), source_id=source_id)
        env = info._made()
        try:
            return replace(info, has_success=reports_success(env))
        finally:
            env.close()

    def make_env(self, **kwargs) -> gym.Env:
        env = self._make_source(**kwargs)
        return FlattenObservation(env) if isinstance(env.observation_space, gym.spaces.Dict) else env

    def _make_source(self, **kwargs) -> gym.Env:
        find_spec(self.source_id)  # imports the module that registers the id, in every process (a preset too)
        return gym.make(self.source_id.rpartition(":")[2], **kwargs)

    def option_rules(self) -> Mapping[str, OptionRule]:
        return {}  # the env's own constructor decides (check_options)

    def _made(self, **kwargs) -> gym.Env:
        """The source env made with ``kwargs``, or a one-line ConfigError saying why it cannot be."""
        try:
            return self._make_source(**kwargs)
        except TypeError as exc:
            raise ConfigError(
                f"invalid config: env.kwargs {dict(kwargs)} are not accepted by {self.source_id!r} ({exc})"
            ) from None
        except ImportError as exc:  # a dependency of the env (seals' MuJoCo envs import imageio)
            raise ConfigError(
                f"invalid config: env.id {self.source_id!r} cannot be made here: {type(exc).__name__}: {exc}"
            ) from None

    def check_options(self, kwargs: Mapping[str, Any]) -> None:
        """Make the env once with ``kwargs``: its constructor refuses what it does not accept; then the spaces."""
        env = self._made(**kwargs)
        try:
            check_spaces(env, self.source_id)
        finally:
            env.close()
