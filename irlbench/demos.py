"""Expert demonstrations: one typed container, a documented ``.npz`` format, a cache, the archives' store.

The file format, field by field (version 2: concatenated steps, per-episode lengths and end flags; version 1,
N episodes of one length as [N, T+1, obs_dim] arrays, still loads): docs/protocol.md, "Demonstrations files".
State ``s_k`` of episode ``n`` carries the normalized timestep ``t_k = k / T_n``, ``T_n`` that episode's own
length, and the trajectory id ``n``; both are derived from the lengths rather than stored.

A job folder holds its demonstrations as ``demos.npz`` (the trainer writes it). An archive
(``python -m irlbench.archive``) keeps each content once, in a **store**: the folder ``demos/`` of the
archive root, the folder that holds the archived sweeps (``reports/data/demos/`` for
``reports/data/<sweep>/...``; ``my_archives/demos/`` for ``my_archives/<sweep>``). A stored file is
``demos/<checksum>.npz`` (``np.savez_compressed``, the format above), named by its content's ``checksum()``;
the archived job keeps ``demos.sha256``, one line: that checksum. ``job_demonstrations`` finds the file
by walking up from the job folder to the first ancestor whose ``demos/`` holds it, and checks its content
against its name; it never records anything, so reading an archive needs no bit-exact re-recording
(MuJoCo + mink recordings differ in their last bits between BLAS kernels and mujoco versions).
A job whose original demonstrations were lost and recorded again (``python -m irlbench.archive --in-place
DIR --record-missing``) also holds ``demos.rerecorded.json`` (``Rerecording``): its original checksum,
the stored one, and the code and platform that recorded it; the report's summary says so
(``irlbench.report.provenance.rerecorded_demonstrations``).

The cache of recordings (``load_or_record``, ``demos.cache_dir``, shared by every checkout) is keyed by
everything that records them: env, env options, count, seed, and ``recording_version``, a hash of the
env's and expert's source (the files of the env's package) and of ``record_expert``. A source hash rather
than a version constant: a constant is forgotten on an edit, and no test could tie it to a recorded
checksum, which differs between BLAS kernels; the hash costs about 5 ms here and, after an edit, one
re-recording.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import platform
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from omegaconf import OmegaConf

from irlbench.envs import ENVS
from irlbench.errors import DemonstrationsError

FORMAT_VERSION = 2  # what ``save`` writes
JOB_FILE = "demos.npz"  # a job's demonstrations, as the trainer writes them
CHECKSUM_FILE = "demos.sha256"  # in an archived job instead: the ``checksum()`` of its file in the store
RERECORDED_FILE = "demos.rerecorded.json"  # beside it where the stored file is a re-recording (``Rerecording``)
STORE = "demos"  # the store: <archive root>/demos/<checksum>.npz
# The observation spread: per-dimension std over the states of this many scripted-expert trajectories
# (``record_expert`` with seed 0, the env's default options).
SPREAD_TRAJECTORIES = 100
SUCCESS_KEYS = ("is_success", "success")  # a last step's info keys read as success: gymnasium-robotics', Minari's
_KEYS = {  # the keys of each readable format version
    1: ("format_version", "env_id", "observations", "actions", "returns", "successes"),
    2: (
        "format_version",
        "env_id",
        "observations",
        "actions",
        "lengths",
        "terminated",
        "truncated",
        "returns",
        "successes",
    ),
}


@dataclass(frozen=True)
class Demonstrations:
    """N episodes of lengths T_n >= 1, laid out as format version 2 stores them: each episode's s_0 .. s_{T_n}
    (and a_0 .. a_{T_n - 1}) concatenated, episode after episode.

    The constructor also takes version 1's layout, N episodes of one length as ``observations`` [N, T+1, obs_dim]
    and ``actions`` [N, T, act_dim] without ``lengths``, and flattens it. ``terminated`` defaults to no episode,
    ``truncated`` to every episode not terminated (each episode ended one way or the other, as version 1's
    fixed-horizon episodes all did, by their time limit); an episode with neither flag is a fragment.
    """

    env_id: str
    observations: np.ndarray  # [sum(T_n + 1), obs_dim]
    actions: np.ndarray  # [sum(T_n), act_dim]
    returns: np.ndarray  # [N] true episode returns (reports only)
    successes: np.ndarray  # [N] ``info["is_success"]`` at the last step
    lengths: np.ndarray | None = None  # [N] int T_n, steps (actions) of each episode
    terminated: np.ndarray | None = None  # [N] bool: the episode ended in a terminal state
    truncated: np.ndarray | None = None  # [N] bool: the episode was cut, by a time limit

    def __post_init__(self):
        obs, acts = np.asarray(self.observations), np.asarray(self.actions)
        if obs.ndim == 3:  # version 1's layout
            if self.lengths is not None or acts.ndim != 3 or acts.shape[:2] != (obs.shape[0], obs.shape[1] - 1):
                raise DemonstrationsError(
                    f"observations {obs.shape} and actions {acts.shape} must be [N, T+1, obs_dim] and "
                    "[N, T, act_dim] without lengths, or concatenated episodes with their lengths"
                )
            lengths = np.full(obs.shape[0], obs.shape[1] - 1, dtype=np.int64)
            obs, acts = obs.reshape(-1, obs.shape[2]), acts.reshape(-1, acts.shape[2])
        else:
            lengths = self._checked_lengths()
            steps = int(lengths.sum())
            if obs.ndim != 2 or acts.ndim != 2 or (len(obs), len(acts)) != (steps + len(lengths), steps):
                raise DemonstrationsError(
                    f"observations {obs.shape} and actions {acts.shape} must be [sum(T_n + 1), obs_dim] and "
                    f"[sum(T_n), act_dim] for the lengths T_n given ({len(lengths)} episodes, {steps} steps)"
                )
        n = len(lengths)
        terminated = np.zeros(n, bool) if self.terminated is None else np.asarray(self.terminated)
        truncated = ~terminated if self.truncated is None else np.asarray(self.truncated)
        for name, values in (("returns", self.returns), ("successes", self.successes)):
            if np.shape(values) != (n,):
                raise DemonstrationsError(f"demonstrations' {name} must have shape ({n},), one per episode")
        for name, values in (("terminated", terminated), ("truncated", truncated)):
            if values.shape != (n,) or values.dtype != bool:
                raise DemonstrationsError(f"demonstrations' {name} must be {n} booleans, one per episode")
        for name, values in (("observations", obs), ("actions", acts)):  # a NaN would only surface as a diverged job
            if not np.isfinite(values).all():
                bad = int(values.size - np.isfinite(values).sum())
                raise DemonstrationsError(
                    f"demonstrations' {name} hold {bad} NaN or infinite values: all must be finite"
                )
        if np.isinf(self.returns).any():  # NaN is allowed: a source without rewards (irlbench.demo_sources)
            raise DemonstrationsError("demonstrations' returns hold infinite values: each must be finite or NaN")
        for name, value in (
            ("observations", obs),
            ("actions", acts),
            ("lengths", lengths),
            ("terminated", terminated),
            ("truncated", truncated),
        ):
            object.__setattr__(self, name, value)  # the canonical layout, once (frozen otherwise)

    def _checked_lengths(self) -> np.ndarray:
        lengths = np.asarray(self.lengths) if self.lengths is not None else None
        if lengths is None or lengths.ndim != 1 or not np.issubdtype(lengths.dtype, np.integer):
            raise DemonstrationsError(
                "demonstrations' lengths must be one integer T_n per episode where observations are concatenated "
                f"[sum(T_n + 1), obs_dim] (got {None if lengths is None else lengths.dtype} {np.shape(lengths)})"
            )
        if (lengths < 1).any():
            raise DemonstrationsError(
                f"demonstrations' lengths must be >= 1 step (episode {int(np.argmin(lengths))} has {lengths.min()})"
            )
        return lengths.astype(np.int64)

    @classmethod
    def from_episodes(
        cls,
        env_id: str,
        observations: Sequence[np.ndarray],
        actions: Sequence[np.ndarray],
        returns: Sequence[float],
        successes: Sequence[bool],
        *,
        terminated: Sequence[bool] | None = None,
        truncated: Sequence[bool] | None = None,
    ) -> Demonstrations:
        """From one entry per episode, of any lengths: observations [T_n + 1, obs_dim], actions [T_n, act_dim],
        its return, success and (optional, defaults as in the class) end flags. The loaders of other formats
        build demonstrations through this (one place that knows the layout)."""
        if len(observations) == 0 or len(observations) != len(actions):
            raise DemonstrationsError(
                f"demonstrations need one observations and one actions array per episode, at least one episode "
                f"(got {len(observations)} and {len(actions)})"
            )
        for n, (obs, acts) in enumerate(zip(observations, actions)):
            if len(obs) != len(acts) + 1:
                raise DemonstrationsError(
                    f"demonstrations' episode {n} has {len(obs)} observations and {len(acts)} actions: "
                    "an episode of T steps has T + 1 observations s_0 .. s_T"
                )
        return cls(
            env_id=env_id,
            observations=np.concatenate([np.asarray(obs, dtype=np.float32) for obs in observations]),
            actions=np.concatenate([np.asarray(acts, dtype=np.float32) for acts in actions]),
            returns=np.asarray(returns, dtype=np.float64),
            successes=np.asarray(successes, dtype=bool),
            lengths=np.array([len(acts) for acts in actions], dtype=np.int64),
            terminated=None if terminated is None else np.asarray(terminated, dtype=bool),
            truncated=None if truncated is None else np.asarray(truncated, dtype=bool),
        )

    @property
    def n_trajectories(self) -> int:
        return len(self.lengths)

    @property
    def n_transitions(self) -> int:
        """sum(T_n): the (s, a, s') transitions of all episodes."""
        return int(self.lengths.sum())

    @property
    def one_length(self) -> bool:
        """Whether every episode has the same length."""
        return bool((self.lengths == self.lengths[:1]).all())  # [:1]: also true without episodes

    @property
    def obs_dim(self) -> int:
        return self.observations.shape[1]

    @property
    def states(self) -> np.ndarray:
        """All states s_0 .. s_{T_n} of every episode, episode-major: [sum(T_n + 1), obs_dim]."""
        return self.observations

    @property
    def episode_starts(self) -> np.ndarray:
        """Row of each episode's s_0 in ``states``: [N]."""
        return np.concatenate([[0], np.cumsum(self.lengths + 1)[:-1]])

    @property
    def episode_observations(self) -> list[np.ndarray]:
        """Each episode's s_0 .. s_{T_n}: N views [T_n + 1, obs_dim]."""
        return np.split(self.observations, np.cumsum(self.lengths + 1)[:-1])

    @property
    def episode_actions(self) -> list[np.ndarray]:
        """Each episode's a_0 .. a_{T_n - 1}: N views [T_n, act_dim]."""
        return np.split(self.actions, np.cumsum(self.lengths)[:-1])

    @property
    def timesteps(self) -> np.ndarray:
        """Normalized timestep t_k = k / T_n of each row of ``states``, T_n its own episode's length."""
        return np.concatenate([np.arange(length + 1) / length for length in self.lengths])

    @property
    def trajectory_ids(self) -> np.ndarray:
        """Trajectory id of each row of ``states``."""
        return np.repeat(np.arange(self.n_trajectories), self.lengths + 1)

    def save(self, path: str | Path, compressed: bool = False) -> Path:
        """Writes format version 2."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp.npz")  # per process: tuning workers share a cache
        (np.savez_compressed if compressed else np.savez)(
            tmp,
            format_version=FORMAT_VERSION,
            env_id=self.env_id,
            observations=self.observations,
            actions=self.actions,
            lengths=self.lengths,
            terminated=self.terminated,
            truncated=self.truncated,
            returns=self.returns,
            successes=self.successes,
        )
        tmp.replace(path)  # atomic: a reader never sees half a file
        return path

    @classmethod
    def load(cls, path: str | Path, env: gym.Env | None = None) -> Demonstrations:
        """Load and check a file of format version 1 or 2; with ``env``, also check it matches the env's spaces."""
        path = Path(path)
        if not path.is_file():
            raise DemonstrationsError(f"demonstrations file {path} does not exist")
        try:
            with np.load(path, allow_pickle=False) as data:
                version = int(data["format_version"]) if "format_version" in data.files else None
                if version not in _KEYS:
                    raise DemonstrationsError(
                        f"demonstrations file {path} has format_version {version}, expected one of {sorted(_KEYS)}"
                    )
                missing = [k for k in _KEYS[version] if k not in data.files]
                if missing:
                    raise DemonstrationsError(f"demonstrations file {path} lacks keys {missing}")
                episodes = (
                    {}
                    if version == 1
                    else {
                        "lengths": data["lengths"],
                        "terminated": data["terminated"].astype(bool),
                        "truncated": data["truncated"].astype(bool),
                    }
                )
                demos = cls(
                    env_id=str(data["env_id"]),
                    observations=data["observations"].astype(np.float32),
                    actions=data["actions"].astype(np.float32),
                    returns=data["returns"].astype(np.float64),
                    successes=data["successes"].astype(bool),
                    **episodes,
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
        if (self.obs_dim,) != obs_shape or self.actions.shape[1:] != act_shape:
            raise DemonstrationsError(
                f"{source}: obs dim {self.obs_dim} / action dim {self.actions.shape[1:]} do not match "
                f"env {env.spec.id if env.spec else env} (obs {obs_shape}, action {act_shape})"
            )

    def checksum(self) -> str:
        """SHA-256 of the content (env id; each array's dtype, shape and bytes), not of a file: an .npz
        written twice differs in its zip timestamps. Content that format version 1 could hold (one length,
        every episode truncated, none terminated) hashes as it did in version 1, its arrays shaped
        [N, T+1, obs_dim] and [N, T, act_dim], so that the store's files keep their names (what archived jobs'
        ``demos.sha256`` say); any other content also hashes its lengths and end flags."""
        digest = hashlib.sha256(self.env_id.encode())
        if self.one_length and self.truncated.all() and not self.terminated.any():
            n, length = self.n_trajectories, int(self.lengths[0])
            arrays = (
                self.observations.reshape(n, length + 1, -1),
                self.actions.reshape(n, length, -1),
                self.returns,
                self.successes,
            )
        else:
            arrays = (
                self.observations,
                self.actions,
                self.lengths,
                self.terminated,
                self.truncated,
                self.returns,
                self.successes,
            )
        for array in arrays:
            digest.update(f"{array.dtype.str}{array.shape}".encode())
            digest.update(np.ascontiguousarray(array).tobytes())
        return digest.hexdigest()

    def to_imitation(self) -> list:
        """As imitation's ``Trajectory`` list (for GAIL). imitation's ``terminal`` marks an episode's end, however
        it ended (its docs: "Episodes are always terminal"); only a fragment, neither flag set, is not terminal."""
        from imitation.data.types import Trajectory

        ended = self.terminated | self.truncated
        return [
            Trajectory(obs=obs, acts=acts, infos=None, terminal=bool(end))
            for obs, acts, end in zip(self.episode_observations, self.episode_actions, ended)
        ]


def record_expert(
    env_name: str, n_trajectories: int, seed: int, env_kwargs: Mapping[str, Any] | None = None
) -> Demonstrations:
    """Roll out the env's scripted expert for ``n_trajectories`` seeded episodes, in the env made with
    ``env_kwargs`` (default: its default options, as the trainer records them whatever the job's options)."""
    info = ENVS[env_name]
    env = gym.make(info.gym_id, **(env_kwargs or {}))
    try:
        return record_episodes(env, info.make_expert(env), n_trajectories, seed)
    finally:
        env.close()


def record_episodes(
    env: gym.Env, act: Callable[[np.ndarray], np.ndarray], n_trajectories: int, seed: int
) -> Demonstrations:
    """``n_trajectories`` episodes of ``act`` (one observation -> one action) in ``env``, episode i reset with
    seed ``seed * 100_003 + i``, each with its own length and end flags; the one recording loop of the scripted
    expert (``record_expert``) and of a given policy (``irlbench.demo_sources.record_policy``)."""
    all_obs, all_acts, returns, successes, ends = [], [], [], [], []
    for episode in range(n_trajectories):
        obs, _ = env.reset(seed=seed * 100_003 + episode)
        observations, actions, episode_return, done = [obs], [], 0.0, False
        while not done:
            action = act(obs)
            obs, reward, terminated, truncated, step_info = env.step(action)
            observations.append(obs)
            actions.append(action)
            episode_return += float(reward)
            done = terminated or truncated
        all_obs.append(np.asarray(observations, dtype=np.float32))
        all_acts.append(np.asarray(actions, dtype=np.float32))
        returns.append(episode_return)
        successes.append(any(bool(step_info.get(key, False)) for key in SUCCESS_KEYS))
        ends.append((terminated, truncated))
    terminated, truncated = np.array(ends, dtype=bool).reshape(-1, 2).T
    return Demonstrations.from_episodes(
        env.spec.id, all_obs, all_acts, returns, successes, terminated=terminated, truncated=truncated
    )


def expert_state_spread(env_name: str, n_trajectories: int = SPREAD_TRAJECTORIES, seed: int = 0) -> np.ndarray:
    """The std of each observation dimension over the scripted expert's states: how an env's
    ``OBSERVATION_SPREAD`` (the unit of ``env.kwargs.obs_noise_std``, ``irlbench.envs.perturbations``) was
    computed (tests/test_perturbations.py recomputes it)."""
    return record_expert(env_name, n_trajectories, seed).states.std(axis=0)


def recording_version(env_name: str) -> str:
    """Hash of the code that records an env's demonstrations: every ``.py`` file of the package that defines
    its ``EnvInfo`` (the env, its expert, the registry, the noise wrappers) and ``record_expert``."""
    package = Path(inspect.getfile(type(ENVS[env_name]))).parent
    digest = hashlib.sha256(inspect.getsource(record_expert).encode())
    for source in sorted(package.glob("*.py")):
        digest.update(source.name.encode() + source.read_bytes())
    return digest.hexdigest()


def load_or_record(
    env_name: str,
    n_trajectories: int,
    seed: int,
    cache_dir: str | Path,
    env_kwargs: Mapping[str, Any] | None = None,
) -> Demonstrations:
    """``record_expert``'s demonstrations, cached under ``cache_dir`` by all it records them from."""
    path = _cache_path(env_name, n_trajectories, seed, cache_dir, env_kwargs or {})
    if path.is_file():
        return Demonstrations.load(path)
    demos = record_expert(env_name, n_trajectories, seed, env_kwargs)
    demos.save(path)
    return demos


def _cache_path(
    env_name: str, n_trajectories: int, seed: int, cache_dir: str | Path, env_kwargs: Mapping[str, Any]
) -> Path:
    key = json.dumps(
        [FORMAT_VERSION, env_name, dict(env_kwargs), n_trajectories, seed, recording_version(env_name)],
        sort_keys=True,
    )
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    return Path(cache_dir).expanduser() / f"{env_name}_n{n_trajectories}_seed{seed}_{digest}.npz"


def store_demonstrations(demos: Demonstrations, store: str | Path) -> str:
    """Writes ``demos`` into the store folder as ``<checksum>.npz``, compressed, unless it is there already;
    returns the checksum (what a job's ``demos.sha256`` says)."""
    checksum = demos.checksum()
    path = Path(store) / f"{checksum}.npz"
    if not path.is_file():
        demos.save(path, compressed=True)
    return checksum


def stored_file(job_dir: str | Path, checksum: str) -> Path | None:
    """``<ancestor>/demos/<checksum>.npz`` of the nearest ancestor of ``job_dir`` that holds it, else None."""
    for ancestor in Path(job_dir).resolve().parents:
        path = ancestor / STORE / f"{checksum}.npz"
        if path.is_file():
            return path
    return None


def load_stored(path: str | Path) -> Demonstrations:
    """A stored file, checked against its name (a one-line ``DemonstrationsError`` where they differ)."""
    path = Path(path)
    demos = Demonstrations.load(path)
    if demos.checksum() != path.stem:
        raise DemonstrationsError(f"stored demonstrations {path} hold content {demos.checksum()[:12]}, not their name")
    return demos


def job_demonstrations(job_dir: str | Path) -> Demonstrations:
    """The demonstrations a job trained on (or their re-recording, where its ``Rerecording`` says so): its
    ``demos.npz``, or the stored file its ``demos.sha256`` names (``stored_file``). Never recorded here. A
    folder with neither file, or a checksum stored nowhere above the job, is a one-line ``DemonstrationsError``."""
    job_dir = Path(job_dir)
    if (job_dir / JOB_FILE).is_file():
        return Demonstrations.load(job_dir / JOB_FILE)
    if not (job_dir / CHECKSUM_FILE).is_file():
        raise DemonstrationsError(f"job {job_dir} holds neither {JOB_FILE} nor {CHECKSUM_FILE}")
    checksum = (job_dir / CHECKSUM_FILE).read_text().strip()
    path = stored_file(job_dir, checksum)
    if path is None:
        raise DemonstrationsError(
            f"job {job_dir}: no folder above it holds its demonstrations {STORE}/{checksum}.npz; copy the "
            f"archive's {STORE}/ folder (python -m irlbench.archive writes it) beside the archived sweeps"
        )
    return load_stored(path)


@dataclass(frozen=True)
class Rerecording:
    """``demos.rerecorded.json``: a job's original demonstrations were not kept; the stored file is the
    scripted expert's recording of the same (env, n_trajectories, seed) on another platform, which
    differs from the original in its last bits (another BLAS kernel or mujoco version)."""

    original: str  # the checksum of the demonstrations the job trained on
    stored: str  # the checksum of the stored re-recording (the job's demos.sha256)
    code_revision: str  # the irlbench revision whose record_expert recorded it
    platform: str  # CPU, BLAS library and kernel, numpy and mujoco versions (``recording_platform``)

    def save(self, job_dir: str | Path) -> None:
        (Path(job_dir) / RERECORDED_FILE).write_text(json.dumps(asdict(self), indent=1) + "\n")

    @classmethod
    def load(cls, job_dir: str | Path) -> Rerecording | None:
        """The job's record, or None where its demonstrations are the originals."""
        path = Path(job_dir) / RERECORDED_FILE
        if not path.is_file():
            return None
        try:
            return cls(**json.loads(path.read_text()))
        except (ValueError, TypeError) as exc:
            raise DemonstrationsError(f"{path} is not a re-recording record ({exc})") from None


def recording_platform() -> str:
    """What a recording's last bits depend on: CPU, BLAS library, version and kernel, numpy, mujoco."""
    import mujoco
    from threadpoolctl import threadpool_info

    blas = [
        f"{i['internal_api']} {i['version']} {i.get('architecture')}"
        for i in threadpool_info()
        if i["user_api"] == "blas"
    ]
    return f"{_cpu_model()}; BLAS {', '.join(blas) or 'unknown'}; numpy {np.__version__}; mujoco {mujoco.__version__}"


def _cpu_model() -> str:
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def scripted_source(job_dir: str | Path) -> tuple[str, int, int]:
    """(env, n_trajectories, seed) of a job whose demonstrations came from the scripted expert (a one-line
    ``DemonstrationsError`` where they came from a file, ``demos.path``, or a given expert, ``demos.expert``)."""
    config = OmegaConf.load(Path(job_dir) / "config.yaml")
    if config.demos.get("path"):
        raise DemonstrationsError(f"job {job_dir} trained on the demonstrations file {config.demos.path}")
    if config.demos.get("expert"):
        raise DemonstrationsError(f"job {job_dir} trained on demonstrations of the expert {config.demos.expert}")
    return str(config.env.name), int(config.demos.n_trajectories), int(config.seed)
