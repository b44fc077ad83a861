"""GAIL baseline: imitation's adversarial trainer on the trainer's own PPO.

The discriminator D is imitation's ``BasicRewardNet`` (state-only by default, inputs normalized by
a ``RunningNorm``); PPO is rewarded with r = -log(1 - D(s)) (``RewardNetFromDiscriminatorLogit``).
Each round of ``GAIL.train`` is one PPO rollout and update on that reward, then
``n_disc_updates_per_round`` discriminator steps on ``demo_batch_size`` expert transitions against
as many transitions drawn from that rollout.

Randomness: imitation 1.0.1's adversarial trainer takes no ``rng``; it draws expert batches from
torch's global generator and generator samples from numpy's, both seeded by the trainer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import gymnasium as gym
import torch
from imitation.algorithms.adversarial.gail import GAIL, RewardNetFromDiscriminatorLogit
from imitation.rewards.reward_nets import BasicRewardNet, RewardNet
from imitation.util import logger as imitation_logger
from imitation.util.networks import RunningNorm
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from irlbench.algos.base import Method, MethodContext, RolloutEndHook
from irlbench.config import MethodConfig, RunConfig, require
from irlbench.envs import ENVS
from irlbench.errors import DivergenceError

MAX_DEFAULT_DEMO_BATCH = 1024

# imitation's per-round means of train_disc's statistics -> our metrics.csv columns
DISC_STATS = {"mean/disc/disc_loss": "loss_disc", "mean/disc/disc_acc": "disc_acc",
              "mean/disc/disc_acc_expert": "disc_acc_expert", "mean/disc/disc_acc_gen": "disc_acc_gen",
              "mean/disc/disc_entropy": "disc_entropy"}


@dataclass
class GailConfig(MethodConfig):
    name: str = "gail"
    demo_batch_size: Optional[int] = None  # expert transitions per discriminator step; None: min(1024, all)
    n_disc_updates_per_round: int = 8  # discriminator steps after each PPO rollout
    disc_learning_rate: float = 1.0e-3  # Adam
    use_action: bool = False  # False: D(s); True: D(s, a)
    hidden_size: int = 32
    n_hidden: int = 2

    def __post_init__(self):
        if self.demo_batch_size is not None:
            require(self.demo_batch_size >= 1, "method.demo_batch_size", ">= 1 or null", self.demo_batch_size)
        require(self.n_disc_updates_per_round >= 1, "method.n_disc_updates_per_round", ">= 1",
                self.n_disc_updates_per_round)
        require(self.disc_learning_rate > 0, "method.disc_learning_rate", "> 0", self.disc_learning_rate)
        require(self.hidden_size >= 1, "method.hidden_size", ">= 1", self.hidden_size)
        require(self.n_hidden >= 0, "method.n_hidden", ">= 0", self.n_hidden)

    def check_against(self, run: RunConfig) -> None:
        if run.demos.path:  # the count is known only once the file is loaded (checked in Gail)
            return
        n_expert = run.demos.n_trajectories * ENVS[run.env.name].horizon
        self.require_enough_demos(n_expert)

    def require_enough_demos(self, n_expert_transitions: int) -> None:
        if self.demo_batch_size is not None:
            require(self.demo_batch_size <= n_expert_transitions, "method.demo_batch_size",
                    f"<= the number of expert transitions ({n_expert_transitions})", self.demo_batch_size)


class ObservationReward(nn.Module):
    """r(s) = reward_net(s, a=0, s'=s, done=0) on a float32 batch [B, obs_dim] -> [B].

    Exact for a state-only discriminator; with ``use_action`` it is the reward of zero actions.
    Calls ``forward`` directly (not imitation's ``predict``) so that it traces to TorchScript.
    """

    def __init__(self, reward_net: RewardNet, action_dim: int):
        super().__init__()
        self.reward_net = reward_net
        self.action_dim = action_dim

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        batch = obs.shape[0]
        return self.reward_net(obs, obs.new_zeros(batch, self.action_dim), obs, obs.new_zeros(batch))


class Gail(Method):
    config_class = GailConfig
    config: GailConfig

    def __init__(self, config: GailConfig, context: MethodContext):
        super().__init__(config, context)
        n_expert = context.demos.n_trajectories * context.demos.horizon
        config.require_enough_demos(n_expert)
        self.demo_batch_size = config.demo_batch_size or min(MAX_DEFAULT_DEMO_BATCH, n_expert)
        # Not wrapped in NormalizedRewardNet: imitation 1.0.1's GAIL wraps the net it is given in
        # RewardNetFromDiscriminatorLogit, which calls base.forward and so bypasses an output
        # normalization silently.
        self.discriminator = BasicRewardNet(
            context.observation_space, context.action_space, use_state=True, use_action=config.use_action,
            use_next_state=False, use_done=False, hid_sizes=[config.hidden_size] * config.n_hidden,
            normalize_input_layer=RunningNorm,
        )
        # Eval mode except inside GAIL's discriminator steps (which restore it), so that rewarding
        # PPO, evaluating and exporting never update the RunningNorm statistics.
        self.discriminator.eval()
        # The same (parameter-free) transform as gail.reward_train, available before GAIL exists.
        action_dim = gym.spaces.flatdim(context.action_space)
        self.reward = ObservationReward(RewardNetFromDiscriminatorLogit(self.discriminator), action_dim)

    def reward_module(self) -> nn.Module:
        return self.reward.eval()

    def wrap_env(self, venv: VecEnv) -> VecEnv:
        return venv  # GAIL wraps it in its own RewardVecEnvWrapper

    def learn(self, ppo: PPO, total_timesteps: int, on_rollout_end: RolloutEndHook) -> None:
        rollout_size = ppo.n_steps * ppo.n_envs
        cfg = self.config
        gail = GAIL(
            demonstrations=self.context.demos.to_imitation(),
            demo_batch_size=self.demo_batch_size,
            venv=ppo.get_env(),
            gen_algo=ppo,
            reward_net=self.discriminator,
            n_disc_updates_per_round=cfg.n_disc_updates_per_round,
            disc_opt_kwargs={"lr": cfg.disc_learning_rate},
            gen_train_timesteps=rollout_size,  # one round = one PPO rollout + update
            gen_replay_buffer_capacity=rollout_size,  # D sees only the latest rollout
            # No output formats: the statistics reach metrics.csv below; the default prints a table
            # on every discriminator step.
            custom_logger=imitation_logger.configure(str(self.context.out_dir / "imitation_log"), format_strs=[]),
        )

        def end_of_round(_round: int) -> None:
            means = gail.logger.default_logger.name_to_value  # cleared by the dump after this callback
            self.latest_losses = {column: float(means[key]) for key, column in DISC_STATS.items()}
            if not math.isfinite(self.latest_losses["loss_disc"]):
                raise DivergenceError("GAIL discriminator loss", ppo.num_timesteps)
            on_rollout_end(ppo)

        try:
            gail.train(total_timesteps, callback=end_of_round)
        except ValueError as exc:  # NaN logits: torch's Bernoulli in imitation's disc statistics refuses them
            if all(torch.isfinite(t).all() for t in self.discriminator.state_dict().values()):
                raise
            raise DivergenceError("GAIL discriminator loss", ppo.num_timesteps) from exc
