"""GAIL baseline: config checks, rounds on the shared PPO, the exported reward, determinism."""

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import read_summary, run_cli
from helpers import compose_run
from imitation.util import networks

from irlbench.algos.gail import Gail
from irlbench.errors import DivergenceError
from irlbench.rewards import export_torchscript
from irlbench.trainer import Job, RolloutEndHook

pytestmark = pytest.mark.slow  # GAIL training jobs, CLI and in-process

DISC_COLUMNS = ["loss_disc", "disc_acc", "disc_acc_expert", "disc_acc_gen", "disc_entropy"]


def smoke_job(tmp_path, *overrides: str) -> Job:
    """A GAIL job after its setup (method, PPO, envs as the trainer builds them), smoke budget."""
    job = Job(compose_run("method=gail", f"demos.cache_dir={tmp_path / 'demos'}", *overrides), tmp_path / "job")
    job.setup()
    return job


def running_norm_stats(method: Gail) -> list[torch.Tensor]:
    norm = method.discriminator.mlp.normalize_input
    return [norm.running_mean.clone(), norm.running_var.clone(), norm.count.clone()]


def test_demo_batch_size_beyond_expert_transitions_is_a_config_error(cli):
    run_dir, proc = cli("method=gail", "method.demo_batch_size=100000", check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "method.demo_batch_size" in lines[0] and "800" in lines[0], proc.stderr
    assert not (run_dir / "summary.json").exists()  # refused before any training


def test_discriminator_trains_at_each_rollout_end_and_the_reward_is_what_ppo_gets(tmp_path, monkeypatch):
    job = smoke_job(tmp_path)
    method, ppo = job.method, job.ppo
    rollout = ppo.n_steps * ppo.n_envs
    seen, update = [], method.on_rollout_end
    monkeypatch.setattr(method, "on_rollout_end", lambda r: seen.append((r.num_timesteps, update(r))) or seen[-1][1])
    ppo.learn(2 * rollout, callback=RolloutEndHook(job))
    assert [t for t, _ in seen] == [rollout, 2 * rollout]  # one discriminator round per rollout
    assert all(sorted(stats) == sorted(DISC_COLUMNS) and np.isfinite(list(stats.values())).all() for _, stats in seen)
    assert running_norm_stats(method)[2] > 0  # the discriminator was trained (RunningNorm saw batches)
    obs = ppo.rollout_buffer.observations.reshape(-1, ppo.observation_space.shape[0])
    zeros = np.zeros(len(obs))
    reward_given_to_ppo = method.gail.venv_train.reward_fn(obs, zeros[:, None], obs, zeros)  # imitation's wrapper
    with torch.inference_mode():
        exported = method.reward_module()(torch.as_tensor(obs)).numpy()
    np.testing.assert_allclose(exported, reward_given_to_ppo, rtol=1e-6)


@pytest.mark.parametrize("capacity", [None, 100])
def test_the_discriminator_samples_the_rollouts_last_gen_replay_buffer_capacity_transitions(tmp_path, capacity):
    """imitation's gen_replay_buffer_capacity (the published HalfCheetah config's 512): D draws its generator
    batches from the rollout's last ``capacity`` transitions in imitation's flattening order; null: all of them."""
    job = smoke_job(tmp_path, f"method.gen_replay_buffer_capacity={'null' if capacity is None else capacity}")
    method, ppo = job.method, job.ppo
    rollout = ppo.n_steps * ppo.n_envs
    stored, drawn = [], []
    store, train_disc = method.replay.store, method.gail.train_disc
    method.replay.store = lambda transitions: stored.append(transitions) or store(transitions)
    method.gail.train_disc = lambda gen_samples: drawn.append(gen_samples["obs"]) or train_disc(gen_samples=gen_samples)
    ppo.learn(rollout, callback=RolloutEndHook(job))
    (transitions,) = stored
    kept = transitions.obs[-(capacity or rollout) :]
    assert len(transitions) == rollout and method.replay.size() == len(kept)
    assert len(drawn) == job.run.method.n_disc_updates_per_round
    kept_rows = {row.tobytes() for row in kept}
    assert all(row.tobytes() in kept_rows for batch in drawn for row in np.asarray(batch, dtype=kept.dtype))
    if capacity:
        assert not {row.tobytes() for row in transitions.obs[:-capacity]} <= kept_rows


def test_a_gen_replay_buffer_capacity_below_one_is_a_config_error():
    from irlbench.errors import ConfigError

    with pytest.raises(ConfigError, match=r"method.gen_replay_buffer_capacity must be >= 1 or null \(got 0\)"):
        compose_run("method=gail", "method.gen_replay_buffer_capacity=0")


def test_reward_module_never_updates_running_norm(tmp_path):
    method = smoke_job(tmp_path).method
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
    assert summary["status"] == "ok" and summary["timesteps_done"] == 8192
    metrics = pd.read_csv(run_dir / "metrics.csv")
    assert list(metrics["timesteps"]) == [0, 4096, 8192]
    assert np.isfinite(metrics[DISC_COLUMNS].iloc[1:].to_numpy()).all()  # no losses before training
    reward = torch.jit.load(str(run_dir / "reward.pt"))
    obs = np.load(run_dir / "eval_rollouts.npz")["observations"]
    learned = reward(torch.as_tensor(obs.reshape(-1, obs.shape[-1]))).detach().numpy()
    assert learned.shape == (obs.shape[0] * obs.shape[1],) and learned.dtype == np.float32
    # the final evaluation scored these same observations with the method's reward_module()
    np.testing.assert_allclose(
        [learned.mean(), learned.std()], metrics[["learned_reward_mean", "learned_reward_std"]].iloc[-1], rtol=1e-5
    )


@pytest.mark.parametrize("use_action", [True, False])
def test_the_state_action_discriminator_rewards_actions(tmp_path, use_action):
    """Two transitions from one state with different actions: r(s, a) tells them apart, r(s) does not; the
    method's reward module gives what PPO is paid (imitation's wrapper)."""
    method = smoke_job(tmp_path, f"method.use_action={str(use_action).lower()}").method
    obs = np.repeat(method.context.demos.states[:1], 2, axis=0).astype(np.float32)
    actions = np.array([[-1.5], [0.5]], dtype=np.float32)
    zeros = np.zeros(2)
    paid = method.gail.venv_train.reward_fn(obs, actions, obs, zeros)
    inputs = np.concatenate([obs, actions], axis=1) if use_action else obs
    with torch.inference_mode():
        exported = method.reward_module()(torch.as_tensor(inputs)).numpy()
    np.testing.assert_allclose(exported, paid, rtol=1e-6)
    assert method.reward_takes_actions is use_action
    if use_action:
        assert abs(paid[0] - paid[1]) > 1e-4
    else:
        assert paid[0] == paid[1]


@pytest.fixture(scope="module")
def state_action_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("gail_sa")
    run_cli(
        f"hydra.run.dir={tmp / 'sweep' / 'job'}",
        f"demos.cache_dir={tmp / 'demos'}",
        "method=gail",
        "method.use_action=true",
        cwd=tmp,
    )
    return tmp


def test_a_state_action_job_exports_r_of_state_and_action_and_says_so(state_action_run):
    run_dir = state_action_run / "sweep" / "job"
    summary = read_summary(run_dir)
    assert summary["status"] == "ok" and summary["method_details"]["reward_inputs"] == "state_action"
    reward = torch.jit.load(str(run_dir / "reward.pt"))
    assert reward(torch.zeros(5, 3 + 1)).shape == (5,)  # Pendulum: 3 observations, 1 action


def test_a_state_action_reward_is_refused_by_transfer_in_one_line(state_action_run, cli):
    run_dir, proc = cli("method=transfer", f"method.reward={state_action_run / 'sweep' / 'job'}", check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "r(s, a)" in lines[0] and "method.use_action=true" in lines[0], proc.stderr
    assert not (run_dir / "summary.json").exists()


def test_the_transfer_sweep_skips_a_state_action_source_saying_why(state_action_run, capsys):
    from irlbench.transfer import main

    assert main([str(state_action_run / "sweep")]) == 2  # its only job is skipped: nothing left to transfer
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines[0].startswith("irlbench.transfer: skipping ") and "r(s, a)" in lines[0]
    assert "no finished job with a state reward.pt" in lines[1]


def test_reward_recovery_names_a_state_action_job_instead_of_scoring_it(state_action_run):
    from irlbench.report.load import load_record
    from irlbench.report.recovery import recovery_table, state_action_labels

    record = load_record(state_action_run / "sweep" / "job")
    assert record.label == "gail[use_action=true]" and record.reward is None
    assert recovery_table([record]).empty
    assert state_action_labels([record]) == ["gail[use_action=true]"]


# NaN logits: imitation's statistics raise a ValueError; inf logits in a single step: an inf mean loss
@pytest.mark.parametrize("bad_logit, n_updates", [(np.nan, 8), (np.inf, 1)])
def test_non_finite_discriminator_loss_is_a_divergence(tmp_path, bad_logit, n_updates):
    job = smoke_job(tmp_path, f"method.n_disc_updates_per_round={n_updates}")
    # bad logits in the discriminator's training steps only (PPO's first rollout stays finite)
    job.method.discriminator.mlp.register_forward_hook(lambda mlp, _, out: out * bad_logit if mlp.training else None)
    with pytest.raises(DivergenceError, match="GAIL discriminator loss at timestep 1024"):
        job.ppo.learn(2 * job.ppo.n_steps * job.ppo.n_envs, callback=RolloutEndHook(job))
    assert job.metrics.rows == []  # the diverged rollout was never evaluated


def test_the_report_names_a_state_action_job_in_reward_recovery(state_action_run, tmp_path):
    from irlbench.report.build import build_report

    report = build_report([state_action_run / "sweep"], tmp_path / "report", reps=200).read_text()
    recovery = report.split("## 4. Reward recovery", 1)[1].split("## 5.", 1)[0]
    assert "Not scored, as their reward is r(s, a), which no state set determines: `gail[use_action=true]`." in recovery
