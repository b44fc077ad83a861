"""One job: demonstrations -> method + PPO -> evaluations on the true reward -> artifacts.

Artifacts of a job (in its output folder), all written to ``partial/`` first and moved into
place at the end, ``summary.json`` last, so a finished result is never replaced by a partial one:

- ``config.yaml``: the resolved config;           - ``metrics.csv``: one row per evaluation;
- ``summary.json``: status ok/diverged/failed, final metrics, reference levels, git revision;
- ``policy.zip``: the SB3 PPO policy;              - ``reward_model.pt``: the reward's state_dict;
- ``reward.pt``: the reward as TorchScript, float32 [B, obs_dim] -> [B] (``torch.jit.load``);
- ``demos.npz``: the demonstrations used;          - ``eval_rollouts.npz``: the final evaluation's
  observations and true rewards (for reward-recovery metrics on agent-visited states).
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import shutil
import subprocess
import time
import traceback
from dataclasses import asdict
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from omegaconf import OmegaConf
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv

from irlbench.algos import METHODS, Method, MethodContext
from irlbench.config import RunConfig
from irlbench.demos import Demonstrations, load_or_record
from irlbench.envs import ENVS
from irlbench.errors import DivergenceError
from irlbench.evaluation import Evaluator, EvalResult, expert_policy, random_policy, sb3_policy
from irlbench.metrics_log import MetricsLog
from irlbench.rewards import export_torchscript

log = logging.getLogger(__name__)

ARTIFACTS = ("config.yaml", "metrics.csv", "policy.zip", "reward_model.pt", "reward.pt", "demos.npz",
             "eval_rollouts.npz")
EVAL_SEED_OFFSET = 1_000_000  # eval episodes never share initial states with training envs


def config_hash(run: RunConfig) -> str:
    """Identity of a job's result: the config without settings that cannot change it."""
    data = asdict(run)
    for key in ("progress_bar", "resume", "logger", "torch_threads", "sweep_name"):
        data.pop(key)
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def git_revision() -> str:
    root = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def finished_summary(out_dir: Path, run: RunConfig) -> dict | None:
    """The summary of an earlier ok run of this exact config in ``out_dir``, if any."""
    path = out_dir / "summary.json"
    if not path.is_file():
        return None
    summary = json.loads(path.read_text())
    if summary.get("status") == "ok" and summary.get("config_hash") == config_hash(run):
        return summary
    return None


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, allow_nan=True) + "\n")
    tmp.replace(path)


def _check_finite_policy(ppo: PPO) -> None:
    if not all(torch.isfinite(p).all() for p in ppo.policy.parameters()):
        raise DivergenceError("policy parameters", ppo.num_timesteps)


class Job:
    def __init__(self, run: RunConfig, out_dir: Path, overrides: list[str] | None = None):
        self.run, self.out_dir, self.overrides = run, Path(out_dir), overrides or []
        self.staging = self.out_dir / "partial"
        self.env_info = ENVS[run.env.name]
        self.start = time.perf_counter()

    # -- setup ---------------------------------------------------------------------------------
    def _demonstrations(self, probe_env: gym.Env) -> Demonstrations:
        cfg = self.run.demos
        if cfg.path:
            return Demonstrations.load(Path(cfg.path).expanduser(), probe_env)
        demos = load_or_record(self.run.env.name, cfg.n_trajectories, self.run.seed, cfg.cache_dir)
        demos.check_matches(probe_env)
        return demos

    def _setup(self) -> tuple[Method, PPO]:
        run, env_kwargs = self.run, dict(self.run.env.kwargs)
        torch.set_num_threads(run.torch_threads)
        set_random_seed(run.seed)
        probe_env = gym.make(self.env_info.gym_id, **env_kwargs)
        self.demos = self._demonstrations(probe_env)
        self.demos.save(self.staging / "demos.npz")
        context = MethodContext(demos=self.demos, observation_space=probe_env.observation_space,
                                action_space=probe_env.action_space, env_info=self.env_info, run=run,
                                out_dir=self.staging, seed=run.seed)
        method = METHODS[run.method.name](run.method, context)
        train_env = make_vec_env(self.env_info.gym_id, n_envs=run.ppo.n_envs, seed=run.seed,
                                 env_kwargs=env_kwargs, vec_env_cls=DummyVecEnv)
        ppo = PPO(run.ppo.policy, method.wrap_env(train_env), seed=run.seed, device=run.device, verbose=0,
                  **run.ppo.sb3_kwargs())
        eval_seed = run.seed + EVAL_SEED_OFFSET
        self.evaluator = Evaluator(self.env_info.gym_id, env_kwargs, run.experiment.n_eval_episodes, eval_seed)
        self.reference = self._reference_levels(probe_env, env_kwargs, eval_seed)
        probe_env.close()
        return method, ppo

    def _reference_levels(self, probe_env: gym.Env, env_kwargs: dict, eval_seed: int) -> dict:
        """Expert and random-policy scores on the same evaluation episodes (for normalized scores)."""
        levels = {}
        for name, policy in (("expert", expert_policy(self.env_info.make_expert(probe_env))),
                             ("random", random_policy(probe_env.action_space, eval_seed))):
            evaluator = Evaluator(self.env_info.gym_id, env_kwargs, self.run.experiment.n_eval_episodes, eval_seed)
            metrics = evaluator.evaluate(policy).metrics()
            evaluator.close()
            levels[f"{name}_return_mean"] = metrics["eval_return_mean"]
            levels[f"{name}_success_rate"] = metrics["eval_success_rate"]
        return levels

    # -- evaluation ----------------------------------------------------------------------------
    def _evaluate(self, method: Method, ppo: PPO) -> EvalResult:
        result = self.evaluator.evaluate(sb3_policy(ppo))
        states = torch.as_tensor(result.observations.reshape(-1, result.observations.shape[-1]))
        with torch.inference_mode():
            learned = method.reward_module()(states).numpy()
        if not np.all(np.isfinite(learned)):
            raise DivergenceError("learned reward", ppo.num_timesteps)
        row = {"timesteps": ppo.num_timesteps, **result.metrics(),
               "learned_reward_mean": float(learned.mean()), "learned_reward_std": float(learned.std()),
               **method.latest_losses, "wall_time_s": time.perf_counter() - self.start}
        self.metrics.log(row)
        # PPO counts its gradient steps in _n_updates (SB3 has no public counter).
        self.last_eval_at, self.last_eval_updates, self.last_result = ppo.num_timesteps, ppo._n_updates, result
        return result

    def _evaluate_final_policy(self, method: Method, ppo: PPO) -> EvalResult:
        """The last row must describe the saved policy. An evaluation at the last rollout's end ran
        before PPO's update on that rollout: it is replaced by one of the updated policy."""
        if ppo._n_updates == self.last_eval_updates:
            return self.last_result
        if ppo.num_timesteps == self.last_eval_at:
            self.metrics.retract_last()
        return self._evaluate(method, ppo)

    def _on_rollout_end(self, method: Method, ppo: PPO) -> None:
        _check_finite_policy(ppo)
        if ppo.num_timesteps - self.last_eval_at >= self.run.experiment.eval_every:
            self._evaluate(method, ppo)

    # -- the job -------------------------------------------------------------------------------
    def execute(self) -> dict:
        run = self.run
        if self.staging.exists():
            shutil.rmtree(self.staging)
        self.staging.mkdir(parents=True)
        (self.staging / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(run)))
        summary = {"method": run.method.name, "env": run.env.name, "gym_id": self.env_info.gym_id,
                   "seed": run.seed, "experiment": run.experiment.name, "config_hash": config_hash(run),
                   "overrides": self.overrides, "git_revision": git_revision(),
                   "total_timesteps": run.experiment.total_timesteps, "status": "failed", "error": None,
                   "diverged_at_timestep": None, "timesteps_done": 0}
        self.metrics = MetricsLog(self.staging / "metrics.csv", run.logger, f"{run.method.name}-{run.env.name}-s{run.seed}",
                                  run.sweep_name, asdict(run), run.experiment.total_timesteps,
                                  run.progress_bar, wandb_dir=self.out_dir)
        ppo = None
        try:
            method, ppo = self._setup()
            summary["reference"] = self.reference
            self.last_eval_at = 0
            self._evaluate(method, ppo)
            method.learn(ppo, run.experiment.total_timesteps, lambda model: self._on_rollout_end(method, model))
            _check_finite_policy(ppo)
            self._save_models(method, ppo, self._evaluate_final_policy(method, ppo))
            summary.update(status="ok", final=self.metrics.rows[-1])
        except DivergenceError as exc:
            log.warning("run diverged: %s", exc)
            at = exc.timesteps if exc.timesteps is not None else (ppo.num_timesteps if ppo else 0)
            summary.update(status="diverged", error=str(exc), diverged_at_timestep=at)
        except Exception as exc:
            log.error("run failed:\n%s", traceback.format_exc())
            summary.update(status="failed", error=f"{type(exc).__name__}: {exc}")
            self._finish(summary, ppo)
            raise
        self._finish(summary, ppo)
        return summary

    def _save_models(self, method: Method, ppo: PPO, final: EvalResult) -> None:
        ppo.save(self.staging / "policy.zip")
        reward = method.reward_module()
        torch.save(reward.state_dict(), self.staging / "reward_model.pt")
        export_torchscript(reward, int(final.observations.shape[-1]), self.staging / "reward.pt")
        np.savez_compressed(self.staging / "eval_rollouts.npz", observations=final.observations,
                            rewards=final.rewards.astype(np.float32), successes=final.successes)

    def _finish(self, summary: dict, ppo: PPO | None) -> None:
        summary["timesteps_done"] = 0 if ppo is None else int(ppo.num_timesteps)
        summary["wall_time_s"] = time.perf_counter() - self.start
        self.metrics.close(summary["status"])
        if hasattr(self, "evaluator"):
            self.evaluator.close()
        for name in ARTIFACTS:
            if (self.staging / name).exists():
                (self.staging / name).replace(self.out_dir / name)
            elif (self.out_dir / name).exists():
                (self.out_dir / name).unlink()  # never leave an older run's file beside this summary
        _write_json(self.out_dir / "summary.json", summary)
        shutil.rmtree(self.staging, ignore_errors=True)
        final = summary.get("final") or {}
        log.info("%s %s seed %d: %s, final return %s, %.0f s", summary["method"], summary["env"], summary["seed"],
                 summary["status"], final.get("eval_return_mean", math.nan), summary["wall_time_s"])
