"""python -m irlbench.expert train: an SB3 expert with rl-zoo3's tuned hyperparameters, saved and scored."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

from irlbench.envs import ENVS
from irlbench.errors import InputError
from irlbench.expert import ZOO, load_policy, parse_pick_args, parse_train_args

REPO = Path(__file__).resolve().parents[1]


def expert_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "irlbench.expert", *args], cwd=cwd, capture_output=True, text=True, check=False
    )


@pytest.mark.slow
def test_train_saves_an_expert_that_demos_expert_reads_and_prints_its_return(tmp_path):
    proc = expert_cli("train", "env=pendulum", "total_timesteps=300", "seed=1", f"out={tmp_path / 'e'}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "ppo on irlbench/Pendulum-v1: rl-zoo3 hyperparams/ppo.yml Pendulum-v1"
    assert lines[-1].startswith(f"saved {tmp_path / 'e' / 'expert.zip'}; mean return over 10 deterministic episodes: ")
    record = json.loads((tmp_path / "e" / "expert.json").read_text())
    assert (record["algo"], record["seed"], record["eval_episodes"]) == ("ppo", 1, 10)
    assert record["total_timesteps"] == 300  # PPO ran one whole rollout (4 x 1,024), as SB3 counts
    assert f"{record['eval_return_mean']:.1f}" in lines[-1]
    assert not (tmp_path / "e" / "vecnormalize.pkl").exists()  # the zoo's Pendulum PPO does not normalize
    policy = load_policy(tmp_path / "e" / "expert.zip", None, gym.make("irlbench/Pendulum-v1"))
    assert policy(np.zeros((2, 3), np.float32)).shape == (2, 1)


@pytest.mark.slow
def test_train_refuses_bad_arguments_in_one_line(tmp_path):
    proc = expert_cli("train", "env=pendulum", "total_timestep=300", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == (
        "irlbench: unknown argument 'total_timestep=300': expected key=value with key in env, algo, total_timesteps, "
        "seed, out, checkpoint_every (did you mean total_timesteps?)\n"
    )


def test_arguments_are_typed_and_env_is_required():
    assert parse_train_args(["env=Pendulum-v1", "algo=sac", "total_timesteps=2e4", "seed=3"]) == {
        "env": "Pendulum-v1",
        "algo": "sac",
        "total_timesteps": 20_000,
        "seed": 3,
    }
    with pytest.raises(InputError) as err:
        parse_train_args(["algo=sac"])
    assert str(err.value) == "env=... is required: an irlbench env or a registered gymnasium id"
    with pytest.raises(InputError) as err:
        parse_train_args(["env=pendulum", "seed=one"])
    assert str(err.value) == "seed must be an integer (got 'one')"
    assert parse_pick_args(["target=1675.8", "out=x"]) == {"target": 1675.8, "out": "x"}
    with pytest.raises(InputError, match=r"^out=\.\.\. is required: the folder to write to$"):
        parse_pick_args(["target=1675.8"])


def test_zoo_entries_are_rl_zoo3s_pendulum_settings():
    """Spot values of hyperparams/ppo.yml and sac.yml (rl-zoo3) for Pendulum-v1, as the docs cite them."""
    ppo, sac = ZOO["Pendulum-v1", "ppo"], ZOO["Pendulum-v1", "sac"]
    assert (ppo.n_envs, ppo.n_timesteps, ppo.kwargs["gamma"], ppo.kwargs["sde_sample_freq"]) == (4, 100_000, 0.9, 4)
    assert (sac.n_timesteps, sac.kwargs) == (20_000, {"learning_rate": 1e-3})


def test_a_generic_env_finds_its_zoo_entry_by_its_own_gymnasium_id():
    from irlbench.expert import zoo_id

    assert zoo_id("halfcheetah", ENVS["halfcheetah"].gym_id) == "seals/HalfCheetah-v1"  # not irlbench/gym.seals...
    assert zoo_id("pendulum", "irlbench/Pendulum-v1") == "Pendulum-v1"
    assert zoo_id("MountainCarContinuous-v0", "MountainCarContinuous-v0") == "MountainCarContinuous-v0"


@pytest.mark.slow  # trains 3 PPO rollouts, then evaluates 3 checkpoints and the final expert
def test_checkpoints_are_experts_scored_on_the_final_experts_episodes(tmp_path):
    from irlbench.expert import evaluate_expert, train

    folder, _ = train("pendulum", total_timesteps=3 * 4096, seed=2, out=str(tmp_path / "e"), checkpoint_every=5000)
    table = pd.read_csv(folder / "checkpoints.csv")
    assert table["timesteps"].tolist() == [5000, 10000]  # the zoo's 4 envs step 4 at a time: 5,000 is a step
    second = evaluate_expert(folder / "checkpoints" / "10000", "ppo", "irlbench/Pendulum-v1", 2)
    assert table["eval_return_mean"].iloc[1] == pytest.approx(second["eval_return_mean"])
    assert table["eval_return_mean"].iloc[0] != table["eval_return_mean"].iloc[1]  # two different policies
    with pytest.raises(InputError, match=r"checkpoint_every must be in \[1, total_timesteps = 300\] \(got 0\)"):
        train("pendulum", total_timesteps=300, out=str(tmp_path / "f"), checkpoint_every=0)

    # pick: the checkpoint nearest the target, as an expert folder that acts as the checkpoint does
    from irlbench.expert import pick

    first_mean, second_mean = table["eval_return_mean"]
    target = second_mean + 0.4 * (first_mean - second_mean)  # nearer the second
    chosen = pick(folder, target, tmp_path / "chosen")
    record = json.loads((tmp_path / "chosen" / "expert.json").read_text())
    assert (record["checkpoint_timesteps"], record["target_return"]) == (10000, target)
    assert evaluate_expert(tmp_path / "chosen", "ppo", "irlbench/Pendulum-v1", 2) == pytest.approx(second)
    assert chosen.stat().st_size < (folder / "checkpoints" / "10000" / "expert.zip").stat().st_size  # slimmed
    tie = table.assign(eval_return_mean=[target + 1.0, target - 1.0])
    tie.to_csv(folder / "checkpoints.csv", index=False)
    pick(folder, target, tmp_path / "tie")
    assert json.loads((tmp_path / "tie" / "expert.json").read_text())["checkpoint_timesteps"] == 5000  # the earliest
