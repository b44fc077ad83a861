"""Core semantics pinned by asymmetric hand values: a sign, direction or index slip fails one of these.

Every expected number is a literal worked out by hand in the comment beside it, never recomputed with the code
under test. The values are chosen so that the usual slips (swapping i and j, flipping a sign, reversing time,
rewarding s_{t+1}, an off-by-one in a flat index) each give a different number.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import torch
from imitation.algorithms.adversarial.gail import RewardNetFromDiscriminatorLogit
from imitation.rewards.reward_nets import BasicRewardNet
from stable_baselines3.common.vec_env import DummyVecEnv

from irlbench.algos.exbal import feature_expectations, projection_step
from irlbench.algos.gail import ObservationReward
from irlbench.algos.texb import TemporalPairSampler, separation_loss, temporal_loss
from irlbench.algos.twcirl import labelled, time_weights
from irlbench.demos import Demonstrations
from irlbench.report.stats import iqm, normalized_score, probability_of_improvement
from irlbench.rewards import RelabelRewardVecEnv
from irlbench.rollouts import Episode
from tests.helpers import with_variants


def demonstrations(observations) -> Demonstrations:
    observations = np.asarray(observations, dtype=np.float32)
    n, length = observations.shape[:2]
    return Demonstrations(
        env_id="hand",
        observations=observations,
        actions=np.zeros((n, length - 1, 1), np.float32),
        returns=np.zeros(n),
        successes=np.ones(n, bool),
    )


# --- 1. TEXB temporal loss ---------------------------------------------------------------------------------------


def test_temporal_loss_rewards_the_later_state_by_a_time_margin():
    r_i, r_j = torch.tensor([0.2, 0.5]), torch.tensor([1.0, 0.3])
    t_i, t_j = torch.tensor([0.25, 0.0]), torch.tensor([0.75, 0.5])
    # alpha (t_j - t_i) - (r_j - r_i), alpha = 0.5:
    #   pair 1: 0.5 * 0.5 - (1.0 - 0.2) = 0.25 - 0.8 = -0.55
    #   pair 2: 0.5 * 0.5 - (0.3 - 0.5) = 0.25 + 0.2 = 0.45
    # (softplus(-0.55) + softplus(0.45)) / 2 = (0.4554925 + 0.9432489) / 2 = 0.6993707
    # slips give: i/j swapped 0.7493707, time sign flipped 0.4842591, reward sign flipped 1.0342591
    loss = temporal_loss(r_i, r_j, t_i, t_j, alpha=0.5)
    assert loss.item() == pytest.approx(0.6993707137303963, rel=1e-6)


def test_temporal_loss_of_one_pair_and_its_mirror():
    one = torch.ones(1)
    # later state earning 1 more than the margin 0.5 * 1 asks: softplus(0.5 - 1.5) = softplus(-1) = 0.3132617
    ordered = temporal_loss(0.0 * one, 1.5 * one, 0.0 * one, one, alpha=0.5)
    # the same rewards on the mirrored times (i later than j is never sampled, but the formula is fixed):
    # softplus(0.5 * (0 - 1) - 1.5) = softplus(-2) = 0.1269280
    mirrored = temporal_loss(0.0 * one, 1.5 * one, one, 0.0 * one, alpha=0.5)
    assert ordered.item() == pytest.approx(0.31326168751822286, rel=1e-6)
    assert mirrored.item() == pytest.approx(0.12692801104297263, rel=1e-6)


# --- 2. TEXB separation loss -------------------------------------------------------------------------------------


def test_separation_loss_pushes_expert_above_agent_by_the_margin():
    r_expert, r_agent = torch.tensor([1.0, 0.5, -0.25]), torch.tensor([0.0, 1.5, -2.0])
    # margin - (r_E - r_pi), margin = 0.5: 0.5 - 1.0 = -0.5, 0.5 - (-1.0) = 1.5, 0.5 - 1.75 = -1.25
    # (softplus(-0.5) + softplus(1.5) + softplus(-1.25)) / 3 = (0.4740770 + 1.7014133 + 0.2519291) / 3 = 0.8091398
    # slips give: expert/agent swapped 1.5085656, margin sign flipped 0.4252323
    loss = separation_loss(r_expert, r_agent, margin=0.5)
    assert loss.item() == pytest.approx(0.8091397811694107, rel=1e-6)


# --- 3. TEXB temporal pair sampler -------------------------------------------------------------------------------

# N = 3 trajectories of T = 2 steps (3 states each), 2-D; delta = 5. Rows of demos.states: trajectory n, step k
# is row 3 n + k. Valid pairs (same trajectory, j > i, Euclidean distance > 5):
#   traj 0, rows 0-2: (0,0) (3,4) (10,0):  0-1 dist 5 (not > 5; L1 would be 7)   0-2 dist 10   1-2 dist sqrt 65
#   traj 1, rows 3-5: (20,0) (26,0) (27,0): 3-4 dist 6   3-5 dist 7   4-5 dist 1 (too close)
#   traj 2, rows 6-8: (40,0) (40,1) (40,9): 6-7 dist 1 (too close)   6-8 dist 9   7-8 dist 8
PAIR_OBSERVATIONS = [[[0, 0], [3, 4], [10, 0]], [[20, 0], [26, 0], [27, 0]], [[40, 0], [40, 1], [40, 9]]]
PAIR_DELTA = 5.0
VALID_PAIRS = {(0, 2), (1, 2), (3, 4), (3, 5), (6, 8), (7, 8)}  # 6 of the 9 same-trajectory ordered pairs


def test_pair_sampler_enumerates_exactly_the_valid_pairs():
    sampler = TemporalPairSampler(demonstrations(PAIR_OBSERVATIONS), PAIR_DELTA)
    assert len(sampler) == 6
    assert set(zip(sampler.first.tolist(), sampler.second.tolist())) == VALID_PAIRS


def test_sampled_pairs_are_same_trajectory_later_and_far_enough():
    demos = demonstrations(PAIR_OBSERVATIONS)
    i, j = TemporalPairSampler(demos, PAIR_DELTA).sample(500, np.random.default_rng(0))
    assert set(zip(i.tolist(), j.tolist())) == VALID_PAIRS  # every draw valid, every valid pair drawn
    assert np.all(demos.trajectory_ids[i] == demos.trajectory_ids[j])
    assert np.all(demos.timesteps[j] > demos.timesteps[i])
    assert np.all(np.linalg.norm(demos.states[j] - demos.states[i], axis=1) > PAIR_DELTA)


# --- 4. Which state is rewarded ----------------------------------------------------------------------------------


class CounterEnv(gym.Env):
    """Observation: a counter that grows by 1 each step; episode e starts at first_start + 100 e."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (1,), np.float32)
    action_space = gym.spaces.Discrete(2)

    def __init__(self, first_start: float, episode_length: int, truncate: bool):
        self.first_start, self.episode_length, self.truncate = first_start, episode_length, truncate
        self.episodes_started, self.counter, self.steps = 0, 0.0, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.counter = self.first_start + 100 * self.episodes_started
        self.episodes_started, self.steps = self.episodes_started + 1, 0
        return np.array([self.counter], np.float32), {}

    def step(self, action):
        self.counter += 1
        self.steps += 1
        end = self.steps == self.episode_length
        true_reward = -self.counter  # what the env pays, to tell apart from the relabelled reward
        terminated, truncated = (False, end) if self.truncate else (end, False)
        return np.array([self.counter], np.float32), true_reward, terminated, truncated, {}


def test_relabelled_reward_is_paid_on_the_state_the_action_was_taken_in():
    # env 0: episodes of 2 steps that terminate, starting at 0, 100, 200;
    # env 1: episodes of 3 steps that are truncated, starting at 1000, 1100.
    venv = DummyVecEnv([lambda: CounterEnv(0.0, 2, truncate=False), lambda: CounterEnv(1000.0, 3, truncate=True)])
    env = RelabelRewardVecEnv(venv, reward_fn=lambda obs: obs[:, 0])  # r(s) = s
    observations = [env.reset()[:, 0].tolist()]
    rewards, dones, true_rewards, terminal_observations = [], [], [], []
    for _ in range(5):
        obs, reward, done, infos = env.step(np.zeros(2, dtype=np.int64))
        observations.append(obs[:, 0].tolist())
        rewards.append(reward.tolist())
        dones.append(done.tolist())
        true_rewards.append([info["true_reward"] for info in infos])
        terminal_observations += [
            float(info["terminal_observation"][0]) for info in infos if "terminal_observation" in info
        ]
    # s_t per step, env 0: 0, 1, | 100, 101, | 200   env 1: 1000, 1001, 1002, | 1100, 1101   (| = auto-reset)
    assert observations[:-1] == [[0, 1000], [1, 1001], [100, 1002], [101, 1100], [200, 1101]]
    assert dones == [[False, False], [True, False], [False, True], [True, False], [False, False]]
    # r(s_t) = s_t: after a done, the next step is paid on the new episode's s_0 (100, 1100, 200)
    assert rewards == [[0, 1000], [1, 1001], [100, 1002], [101, 1100], [200, 1101]]
    # r(s_{t+1}) would have been [[1, 1001], [2, 1002], [101, 1003], [102, 1101], [201, 1102]]
    assert sorted(terminal_observations) == [2, 102, 1003]
    assert not set(terminal_observations) & {r for row in rewards for r in row}  # a final state is never paid
    # the env's own reward -s_{t+1} (terminal state before the reset) travels in info["true_reward"]
    assert true_rewards == [[-1, -1001], [-2, -1002], [-101, -1003], [-102, -1101], [-201, -1102]]


# --- 5. EXBAL feature expectations and projection ----------------------------------------------------------------


def test_feature_expectations_reverse_weighs_the_last_state_by_one():
    features = np.array([[1.0, 0.0], [2.0, 1.0], [4.0, 3.0]])  # phi(s_0), phi(s_1), phi(s_2): differ per step
    # reverse, gamma = 0.5: weights gamma^(T-1-t) = (0.25, 0.5, 1):
    #   (0.25 * 1 + 0.5 * 2 + 4, 0.25 * 0 + 0.5 * 1 + 3) = (5.25, 3.5)
    np.testing.assert_allclose(feature_expectations(features, 0.5, "reverse"), [5.25, 3.5])
    # forward: weights gamma^t = (1, 0.5, 0.25): (1 + 0.5 * 2 + 0.25 * 4, 0 + 0.5 * 1 + 0.25 * 3) = (3.0, 1.25)
    np.testing.assert_allclose(feature_expectations(features, 0.5, "forward"), [3.0, 1.25])


def test_projection_step_moves_mu_bar_along_the_segment_by_the_projected_coefficient():
    mu_bar, mu_i, mu_e = np.array([1.0, 1.0]), np.array([3.0, 2.0]), np.array([2.0, 3.0])
    # step d = mu_i - mu_bar = (2, 1), d.d = 5; d.(mu_E - mu_bar) = (2, 1).(1, 2) = 4: coefficient 4/5 = 0.8 in [0, 1]
    # mu_bar' = (1, 1) + 0.8 (2, 1) = (2.6, 1.8); w = mu_E - mu_bar' = (-0.6, 1.2); t = sqrt(0.36 + 1.44) = sqrt 1.8
    new_mu_bar, w, t = projection_step(mu_bar, mu_i, mu_e)
    np.testing.assert_allclose(new_mu_bar, [2.6, 1.8])
    np.testing.assert_allclose(w, [-0.6, 1.2])
    assert t == pytest.approx(1.3416407864998738)  # sqrt 1.8


def test_projection_step_clips_a_coefficient_beyond_the_segment_to_one():
    mu_bar, mu_i, mu_e = np.array([1.0, 1.0]), np.array([2.0, 1.5]), np.array([3.0, 2.0])
    # d = (1, 0.5), d.d = 1.25; d.(mu_E - mu_bar) = (1, 0.5).(2, 1) = 2.5: coefficient 2 -> clipped to 1
    # mu_bar' = mu_i = (2, 1.5); w = (1, 0.5); t = sqrt 1.25 (unclipped: mu_bar' = (3, 2), t = 0)
    new_mu_bar, w, t = projection_step(mu_bar, mu_i, mu_e)
    np.testing.assert_allclose(new_mu_bar, [2.0, 1.5])
    np.testing.assert_allclose(w, [1.0, 0.5])
    assert t == pytest.approx(1.118033988749895)  # sqrt 1.25


# --- 6. TW-CIRL time weights and labels --------------------------------------------------------------------------

# T = 3, alpha = ln 2, so e^(alpha t) = 2^t: f(t) = (2^t - 1) / (2^3 - 1) = (2^t - 1) / 7
#   w(0) = 1 - (1 - 0)^0 = 0;  w(1) = 1 - (1 - 1/7)^1 = 1/7;  w(2) = 1 - (1 - 3/7)^2 = 1 - 16/49 = 33/49
HAND_WEIGHTS = [0.0, 0.14285714285714285, 0.673469387755102]  # 0, 1/7, 33/49


def test_time_weights_by_hand():
    weights = time_weights(3, math.log(2))
    np.testing.assert_allclose(weights, HAND_WEIGHTS, rtol=1e-12, atol=1e-15)
    assert weights[0] == 0 and np.all(np.diff(weights) > 0)


def test_labels_are_plus_weights_for_a_success_and_minus_weights_for_a_failure():
    states = np.array([[5.0], [6.0], [7.0]], np.float32)
    success_states, success_labels = labelled(Episode(states, success=True), math.log(2))
    failure_states, failure_labels = labelled(Episode(states, success=False), math.log(2))
    np.testing.assert_array_equal(success_states, states)
    np.testing.assert_array_equal(failure_states, states)
    np.testing.assert_allclose(success_labels, [0.0, 0.14285714285714285, 0.673469387755102])  # +(0, 1/7, 33/49)
    np.testing.assert_allclose(failure_labels, [0.0, -0.14285714285714285, -0.673469387755102])  # -(0, 1/7, 33/49)


# --- 7. Demonstrations layout ------------------------------------------------------------------------------------


def test_demonstration_rows_carry_their_timestep_and_trajectory():
    # N = 2, T = 3: observation of trajectory n, step k is 10 n + k
    demos = demonstrations([[[0], [1], [2], [3]], [[10], [11], [12], [13]]])
    np.testing.assert_array_equal(demos.states[:, 0], [0, 1, 2, 3, 10, 11, 12, 13])
    np.testing.assert_allclose(demos.timesteps, [0 / 3, 1 / 3, 2 / 3, 3 / 3, 0 / 3, 1 / 3, 2 / 3, 3 / 3])  # k / T
    np.testing.assert_array_equal(demos.trajectory_ids, [0, 0, 0, 0, 1, 1, 1, 1])


# --- 8. Report statistics ----------------------------------------------------------------------------------------


def test_normalized_score_is_zero_at_random_and_one_at_expert():
    # random -2, expert 8: (7 - (-2)) / (8 - (-2)) = 9/10; (-2 + 2) / 10 = 0; (13 + 2) / 10 = 1.5; (8 + 2) / 10 = 1
    # (expert and random swapped: (7 - 8) / (-2 - 8) = 0.1)
    np.testing.assert_allclose(normalized_score([7.0, -2.0, 13.0, 8.0], -2.0, 8.0), [0.9, 0.0, 1.5, 1.0])


def test_iqm_is_the_25_percent_trimmed_mean():
    # sorted: 0 1 | 2 4 8 16 | 32 64 -> (2 + 4 + 8 + 16) / 4 = 7.5  (median 6, mean 15.875, 12.5 % trimmed 10.5)
    assert iqm([64.0, 2.0, 32.0, 0.0, 16.0, 1.0, 8.0, 4.0]) == pytest.approx(7.5)


def test_probability_of_improvement_is_mann_whitney_over_pairs_with_ties_as_half():
    rows = []
    # random -2, expert 8: normalized = (return + 2) / 10
    for env, texb_returns, gail_returns in [("a", [7.0, 3.0, 1.0], [3.0, -1.0]), ("b", [-2.0, -1.0, 0.0], [3.0, 2.0])]:
        for method, returns in [("texb", texb_returns), ("gail", gail_returns)]:
            rows += [
                {"env": env, "method": method, "seed": seed, "final_return": ret} for seed, ret in enumerate(returns)
            ]
    ok = with_variants(pd.DataFrame(rows).assign(random_return_mean=-2.0, expert_return_mean=8.0))
    table = probability_of_improvement(ok, target="texb", reps=10).set_index("env")
    # env a: texb (0.9, 0.5, 0.3) vs gail (0.5, 0.1): 0.9 wins 2; 0.5 ties 0.5 (1/2) and wins 0.1 (1);
    #        0.3 loses to 0.5, wins 0.1 (1): U = 2 + 1.5 + 1 = 4.5 of 3 * 2 = 6 pairs -> 0.75
    # env b: texb (0, 0.1, 0.2) vs gail (0.5, 0.4): no win -> 0;   all envs: (0.75 + 0) / 2 = 0.375
    assert table.loc["a", "probability_of_improvement"] == pytest.approx(0.75)
    assert table.loc["b", "probability_of_improvement"] == pytest.approx(0.0)
    assert table.loc["all", "probability_of_improvement"] == pytest.approx(0.375)
    assert (table["over"] == "gail").all()


# --- 9. GAIL's exported reward -----------------------------------------------------------------------------------


def hand_discriminator() -> BasicRewardNet:
    """A state-only D with logit(s) = 2 s_0 - s_1 + 0.5 (no hidden layer, no input normalization)."""
    box = gym.spaces.Box(-np.inf, np.inf, (2,))
    discriminator = BasicRewardNet(
        box,
        gym.spaces.Box(-1, 1, (1,)),
        use_state=True,
        use_action=False,
        use_next_state=False,
        use_done=False,
        hid_sizes=[],
    )
    with torch.no_grad():
        discriminator.mlp.dense_final.weight.copy_(torch.tensor([[2.0, -1.0]]))
        discriminator.mlp.dense_final.bias.fill_(0.5)
    return discriminator.eval()


def test_gail_reward_is_minus_log_one_minus_d_and_grows_with_the_logit():
    reward = ObservationReward(RewardNetFromDiscriminatorLogit(hand_discriminator()), action_dim=1)
    with torch.no_grad():
        rewards = reward(torch.tensor([[1.0, 1.0], [0.0, 1.5]])).tolist()
    # logits: 2 * 1 - 1 + 0.5 = 1.5 (more expert-like) and 2 * 0 - 1.5 + 0.5 = -1.0
    # -log(1 - sigmoid(L)) = softplus(L): softplus(1.5) = log(1 + e^1.5) = 1.7014133; softplus(-1) = 0.3132617
    assert rewards == pytest.approx([1.7014132779827524, 0.31326168751822286], rel=1e-6)
    assert rewards[0] == pytest.approx(-math.log(1 - 1 / (1 + math.exp(-1.5))), rel=1e-6)
