"""TIAGo++ reach env: spaces, observation layout, reward, determinism, errors, expert."""

import os
import pathlib

_LOCAL_MENAGERIE = pathlib.Path(__file__).resolve().parents[2] / "shared" / "menagerie"
if _LOCAL_MENAGERIE.is_dir():  # machines without internet carry a local copy of the model
    os.environ.setdefault("MENAGERIE_ROOT", str(_LOCAL_MENAGERIE))

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import torch

from irlbench.envs import (
    ENVS,
    tiago_reach,
    tiago_scene,
)
from irlbench.envs.tiago_reach import (
    TARGET_POS_HIGH,
    TARGET_POS_LOW,
    TiagoModelUnavailableError,
    TiagoReachEnv,
    TiagoReachExpert,
    check_options,
    tiago_state_reward,
)
from irlbench.errors import ConfigError, RenderUnavailableError

HORIZON = ENVS["tiago_reach"].horizon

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
        obs, *_ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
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
    except RenderUnavailableError as e:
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
    tiago_reach.compiled_model.cache_clear()  # this process's envs have compiled the model already
    with pytest.raises(TiagoModelUnavailableError, match="could not be loaded") as raised:
        TiagoReachEnv()
    assert "\n" not in str(raised.value)


def test_nominal_pose_is_identity_and_box_corners_are_reachable(env):
    import itertools

    from irlbench.perf import PoseIK

    obs, _ = env.reset(seed=0)
    assert np.linalg.norm(obs[3:6]) < 0.1  # nominal gripper orientation = site identity (+ reset noise)
    ik = PoseIK(env)
    nominal = env.nominal_qpos[env.arm_qpos_indices]
    for corner in itertools.product(*zip(TARGET_POS_LOW, TARGET_POS_HIGH)):
        d_pos, d_rot = ik.solve(np.array(corner), np.zeros(3), nominal, iters=150)
        assert d_pos < 5e-3 and d_rot < 2e-2, (corner, d_pos, d_rot)


def test_the_registry_is_the_one_source_of_the_horizon():
    from irlbench import perf

    assert not hasattr(tiago_reach, "HORIZON")
    assert gym.make("irlbench/TiagoReach-v0").spec.max_episode_steps == ENVS["tiago_reach"].horizon
    assert perf.horizon("tiago_reach") == ENVS["tiago_reach"].horizon
    with pytest.raises(ConfigError, match="horizon is not an option"):
        check_options({"horizon": 100})


# --- one compiled model per process -----------------------------------------------------------


def _trajectory(env, seed, actions):
    obs = [env.reset(seed=seed)[0]]
    for action in actions:
        obs.append(env.step(action)[0])
    return np.array(obs), env.data.qpos.copy()


def test_envs_of_the_same_options_share_one_model_and_nothing_else():
    env, same, finer = TiagoReachEnv(), TiagoReachEnv(max_pos_step=0.03), TiagoReachEnv(n_substeps=20)
    assert same.model is env.model and same.data is not env.data and same.ik is not env.ik
    assert finer.model is not env.model and finer.model.opt.timestep == pytest.approx(0.002)
    assert env.model.opt.timestep == pytest.approx(0.004)


def test_two_envs_stepped_differently_never_affect_each_other():
    """Interleaved on one model, each env moves exactly as it moves alone."""
    rng = np.random.default_rng(11)
    actions_a, actions_b = rng.uniform(-1, 1, (25, 6)).astype(np.float32), rng.uniform(-1, 1, (15, 6))
    alone_a, alone_b = _trajectory(TiagoReachEnv(), 3, actions_a), _trajectory(TiagoReachEnv(), 8, actions_b)
    env_a, env_b = TiagoReachEnv(), TiagoReachEnv()
    assert env_a.model is env_b.model
    env_b.reset(seed=99)
    obs_a = [env_a.reset(seed=3)[0]]
    for action in actions_a[:10]:
        obs_a.append(env_a.step(action)[0])
        env_b.step(-action)  # the other env, in another episode, moving the other way
    obs_b = [env_b.reset(seed=8)[0]]  # a reset of one in the middle of the other's episode
    for action_a, action_b in zip(actions_a[10:], actions_b):
        obs_a.append(env_a.step(action_a)[0])
        obs_b.append(env_b.step(action_b)[0])
    np.testing.assert_array_equal(np.array(obs_a), alone_a[0])
    np.testing.assert_array_equal(env_a.data.qpos, alone_a[1])
    np.testing.assert_array_equal(np.array(obs_b), alone_b[0])
    np.testing.assert_array_equal(env_b.data.qpos, alone_b[1])


# --- options ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("max_pos_step", -1, "env.kwargs.max_pos_step must be > 0 (got -1.0)"),
        ("max_rot_step", 0, "env.kwargs.max_rot_step must be > 0 (got 0.0)"),
        ("n_substeps", 0, "env.kwargs.n_substeps must be an integer >= 1 (got 0)"),
        ("n_substeps", 2.5, "env.kwargs.n_substeps must be an integer >= 1 (got 2.5)"),
        ("target_rot_range", 3.2, "env.kwargs.target_rot_range must be in (0, pi) (got 3.2)"),
        ("target_rot_range", 0.0, "env.kwargs.target_rot_range must be in (0, pi) (got 0.0)"),
        ("pos_threshold", float("nan"), "env.kwargs.pos_threshold must be > 0 (got nan)"),
        ("rot_threshold", "0.1", "env.kwargs.rot_threshold must be > 0 (got '0.1')"),
        ("init_noise", -0.01, "env.kwargs.init_noise must be >= 0 (got -0.01)"),
        ("render_mode", "human", "env.kwargs.render_mode must be null or 'rgb_array' (got 'human')"),
        ("render_size", [0, 64], "env.kwargs.render_size must be [height, width] of positive integers (got [0, 64])"),
    ],
)
def test_check_options_rejects_bad_values_in_one_line(key, value, message):
    with pytest.raises(ConfigError) as raised:
        check_options({key: value})
    assert str(raised.value) == f"invalid config: {message}"


def test_check_options_names_the_accepted_options_of_an_unknown_key():
    with pytest.raises(ConfigError) as raised:
        check_options({"max_pos_stp": 0.02})
    accepted = ", ".join(tiago_reach.OPTION_RULES)
    assert str(raised.value) == (
        f"invalid config: env.kwargs.max_pos_stp is not an option of tiago_reach (accepted: {accepted})"
    )


def test_check_options_accepts_the_yaml_defaults_and_the_env_checks_its_own():
    from omegaconf import OmegaConf

    conf = OmegaConf.load(pathlib.Path(__file__).resolve().parents[1] / "conf" / "env" / "tiago_reach.yaml")
    ENVS["tiago_reach"].check_options(dict(conf.kwargs))  # the env's own options and the noise wrappers'
    with pytest.raises(ConfigError, match="obs_noise_std is not an option"):
        check_options(dict(conf.kwargs))  # TiagoReachEnv's own arguments only
    check_options(dict(OmegaConf.create({"render_size": [48, 64], "n_substeps": 20, "init_noise": 0})))
    with pytest.raises(ConfigError, match="max_pos_step must be > 0"):
        TiagoReachEnv(max_pos_step=-1)


# --- speed measures keep the dynamics ----------------------------------------------------------


def _directed_actions(seed, steps=100):
    """A drift in one random direction plus noise: drives the arm to the edges of its reach."""
    rng = np.random.default_rng(seed)
    direction = rng.uniform(-1, 1, 6)
    return np.clip(direction + 0.5 * rng.uniform(-1, 1, (steps, 6)), -1, 1).astype(np.float32)


def test_every_contact_involves_the_right_arm(monkeypatch):
    """Held-held collision checks are skipped; over random motion with every check done, each contact
    has a right-arm geom in it, and the filtered env moves exactly like the unfiltered one."""
    filtered = TiagoReachEnv()

    def compile_unfiltered(n_substeps, dynamics):  # compiled_model's own copy, every collision check kept
        model = tiago_reach.build_tiago_model(filter_held_contacts=False)
        model.opt.timestep = tiago_reach.CONTROL_DT / n_substeps
        return model

    monkeypatch.setattr(tiago_reach, "compiled_model", compile_unfiltered)
    unfiltered = TiagoReachEnv()
    moving = tiago_scene.moving_geoms(unfiltered.model)
    contacts = 0
    for seed in range(4):
        for env in (filtered, unfiltered):
            env.reset(seed=seed)
        for action in _directed_actions(seed):
            obs, *_ = filtered.step(action)
            np.testing.assert_array_equal(unfiltered.step(action)[0], obs)
            data = unfiltered.data
            contacts += data.ncon
            assert all(moving[c.geom1] or moving[c.geom2] for c in data.contact[: data.ncon])
    assert contacts > 0  # the arm does touch itself, the torso or the head: contacts stay enabled


def _control_step_from(env, qpos, qvel, ctrl, n_substeps):
    """Arm qpos and ee position one 40 ms control step after (qpos, qvel) under ``ctrl``."""
    model = env.model
    timestep = model.opt.timestep
    model.opt.timestep = tiago_reach.CONTROL_DT / n_substeps
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos, qvel, ctrl
    mujoco.mj_step(model, data, nstep=n_substeps)
    mujoco.mj_kinematics(model, data)
    model.opt.timestep = timestep
    return data.qpos[env.arm_qpos_indices].copy(), data.site(env.ee_site_id).xpos.copy()


def test_default_substeps_track_joint_targets_like_the_2ms_reference(env):
    """From states along random and directed motion, one control step at the default n_substeps ends
    within tolerance of 20 x 2 ms: ee position within 1 mm (median) / 5 mm (worst), arm joints
    within 0.03 rad; the reference itself differs from 80 x 0.5 ms by about half of that."""
    pos_errors, joint_errors = [], []
    for seed in range(3):
        env.reset(seed=seed)
        for action in _directed_actions(seed, steps=40):
            qpos, qvel = env.data.qpos.copy(), env.data.qvel.copy()
            env.step(action)
            reference = _control_step_from(env, qpos, qvel, env.data.ctrl, 20)
            tested = _control_step_from(env, qpos, qvel, env.data.ctrl, env.n_substeps)
            joint_errors.append(np.abs(tested[0] - reference[0]).max())
            pos_errors.append(np.linalg.norm(tested[1] - reference[1]))
            assert np.all(np.isfinite(env.data.qvel)) and np.abs(env.data.qvel).max() < 20  # stable
    assert np.median(pos_errors) < 1e-3 and max(pos_errors) < 5e-3, (np.median(pos_errors), max(pos_errors))
    assert max(joint_errors) < 0.03, max(joint_errors)


def test_control_step_is_40ms_whatever_the_substeps():
    for n_substeps in (10, 20):
        env = TiagoReachEnv(n_substeps=n_substeps)
        env.reset(seed=0)
        env.step(np.zeros(6, np.float32))
        assert env.data.time == pytest.approx(0.04) and env.control_dt == pytest.approx(0.04)


def test_observation_is_of_the_state_after_the_step(env):
    env.reset(seed=1)
    obs, *_ = env.step(np.ones(6, np.float32))
    data = mujoco.MjData(env.model)
    data.qpos[:], data.qvel[:] = env.data.qpos, env.data.qvel
    mujoco.mj_forward(env.model, data)
    np.testing.assert_allclose(obs[0:3], data.site(env.ee_site_id).xpos, atol=1e-6)
    velocity = np.zeros(6)
    mujoco.mj_objectVelocity(env.model, data, mujoco.mjtObj.mjOBJ_SITE, env.ee_site_id, velocity, 0)
    np.testing.assert_allclose(obs[6:9], velocity[3:], atol=1e-5)


def test_arm_ik_solves_minks_full_qp(env):
    """The 7-dof QP gives mink.solve_ik's answer with every other dof frozen by equality constraints."""
    import mink

    ik = env.ik
    rng = np.random.default_rng(0)
    lower, upper = ik.lower, ik.upper
    for _ in range(20):
        arm_qpos = rng.uniform(lower + 0.05, upper - 0.05)
        if rng.random() < 0.3:  # on a limit, where the bounds bind
            joint = rng.integers(7)
            arm_qpos[joint] = upper[joint] if rng.random() < 0.5 else lower[joint]
        qpos = env.nominal_qpos
        qpos[env.arm_qpos_indices] = arm_qpos
        configuration = mink.Configuration(env.model, qpos)
        site = configuration.data.site(env.ee_site_id)
        rotation = tiago_reach.rotvec_to_matrix(rng.uniform(-0.1, 0.1, 3)) @ site.xmat.reshape(3, 3)
        position = site.xpos + rng.uniform(-0.02, 0.02, 3)
        target = mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation), position)
        ik.frame_task.set_target(target)
        velocity = mink.solve_ik(
            configuration, ik.tasks, 0.04, "daqp", damping=ik.DAMPING, limits=ik.limits, constraints=ik.constraints
        )
        expected = configuration.integrate(velocity, 0.04)
        np.testing.assert_allclose(ik.solve(arm_qpos, target, 0.04), expected, atol=1e-6)
