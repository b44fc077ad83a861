"""GAIL baseline: config checks, rounds on the shared PPO, the exported reward, determinism."""

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import read_summary, run_cli
from helpers import compose_run
from imitation.util import networks
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv

from irlbench.algos.base import MethodContext
from irlbench.algos.gail import Gail
from irlbench.demos import record_expert
from irlbench.envs import ENVS
from irlbench.errors import DivergenceError
from irlbench.rewards import export_torchscript

DISC_COLUMNS = ["loss_disc", "disc_acc", "disc_acc_expert", "disc_acc_gen", "disc_entropy"]


def smoke_method(tmp_path, *overrides: str) -> tuple[Gail, PPO]:
    """A Gail method and PPO built as the trainer builds them, on the smoke budget."""
    run = compose_run("method=gail", *overrides)
    info = ENVS[run.env.name]
    venv = make_vec_env(info.gym_id, n_envs=run.ppo.n_envs, seed=run.seed, vec_env_cls=DummyVecEnv)
    context = MethodContext(demos=record_expert(run.env.name, run.demos.n_trajectories, run.seed),
                            observation_space=venv.observation_space, action_space=venv.action_space,
                            env_info=info, run=run, out_dir=tmp_path, seed=run.seed)
    method = Gail(run.method, context)
    ppo = PPO(run.ppo.policy, method.wrap_env(venv), seed=run.seed, device=run.device,
              **run.ppo.sb3_kwargs())
    return method, ppo


def running_norm_stats(method: Gail) -> list[torch.Tensor]:
    norm = method.discriminator.mlp.normalize_input
    return [norm.running_mean.clone(), norm.running_var.clone(), norm.count.clone()]


def test_demo_batch_size_beyond_expert_transitions_is_a_config_error(cli):
    run_dir, proc = cli("method=gail", "method.demo_batch_size=100000", check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "method.demo_batch_size" in lines[0] and "800" in lines[0], proc.stderr
    assert not (run_dir / "summary.json").exists()  # refused before any training


def test_rounds_are_ppo_rollouts_and_the_reward_is_what_ppo_gets(tmp_path):
    method, ppo = smoke_method(tmp_path)
    rollout = ppo.n_steps * ppo.n_envs
    seen = []
    method.learn(ppo, 2 * rollout, lambda model: seen.append((model.num_timesteps, dict(method.latest_losses))))
    assert [t for t, _ in seen] == [rollout, 2 * rollout]  # once per round, one rollout per round
    assert all(sorted(losses) == sorted(DISC_COLUMNS) and np.isfinite(list(losses.values())).all()
               for _, losses in seen)
    assert running_norm_stats(method)[2] > 0  # the discriminator was trained (RunningNorm saw batches)
    obs = ppo.rollout_buffer.observations.reshape(-1, ppo.observation_space.shape[0])
    zeros = np.zeros(len(obs))
    reward_given_to_ppo = ppo.get_env().reward_fn(obs, zeros[:, None], obs, zeros)  # imitation's wrapper
    with torch.inference_mode():
        exported = method.reward_module()(torch.as_tensor(obs)).numpy()
    np.testing.assert_allclose(exported, reward_given_to_ppo, rtol=1e-6)


def test_reward_module_never_updates_running_norm(tmp_path):
    method, _ = smoke_method(tmp_path)
    states = np.random.default_rng(0).normal(size=(64, 3))
    with networks.training(method.discriminator):  # non-trivial statistics, as after a discriminator step
        method.discriminator(*method.discriminator.preprocess(states, np.zeros((64, 1)), states, np.zeros(64)))
    before = running_norm_stats(method)
    method.discriminator.train()  # even if left in training mode, reward_module() evaluates
    obs = torch.randn(32, 3)
    method.reward_module()(obs)
    with torch.inference_mode():
        expected = method.reward_module()(obs)
    export_torchscript(method.reward_module(), 3, tmp_path / "reward.pt")
    with torch.inference_mode():
        loaded = torch.jit.load(str(tmp_path / "reward.pt"))(obs)
    np.testing.assert_allclose(loaded, expected, rtol=1e-6)
    for b, a in zip(before, running_norm_stats(method)):
        assert torch.equal(b, a)


@pytest.fixture(scope="module")
def state_only_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("gail")
    run_cli(f"hydra.run.dir={tmp / 'run'}", f"demos.cache_dir={tmp / 'demos'}", "method=gail", cwd=tmp)
    return tmp


def test_smoke_run_exports_the_discriminator_reward(state_only_run):
    run_dir = state_only_run / "run"
    summary = read_summary(run_dir)
    assert summary["status"] == "ok" and summary["timesteps_done"] == 4096
    metrics = pd.read_csv(run_dir / "metrics.csv")
    assert list(metrics["timesteps"]) == [0, 2048, 4096]
    assert np.isfinite(metrics[DISC_COLUMNS].iloc[1:].to_numpy()).all()  # no losses before training
    reward = torch.jit.load(str(run_dir / "reward.pt"))
    obs = np.load(run_dir / "eval_rollouts.npz")["observations"]
    learned = reward(torch.as_tensor(obs.reshape(-1, obs.shape[-1]))).detach().numpy()
    assert learned.shape == (obs.shape[0] * obs.shape[1],) and learned.dtype == np.float32
    # the final evaluation scored these same observations with the method's reward_module()
    np.testing.assert_allclose([learned.mean(), learned.std()],
                               metrics[["learned_reward_mean", "learned_reward_std"]].iloc[-1], rtol=1e-5)


def test_state_action_discriminator_runs(cli):
    run_dir, _ = cli("method=gail", "method.use_action=true")
    assert read_summary(run_dir)["status"] == "ok"
    reward = torch.jit.load(str(run_dir / "reward.pt"))
    assert reward(torch.zeros(5, 3)).shape == (5,)


# NaN logits: imitation's statistics raise a ValueError; inf logits in a single step: an inf mean loss
@pytest.mark.parametrize("bad_logit, n_updates", [(np.nan, 8), (np.inf, 1)])
def test_non_finite_discriminator_loss_is_a_divergence(tmp_path, bad_logit, n_updates):
    method, ppo = smoke_method(tmp_path, f"method.n_disc_updates_per_round={n_updates}")
    # bad logits in the discriminator's training steps only (PPO's first rollout stays finite)
    method.discriminator.mlp.register_forward_hook(lambda mlp, _, out: out * bad_logit if mlp.training else None)
    with pytest.raises(DivergenceError, match="GAIL discriminator loss at timestep 1024"):
        method.learn(ppo, 2 * ppo.n_steps * ppo.n_envs, lambda model: pytest.fail("evaluated a diverged run"))
