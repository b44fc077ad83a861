"""TW-CIRL: time weights by hand, labels from is_success only, episodes from PPO, the CLI."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest
import torch

from irlbench.algos.base import MethodContext
from irlbench.algos.twcirl import TwCirl, time_weights
from irlbench.demos import Demonstrations
from irlbench.errors import DivergenceError, InputError
from irlbench.rollouts import Episode
from tests.helpers import compose_run


def hand_weight(t: int, T: int, alpha: float) -> float:
    f = (math.exp(alpha * t) - 1) / (math.exp(alpha * T) - 1)
    return 1 - (1 - f) ** t


@pytest.mark.parametrize("alpha, T", [(0.02, 200), (0.05, 200), (0.1, 100), (1.0, 10)])
def test_time_weights_match_the_formula(alpha, T):
    expected = [hand_weight(t, T, alpha) for t in range(T)]
    np.testing.assert_allclose(time_weights(T, alpha), expected, rtol=1e-9, atol=1e-12)


def test_time_weights_reproduce_the_notes():
    # NOTES.md, T = 200: alpha .02 -> w(25, 50, 100, 150) = .26, .80, 1, 1; alpha .05 -> .003, .025, .49, 1
    np.testing.assert_allclose(time_weights(200, 0.02)[[25, 50, 100, 150]], [0.26, 0.80, 1, 1], atol=0.005)
    np.testing.assert_allclose(time_weights(200, 0.05)[[25, 50, 100, 150]], [0.003, 0.025, 0.49, 1], atol=0.005)
    # by hand: T = 2, alpha = ln 2: f(1) = (2 - 1) / (4 - 1) = 1/3, w(1) = 1 - (2/3)^1 = 1/3; w(0) = 0
    np.testing.assert_allclose(time_weights(2, math.log(2)), [0.0, 1 / 3])
    assert np.isfinite(time_weights(10_000, 1.0)).all()  # e^(alpha T) would overflow


def _method(**overrides) -> TwCirl:
    rng = np.random.default_rng(0)
    n, horizon = 2, 10
    demos = Demonstrations(
        env_id="x",
        observations=rng.normal(size=(n, horizon + 1, 3)).astype(np.float32),
        actions=np.zeros((n, horizon, 1), np.float32),
        returns=np.zeros(n),
        successes=np.zeros(n, bool),
    )
    box = gym.spaces.Box(-np.inf, np.inf, (3,))
    context = MethodContext(
        demos=demos, observation_space=box, action_space=box, horizon=horizon, rollout_size=20, out_dir=None, seed=0
    )
    return TwCirl(dataclasses.replace(compose_run("method=twcirl").method, **overrides), context)


@pytest.mark.slow  # over ~5 s (pyproject.toml: the fast subset stays under a minute)
def test_labels_come_from_is_success():
    method = _method(updates_per_round=300)
    weights = time_weights(10, method.config.alpha)
    success = Episode(np.full((10, 3), 2.0, np.float32), success=True)
    failure = Episode(np.full((10, 3), -2.0, np.float32), success=False)
    stats = method.update([success, failure], num_timesteps=20)
    (_, success_labels), (_, failure_labels) = method.agent
    np.testing.assert_allclose(success_labels, weights)
    np.testing.assert_allclose(failure_labels, -weights)
    # demos count as successes whatever their recorded flag (all False here)
    assert all((labels >= 0).all() for _, labels in method.expert)
    assert stats["twcirl_success_fraction"] == 0.5
    # positive labels: 9 of 10 states (w(0) = 0) in each of the 2 demos and the success, none in the failure
    assert stats["twcirl_positive_label_share"] == pytest.approx(27 / 40)
    with torch.no_grad():
        rewards = method.model(torch.tensor([[2.0] * 3, [-2.0] * 3]))
    assert rewards[0] > rewards[1]


def test_dataset_keeps_the_demos_and_the_most_recent_agent_episodes():
    method = _method(max_trajectories=2, updates_per_round=1)
    episodes = [Episode(np.full((10, 3), float(k), np.float32), success=False) for k in range(3)]
    method.update(episodes, num_timesteps=30)
    assert [states[0, 0] for states, _ in method.agent] == [1.0, 2.0]
    assert len(method.expert) == 2


def test_by_default_every_agent_episode_stays_in_the_dataset():
    method = _method(updates_per_round=1)
    for k in range(3):  # 3 updates of 50 failures each
        episodes = [Episode(np.full((10, 3), float(50 * k + i), np.float32), success=False) for i in range(50)]
        method.update(episodes, num_timesteps=500 * (k + 1))
    assert [states[0, 0] for states, _ in method.agent] == [float(i) for i in range(150)]
    # 2 demos x 9 positive states (w(0) = 0) among 152 episodes x 10 states
    assert method.positive_label_share() == pytest.approx(18 / 1520)


def test_a_cap_below_one_is_refused_naming_what_is_accepted():
    with pytest.raises(InputError) as error:
        compose_run("method=twcirl", "method.max_trajectories=0")
    assert str(error.value) == "invalid config: method.max_trajectories must be >= 1 or null (all) (got 0)"


def test_non_finite_loss_raises_divergence():
    method = _method(updates_per_round=1)
    with torch.no_grad():
        method.model.head.bias.fill_(float("nan"))
    with pytest.raises(DivergenceError, match="at timestep 7"):
        method.fit(num_timesteps=7)


@pytest.mark.slow
def test_cli_rejects_a_bad_value_in_one_line(cli):
    _, proc = cli("method=twcirl", "method.alpha=0", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["irlbench: invalid config: method.alpha must be > 0 (got 0.0)"]
