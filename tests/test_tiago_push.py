"""TIAGo++ push env: the shared scene keeps reach as it was; contacts, expert, options, features, smoke runs."""

import os
import pathlib
import subprocess
import sys

_LOCAL_MENAGERIE = pathlib.Path(__file__).resolve().parents[2] / "shared" / "menagerie"
if _LOCAL_MENAGERIE.is_dir():  # machines without internet carry a local copy of the model
    os.environ.setdefault("MENAGERIE_ROOT", str(_LOCAL_MENAGERIE))

import numpy as np
import pytest
import torch

from irlbench.envs import ENVS, tiago_push
from irlbench.envs.tiago_push import TABLE_TOP_Z, TiagoPushEnv
from irlbench.envs.tiago_push_features import OBSERVATION_NAMES, PUSH_TASK_FEATURES, TiagoPushTaskFeatures
from irlbench.envs.tiago_reach import TiagoReachEnv
from irlbench.errors import ConfigError
from tests.conftest import read_summary

torch.set_num_threads(1)

# A reach episode (reset seed 7, the actions of _reach_actions) observed at steps 0, 6 and 12, recorded
# with the code before the shared scene module (tiago_scene) existed, commit 4d4ac1a.
REACH_RECORDED = np.array(
    [
        [0.674755, -0.1440735, 0.7373418, -0.0111989, 0.002728, 0.0052788, 0.0, 0.0, 0.0]
        + [0.0, 0.0, 0.0, 0.7231843, -0.0608792, 0.743587, -0.206264, -0.2320322, -0.2567],
        [0.6778656, -0.1568909, 0.857775, -0.2323986, -0.8160406, 0.3704664, -0.1151184, -0.1197787, 0.6247852]
        + [0.8622795, -2.0806108, 1.1507031, 0.7231843, -0.0608792, 0.743587, -0.206264, -0.2320322, -0.2567],
        [0.6357459, -0.1830322, 1.0166664, -0.2834453, -1.5739007, 0.4757407, -0.2024427, -0.1073116, 0.7397326]
        + [0.5744484, -3.0433509, 0.3854553, 0.7231843, -0.0608792, 0.743587, -0.206264, -0.2320322, -0.2567],
    ]
)


def _reach_actions() -> np.ndarray:
    rng = np.random.default_rng(3)
    return np.clip(np.array([0.9, -0.6, 0.4, 0.3, -0.5, 0.7]) + 0.3 * rng.uniform(-1, 1, (12, 6)), -1, 1)


def test_reach_moves_as_before_the_shared_scene_module():
    """Tolerance 1e-6: MuJoCo + mink differ across CPUs in the last bits (docs/tiago_reach.md), never by this."""
    env = TiagoReachEnv()
    observations = [env.reset(seed=7)[0]]
    for action in _reach_actions():
        observations.append(env.step(action.astype(np.float32))[0])
    np.testing.assert_allclose(np.array(observations)[[0, 6, 12]], REACH_RECORDED, rtol=1e-6, atol=1e-6)


# --- the push env ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def env():
    env = TiagoPushEnv()
    yield env
    env.close()


def test_observation_names_cover_the_observation(env):
    assert len(OBSERVATION_NAMES) == env.observation_space.shape[0] == tiago_push.OBS_DIM == 28
    assert len(set(OBSERVATION_NAMES)) == len(OBSERVATION_NAMES)
    obs, _ = env.reset(seed=4)
    named = dict(zip(OBSERVATION_NAMES, obs))
    tip, cube = env.data.site("tip").xpos, env.data.body("cube").xpos
    np.testing.assert_allclose([named["tip_x"], named["tip_y"], named["tip_z"]], tip, atol=1e-6)
    np.testing.assert_allclose([named["cube_x"], named["cube_y"], named["cube_z"]], cube, atol=1e-6)
    np.testing.assert_allclose([named["goal_x"], named["goal_y"]], env.goal, atol=1e-6)
    tool_height = TABLE_TOP_Z + tiago_push.TIP_HEIGHT
    assert named["tip_z"] == pytest.approx(tool_height, abs=0.015)  # the nominal pose, with init_noise
    assert named["cube_sin_yaw"] ** 2 + named["cube_cos_yaw"] ** 2 == pytest.approx(1, abs=1e-5)
    for _ in range(25):
        obs, *_ = env.step(np.zeros(2, np.float32))
    assert obs[14] == pytest.approx(tool_height, abs=2e-3)  # the IK holds the tool height
    np.testing.assert_allclose(obs[3:6], 0, atol=0.02)  # and the nominal orientation


def test_the_reference_leads_the_tip_by_at_most_max_lead_inside_the_reachable_box(env):
    """A constant action far past the reachable box: the reference never runs away from the lagging tip."""
    obs, _ = env.reset(seed=0)
    leads = []
    for _ in range(80):
        obs, *_ = env.step(np.array([-1.0, -1.0], np.float32))
        leads.append(np.linalg.norm(obs[26:28] - obs[12:14]))
        assert np.all(obs[26:28] >= tiago_push.REACHABLE_LOW - 1e-6)
    assert max(leads) <= tiago_push.MAX_LEAD + 1e-6 and max(leads) > 0.5 * tiago_push.MAX_LEAD
    np.testing.assert_allclose(obs[26:28], tiago_push.REACHABLE_LOW, atol=1e-6)  # held at the corner


def test_coverage_states_are_consistent_tool_poses():
    states = ENVS["tiago_push"].coverage_states(500, np.random.default_rng(0))
    assert states.shape == (500, 28) and states.dtype == np.float32
    np.testing.assert_allclose(states[:, 12:15] - states[:, 0:3], np.tile(tiago_push.TIP_OFFSET, (500, 1)), atol=1e-6)
    assert np.all(np.isfinite(ENVS["tiago_push"].state_reward(torch.as_tensor(states)).numpy()))
    assert "uniform in a box" in ENVS["tiago_push"].coverage_description()


def test_the_tool_reaches_the_whole_reachable_box():
    """IK from the reach env's nominal pose gets the tip to the corners, edge midpoints and centre of the
    box that region checks and the tool's reference clamp rely on, at the tool height and orientation."""
    import itertools

    from irlbench.perf import PoseIK

    reach = TiagoReachEnv()
    reach.reset(seed=0)
    ik, nominal = PoseIK(reach), reach.nominal_qpos[reach.arm_qpos_indices]
    xs = (*tiago_push.REACHABLE_TIP_X, np.mean(tiago_push.REACHABLE_TIP_X))
    ys = (*tiago_push.REACHABLE_TIP_Y, np.mean(tiago_push.REACHABLE_TIP_Y))
    for x, y in itertools.product(xs, ys):
        site = np.array([x, y, TABLE_TOP_Z + tiago_push.TIP_HEIGHT]) - tiago_push.TIP_OFFSET
        d_pos, d_rot = ik.solve(site, np.zeros(3), nominal, iters=150)
        assert d_pos < 3e-3 and d_rot < 2e-2, (x, y, d_pos, d_rot)


def test_nominal_pose_puts_the_tip_home_at_the_tool_height():
    env = TiagoPushEnv(init_noise=0)
    env.reset(seed=0)
    np.testing.assert_allclose(env.data.site("tip").xpos, [*tiago_push.TIP_HOME, TABLE_TOP_Z + 0.015], atol=1e-3)
    np.testing.assert_allclose(env.data.site("ee").xmat.reshape(3, 3), np.eye(3), atol=1e-3)


def test_reward_and_success_are_the_documented_functions_of_the_state(env):
    obs, _ = env.reset(seed=2)
    rng = np.random.default_rng(2)
    observations, rewards = [], []
    for _ in range(5):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        assert not terminated and not truncated
        tip, cube, goal = obs[12:14], obs[15:17], obs[24:26]
        d_goal = np.linalg.norm(cube - goal)
        push_point = cube - 0.0325 * (goal - cube) / np.sqrt(d_goal**2 + 0.005**2)
        assert reward == pytest.approx(-(np.linalg.norm(tip - push_point) + 2 * d_goal), abs=1e-5)
        assert info["is_success"] == (d_goal < 0.03)
        observations.append(obs)
        rewards.append(reward)
    batch = ENVS["tiago_push"].state_reward(torch.as_tensor(np.stack(observations)))
    np.testing.assert_allclose(batch.numpy(), rewards, atol=1e-5)


def test_goals_lie_in_the_region_at_the_documented_distance(env):
    x_low, x_high, y_low, y_high = env.region
    for seed in range(100):
        obs, _ = env.reset(seed=seed)
        cube, goal = obs[15:17], obs[24:26]
        for point in (cube, goal):
            assert x_low - 1e-6 <= point[0] <= x_high + 1e-6 and y_low - 1e-6 <= point[1] <= y_high + 1e-6
        assert 0.08 - 1e-6 <= np.linalg.norm(goal - cube) <= 0.12 + 1e-6


def test_goals_lie_within_a_narrow_goal_angle():
    """A cone pointing away from the robot (+x) and to its left: every goal in it, inside the region, cubes
    near the region's far edge redrawn."""
    env = TiagoPushEnv(goal_angle=(0.2, 0.9))
    x_low, x_high, y_low, y_high = env.region
    for seed in range(60):
        obs, _ = env.reset(seed=seed)
        cube, goal = obs[15:17], obs[24:26]
        angle = np.arctan2(*(goal - cube)[::-1])
        assert 0.2 - 1e-4 <= angle <= 0.9 + 1e-4
        assert x_low - 1e-6 <= goal[0] <= x_high + 1e-6 and y_low - 1e-6 <= goal[1] <= y_high + 1e-6
    env.close()


def test_the_cube_stays_put_untouched_and_moves_when_pushed(env):
    """Contact: untouched, the cube moves less than 1 mm over an episode and rests on the table; the tool
    driven into it pushes it along."""
    half = env.cube_half_size
    obs, _ = env.reset(seed=0)
    start = obs[15:18].copy()
    for _ in range(ENVS["tiago_push"].horizon):
        obs, *_ = env.step(np.zeros(2, np.float32))
        assert obs[17] == pytest.approx(TABLE_TOP_Z + half, abs=1e-3)  # the table holds it
    assert np.linalg.norm(obs[15:18] - start) < 1e-3
    obs, _ = env.reset(seed=1)  # a cube the straight drive meets square (seed 0's is on the region's right edge)
    start = obs[15:18].copy()
    for _ in range(60):
        towards = obs[15:17] - obs[12:14]
        obs, *_ = env.step((towards / np.linalg.norm(towards)).astype(np.float32))
    moved = obs[15:17] - start[:2]
    assert np.linalg.norm(moved) > 0.02 and obs[17] == pytest.approx(TABLE_TOP_Z + half, abs=1e-3)


def test_expert_pushes_the_cube_to_the_goal():
    import gymnasium as gym

    from irlbench.evaluation import evaluation_seeds

    env = gym.make("irlbench/TiagoPush-v0")
    expert = ENVS["tiago_push"].make_expert(env)
    for seed in evaluation_seeds(1, 3):  # seed 1's first final-evaluation episodes
        obs, _ = env.reset(seed=seed)
        truncated = False
        while not truncated:
            obs, _, terminated, truncated, info = env.step(expert(obs))
            assert not terminated
        assert info["is_success"], (seed, info)


def test_gymnasium_env_checker(env):
    from gymnasium.utils.env_checker import check_env

    check_env(env, skip_render_check=True)


@pytest.mark.parametrize("action, problem", [(np.array([np.nan, 0.0]), "finite"), (np.zeros(6), r"shape \(2,\)")])
def test_bad_actions_raise_a_clear_error(env, action, problem):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=problem):
        env.step(action)


def test_rgb_array_renders_or_says_why():
    """In a child process under the backend irlbench.rendering picks: headless, MuJoCo's default GLFW aborts the
    process that tries it (docs/design-notes.md), which would take a test worker with it."""
    from irlbench.errors import RenderUnavailableError
    from irlbench.rendering import gl_backend

    try:
        backend = gl_backend()
    except RenderUnavailableError as e:
        pytest.skip(str(e))
    code = (
        "import numpy as np\n"
        "from irlbench.envs.tiago_push import TiagoPushEnv\n"
        "env = TiagoPushEnv(render_mode='rgb_array', render_size=(48, 64))\n"
        "env.reset(seed=0)\n"
        "frame = env.render()\n"
        "print(frame.shape, frame.dtype, frame.std() > 0)\n"
    )
    child = subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, "MUJOCO_GL": backend},
        capture_output=True,
        text=True,
        check=False,
    )
    assert child.returncode == 0, child.stderr[-2000:]
    assert child.stdout.split("\n")[-2] == "(48, 64, 3) uint8 True"


# --- options ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("cube_size", 0, "env.kwargs.cube_size must be in [0.02, 0.08] m (got 0.0)"),
        ("cube_size", -0.04, "env.kwargs.cube_size must be in [0.02, 0.08] m (got -0.04)"),
        ("table_friction_scale", -0.5, "env.kwargs.table_friction_scale must be >= 0 (got -0.5)"),
        ("cube_mass_scale", 0, "env.kwargs.cube_mass_scale must be > 0 (got 0.0)"),
        ("region", [0.58, 1.2, -0.25, 0.0], "env.kwargs.region must be "),  # past the table's reachable part
        ("region", [0.58, 0.73, -0.6, -0.45], "env.kwargs.region must be "),  # off the table
        ("region", [0.73, 0.58, -0.25, 0.0], "env.kwargs.region must be "),  # low > high
        ("goal_distance", [0.12, 0.08], "env.kwargs.goal_distance must be [low, high] m with 0 < low <= high"),
        ("goal_distance", [0.05, 0.2], "env.kwargs.goal_distance [0.05, 0.2] does not fit env.kwargs.region"),
        ("goal_angle", [0.5, -0.5], "env.kwargs.goal_angle must be [low, high] radians from the robot's forward"),
        ("goal_angle", [-4.0, 0.0], "env.kwargs.goal_angle must be [low, high] radians from the robot's forward"),
    ],
)
def test_bad_options_are_one_line_errors(key, value, message):
    with pytest.raises(ConfigError) as raised:
        ENVS["tiago_push"].check_options({key: value})
    assert str(raised.value).startswith(f"invalid config: {message}") and "\n" not in str(raised.value)


def test_a_region_error_states_the_accepted_box():
    with pytest.raises(ConfigError) as raised:
        tiago_push.check_options({"region": [0.58, 1.2, -0.25, 0.0]})
    assert "x in [0.57, 0.73] and y in [-0.33, 0.05] m (got [0.58, 1.2, -0.25, 0.0])" in str(raised.value)


def test_the_yaml_defaults_are_the_envs_and_pass_the_checks():
    import inspect

    from omegaconf import OmegaConf

    conf = OmegaConf.load(pathlib.Path(__file__).resolve().parents[1] / "conf" / "env" / "tiago_push.yaml")
    kwargs = OmegaConf.to_container(conf.kwargs)
    ENVS["tiago_push"].check_options(kwargs)
    defaults = inspect.signature(TiagoPushEnv.__init__).parameters
    for key, value in kwargs.items():
        if key in defaults:
            expected = defaults[key].default
            assert value == (list(expected) if isinstance(expected, tuple) else expected), key


@pytest.mark.slow
def test_cli_refuses_a_bad_cube_before_anything_runs(cli):
    run_dir, proc = cli("env=tiago_push", "method=texb", "env.kwargs.cube_size=0", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "irlbench: invalid config: env.kwargs.cube_size must be in [0.02, 0.08] m (got 0.0)"
    ]
    assert not (run_dir / "summary.json").exists()


def test_dynamics_options_scale_the_cube_and_the_table():
    nominal, shifted = TiagoPushEnv(), TiagoPushEnv(cube_mass_scale=1.5, table_friction_scale=0.4, cube_size=0.05)
    assert nominal.model.body("cube").mass[0] == pytest.approx(0.1)
    assert shifted.model.body("cube").mass[0] == pytest.approx(0.15)
    assert nominal.model.geom("table").friction[0] == pytest.approx(0.5)
    assert shifted.model.geom("table").friction[0] == pytest.approx(0.2)
    assert shifted.model.geom("cube").size == pytest.approx([0.025] * 3)
    assert shifted.reset(seed=0)[0][17] == pytest.approx(TABLE_TOP_Z + 0.025, abs=1e-6)  # resting on the table


# --- task features ------------------------------------------------------------------------------


def test_task_features_are_the_documented_quantities():
    obs = np.zeros((1, 28), np.float32)
    obs[0, 6:9] = (0.1, -0.2, 0.05)  # ee velocity
    obs[0, 12:14] = (0.60, -0.10)  # tip
    obs[0, 15:17] = (0.63, -0.14)  # cube
    obs[0, 20:23] = (0.03, 0.04, 0.0)  # cube velocity
    obs[0, 24:26] = (0.70, -0.02)  # goal
    features = ENVS["tiago_push"].task_features()(torch.as_tensor(obs)).double().numpy()[0]
    assert isinstance(ENVS["tiago_push"].task_features(), TiagoPushTaskFeatures)
    expected = [0.03, -0.04, 0.05, 0.07, 0.12, np.hypot(0.07, 0.12), 0.05, np.sqrt(0.01 + 0.04 + 0.0025)]
    assert len(PUSH_TASK_FEATURES) == len(expected)
    np.testing.assert_allclose(features, expected, atol=1e-6)


# --- end to end -------------------------------------------------------------------------------------


@pytest.mark.slow
def test_exbal_smoke_run_on_tiago_push(cli):  # TEXB's: tests/test_texb_features.py
    cheap = ("experiment.n_eval_episodes=2", "experiment.n_final_eval_episodes=3", "ppo.n_envs=4")
    run_dir, _ = cli("env=tiago_push", "method=exbal", "method.features=task", *cheap)
    summary = read_summary(run_dir)
    assert summary["status"] == "ok", summary["error"]
    assert summary["env"] == "tiago_push" and summary["reference"]["expert_success_rate"] >= 0.9
    assert (run_dir / "reward.pt").is_file()


# --- irlbench.perf's push measurements --------------------------------------------------------------


@pytest.mark.needs_tiago_model  # perf reports a missing model as one line and exit 2, not an exception
def test_perf_measures_the_push_expert_on_the_evaluators_episodes(capsys):
    from irlbench import perf

    perf.main(["expert", "--env", "tiago_push", "--episodes", "1", "--seeds", "3"])
    out = capsys.readouterr().out
    assert "first 1 final-evaluation episodes of seeds [3]" in out
    assert "  seed 3: success 1.00 (1/1)" in out  # episode 1,003,000, which the expert pushes home


@pytest.mark.needs_tiago_model  # perf reports a missing model as one line and exit 2, not an exception
def test_perf_times_push_against_reach_in_one_run(capsys):
    from irlbench import perf

    perf.main(["env-pair", "--steps", "20", "--repeats", "1"])
    out = capsys.readouterr().out
    assert "tiago_reach: 10 substeps x 4 ms, 20 steps, median of 1" in out
    assert "tiago_push: 10 substeps x 4 ms, 20 steps, median of 1" in out
    assert "env steps/s tiago_push / tiago_reach: " in out


@pytest.mark.slow
def test_observation_spread_is_the_experts():
    from irlbench.demos import expert_state_spread

    np.testing.assert_allclose(expert_state_spread("tiago_push"), tiago_push.OBSERVATION_SPREAD, rtol=1e-3)
