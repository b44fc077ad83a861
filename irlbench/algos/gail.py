"""GAIL baseline: imitation's GAIL pieces driven by the trainer's loop.

The discriminator D is imitation's ``BasicRewardNet`` (state-only by default, inputs normalized by
a ``RunningNorm``); PPO is rewarded with r = -log(1 - D(s)) (``RewardNetFromDiscriminatorLogit``)
through imitation's ``RewardVecEnvWrapper`` over its ``BufferingWrapper``. With ``use_action`` D sees
(s, a) and PPO gets r(s, a) of the action it took, as in imitation; that reward is no function of the
state alone, so the method says so (``reward_takes_actions``) and its ``reward_module()`` takes the
state and the action, concatenated. At each rollout end
(before PPO's update, like every method) the rollout's transitions are popped from the buffering
env into a replay buffer (of one rollout, or of the rollout's last ``gen_replay_buffer_capacity``
transitions, as imitation's ``ReplayBuffer`` keeps them), and ``n_disc_updates_per_round`` steps of imitation's
``train_disc`` run on ``demo_batch_size`` expert transitions against as many drawn from that buffer.
imitation's own loop (``GAIL.train``/``train_gen``) is never used: the trainer owns the loop.

Randomness: imitation 1.0.1's adversarial trainer takes no ``rng``; it draws expert batches from
torch's global generator and generator samples from numpy's, both seeded by the trainer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch
from imitation.algorithms.adversarial.gail import GAIL, RewardNetFromDiscriminatorLogit
from imitation.data import rollout as imitation_rollout
from imitation.data import types as imitation_types
from imitation.data.buffer import ReplayBuffer
from imitation.rewards.reward_nets import BasicRewardNet, RewardNet
from imitation.util import logger as imitation_logger
from imitation.util import networks
from imitation.util.networks import RunningNorm
from omegaconf import MISSING
from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from irlbench.algos.base import Method, MethodContext, TrainingStats
from irlbench.config import RewardNetConfig, RunConfig, require
from irlbench.demos import Demonstrations
from irlbench.envs import ENVS
from irlbench.errors import DivergenceError
from irlbench.rollouts import Rollout

MAX_DEFAULT_DEMO_BATCH = 1024

# train_disc's statistics -> our metrics.csv columns (means over a round's discriminator steps)
DISC_STATS = {
    "disc_loss": "loss_disc",
    "disc_acc": "disc_acc",
    "disc_acc_expert": "disc_acc_expert",
    "disc_acc_gen": "disc_acc_gen",
    "disc_entropy": "disc_entropy",
}


@dataclass
class GailConfig(RewardNetConfig):
    """Values: conf/method/gail.yaml. The reward net is the discriminator D."""

    name: str = "gail"
    demo_batch_size: int | None = MISSING  # expert transitions per discriminator step; None: min(1024, all)
    n_disc_updates_per_round: int = MISSING  # discriminator steps after each PPO rollout
    disc_learning_rate: float = MISSING  # Adam
    use_action: bool = MISSING  # False: D(s); True: D(s, a)
    gen_replay_buffer_capacity: int | None = MISSING  # generator transitions D samples from; None: the rollout

    def __post_init__(self):
        super().__post_init__()
        if self.demo_batch_size is not None:
            require(self.demo_batch_size >= 1, "method.demo_batch_size", ">= 1 or null", self.demo_batch_size)
        require(
            self.n_disc_updates_per_round >= 1, "method.n_disc_updates_per_round", ">= 1", self.n_disc_updates_per_round
        )
        require(self.disc_learning_rate > 0, "method.disc_learning_rate", "> 0", self.disc_learning_rate)
        capacity = self.gen_replay_buffer_capacity
        require(capacity is None or capacity >= 1, "method.gen_replay_buffer_capacity", ">= 1 or null", capacity)

    def check_against(self, run: RunConfig) -> None:
        if run.demos.path:  # the count is known only once the file is loaded (checked in Gail)
            return
        n_expert = run.demos.n_trajectories * ENVS[run.env.name].horizon
        self.require_enough_demos(n_expert)

    def require_enough_demos(self, n_expert_transitions: int) -> None:
        if self.demo_batch_size is not None:
            require(
                self.demo_batch_size <= n_expert_transitions,
                "method.demo_batch_size",
                f"<= the number of expert transitions ({n_expert_transitions})",
                self.demo_batch_size,
            )


def variable_horizon(demos: Demonstrations) -> bool:
    """Whether the demonstrations' episodes differ in length or end at a terminal state (an env that terminates
    early): imitation's ``allow_variable_horizon``, which warns that "variable horizon episodes leak information
    about the reward via termination condition" (docs/methods.md)."""
    return not demos.one_length or bool(demos.terminated.any())


class ObservationReward(nn.Module):
    """r(s) = reward_net(s, a=0, s'=s, done=0) on a float32 batch [B, obs_dim] -> [B], for a state-only
    discriminator (which ignores a). Calls ``forward`` directly (not imitation's ``predict``) so that it
    traces to TorchScript."""

    def __init__(self, reward_net: RewardNet, action_dim: int):
        super().__init__()
        self.reward_net = reward_net
        self.action_dim = action_dim

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        batch = obs.shape[0]
        return self.reward_net(obs, obs.new_zeros(batch, self.action_dim), obs, obs.new_zeros(batch))


class StateActionReward(nn.Module):
    """r(s, a) = reward_net(s, a, s'=s, done=0) on a float32 batch [B, obs_dim + action_dim] (the state, then
    the action) -> [B], for a state-action discriminator (which ignores s' and done)."""

    def __init__(self, reward_net: RewardNet, obs_dim: int):
        super().__init__()
        self.reward_net = reward_net
        self.obs_dim = obs_dim

    def forward(self, state_action: torch.Tensor) -> torch.Tensor:
        obs, action = state_action[:, : self.obs_dim], state_action[:, self.obs_dim :]
        return self.reward_net(obs, action, obs, obs.new_zeros(obs.shape[0]))


class _NoGenerator:
    """What imitation's ``AdversarialTrainer`` constructor needs of a generator, for a trainer that
    owns PPO itself: a device, and ``set_env``/``set_logger`` (the wrapped env is kept here, unused).
    Its ``policy`` is no SB3 policy, so imitation computes no policy log-probabilities for the
    discriminator batches; GAIL's logits do not use them (AIRL's would)."""

    device = torch.device("cpu")
    policy = object()

    def __init__(self):
        self.env: VecEnv | None = None

    def set_env(self, env: VecEnv) -> None:
        self.env = env

    def get_env(self) -> VecEnv | None:
        return self.env

    def set_logger(self, logger) -> None:
        pass


class Gail(Method):
    config_class = GailConfig
    config: GailConfig

    def __init__(self, config: GailConfig, context: MethodContext):
        super().__init__(config, context)
        n_expert = context.demos.n_transitions
        config.require_enough_demos(n_expert)
        self.demo_batch_size = config.demo_batch_size or min(MAX_DEFAULT_DEMO_BATCH, n_expert)
        # Not wrapped in NormalizedRewardNet: imitation 1.0.1's GAIL wraps the net it is given in
        # RewardNetFromDiscriminatorLogit, which calls base.forward and so bypasses an output
        # normalization silently.
        self.discriminator = BasicRewardNet(
            context.observation_space,
            context.action_space,
            use_state=True,
            use_action=config.use_action,
            use_next_state=False,
            use_done=False,
            hid_sizes=[config.hidden_size] * config.n_hidden,
            normalize_input_layer=RunningNorm,
        )
        # Eval mode except inside the discriminator steps, so that rewarding PPO, evaluating and
        # exporting never update the RunningNorm statistics.
        self.discriminator.eval()
        # The same (parameter-free) transform as gail.reward_train, available before GAIL exists.
        logit_reward = RewardNetFromDiscriminatorLogit(self.discriminator)
        if config.use_action:
            self.reward = StateActionReward(logit_reward, context.obs_dim)
        else:
            self.reward = ObservationReward(logit_reward, gym.spaces.flatdim(context.action_space))
        self.gail: GAIL | None = None
        self.replay: ReplayBuffer | None = None

    @property
    def reward_takes_actions(self) -> bool:
        return self.config.use_action

    def reward_module(self) -> nn.Module:
        return self.reward.eval()

    def reward_env(self, venv: VecEnv) -> VecEnv:
        """imitation's reward wrapper over its buffering env, built by its own GAIL constructor."""
        cfg = self.config
        self.gail = GAIL(
            demonstrations=self.context.demos.to_imitation(),
            demo_batch_size=self.demo_batch_size,
            venv=venv,
            gen_algo=_NoGenerator(),
            reward_net=self.discriminator,
            n_disc_updates_per_round=cfg.n_disc_updates_per_round,
            disc_opt_kwargs={"lr": cfg.disc_learning_rate},
            gen_train_timesteps=self.context.rollout_size,
            allow_variable_horizon=variable_horizon(self.context.demos),
            # No output formats: the statistics reach metrics.csv through on_rollout_end; the
            # default prints a table on every discriminator step.
            custom_logger=imitation_logger.configure(str(self.context.out_dir / "imitation_log"), format_strs=[]),
        )
        # D sees only the latest rollout, or its last gen_replay_buffer_capacity transitions
        self.replay = ReplayBuffer(cfg.gen_replay_buffer_capacity or self.context.rollout_size, venv)
        return self.gail.venv_train

    def on_rollout_end(self, rollout: Rollout) -> TrainingStats:
        trajectories, _ = self.gail.venv_buffering.pop_trajectories()
        self.replay.store(imitation_rollout.flatten_trajectories_with_rew(trajectories))
        steps = []
        try:
            for _ in range(self.config.n_disc_updates_per_round):
                generated = imitation_types.dataclass_quick_asdict(self.replay.sample(self.demo_batch_size))
                with networks.training(self.discriminator):
                    steps.append(self.gail.train_disc(gen_samples=generated))
        except ValueError as exc:  # NaN logits: torch's Bernoulli in imitation's disc statistics refuses them
            if all(torch.isfinite(t).all() for t in self.discriminator.state_dict().values()):
                raise
            raise DivergenceError("GAIL discriminator loss", rollout.num_timesteps) from exc
        stats = {column: float(np.mean([step[key] for step in steps])) for key, column in DISC_STATS.items()}
        if not math.isfinite(stats["loss_disc"]):
            raise DivergenceError("GAIL discriminator loss", rollout.num_timesteps)
        return stats
