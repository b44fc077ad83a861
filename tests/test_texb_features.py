"""TEXB-IRL on the env's task features (``method.features=task``): what the network sees, what delta is
measured on, the export on raw observations, the refusal where an env has none, and TIAGo end to end."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from torch import nn

from irlbench.algos.base import MethodContext
from irlbench.algos.texb import TaskFeatureReward, TemporalPairSampler, TexbConfig, TexbIRL
from irlbench.demos import Demonstrations
from irlbench.envs import ENVS
from irlbench.envs.pendulum import PendulumInfo
from irlbench.envs.tiago_features import TiagoTaskFeatures
from irlbench.errors import ConfigError
from irlbench.rewards import RewardModel, export_torchscript, numpy_reward
from tests.conftest import read_summary
from tests.helpers import compose_run


class StubFeatures(nn.Module):
    """phi(s) = (s_0 - 2 s_1, 2 s_2) on 3-D states: unequal weights, and s_1 enters only through a difference."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.stack([obs[:, 0] - 2 * obs[:, 1], 2 * obs[:, 2]], dim=-1)


def stub_demos() -> Demonstrations:
    # phi of the four expert states: (2, 2), (0, 2) | (2, -2), (0, -2): mean (1, 0), std (1, 2).
    # Within each trajectory the raw step is 1 (first) and 2 (second) long, the feature step 2 and 2.
    obs = np.array([[[2, 0, 1], [2, 1, 1]], [[2, 0, -1], [0, 0, -1]]], np.float32)
    return Demonstrations(
        env_id="x",
        observations=obs,
        actions=np.zeros((2, 1, 1), np.float32),
        returns=np.zeros(2),
        successes=np.ones(2, bool),
    )


SMALL_TEXB = {
    "update_every": 1,
    "alpha": 0.05,
    "margin": 0.05,
    "lambda_cross": 1.0,
    "temporal_weight": 1.0,
    "delta": 0.0,
    "max_grad_norm": 0.5,
    "updates_per_round": 3,
    "batch_size": 8,
    "learning_rate": 1e-2,
    "hidden_size": 16,
    "n_hidden": 2,
}


def texb(features: str, task_features, demos: Demonstrations, tmp_path, **changes) -> TexbIRL:
    context = MethodContext(
        demos=demos,
        observation_space=gym.spaces.Box(-np.inf, np.inf, (demos.obs_dim,), np.float32),
        action_space=gym.spaces.Box(-1, 1, (1,), np.float32),
        horizon=int(demos.lengths.max()),
        rollout_size=8,
        out_dir=tmp_path,
        seed=0,
        task_features=task_features,
    )
    return TexbIRL(TexbConfig(**{**SMALL_TEXB, "features": features, **changes}), context)


def test_the_network_sees_the_task_features(tmp_path):
    method = texb("task", StubFeatures(), stub_demos(), tmp_path, n_hidden=0)  # r = head(standardized phi(s))
    # the net's standardization is that of the expert states' features, not of their raw states
    np.testing.assert_allclose(method.net.obs_mean.numpy(), [1.0, 0.0])
    np.testing.assert_allclose(method.net.obs_std.numpy(), [1.0, 2.0])
    with torch.no_grad():
        method.net.head.weight.copy_(torch.tensor([[2.0, -0.5]]))
        method.net.head.bias.fill_(0.25)
    # r = 2 (x_1 - 1) / 1 - 0.5 x_2 / 2 + 0.25 with x = (s_0 - 2 s_1, 2 s_2):
    # (0.5, 1, 2) -> x = (-1.5, 4) -> 2 (-2.5) - 0.5 (2) + 0.25 = -5.75;
    # (2.5, 2, 2), far from it in raw space, has the same x and so the same reward;
    # (0.5, 1, -2) -> x = (-1.5, -4) -> -5 + 1 + 0.25 = -3.75
    states = torch.tensor([[0.5, 1.0, 2.0], [2.5, 2.0, 2.0], [0.5, 1.0, -2.0]])
    np.testing.assert_allclose(numpy_reward(method.reward_module())(states.numpy()), [-5.75, -5.75, -3.75], rtol=1e-6)


def test_raw_features_keep_the_plain_reward_model(tmp_path):
    method = texb("raw", StubFeatures(), stub_demos(), tmp_path)
    assert isinstance(method.reward_module(), RewardModel) and method.net.obs_mean.shape == (3,)


def test_delta_is_measured_on_what_the_network_sees(tmp_path):
    # delta 1.5: in feature space both trajectories' steps (2 and 2) count; in raw space only the second's (1, 2)
    demos = stub_demos()
    task = TemporalPairSampler(demos, 1.5, feature_map=StubFeatures())
    assert (task.first.tolist(), task.second.tolist()) == ([0, 2], [1, 3])
    raw = TemporalPairSampler(demos, 1.5)
    assert (raw.first.tolist(), raw.second.tolist()) == ([2], [3])
    assert len(texb("task", StubFeatures(), demos, tmp_path, delta=1.5).sampler) == 2


def test_export_takes_raw_observations_and_equals_the_training_reward(tmp_path):
    rng = np.random.default_rng(4)
    demos = Demonstrations(
        env_id="x",
        observations=rng.uniform(-0.5, 0.5, size=(3, 7, 18)).astype(np.float32),
        actions=np.zeros((3, 6, 1), np.float32),
        returns=np.zeros(3),
        successes=np.ones(3, bool),
    )
    method = texb("task", TiagoTaskFeatures(), demos, tmp_path)
    before = method.reward_module()(torch.as_tensor(demos.states)).detach().clone()
    method.update(rng.uniform(-0.5, 0.5, size=(16, 18)).astype(np.float32), num_timesteps=16)
    states = rng.uniform(-0.5, 0.5, size=(32, 18)).astype(np.float32)
    trained = numpy_reward(method.reward_module())(states)
    assert not torch.allclose(method.reward_module()(torch.as_tensor(demos.states)), before)  # the update moved it
    exported = torch.jit.load(export_torchscript(method.reward_module(), 18, tmp_path / "reward.pt"))
    with torch.no_grad():
        np.testing.assert_allclose(exported(torch.as_tensor(states)).numpy(), trained, rtol=1e-5, atol=1e-6)
    # the feature map is inside: the export equals the trained net on phi_task(s), computed apart
    with torch.no_grad():
        on_features = method.net(TiagoTaskFeatures()(torch.as_tensor(states))).numpy()
    np.testing.assert_allclose(trained, on_features, rtol=1e-6)


def test_task_features_are_refused_where_the_env_defines_none(monkeypatch, tmp_path):
    with pytest.raises(ConfigError) as err:
        compose_run("method=texb", "method.features=auto")
    assert str(err.value) == "invalid config: method.features must be raw or task (got 'auto')"
    assert compose_run("method=texb").method.features == "raw"
    assert compose_run("method=texb", "method.features=task").method.features == "task"  # Pendulum defines them
    monkeypatch.setattr(PendulumInfo, "task_features", lambda self: None)  # an env that defines none
    with pytest.raises(ConfigError) as err:
        compose_run("method=texb", "method.features=task")
    assert str(err.value) == (
        "invalid config: method.features=task needs task features, and env pendulum defines none "
        "(use method.features=raw)"
    )
    with pytest.raises(ConfigError, match="method.features=task needs task features"):
        texb("task", None, stub_demos(), tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("env", ["tiago_reach", "tiago_push"])
def test_task_feature_smoke_run_on_tiago(cli, env):
    """TEXB end to end on each TIAGo task (raw states: the Pendulum runs' code path, tests/test_cli.py)."""
    cheap = ("experiment.n_eval_episodes=2", "experiment.n_final_eval_episodes=3")
    run_dir, _ = cli(f"env={env}", "method=texb", "method.features=task", *cheap)
    summary = read_summary(run_dir)
    assert summary["status"] == "ok", summary["error"]
    assert summary["env"] == env and summary["reference"]["expert_success_rate"] >= 0.9
    # reward.pt takes the env's raw observations and equals the reward the job trained (its state_dict)
    observations = np.load(run_dir / "eval_rollouts.npz")["observations"]
    states = torch.as_tensor(observations.reshape(-1, observations.shape[-1]))
    feature_map = ENVS[env].task_features()
    n_features = feature_map(states[:1]).shape[1]
    trained = TaskFeatureReward(feature_map, RewardModel(n_features, hidden_size=128, n_hidden=2))  # texb.yaml
    trained.load_state_dict(torch.load(run_dir / "reward_model.pt"))
    with torch.no_grad():
        exported = torch.jit.load(run_dir / "reward.pt")(states)
        np.testing.assert_allclose(exported, trained(states), rtol=1e-5, atol=1e-6)
