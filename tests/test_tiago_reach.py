"""TIAGo++ reach env: spaces, observation layout, reward, determinism, errors, expert."""

import os
import pathlib

_LOCAL_MENAGERIE = pathlib.Path(__file__).resolve().parents[2] / "shared" / "menagerie"
if _LOCAL_MENAGERIE.is_dir():  # machines without internet carry a local copy of the model
    os.environ.setdefault("MENAGERIE_ROOT", str(_LOCAL_MENAGERIE))

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torch  # noqa: E402

from tests.conftest import read_summary  # noqa: E402
from irlbench.envs import tiago_reach  # noqa: E402
from irlbench.envs.tiago_reach import (  # noqa: E402
    HORIZON,
    TARGET_POS_HIGH,
    TARGET_POS_LOW,
    TiagoModelUnavailableError,
    TiagoReachEnv,
    TiagoReachExpert,
    tiago_state_reward,
)

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def env():
    env = TiagoReachEnv()
    yield env
    env.close()


def test_spaces_and_observation_layout(env):
    assert env.observation_space.shape == (18,) and env.observation_space.dtype == np.float32
    assert env.action_space.shape == (6,) and env.action_space.dtype == np.float32
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    obs, info = env.reset(seed=3)
    assert obs.shape == (18,) and obs.dtype == np.float32
    # base_link is welded at the world origin, so world coordinates are base-frame coordinates
    base = env.data.body("base_link")
    np.testing.assert_allclose(base.xpos, 0.0)
    np.testing.assert_allclose(base.xmat.reshape(3, 3), np.eye(3))
    mocap = env.model.body("target").mocapid[0]
    np.testing.assert_allclose(obs[12:15], env.data.mocap_pos[mocap], atol=1e-6)
    mocap_mat = np.zeros(9)
    mujoco.mju_quat2Mat(mocap_mat, env.data.mocap_quat[mocap])
    np.testing.assert_allclose(tiago_reach.rotvec_to_matrix(obs[15:18]), mocap_mat.reshape(3, 3), atol=1e-5)
    site = env.data.site("ee")
    np.testing.assert_allclose(obs[0:3], site.xpos, atol=1e-6)
    np.testing.assert_allclose(tiago_reach.rotvec_to_matrix(obs[3:6]), site.xmat.reshape(3, 3), atol=1e-5)
    np.testing.assert_allclose(obs[6:12], 0.0)  # at rest after reset
    assert set(info) >= {"is_success", "d_pos", "d_rot"}


def test_reward_recomputed_from_observation(env):
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    observations, rewards = [], []
    for _ in range(5):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        assert not terminated and not truncated
        d_pos = np.linalg.norm(obs[12:15] - obs[0:3])
        d_rot = np.linalg.norm(obs[15:18] - obs[3:6])
        assert reward == pytest.approx(-(d_pos + 0.1 * d_rot), abs=1e-6)
        assert info["is_success"] == (d_pos < env.pos_threshold and d_rot < env.rot_threshold)
        observations.append(obs)
        rewards.append(reward)
    batch = tiago_state_reward(torch.as_tensor(np.stack(observations)))
    assert batch.shape == (5,)
    np.testing.assert_allclose(batch.numpy(), rewards, atol=1e-5)
    assert np.linalg.norm(obs[6:9]) > 0  # the arm moved, so the velocities are live


def test_targets_stay_in_the_box(env):
    for seed in range(200):
        obs, _ = env.reset(seed=seed)
        assert np.all(obs[12:15] >= TARGET_POS_LOW - 1e-6) and np.all(obs[12:15] <= TARGET_POS_HIGH + 1e-6)
        assert np.all(np.abs(obs[15:18]) <= env.target_rot_range + 1e-6)


def _rollout(env, seed, steps=10):
    obs, _ = env.reset(seed=seed)
    trajectory = [obs]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        obs, reward, *_ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        trajectory.append(obs)
    return np.stack(trajectory)


def test_seeded_resets_and_rollouts_are_deterministic(env):
    first, second = env.reset(seed=11)[0], env.reset(seed=11)[0]
    np.testing.assert_array_equal(first, second)
    assert not np.array_equal(first, env.reset(seed=12)[0])
    np.testing.assert_array_equal(_rollout(env, 5), _rollout(TiagoReachEnv(), 5))


@pytest.mark.parametrize(
    "action, problem",
    [
        (np.array([np.nan, 0, 0, 0, 0, 0]), "finite"),
        (np.array([0, 0, np.inf, 0, 0, 0]), "finite"),
        (np.zeros(5), r"shape \(6,\)"),
        (np.zeros((1, 6)), r"shape \(6,\)"),
    ],
)
def test_bad_actions_raise_a_clear_error(env, action, problem):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=problem):
        env.step(action)


def test_out_of_bound_actions_are_clipped(env):
    env.reset(seed=0)
    clipped = env.step(np.full(6, 1.0, np.float32))[0]
    env.reset(seed=0)
    np.testing.assert_array_equal(env.step(np.full(6, 7.0, np.float32))[0], clipped)


def test_expert_reaches_targets():
    env = gym.wrappers.TimeLimit(TiagoReachEnv(), max_episode_steps=HORIZON)
    expert = TiagoReachExpert.for_env(env)
    assert expert.max_pos_step == env.unwrapped.max_pos_step
    for seed in (0, 1, 2):
        obs, _ = env.reset(seed=seed)
        truncated = False
        while not truncated:
            obs, _, terminated, truncated, info = env.step(expert(obs))
            assert not terminated
        assert info["is_success"], (seed, info)


def test_gymnasium_and_sb3_env_checkers(env):
    from gymnasium.utils.env_checker import check_env as gym_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    gym_check_env(env, skip_render_check=True)
    sb3_check_env(env, warn=True)


def test_rgb_array_renders_or_says_why():
    env = TiagoReachEnv(render_mode="rgb_array", render_size=(48, 64))
    env.reset(seed=0)
    try:
        frame = env.render()
    except RuntimeError as e:
        assert "OpenGL backend" in str(e)
    else:
        assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    finally:
        env.close()


def test_missing_model_error_is_one_clear_line(monkeypatch, tmp_path):
    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path))  # a local tree without the model
    with pytest.raises(TiagoModelUnavailableError, match="connect to the internet .* MENAGERIE_ROOT"):
        tiago_reach.load_tiago_spec()
    # no local tree and no network: an unreachable download URL fails at once
    monkeypatch.delenv("MENAGERIE_ROOT")
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("MENAGERIE_BASE_URL", (tmp_path / "no-such-server").as_uri())
    with pytest.raises(TiagoModelUnavailableError, match="could not be loaded") as raised:
        TiagoReachEnv()
    assert "\n" not in str(raised.value)


def test_nominal_pose_is_identity_and_box_corners_are_reachable(env):
    import itertools

    from irlbench.bench import PoseIK

    obs, _ = env.reset(seed=0)
    assert np.linalg.norm(obs[3:6]) < 0.1  # nominal gripper orientation = site identity (+ reset noise)
    ik = PoseIK(env)
    nominal = env._nominal_qpos[env._arm_qadr]
    for corner in itertools.product(*zip(TARGET_POS_LOW, TARGET_POS_HIGH)):
        d_pos, d_rot = ik.solve(np.array(corner), np.zeros(3), nominal, iters=150)
        assert d_pos < 5e-3 and d_rot < 2e-2, (corner, d_pos, d_rot)


def test_texb_smoke_run_on_tiago_reach(cli):
    run_dir, _ = cli("method=texb", "env=tiago_reach")
    summary = read_summary(run_dir)
    assert summary["status"] == "ok", summary["error"]
    assert summary["env"] == "tiago_reach" and summary["reference"]["expert_success_rate"] >= 0.9
    assert (run_dir / "reward.pt").is_file()


def test_registry_horizon_matches_the_env():
    from irlbench.envs import ENVS

    assert ENVS["tiago_reach"].horizon == tiago_reach.HORIZON
    assert gym.make("irlbench/TiagoReach-v0").spec.max_episode_steps == tiago_reach.HORIZON
