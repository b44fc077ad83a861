"""Expert demonstrations: one typed container, a documented ``.npz`` format, a cache.

File format (``numpy.savez``, version 1), N trajectories of fixed length T:

==================  ==================  ===========================================
key                 shape / dtype       meaning
==================  ==================  ===========================================
``format_version``  () int              1
``env_id``          () str              gymnasium id the demos were recorded on
``observations``    [N, T+1, obs] f32   s_0 .. s_T (s_T is the final observation)
``actions``         [N, T, act] f32     a_0 .. a_{T-1}
``returns``         [N] f64             true episode return (reports only)
``successes``       [N] bool            ``info["is_success"]`` at the last step
==================  ==================  ===========================================

State ``s_k`` of trajectory ``n`` carries the normalized timestep ``t_k = k / T`` and the
trajectory id ``n``; both are derived from the layout rather than stored.

A job folder holds its demonstrations as ``demos.npz``, or, once archived
(``python -m irlbench.archive``), as ``demos.sha256`` alone where they came from the
scripted expert: those are a pure function of (env, n_trajectories, seed), so ``job_demonstrations``
records them again and checks the checksum instead of committing one copy per job.
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
from omegaconf import OmegaConf

from irlbench.envs import ENVS
from irlbench.errors import DemonstrationsError

FORMAT_VERSION = 1
JOB_FILE = "demos.npz"  # a job's demonstrations, as the trainer writes them
CHECKSUM_FILE = "demos.sha256"  # in an archived job instead: the scripted expert's demos' ``checksum()``
_KEYS = ("format_version", "env_id", "observations", "actions", "returns", "successes")


@dataclass(frozen=True)
class Demonstrations:
    env_id: str
    observations: np.ndarray
    actions: np.ndarray
    returns: np.ndarray
    successes: np.ndarray

    def __post_init__(self):
        obs, acts = self.observations, self.actions
        if obs.ndim != 3 or acts.ndim != 3 or acts.shape[:2] != (obs.shape[0], obs.shape[1] - 1):
            raise DemonstrationsError(
                f"observations {self.observations.shape} and actions {self.actions.shape} "
                "must be [N, T+1, obs_dim] and [N, T, act_dim]"
            )
        n = obs.shape[0]
        if self.returns.shape != (n,) or self.successes.shape != (n,):
            raise DemonstrationsError(f"returns/successes must have shape ({n},)")
        for name in ("observations", "actions", "returns"):  # a NaN would only surface as a diverged job
            values = getattr(self, name)
            if not np.isfinite(values).all():
                bad = int(values.size - np.isfinite(values).sum())
                raise DemonstrationsError(
                    f"demonstrations' {name} hold {bad} NaN or infinite values: all must be finite"
                )

    @property
    def n_trajectories(self) -> int:
        return self.observations.shape[0]

    @property
    def horizon(self) -> int:
        return self.actions.shape[1]

    @property
    def obs_dim(self) -> int:
        return self.observations.shape[2]

    @property
    def states(self) -> np.ndarray:
        """All states, trajectory-major: [N * (T+1), obs_dim]."""
        return self.observations.reshape(-1, self.obs_dim)

    @property
    def timesteps(self) -> np.ndarray:
        """Normalized timestep t_k = k / T of each row of ``states``."""
        return np.tile(np.arange(self.horizon + 1) / self.horizon, self.n_trajectories)

    @property
    def trajectory_ids(self) -> np.ndarray:
        """Trajectory id of each row of ``states``."""
        return np.repeat(np.arange(self.n_trajectories), self.horizon + 1)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp.npz")  # per process: tuning workers share a cache
        np.savez(
            tmp,
            format_version=FORMAT_VERSION,
            env_id=self.env_id,
            observations=self.observations,
            actions=self.actions,
            returns=self.returns,
            successes=self.successes,
        )
        tmp.replace(path)  # atomic: a reader never sees half a file
        return path

    @classmethod
    def load(cls, path: str | Path, env: gym.Env | None = None) -> Demonstrations:
        """Load and check a file; with ``env``, also check it matches the env's spaces."""
        path = Path(path)
        if not path.is_file():
            raise DemonstrationsError(f"demonstrations file {path} does not exist")
        try:
            with np.load(path, allow_pickle=False) as data:
                missing = [k for k in _KEYS if k not in data.files]
                if missing:
                    raise DemonstrationsError(f"demonstrations file {path} lacks keys {missing}")
                if int(data["format_version"]) != FORMAT_VERSION:
                    raise DemonstrationsError(
                        f"demonstrations file {path} has format_version {int(data['format_version'])}, "
                        f"expected {FORMAT_VERSION}"
                    )
                demos = cls(
                    env_id=str(data["env_id"]),
                    observations=data["observations"].astype(np.float32),
                    actions=data["actions"].astype(np.float32),
                    returns=data["returns"].astype(np.float64),
                    successes=data["successes"].astype(bool),
                )
        except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
            if isinstance(exc, DemonstrationsError):
                raise DemonstrationsError(str(exc).replace("\n", " ")) from None
            raise DemonstrationsError(f"demonstrations file {path} is truncated or not an .npz ({exc})") from None
        if env is not None:
            demos.check_matches(env, path)
        return demos

    def check_matches(self, env: gym.Env, source: object = "demonstrations") -> None:
        obs_shape, act_shape = env.observation_space.shape, env.action_space.shape
        if (self.obs_dim,) != obs_shape or self.actions.shape[2:] != act_shape:
            raise DemonstrationsError(
                f"{source}: obs dim {self.obs_dim} / action dim {self.actions.shape[2:]} do not match "
                f"env {env.spec.id if env.spec else env} (obs {obs_shape}, action {act_shape})"
            )

    def checksum(self) -> str:
        """SHA-256 of the content (env id; each array's dtype, shape and bytes), not of a file: an .npz
        written twice differs in its zip timestamps."""
        digest = hashlib.sha256(self.env_id.encode())
        for array in (self.observations, self.actions, self.returns, self.successes):
            digest.update(f"{array.dtype.str}{array.shape}".encode())
            digest.update(np.ascontiguousarray(array).tobytes())
        return digest.hexdigest()

    def to_imitation(self) -> list:
        """As imitation's ``Trajectory`` list (for GAIL)."""
        from imitation.data.types import Trajectory

        return [
            Trajectory(obs=obs, acts=acts, infos=None, terminal=True)
            for obs, acts in zip(self.observations, self.actions)
        ]


def record_expert(env_name: str, n_trajectories: int, seed: int) -> Demonstrations:
    """Roll out the env's scripted expert for ``n_trajectories`` seeded episodes."""
    info = ENVS[env_name]
    env = gym.make(info.gym_id)
    expert = info.make_expert(env)
    all_obs, all_acts, returns, successes = [], [], [], []
    for episode in range(n_trajectories):
        obs, _ = env.reset(seed=seed * 100_003 + episode)
        observations, actions, episode_return, done = [obs], [], 0.0, False
        while not done:
            action = expert(obs)
            obs, reward, terminated, truncated, step_info = env.step(action)
            observations.append(obs)
            actions.append(action)
            episode_return += float(reward)
            done = terminated or truncated
        all_obs.append(np.asarray(observations, dtype=np.float32))
        all_acts.append(np.asarray(actions, dtype=np.float32))
        returns.append(episode_return)
        successes.append(bool(step_info.get("is_success", False)))
    env.close()
    return Demonstrations(
        env_id=info.gym_id,
        observations=np.stack(all_obs),
        actions=np.stack(all_acts),
        returns=np.asarray(returns),
        successes=np.asarray(successes),
    )


def load_or_record(env_name: str, n_trajectories: int, seed: int, cache_dir: str | Path) -> Demonstrations:
    """Demonstrations cached by (env, n_trajectories, seed) under ``cache_dir``."""
    path = _cache_path(env_name, n_trajectories, seed, cache_dir)
    if path.is_file():
        return Demonstrations.load(path)
    demos = record_expert(env_name, n_trajectories, seed)
    demos.save(path)
    return demos


def job_demonstrations(job_dir: str | Path, cache_dir: str | Path | None = None) -> Demonstrations:
    """The demonstrations a job trained on: its ``demos.npz``, or where an archive left only
    ``demos.sha256``, the scripted expert's demonstrations for the job's (env, n_trajectories, seed),
    from ``cache_dir`` (default: the job's ``demos.cache_dir``) or recorded again, checked against that
    checksum. A mismatch or a folder with neither file is a one-line ``DemonstrationsError``."""
    job_dir = Path(job_dir)
    if (job_dir / JOB_FILE).is_file():
        return Demonstrations.load(job_dir / JOB_FILE)
    if not (job_dir / CHECKSUM_FILE).is_file():
        raise DemonstrationsError(f"job {job_dir} holds neither {JOB_FILE} nor {CHECKSUM_FILE}")
    recorded = (job_dir / CHECKSUM_FILE).read_text().strip()
    env, n_trajectories, seed, config_cache_dir = _scripted_source(job_dir)
    demos = load_or_record(env, n_trajectories, seed, cache_dir or config_cache_dir)
    if demos.checksum() != recorded:  # a cached file from another irlbench: record afresh before judging
        demos = record_expert(env, n_trajectories, seed)
        if demos.checksum() != recorded:
            raise DemonstrationsError(
                f"job {job_dir}: the scripted {env} expert's {n_trajectories} demonstrations for seed {seed} "
                f"record with checksum {demos.checksum()[:12]}, the job's {CHECKSUM_FILE} says {recorded[:12]}: "
                "the expert or env changed since; run the irlbench revision in its summary.json"
            )
        demos.save(_cache_path(env, n_trajectories, seed, cache_dir or config_cache_dir))
    return demos


def store_checksum(job_dir: str | Path, cache_dir: str | Path | None = None) -> bool:
    """Replaces a job's ``demos.npz`` by ``demos.sha256`` where the scripted expert records the same
    arrays again (bit for bit); keeps the file where the demos came from a user's file (``demos.path``)
    or record otherwise. True where it replaced it."""
    job_dir = Path(job_dir)
    demos = Demonstrations.load(job_dir / JOB_FILE)
    try:
        env, n_trajectories, seed, config_cache_dir = _scripted_source(job_dir)
    except DemonstrationsError:
        return False
    again = load_or_record(env, n_trajectories, seed, cache_dir or config_cache_dir)
    if again.checksum() != demos.checksum():
        again = record_expert(env, n_trajectories, seed)
        if again.checksum() != demos.checksum():
            return False
    (job_dir / CHECKSUM_FILE).write_text(demos.checksum() + "\n")
    (job_dir / JOB_FILE).unlink()
    return True


def _scripted_source(job_dir: Path) -> tuple[str, int, int, str]:
    """(env, n_trajectories, seed, cache_dir) of a job whose demos came from the scripted expert."""
    config = OmegaConf.load(job_dir / "config.yaml")
    if config.demos.get("path"):
        raise DemonstrationsError(f"job {job_dir} trained on the demonstrations file {config.demos.path}")
    return str(config.env.name), int(config.demos.n_trajectories), int(config.seed), str(config.demos.cache_dir)


def _cache_path(env_name: str, n_trajectories: int, seed: int, cache_dir: str | Path) -> Path:
    return Path(cache_dir).expanduser() / f"{env_name}_n{n_trajectories}_seed{seed}.npz"
