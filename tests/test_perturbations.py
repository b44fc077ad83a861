"""Perturbation options: observation and action noise wrappers, Pendulum's m / l / g, TIAGo's arm dynamics
scales, and their one-line option errors."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from irlbench.demos import expert_state_spread
from irlbench.envs import ENVS
from irlbench.envs.pendulum import OBSERVATION_SPREAD as PENDULUM_SPREAD
from irlbench.envs.perturbations import (
    ACTION_STREAM,
    OBSERVATION_STREAM,
    ActionNoise,
    ObservationNoise,
    with_noise,
)
from irlbench.errors import ConfigError

PENDULUM_INFO = ENVS["pendulum"]
PENDULUM = PENDULUM_INFO.gym_id


class Recorder(gym.Env):
    """A fixed observation (3, -1); records the actions it executes; reward = the first action component."""

    observation_space = gym.spaces.Box(-10.0, 10.0, (2,), np.float32)
    action_space = gym.spaces.Box(np.array([-2.0, 0.0], np.float32), np.array([2.0, 1.0], np.float32))

    def __init__(self):
        self.executed = []

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.array([3.0, -1.0], np.float32), {"is_success": False}

    def step(self, action):
        self.executed.append(np.array(action))
        return np.array([3.0, -1.0], np.float32), float(action[0]), False, False, {"is_success": True}


def test_observation_noise_is_seeded_from_reset_and_scaled_per_dimension():
    env = ObservationNoise(Recorder(), np.array([0.5, 2.0]))
    obs, info = env.reset(seed=7)
    draws = np.random.default_rng([OBSERVATION_STREAM, 7]).normal(0.0, [0.5, 2.0], (2, 2))
    np.testing.assert_allclose(obs, np.array([3.0, -1.0]) + draws[0], rtol=1e-6)
    assert obs.dtype == np.float32 and info == {"is_success": False}
    obs, reward, *_, info = env.step(np.array([1.5, 0.5], np.float32))
    np.testing.assert_allclose(obs, np.array([3.0, -1.0]) + draws[1], rtol=1e-6)
    assert reward == 1.5 and info == {"is_success": True}  # the env's own reward and info, untouched
    again, _ = env.reset(seed=7)
    np.testing.assert_array_equal(again, np.float32(np.array([3.0, -1.0]) + draws[0]))
    other, _ = env.reset(seed=8)
    assert not np.allclose(other, again)


def test_action_noise_is_on_the_normalized_action_and_clipped_after():
    recorder = Recorder()
    env = ActionNoise(recorder, 0.3)
    env.reset(seed=5)
    z = np.random.default_rng([ACTION_STREAM, 5]).normal(0.0, 1.0, (2, 2))
    env.step(np.array([1.9, 0.5], np.float32))
    env.step(np.array([-1.0, 0.9], np.float32))
    half_widths = np.array([2.0, 0.5])  # of [-2, 2] and [0, 1]
    expected = np.clip(np.array([[1.9, 0.5], [-1.0, 0.9]]) + 0.3 * half_widths * z, [-2.0, 0.0], [2.0, 1.0])
    np.testing.assert_allclose(np.array(recorder.executed), expected, rtol=1e-6)
    assert np.any(expected == 2.0) or np.any(expected == 1.0) or np.any(expected == 0.0)  # a bound binds


def test_zero_noise_adds_no_wrapper():
    env = Recorder()
    assert with_noise(env, "pendulum", np.ones(2)) is env
    assert with_noise(env, "pendulum", np.ones(2), obs_noise_std=0, action_noise_std=0) is env


def _rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    states, rewards, successes, observations = [env.unwrapped.state.copy()], [], [], [obs]
    for action in actions:
        obs, reward, _, _, info = env.step(action)
        states.append(env.unwrapped.state.copy())
        rewards.append(reward)
        successes.append(info["is_success"])
        observations.append(obs)
    return np.array(states), np.array(rewards), np.array(successes), np.array(observations)


def test_pendulum_observation_noise_leaves_states_rewards_and_success_noiseless():
    """The noiseless expert's actions replayed under strong observation noise: the same states, rewards
    and successes (which a success read off noisy observations would flip)."""
    plain_env = gym.make(PENDULUM)
    expert, (obs, _) = PENDULUM_INFO.make_expert(plain_env), plain_env.reset(seed=3)
    actions = []
    for _ in range(200):
        actions.append(expert(obs))
        obs, *_ = plain_env.step(actions[-1])
    plain = _rollout(gym.make(PENDULUM), 3, actions)
    noisy = _rollout(gym.make(PENDULUM, obs_noise_std=1.0), 3, actions)
    assert plain[2].sum() > 50  # the expert holds the pendulum upright for a while
    np.testing.assert_array_equal(noisy[0], plain[0])  # the env's own state and its random start
    np.testing.assert_array_equal(noisy[1], plain[1])
    np.testing.assert_array_equal(noisy[2], plain[2])
    deviation = (noisy[3] - plain[3]) / PENDULUM_SPREAD
    assert 0.9 < deviation.std() < 1.1  # std 1 spread, in each dimension's own unit


def test_pendulum_m_l_g_set_the_dynamics():
    env = gym.make(PENDULUM, m=2.0, l=0.5, g=9.0)
    env.reset(seed=0)
    pendulum = env.unwrapped
    pendulum.state = np.array([0.3, -1.0])
    env.step(np.array([1.5], np.float32))
    # gymnasium's update: thdot' = thdot + (3 g / (2 l) sin th + 3 / (m l^2) u) dt, dt = 0.05
    expected = -1.0 + (3 * 9.0 / (2 * 0.5) * np.sin(0.3) + 3.0 / (2.0 * 0.25) * 1.5) * 0.05
    assert pendulum.state[1] == pytest.approx(expected)
    assert pendulum.state[0] == pytest.approx(0.3 + expected * 0.05)


@pytest.mark.parametrize(
    "env_name, kwargs, message",
    [
        ("pendulum", {"obs_noise_std": -1}, "env.kwargs.obs_noise_std must be >= 0 (got -1.0)"),
        ("pendulum", {"action_noise_std": "high"}, "env.kwargs.action_noise_std must be >= 0 (got 'high')"),
        ("pendulum", {"m": 0}, "env.kwargs.m must be > 0 (got 0.0)"),
        ("pendulum", {"l": -0.5}, "env.kwargs.l must be > 0 (got -0.5)"),
        ("tiago_reach", {"obs_noise_std": -0.01}, "env.kwargs.obs_noise_std must be >= 0 (got -0.01)"),
        ("tiago_reach", {"action_noise_std": float("inf")}, "env.kwargs.action_noise_std must be >= 0 (got inf)"),
        ("tiago_reach", {"arm_kp_scale": 0}, "env.kwargs.arm_kp_scale must be > 0 (got 0.0)"),
        ("tiago_reach", {"arm_mass_scale": -1.2}, "env.kwargs.arm_mass_scale must be > 0 (got -1.2)"),
        ("tiago_reach", {"arm_damping_scale": None}, "env.kwargs.arm_damping_scale must be > 0 (got None)"),
    ],
)
def test_bad_perturbation_options_are_one_line_config_errors(env_name, kwargs, message):
    with pytest.raises(ConfigError) as raised:
        ENVS[env_name].check_options(kwargs)
    assert str(raised.value) == f"invalid config: {message}"


def test_the_env_entry_point_checks_the_noise_options_too():
    with pytest.raises(ConfigError, match=r"obs_noise_std must be >= 0 \(got -1.0\)"):
        gym.make(PENDULUM, obs_noise_std=-1)
    with pytest.raises(ConfigError, match=r"m must be > 0"):
        gym.make(PENDULUM, m=-1)


@pytest.mark.slow
def test_a_negative_noise_level_on_the_command_line_is_one_line_exit_2(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "irlbench.run", "env.kwargs.obs_noise_std=-1", f"hydra.run.dir={tmp_path}"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "irlbench: invalid config: env.kwargs.obs_noise_std must be >= 0 (got -1.0)"


def test_pendulum_observation_spread_is_the_experts_state_spread():
    np.testing.assert_allclose(expert_state_spread("pendulum"), PENDULUM_SPREAD, rtol=1e-3)


# --- TIAGo's arm dynamics ------------------------------------------------------------------------


def test_tiago_scales_change_the_arm_and_nothing_else():
    from irlbench.envs.tiago_reach import ARM_JOINTS, TiagoReachEnv

    nominal = TiagoReachEnv()
    shifted = TiagoReachEnv(arm_kp_scale=1.2, arm_mass_scale=0.8, arm_damping_scale=1.5)
    assert (
        shifted.model is not nominal.model
        and TiagoReachEnv(arm_kp_scale=1.2, arm_mass_scale=0.8, arm_damping_scale=1.5).model is shifted.model
    )
    a, b = nominal.model, shifted.model
    joints = [a.joint(name).id for name in ARM_JOINTS]
    arm_actuators = np.isin(a.actuator_trnid[:, 0], joints)
    np.testing.assert_allclose(b.actuator_gainprm[arm_actuators, 0], 1.2 * a.actuator_gainprm[arm_actuators, 0])
    np.testing.assert_allclose(b.actuator_biasprm[arm_actuators, 1], 1.2 * a.actuator_biasprm[arm_actuators, 1])
    np.testing.assert_array_equal(b.actuator_biasprm[:, 2], a.actuator_biasprm[:, 2])  # kv kept
    np.testing.assert_array_equal(b.actuator_gainprm[~arm_actuators], a.actuator_gainprm[~arm_actuators])
    links = np.array([a.body(f"arm_right_{i}_link").id for i in range(1, 8)])
    np.testing.assert_allclose(b.body_mass[links], 0.8 * a.body_mass[links])
    np.testing.assert_allclose(b.body_inertia[links], 0.8 * a.body_inertia[links])
    others = np.setdiff1d(np.arange(a.nbody), links)
    np.testing.assert_array_equal(b.body_mass[others], a.body_mass[others])
    arm_dofs = a.jnt_dofadr[joints]
    np.testing.assert_allclose(b.dof_damping[arm_dofs], 1.5 * a.dof_damping[arm_dofs])
    np.testing.assert_array_equal(np.delete(b.dof_damping, arm_dofs), np.delete(a.dof_damping, arm_dofs))


def test_a_weaker_arm_servo_tracks_more_slowly():
    from irlbench.envs.tiago_reach import TiagoReachEnv

    def distance_moved(env):
        obs, _ = env.reset(seed=4)
        start = obs[:3].copy()
        for _ in range(3):
            obs, *_ = env.step(np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0], np.float32))
        return np.linalg.norm(obs[:3] - start)

    nominal, weak = distance_moved(TiagoReachEnv()), distance_moved(TiagoReachEnv(arm_kp_scale=0.5))
    assert weak < nominal


@pytest.mark.slow
def test_tiago_observation_spread_is_the_experts_state_spread():
    from irlbench.envs.tiago_reach import OBSERVATION_SPREAD

    np.testing.assert_allclose(expert_state_spread("tiago_reach"), OBSERVATION_SPREAD, rtol=1e-3)
