"""One job: demonstrations -> method + PPO -> evaluations on the true reward -> artifacts.

The job owns the loop for every method. Training env, inner to outer: the env's own VecEnv (with
Monitor), ``RolloutRecorder`` (raw states and episodes for the method), the method's
``reward_env`` (the reward PPO is paid), a finite-reward check, then, if the PPO settings ask for
it, ``VecNormalize`` (only the policy sees normalized observations). ``PPO.learn`` runs the whole
budget, rounded up to whole rollouts for every method alike; at each rollout end, before PPO's
update, the method's ``on_rollout_end`` runs, then an evaluation if ``eval_every`` steps passed.

Artifacts of a job (in its output folder), all written to ``partial/`` first and moved into
place at the end, ``summary.json`` last, so a finished result is never replaced by a partial one; an
interrupted job (Ctrl-C, SIGTERM) keeps only its ``config.yaml`` (and ``git.diff``) beside its summary:

- ``config.yaml``: the resolved config;
- ``metrics.csv``: one row per evaluation; periodic rows average ``experiment.n_eval_episodes``
  episodes, the last row (the saved policy) ``experiment.n_final_eval_episodes`` (evaluation protocol 3);
- ``summary.json``: status ok/diverged/failed/interrupted, final metrics, reference levels, git revision, package
  versions and platform, the method's ``summary_fields()`` (``method_details``), seconds per part (``timings``);
- ``git.diff``: ``git diff HEAD`` of the irlbench checkout, only where it had uncommitted changes (``+dirty``);
- ``policy.zip``: the SB3 PPO policy;              - ``vecnormalize.pkl``: its observation
  normalization statistics (only with ``ppo.normalize_*``; ``VecNormalize.load``);
- ``reward_model.pt``: the reward's state_dict;   - ``demos.npz``: the demonstrations used;
- ``reward.pt``: the reward as TorchScript, float32 [B, obs_dim] -> [B] (``torch.jit.load``); where the method's
  reward takes actions (``Method.reward_takes_actions``), [B, obs_dim + action_dim] -> [B], and the summary's
  ``method_details.reward_inputs`` says ``state_action``;
- ``eval_rollouts.npz``: the final evaluation's raw observations, true rewards, successes, episode lengths.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import shutil
import signal
import threading
import time
import traceback
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecEnvWrapper, VecNormalize

from irlbench.algos.base import Method, MethodContext, TrainingStats
from irlbench.config import LATER_FIELDS, RESULT_NEUTRAL_KEYS, RunConfig
from irlbench.demo_sources import demonstrations_for, reference_expert
from irlbench.demos import Demonstrations
from irlbench.envs import ENVS
from irlbench.errors import DemonstrationsError, DivergenceError, InputError
from irlbench.evaluation import (
    PROTOCOL_VERSION,
    EvalResult,
    Evaluator,
    evaluation_seeds,
    random_policy,
    sb3_policy,
)
from irlbench.metrics_log import MetricsLog
from irlbench.origin import GIT_DIFF, git_diff, git_revision, package_versions, platform_info
from irlbench.registry import METHODS
from irlbench.rewards import export_torchscript
from irlbench.rollouts import RolloutRecorder
from irlbench.summary import STATE_ACTION_INPUTS, JobSummary, ReferenceLevels

log = logging.getLogger(__name__)

ARTIFACTS = (
    "config.yaml",
    "metrics.csv",
    "policy.zip",
    "reward_model.pt",
    "reward.pt",
    "demos.npz",
    "eval_rollouts.npz",
)
OPTIONAL_ARTIFACTS = ("vecnormalize.pkl",)  # written only where the PPO settings normalize
JOB_FILES = (*ARTIFACTS, *OPTIONAL_ARTIFACTS, GIT_DIFF)  # git.diff: only where the checkout was dirty
# What the job was, moved into place however it ended (the others are results, half written by an interruption).
RECORD_FILES = ("config.yaml", GIT_DIFF)


def _parent(data: dict, dotted_key: str) -> tuple[dict, str]:
    """The mapping that holds ``dotted_key``'s last part (empty where a parent is missing), and that part."""
    *parents, last = dotted_key.split(".")
    for key in parents:
        data = data.get(key, {})
    return data, last


def _without(data: dict, dotted_key: str) -> None:
    parent, last = _parent(data, dotted_key)
    parent.pop(last, None)


def config_hash(run: RunConfig) -> str:
    """Identity of a job's result: the config without the settings that cannot change it, nor the later-added
    fields at the value that does what jobs stored before them did (``LATER_FIELDS``)."""
    data = asdict(run)
    for key in RESULT_NEUTRAL_KEYS:
        _without(data, key)
    for key, earlier_behaviour in LATER_FIELDS.items():
        parent, last = _parent(data, key)
        if last in parent and parent[last] == earlier_behaviour:
            del parent[last]
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def rounded_budget(total_timesteps: int, rollout_size: int) -> int:
    """The env steps a job runs: whole PPO rollouts, at least ``total_timesteps``."""
    return math.ceil(total_timesteps / rollout_size) * rollout_size


def _flat(data: dict, prefix: str = "") -> dict[str, object]:
    flat = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        flat.update(_flat(value, name + ".") if isinstance(value, dict) else {name: value})
    return flat


def _neutral(key: str) -> bool:
    return any(key == neutral or key.startswith(neutral + ".") for neutral in RESULT_NEUTRAL_KEYS)


def differing_keys(config_file: Path, run: RunConfig) -> list[str]:
    """The dotted keys whose values differ between a job's ``config.yaml`` and ``run`` (result-neutral ones left
    out); empty where the file is missing or unreadable."""
    try:
        earlier = _flat(OmegaConf.to_container(OmegaConf.load(config_file), resolve=True))
    except (OSError, ValueError, OmegaConfBaseException):
        return []
    this = _flat(OmegaConf.to_container(OmegaConf.structured(run), resolve=True))
    return sorted(k for k in earlier.keys() | this.keys() if not _neutral(k) and earlier.get(k) != this.get(k))


def finished_summary(out_dir: Path, run: RunConfig) -> JobSummary | None:
    """The summary of an earlier ok run of this exact config in ``out_dir``, if any. A finished job (ok or
    diverged) of another config there is a one-line ``InputError`` unless ``run.overwrite``, and a summary this
    irlbench cannot read a ``SummaryError``: neither is ever replaced silently."""
    if not (Path(out_dir) / "summary.json").is_file():
        return None
    summary, this = JobSummary.load(out_dir), config_hash(run)
    if summary.config_hash != this:
        if summary.finished and not run.overwrite:
            differ = differing_keys(Path(out_dir) / "config.yaml", run)
            raise InputError(
                f"{out_dir} holds a finished job ({summary.status}) of config {summary.config_hash}, this one is "
                f"{this}{' (they differ in ' + ', '.join(differ) + ')' if differ else ''}: choose another output "
                "folder, or pass overwrite=true to replace it"
            )
        return None
    return summary if summary.ok else None


def _check_finite_policy(ppo: PPO) -> None:
    if not all(torch.isfinite(p).all() for p in ppo.policy.parameters()):
        raise DivergenceError("policy parameters", ppo.num_timesteps)


class FiniteRewardCheck(VecEnvWrapper):
    """Stops the job as diverged when the reward a method pays PPO is NaN or inf."""

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        if not np.all(np.isfinite(rewards)):
            raise DivergenceError("learned reward")
        return obs, rewards, dones, infos


class JobInterrupted(BaseException):
    """A termination signal (SIGTERM, as a launcher sends) turned into an exception, so that the job records it
    as ``interrupted`` as it does Ctrl-C (a ``BaseException``, like ``KeyboardInterrupt``: no handler of
    ordinary errors catches it)."""


@contextmanager
def sigterm_raises() -> Iterator[None]:
    """Within the block, SIGTERM raises ``JobInterrupted`` (only the main thread can receive signals)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise JobInterrupted(f"{signal.Signals(signum).name} received")

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class Timings:
    """Seconds a job spends in each of its parts (the summary's ``timings``), summed over the job."""

    def __init__(self):
        self.seconds: dict[str, float] = defaultdict(float)

    @contextmanager
    def part(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[name] += time.perf_counter() - start


class RolloutEndHook(BaseCallback):
    """The job's one callback into ``PPO.learn``: at each rollout end, before PPO's update. It also
    times PPO's own parts: rollout start to end is ``ppo_rollouts`` (env steps, with the method's
    reward relabelling), the end of the hook to the next rollout start (or the end of ``learn``) is
    ``ppo_updates``."""

    def __init__(self, job: Job):
        super().__init__()
        self.job = job
        self.mark = time.perf_counter()

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        self._lap("ppo_updates")

    def _on_rollout_end(self) -> None:
        self._lap("ppo_rollouts")
        self.job.on_rollout_end()
        self.mark = time.perf_counter()

    def _on_training_end(self) -> None:
        self._lap("ppo_updates")

    def _lap(self, part: str) -> None:
        now = time.perf_counter()
        self.job.timings.seconds[part] += now - self.mark
        self.mark = now


class Job:
    """setup -> learn -> save, with ``summary.json`` written whatever happens (see ``execute``)."""

    def __init__(self, run: RunConfig, out_dir: Path, overrides: list[str] | None = None):
        self.run = run
        self.out_dir = Path(out_dir)
        self.overrides = list(overrides or [])
        self.staging = self.out_dir / "partial"
        self.env_info = ENVS[run.env.name]
        self.total_timesteps = rounded_budget(run.experiment.total_timesteps, run.ppo.rollout_size)
        self.start = time.perf_counter()
        self.metrics: MetricsLog | None = None
        self.method: Method | None = None
        self.ppo: PPO | None = None
        self.recorder: RolloutRecorder | None = None
        self.normalizer: VecNormalize | None = None
        self.evaluator: Evaluator | None = None
        self.latest_stats: TrainingStats = {}
        self.last_eval_at = -1  # env steps of the latest evaluation row
        self.timings = Timings()
        self.last_result: EvalResult | None = None
        self.summary = JobSummary(
            method=run.method.name,
            env=run.env.name,
            gym_id=self.env_info.gym_id,
            seed=run.seed,
            experiment=run.experiment.name,
            config_hash=config_hash(run),
            overrides=self.overrides,
            git_revision=git_revision(),
            packages=package_versions(),
            platform=platform_info(),  # numpy's and torch's BLAS are loaded by now (imported above)
            protocol_version=PROTOCOL_VERSION,
            requested_total_timesteps=run.experiment.total_timesteps,
            total_timesteps=self.total_timesteps,
        )

    # -- the job ---------------------------------------------------------------------------------
    def execute(self) -> JobSummary:
        """Run the job; ``summary.json`` is written in every case (ok, diverged, failed, interrupted).
        A failure or an interruption is re-raised after it is recorded (the CLI decides how to show it)."""
        try:
            with sigterm_raises():
                self._execute()
        finally:
            self._finish()
        return self.summary

    def _execute(self) -> None:
        try:
            self.setup()
            self.learn()
            self.save()
            self.summary.status, self.summary.final = "ok", self.metrics.rows[-1]
        except DivergenceError as exc:
            log.warning("run diverged: %s", exc)
            at = exc.timesteps if exc.timesteps is not None else (self.ppo.num_timesteps if self.ppo else 0)
            self.summary.status, self.summary.error, self.summary.diverged_at_timestep = "diverged", str(exc), at
        except InputError as exc:
            log.error("run failed: %s", exc)
            self.summary.error = f"{type(exc).__name__}: {exc}"
            raise
        except Exception as exc:
            log.error("run failed:\n%s", traceback.format_exc())
            self.summary.error = f"{type(exc).__name__}: {exc}"
            raise
        except (KeyboardInterrupt, JobInterrupted) as exc:
            reason = str(exc) if isinstance(exc, JobInterrupted) else "KeyboardInterrupt (Ctrl-C or SIGINT)"
            log.warning("run interrupted: %s", reason)
            self.summary.status, self.summary.error = "interrupted", f"{reason} at {self._timesteps()} env steps"
            raise

    # -- setup -------------------------------------------------------------------------------------
    def setup(self) -> None:
        run, env_kwargs = self.run, dict(self.run.env.kwargs)
        if self.staging.exists():
            shutil.rmtree(self.staging)
        self.staging.mkdir(parents=True)
        (self.staging / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(run)))
        if self.summary.git_revision.endswith("+dirty"):  # what the revision alone does not say
            (self.staging / GIT_DIFF).write_text(git_diff())
        self.metrics = MetricsLog(
            self.staging / "metrics.csv",
            run.logger,
            run_name=f"{run.method.name}-{run.env.name}-s{run.seed}",
            group=run.sweep_name,
            config=asdict(run),
            total_timesteps=self.total_timesteps,
            progress_bar=run.progress_bar,
            wandb_dir=self.out_dir,
        )
        if self.total_timesteps != run.experiment.total_timesteps:
            log.info(
                "budget %d rounded up to %d env steps (whole rollouts of %d)",
                run.experiment.total_timesteps,
                self.total_timesteps,
                run.ppo.rollout_size,
            )
        torch.set_num_threads(run.torch_threads)
        set_random_seed(run.seed)
        probe_env = gym.make(self.env_info.gym_id, **env_kwargs)
        with self.timings.part("demonstrations"):
            demos = demonstrations_for(run, probe_env)
        demos.save(self.staging / "demos.npz")
        method_class = METHODS[run.method.name]
        context = MethodContext(
            demos=demos,
            observation_space=probe_env.observation_space,
            action_space=probe_env.action_space,
            horizon=self.env_info.horizon,
            rollout_size=run.ppo.rollout_size,
            out_dir=self.staging,
            seed=run.seed,
            true_state_reward=self.env_info.state_reward if method_class.uses_true_reward else None,
            task_features=self.env_info.task_features(),
        )
        self.method = method_class(run.method, context)
        self.summary.method_details = self.method.summary_fields()
        if self.method.reward_takes_actions:
            self.summary.method_details["reward_inputs"] = STATE_ACTION_INPUTS
        self.ppo = PPO(
            run.ppo.policy,
            self._training_env(env_kwargs),
            seed=run.seed,
            device=run.device,
            verbose=0,
            **run.ppo.sb3_kwargs(),
        )
        # Protocol 3: this seed's own episodes; the final evaluation runs them all, periodic ones the first.
        seeds = evaluation_seeds(run.seed, run.experiment.n_final_eval_episodes)
        self.evaluator = Evaluator(self.env_info.gym_id, env_kwargs, seeds)
        with self.timings.part("reference_levels"):
            self.summary.reference = self._reference_levels(probe_env, seeds[0], demos)
        probe_env.close()

    def _training_env(self, env_kwargs: dict) -> VecEnv:
        ppo_cfg = self.run.ppo
        venv = make_vec_env(
            self.env_info.gym_id,
            n_envs=ppo_cfg.n_envs,
            seed=self.run.seed,
            env_kwargs=env_kwargs,
            vec_env_cls=DummyVecEnv,
        )
        self.recorder = RolloutRecorder(venv)
        venv = FiniteRewardCheck(self.method.reward_env(self.recorder))
        if ppo_cfg.normalize_observations or ppo_cfg.normalize_rewards:
            venv = self.normalizer = VecNormalize(
                venv,
                norm_obs=ppo_cfg.normalize_observations,
                norm_reward=ppo_cfg.normalize_rewards,
                clip_obs=ppo_cfg.clip_observations,
                gamma=ppo_cfg.gamma,
            )
        return venv

    def _reference_levels(self, probe_env: gym.Env, random_seed: int, demos: Demonstrations) -> ReferenceLevels:
        """Expert and random-policy scores on the job's final-evaluation episodes (for normalized scores). The
        expert is the policy behind the demonstrations (``irlbench.demo_sources.reference_expert``); where there is
        none (an env without a scripted expert, demonstrations from a file), the demonstrations' own mean return
        and success rate stand for it."""
        levels, policies = {}, {"random": random_policy(probe_env.action_space, random_seed)}
        expert = reference_expert(self.run, probe_env)
        if expert is not None:
            policies["expert"] = expert
        elif np.isnan(demos.returns).any():
            raise DemonstrationsError(
                f"env {self.run.env.name} has no scripted expert and demos.path {self.run.demos.path} records no "
                "returns, so the expert level is unknown: give demonstrations with rewards, or demos.expert=<SB3 .zip>"
            )
        else:
            levels["expert_return_mean"] = float(demos.returns.mean())
            levels["expert_success_rate"] = float(demos.successes.mean()) if self.env_info.has_success else math.nan
        for name, policy in policies.items():
            metrics = self.evaluator.evaluate(policy).metrics()
            levels[f"{name}_return_mean"] = metrics["eval_return_mean"]
            levels[f"{name}_success_rate"] = metrics["eval_success_rate"]
        return ReferenceLevels(**levels)

    # -- learning ------------------------------------------------------------------------------------
    def learn(self) -> None:
        self._evaluate()
        self.ppo.learn(self.total_timesteps, callback=RolloutEndHook(self))
        _check_finite_policy(self.ppo)
        self._evaluate(final=True)  # the last row: the saved policy, after PPO's update on the last rollout

    def on_rollout_end(self) -> None:
        """The method's update on the finished rollout, then (if due) an evaluation; PPO updates after."""
        ppo = self.ppo
        _check_finite_policy(ppo)
        with self.timings.part("reward_updates"):
            self.latest_stats.update(self.method.on_rollout_end(self.recorder.pop_rollout(ppo.num_timesteps)))
        # The last rollout's end is left to the final evaluation, of the policy PPO's update then gives.
        due = ppo.num_timesteps - self.last_eval_at >= self.run.experiment.eval_every
        if due and ppo.num_timesteps < self.total_timesteps:
            self._evaluate()

    def _evaluate(self, final: bool = False) -> EvalResult:
        """A ``metrics.csv`` row: periodic evaluations run the first ``n_eval_episodes`` of the seed's
        episodes, the final one (``final``) all ``n_final_eval_episodes``."""
        ppo, experiment = self.ppo, self.run.experiment
        with self.timings.part("final_evaluation" if final else "evaluations"):
            n_episodes = experiment.n_final_eval_episodes if final else experiment.n_eval_episodes
            policy = sb3_policy(ppo, self.normalizer)
            result = self.evaluator.evaluate(policy, n_episodes)
            inputs = result.visited_states()
            if self.method.reward_takes_actions:  # the deterministic policy's actions: those the evaluation took
                inputs = np.concatenate([inputs, policy(inputs)], axis=1, dtype=np.float32)
            with torch.inference_mode():
                learned = self.method.reward_module()(torch.as_tensor(inputs)).numpy()
        if not np.all(np.isfinite(learned)):
            raise DivergenceError("learned reward", ppo.num_timesteps)
        row = {
            "timesteps": ppo.num_timesteps,
            **result.metrics(),
            "learned_reward_mean": float(learned.mean()),
            "learned_reward_std": float(learned.std()),
            **self.latest_stats,
            "wall_time_s": time.perf_counter() - self.start,
        }
        self.metrics.log(row)
        self.last_eval_at, self.last_result = ppo.num_timesteps, result
        return result

    # -- artifacts -----------------------------------------------------------------------------------
    def save(self) -> None:
        final = self.last_result
        self.ppo.save(self.staging / "policy.zip")
        if self.normalizer is not None:
            self.normalizer.save(str(self.staging / "vecnormalize.pkl"))
        reward = self.method.reward_module()
        torch.save(reward.state_dict(), self.staging / "reward_model.pt")
        width = int(final.observations.shape[-1])
        if self.method.reward_takes_actions:
            width += gym.spaces.flatdim(self.ppo.action_space)
        export_torchscript(reward, width, self.staging / "reward.pt")
        np.savez_compressed(
            self.staging / "eval_rollouts.npz",
            observations=final.observations,
            rewards=final.rewards.astype(np.float32),
            successes=final.successes,
            lengths=final.lengths,
        )

    def _timesteps(self) -> int:
        return 0 if self.ppo is None else int(self.ppo.num_timesteps)

    def _finish(self) -> None:
        """Move the job's files into place, ``summary.json`` last. An interrupted job's results are half
        written: only what the job was (``RECORD_FILES``) is kept of them, and no earlier run's result stays."""
        summary = self.summary
        summary.timesteps_done = self._timesteps()
        summary.wall_time_s = time.perf_counter() - self.start
        summary.timings = dict(self.timings.seconds)
        if self.metrics is not None:
            self.metrics.close(summary.status)
        if self.evaluator is not None:
            self.evaluator.close()
        self.out_dir.mkdir(parents=True, exist_ok=True)
        kept = RECORD_FILES if summary.status == "interrupted" else JOB_FILES
        for name in JOB_FILES:
            if name in kept and (self.staging / name).exists():
                (self.staging / name).replace(self.out_dir / name)
            elif (self.out_dir / name).exists():
                (self.out_dir / name).unlink()  # never leave an older run's file beside this summary
        summary.save(self.out_dir)
        shutil.rmtree(self.staging, ignore_errors=True)
        log.info(
            "%s %s seed %d: %s, final return %s, %.0f s",
            summary.method,
            summary.env,
            summary.seed,
            summary.status,
            summary.final_return,
            summary.wall_time_s,
        )
