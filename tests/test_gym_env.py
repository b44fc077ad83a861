"""``env=gym env.id=<id>``: any registered Gymnasium env under irlbench/envs/gym_env.py's contract, and what
a run on an env without an optional capability does (EnvInfo.check_run), all before any training."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from irlbench.envs import ENVS, PendulumInfo, register_env
from irlbench.errors import ConfigError, InputError
from tests.helpers import compose_run

REPO = Path(__file__).resolve().parents[1]

DICT_ID = "irlbench_test/DictObs-v0"
UNLIMITED_ID = "irlbench_test/Unlimited-v0"


class DictObsEnv(gym.Env):
    """Observations {"velocity": [1, 2], "angle": [3]}: insertion order is not the sorted order."""

    observation_space = gym.spaces.Dict({"velocity": gym.spaces.Box(-5, 5, (2,)), "angle": gym.spaces.Box(-5, 5, (1,))})
    action_space = gym.spaces.Box(-1, 1, (1,))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return {"velocity": np.array([1.0, 2.0], np.float32), "angle": np.array([3.0], np.float32)}, {}

    def step(self, action):
        return self.reset()[0], 0.0, False, False, {}


class UnlimitedEnv(gym.Env):
    """No TimeLimit of its own (registered without max_episode_steps)."""

    observation_space = gym.spaces.Box(-1, 1, (2,))
    action_space = gym.spaces.Box(-1, 1, (2,))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(2, np.float32), {}

    def step(self, action):
        return np.zeros(2, np.float32), 0.0, False, False, {}


class GoalEnv(UnlimitedEnv):
    """Reports info["is_success"] after a step, as gymnasium-robotics' goal envs do (not at reset)."""

    def step(self, action):
        return np.zeros(2, np.float32), 0.0, False, False, {"is_success": float(action[0] > 0)}


GOAL_ID = "irlbench_test/Goal-v0"
for _id, _entry in ((DICT_ID, DictObsEnv), (UNLIMITED_ID, UnlimitedEnv), (GOAL_ID, GoalEnv)):
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=_entry, max_episode_steps=None if _entry is UnlimitedEnv else 5)


def gym_run(gym_id: str, *overrides: str, demos_path: str = "/nowhere/demos.npz"):
    return compose_run("env=gym", f"env.id={gym_id}", f"demos.path={demos_path}", *overrides)


def one_line_error(*overrides: str, **kwargs) -> str:
    with pytest.raises(ConfigError) as err:
        gym_run(*overrides, **kwargs)
    message = str(err.value)
    assert "\n" not in message
    return message


def test_dict_observations_are_flattened_in_sorted_key_order():
    run = gym_run(DICT_ID)
    env = gym.make(ENVS[run.env.name].gym_id)
    obs, _ = env.reset(seed=0)
    assert obs.tolist() == [3.0, 1.0, 2.0]  # angle, then velocity: sorted keys, not the Dict's own order
    assert env.observation_space.shape == (3,)


def test_the_name_is_gym_id_and_the_horizon_the_ids_own():
    run = gym_run("Pendulum-v1")
    info = ENVS[run.env.name]
    assert run.env.name == "gym:Pendulum-v1" and info.horizon == 200
    assert gym.spec(info.gym_id).max_episode_steps == 200


def test_an_id_without_a_time_limit_takes_env_horizon():
    assert "env.horizon must be set" in one_line_error(UNLIMITED_ID)
    run = gym_run(UNLIMITED_ID, "env.horizon=7")
    info = ENVS[run.env.name]
    assert run.env.name == f"gym:{UNLIMITED_ID}@7" and info.horizon == 7
    env = gym.make(info.gym_id)
    env.reset(seed=0)
    steps = 0
    while not any(env.step(env.action_space.sample())[2:4]):
        steps += 1
    assert steps + 1 == 7


def test_env_horizon_is_refused_where_the_id_has_its_own():
    assert "env.horizon must be null for 'Pendulum-v1', whose max_episode_steps is 200" in one_line_error(
        "Pendulum-v1", "env.horizon=50"
    )


def test_discrete_actions_are_refused_saying_why():
    message = one_line_error("CartPole-v1")
    assert "'CartPole-v1' has a Discrete action space" in message and "accepted: a Box action space" in message


def test_an_unknown_id_is_named_with_its_closest_match():
    message = one_line_error("Pendulm-v1")
    assert "env.id 'Pendulm-v1' is not a registered Gymnasium id (closest: 'Pendulum-v1')" in message


def test_an_env_without_an_expert_needs_a_demonstrations_file():
    with pytest.raises(ConfigError) as err:
        compose_run("env=gym", "env.id=Pendulum-v1")
    assert "has no scripted expert" in str(err.value)
    assert "demos.path=" in str(err.value) and "demos.expert=" in str(err.value)


@pytest.mark.parametrize(
    "overrides, said",
    [
        (["method=twcirl"], "method=twcirl needs a success signal"),
        (["method=oracle"], "method=oracle needs the env's state reward"),
        (["method=exbal", "method.features=task"], "method.features=task needs task features"),
    ],
)
def test_a_method_that_needs_an_absent_capability_is_refused(overrides, said):
    assert said in one_line_error("Pendulum-v1", *overrides)


def test_the_same_methods_run_where_the_env_has_the_capability():
    for overrides in (["method=twcirl"], ["method=oracle"], ["method=exbal", "method.features=task"]):
        assert compose_run(*overrides).env.name == "pendulum"


def test_an_env_whose_infos_carry_is_success_reports_success_and_others_do_not():
    goal = ENVS[f"gym:{GOAL_ID}"]
    assert goal.has_success and not ENVS[f"gym:{UNLIMITED_ID}@5"].has_success
    goal.check_run("twcirl", demos_path="demos.npz")  # TW-CIRL's success labels exist: not refused
    with pytest.raises(ConfigError, match="method=twcirl needs a success signal"):
        ENVS[f"gym:{UNLIMITED_ID}@5"].check_run("twcirl", demos_path="demos.npz")


def test_register_env_refuses_a_taken_name():
    with pytest.raises(InputError, match="env name 'pendulum' is taken by irlbench.envs.pendulum.PendulumInfo"):
        register_env(PendulumInfo(horizon=100))
    assert register_env(PendulumInfo()) == ENVS["pendulum"]  # the same description again: accepted


def test_the_halfcheetah_preset_has_seals_own_horizon():
    from irlbench.envs import HALFCHEETAH
    from irlbench.envs.gym_env import find_spec

    assert find_spec(HALFCHEETAH.source_id).max_episode_steps == HALFCHEETAH.horizon == 1000


def test_the_halfcheetah_demonstrations_come_from_the_committed_expert_nearest_the_published_one():
    """docs/halfcheetah.md's rule: the committed expert is the checkpoint nearest 1,675.8 of its training."""
    import json

    expert = Path(compose_run("env=halfcheetah").demos.expert)
    record = json.loads((REPO / expert.parent / "expert.json").read_text())
    assert (REPO / expert).is_file() and (REPO / expert.parent / "vecnormalize.pkl").is_file()
    assert (record["gym_id"], record["target_return"]) == ("irlbench/gym.seals.HalfCheetah-v1", 1675.8)
    candidates = [line.split(",") for line in (REPO / expert.parent / "checkpoints.csv").read_text().splitlines()[1:]]
    nearest = min(candidates, key=lambda row: (abs(float(row[1]) - 1675.8), int(row[0])))
    assert int(nearest[0]) == record["checkpoint_timesteps"]


@pytest.mark.slow  # a CLI training job, then the report in a fresh process
def test_a_gym_env_job_takes_its_expert_level_from_the_demonstrations_and_reports(cli, tmp_path):
    from irlbench.demos import record_expert
    from tests.conftest import read_summary

    demos = record_expert("pendulum", 4, seed=0)  # Pendulum-v1's own observations, from the scripted expert
    demos.save(tmp_path / "demos.npz")
    run_dir, _ = cli(
        "env=gym",
        "env.id=Pendulum-v1",
        f"demos.path={tmp_path / 'demos.npz'}",
        "demos.n_trajectories=4",
        "method.update_every=1024",
    )
    summary = read_summary(run_dir)
    assert summary["status"] == "ok" and summary["env"] == "gym:Pendulum-v1"
    assert summary["reference"]["expert_return_mean"] == pytest.approx(demos.returns.mean())
    assert np.isnan(summary["reference"]["expert_success_rate"])  # Pendulum-v1 itself reports no success
    report = subprocess.run(
        [sys.executable, "-m", "irlbench.report", str(run_dir), "--out", str(tmp_path / "report")],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert report.returncode == 0, report.stderr
    assert "gym:Pendulum-v1 has no success signal" in (tmp_path / "report" / "report.md").read_text()


@pytest.mark.slow  # the docs' example script, then a CLI training job on its id
def test_the_docs_gym_id_example_records_variable_length_demonstrations_and_runs(tmp_path):
    import json
    import os
    import shutil

    from irlbench.demos import Demonstrations
    from tests.conftest import REPO

    shutil.copy(REPO / "examples" / "gym_id" / "drift.py", tmp_path)
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    subprocess.run([sys.executable, "drift.py"], cwd=tmp_path, env=env, check=True, capture_output=True)
    demos = Demonstrations.load(tmp_path / "drift_demos.npz")
    assert len(set(demos.lengths.tolist())) > 1 and demos.terminated.all()  # each ends at the goal, when it does
    command = [sys.executable, "-m", "irlbench.run", "env=gym", "env.id=drift:Drift-v0", "demos.path=drift_demos.npz"]
    command += ["demos.n_trajectories=10", "experiment=smoke", "method=texb", "method.update_every=1024"]
    command += ["hydra.run.dir=run", "progress_bar=false"]
    run = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert (summary["status"], summary["env"]) == ("ok", "gym:drift:Drift-v0")
    assert summary["reference"]["expert_return_mean"] == pytest.approx(demos.returns.mean())
