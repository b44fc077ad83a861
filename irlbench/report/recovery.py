"""Reward recovery: how well a learned state reward matches the env's true one.

For state-only rewards, EPIC's canonicalization (Gleave et al. 2021) reduces to subtracting the
reward's mean under the coverage distribution, and EPIC distance to the Pearson distance
sqrt((1 - rho) / 2) of the two rewards over coverage samples: 0 for positive affine transforms,
1 for a sign flip. Each state set (uniform, expert-visited, agent-visited) serves in turn as the
coverage distribution; the uniform one is EPIC's usual choice.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from scipy import stats

from irlbench.envs import ENVS

N_COVERAGE = 10_000
COVERAGE_SEED = 0
PENDULUM_THETA_DOT_MAX = 8.0
PENDULUM_GRID = 101  # per axis: the same grid as the landscapes
STATE_SETS = ("uniform", "expert", "agent")


def pearson(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson correlation; NaN when either side is constant (a constant reward matches nothing)."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if len(x) < 2 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan
    return float(np.corrcoef(x, y)[0, 1])


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    if len(x) < 2 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan
    return float(stats.spearmanr(x, y).statistic)


def epic_distance(learned: np.ndarray, true: np.ndarray) -> float:
    """EPIC distance of two state-only rewards sampled on the coverage distribution, in [0, 1]."""
    rho = pearson(learned, true)
    return math.sqrt(max(0.0, 1.0 - rho) / 2.0) if not math.isnan(rho) else math.nan


def pendulum_obs(theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
    """Pendulum observations (cos theta, sin theta, theta_dot), float32 [B, 3]."""
    return np.stack([np.cos(theta), np.sin(theta), theta_dot], axis=-1).astype(np.float32)


def obs_to_theta(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of ``pendulum_obs``: (theta = atan2(sin, cos), theta_dot)."""
    return np.arctan2(obs[..., 1], obs[..., 0]), obs[..., 2]


def pendulum_grid(n: int = PENDULUM_GRID) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta in [-pi, pi] x theta_dot in [-8, 8]: meshgrids [n, n] and observations [n*n, 3]."""
    theta, theta_dot = np.meshgrid(np.linspace(-np.pi, np.pi, n),
                                   np.linspace(-PENDULUM_THETA_DOT_MAX, PENDULUM_THETA_DOT_MAX, n))
    return theta, theta_dot, pendulum_obs(theta.ravel(), theta_dot.ravel())


def uniform_states(env: str, reference_states: np.ndarray, rng: np.random.Generator,
                   n: int = N_COVERAGE) -> np.ndarray:
    """The coverage states: Pendulum, the uniform (theta, theta_dot) grid over [-pi, pi] x [-8, 8];
    any other env (unbounded observation box), n samples uniform in the bounding box of
    ``reference_states``."""
    if env == "pendulum":
        return pendulum_grid()[2]
    low, high = reference_states.min(axis=0), reference_states.max(axis=0)
    return rng.uniform(low, high, (n, reference_states.shape[1])).astype(np.float32)


def evaluate_reward(fn, states: np.ndarray) -> np.ndarray:
    """A torch reward ``[B, obs_dim] -> [B]`` on a numpy batch."""
    with torch.inference_mode():
        return fn(torch.as_tensor(states, dtype=torch.float32)).double().numpy()


def true_reward(env: str, states: np.ndarray) -> np.ndarray:
    return evaluate_reward(ENVS[env].state_reward, states)


def recovery_metrics(learned: np.ndarray, true: np.ndarray) -> dict[str, float]:
    return {"pearson": pearson(learned, true), "spearman": spearman(learned, true),
            "epic": epic_distance(learned, true)}


def job_states(job_dir: Path) -> dict[str, np.ndarray]:
    """Expert-visited (demos.npz) and agent-visited (eval_rollouts.npz) states, each [B, obs_dim]."""
    with np.load(job_dir / "demos.npz") as demos, np.load(job_dir / "eval_rollouts.npz") as rollouts:
        expert, agent = demos["observations"], rollouts["observations"]
    return {"expert": expert.reshape(-1, expert.shape[-1]), "agent": agent.reshape(-1, agent.shape[-1])}


def job_recovery(job_dir: Path, env: str) -> list[dict]:
    """One row per state set (uniform, expert, agent) for one job with a ``reward.pt``."""
    reward = torch.jit.load(str(job_dir / "reward.pt"))
    states = job_states(job_dir)
    # A fixed seed: on Pendulum every job is scored on the very same coverage sample.
    rng = np.random.default_rng(COVERAGE_SEED)
    states["uniform"] = uniform_states(env, np.concatenate([states["expert"], states["agent"]]), rng)
    return [{"state_set": name, "n_states": len(states[name]),
             **recovery_metrics(evaluate_reward(reward, states[name]), true_reward(env, states[name]))}
            for name in STATE_SETS]


def recovery_table(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per-job recovery metrics of every job with a reward.pt: env, method, seed, state_set, metrics."""
    rows = []
    for job in jobs.itertuples():
        if (Path(job.path) / "reward.pt").is_file():
            rows += [{"env": job.env, "method": job.method, "seed": job.seed, **r}
                     for r in job_recovery(Path(job.path), job.env)]
    return pd.DataFrame(rows, columns=["env", "method", "seed", "state_set", "n_states", "pearson", "spearman",
                                       "epic"])


def recovery_summary(per_job: pd.DataFrame) -> pd.DataFrame:
    """Mean and std over seeds per env, method and state set, with n."""
    grouped = per_job.groupby(["env", "method", "state_set"], sort=True)
    summary = grouped[["pearson", "spearman", "epic"]].agg(["mean", "std"])
    summary.columns = [f"{metric}_{stat}" for metric, stat in summary.columns]
    summary.insert(0, "n", grouped.size())
    summary = summary.reset_index()
    summary["state_set"] = pd.Categorical(summary["state_set"], STATE_SETS, ordered=True)
    return summary.sort_values(["env", "method", "state_set"], ignore_index=True).astype({"state_set": str})
