"""Where a job's demonstrations come from: the env's scripted expert, a user's file or directory
(``demos.path``), or a user's Stable-Baselines3 expert (``demos.expert``). Each source builds
``irlbench.demos.Demonstrations`` through ``Demonstrations.from_episodes``; docs/demonstrations.md lists them.

``demos.path`` is dispatched on what it is:

- a file: irlbench's ``.npz`` (``Demonstrations.save``; its fields in ``irlbench/demos.py``);
- a directory written by ``imitation.data.serialize.save`` (a HuggingFace dataset: ``dataset_info.json``,
  ``state.json``), a list of imitation ``Trajectory``s;
- a Minari dataset directory (``metadata.json`` in it or in its ``data/``), read with the optional ``minari``.

Returns where a source has none (an imitation ``Trajectory`` without ``rews``) are NaN, "not recorded": nothing
reads them but reports and, for an env without a scripted expert, the expert level (irlbench.trainer), which
refuses NaN ones. Successes where a source
has none (no ``is_success`` or ``success`` in its last info) are False.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

from irlbench.config import RunConfig
from irlbench.demos import (
    CHECKSUM_FILE,
    SUCCESS_KEYS,
    Demonstrations,
    load_or_record,
    load_stored,
    record_episodes,
    stored_file,
)
from irlbench.envs import ENVS
from irlbench.errors import DemonstrationsError
from irlbench.evaluation import Policy, expert_policy

log = logging.getLogger("irlbench")
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml where built: 382 configs in about 0.5 s

ACCEPTED = (
    "an .npz written by irlbench.demos.Demonstrations.save, a directory written by imitation.data.serialize.save, "
    "or a Minari dataset directory"
)


def demonstrations_for(run: RunConfig, env: gym.Env) -> Demonstrations:
    """The demonstrations a job trains on, checked against ``env``'s spaces and ``demos.n_trajectories``:
    ``demos.path``'s; else the recording of ``demos.expert`` or of the scripted expert that ``demos.archive``'s
    jobs trained on (``archived_recording``); else that recording made here (the scripted expert's cached,
    ``load_or_record``)."""
    cfg = run.demos
    if cfg.path:
        demos = load_path(cfg.path, env)
        if demos.n_trajectories != cfg.n_trajectories:  # an .npz was already checked at composition
            raise DemonstrationsError(
                f"demos.path {cfg.path} holds {demos.n_trajectories} trajectories, demos.n_trajectories is "
                f"{cfg.n_trajectories}: set demos.n_trajectories={demos.n_trajectories} (all of them are used)"
            )
        return demos
    seed = recording_seed(run)
    stored = (
        None if not cfg.archive else archived_recording(cfg.archive, run.env.name, cfg.n_trajectories, seed, cfg.expert)
    )
    if stored is not None:
        log.info("demonstrations: %s, the recording the archive %s's jobs trained on", stored, cfg.archive)
        return _checked(load_stored(stored), env, f"demos.archive's {stored}")
    if cfg.expert:
        return record_policy(expert_policy_of(run, env), env.spec.id, cfg.n_trajectories, seed)
    demos = load_or_record(run.env.name, cfg.n_trajectories, seed, cfg.cache_dir)
    demos.check_matches(env)
    return demos


def recording_seed(run: RunConfig) -> int:
    """The seed of the recording the job trains on: ``demos.recording_seed``, else the job's own."""
    return run.seed if run.demos.recording_seed is None else run.demos.recording_seed


def stored_recording_seed(config) -> int:
    """``recording_seed`` of a finished job, read from its ``config.yaml`` (a mapping: yaml's or OmegaConf's)."""
    recording = config["demos"].get("recording_seed")
    return int(config["seed"] if recording is None else recording)


def archived_recording(
    archive: str | Path, env_name: str, n_trajectories: int, seed: int, expert: str | None = None
) -> Path | None:
    """The stored file (``<archive>/.../demos/<checksum>.npz``) of the recording that the archive's jobs trained
    on for this source: the scripted expert's (``expert`` None) or the given expert's ``n_trajectories`` episodes
    on ``env_name`` at ``seed``; None where no archived job recorded it. A recording made again on another CPU
    differs from the archived one (MuJoCo + mink's IK loop amplifies last-bit differences: up to 6.7 mm in 7-9 %
    of TIAGo reach's episodes), so a sweep that spans machines reads this file instead. Jobs on a demonstrations
    file (``demos.path``) are not recordings and are passed over; two different files for one source are a
    one-line ``DemonstrationsError``. Experts are compared by resolved path."""
    wanted = (env_name, n_trajectories, seed, _resolved(expert))
    found: dict[Path, list[Path]] = {}
    for checksum_file in sorted(Path(archive).expanduser().rglob(CHECKSUM_FILE)):
        job_dir = checksum_file.parent
        with open(job_dir / "config.yaml") as file:
            config = yaml.load(file, Loader=_YAML_LOADER)
        demos = config["demos"]
        if demos.get("path"):
            continue
        source = (
            config["env"]["name"],
            demos["n_trajectories"],
            stored_recording_seed(config),
            _resolved(demos.get("expert")),
        )
        if source != wanted:
            continue
        checksum = checksum_file.read_text().strip()
        path = stored_file(job_dir, checksum)
        if path is None:
            raise DemonstrationsError(
                f"demos.archive: job {job_dir}'s demonstrations {checksum[:12]} are stored nowhere above it"
            )
        found.setdefault(path, []).append(job_dir)
    if len(found) > 1:
        listed = "; ".join(f"{path.name} ({len(jobs)} jobs, e.g. {jobs[0]})" for path, jobs in found.items())
        raise DemonstrationsError(
            f"demos.archive {archive} holds {len(found)} recordings of {env_name}'s n_trajectories={n_trajectories} "
            f"seed={seed}: {listed}; give demos.path=<one of them> or an archive with one"
        )
    return next(iter(found), None)


def _resolved(expert: str | None) -> str | None:
    return str(Path(expert).expanduser().resolve()) if expert else None


def reference_expert(run: RunConfig, env: gym.Env) -> Policy | None:
    """The expert of the reference levels: the given policy (``demos.expert``), else the env's scripted expert
    (with ``demos.path`` too, the file's own expert being unknown); None where the env has no scripted expert."""
    if run.demos.expert:
        return expert_policy_of(run, env)
    info = ENVS[run.env.name]
    return expert_policy(info.make_expert(env)) if info.has_expert else None


def expert_policy_of(run: RunConfig, env: gym.Env) -> Policy:
    from irlbench.expert import load_policy

    return load_policy(run.demos.expert, run.demos.expert_algo, env)


def load_path(path: str | Path, env: gym.Env) -> Demonstrations:
    """``demos.path``'s demonstrations, by what the path is (see the module's docstring)."""
    path = Path(path).expanduser()
    if path.is_file():
        return Demonstrations.load(path, env)
    if not path.is_dir():
        raise DemonstrationsError(f"demos.path {path} does not exist: give {ACCEPTED}")
    if (path / "dataset_info.json").is_file() and (path / "state.json").is_file():
        return load_imitation(path, env)
    if (path / "metadata.json").is_file() or (path / "data" / "metadata.json").is_file():
        return load_minari(path, env)
    raise DemonstrationsError(
        f"demos.path {path} is a directory of neither imitation's trajectories (dataset_info.json, state.json) nor "
        f"a Minari dataset (metadata.json): give {ACCEPTED}"
    )


def load_imitation(path: str | Path, env: gym.Env) -> Demonstrations:
    """A directory written by ``imitation.data.serialize.save``."""
    from imitation.data import serialize

    try:
        trajectories = list(serialize.load(str(path)))
    except (KeyError, ValueError, OSError, TypeError) as exc:
        raise DemonstrationsError(f"demos.path {path}: not imitation's trajectories ({type(exc).__name__}: {exc})")
    return from_trajectories(trajectories, env, f"demos.path {path}")


def from_trajectories(trajectories: Sequence, env: gym.Env, source: str) -> Demonstrations:
    """From imitation ``Trajectory``s (``TrajectoryWithRew``: their returns too) recorded on ``env``."""
    if not trajectories:
        raise DemonstrationsError(f"{source} holds no trajectories")
    if not all(isinstance(t.obs, np.ndarray) for t in trajectories):
        raise DemonstrationsError(f"{source}: dict observations are not supported: give Box (array) observations")
    returns = [float(np.sum(t.rews)) if getattr(t, "rews", None) is not None else float("nan") for t in trajectories]
    successes = [_success(t.infos[-1] if t.infos is not None and len(t.infos) else {}) for t in trajectories]
    return _checked(
        Demonstrations.from_episodes(
            env.spec.id,
            [t.obs for t in trajectories],
            [t.acts for t in trajectories],
            returns,
            successes,
            terminated=[bool(t.terminal) for t in trajectories],  # the rest truncated (the class's default)
        ),
        env,
        source,
    )


def load_minari(path: str | Path, env: gym.Env) -> Demonstrations:
    """A Minari dataset directory (the dataset's folder, or its ``data/``), read without any network."""
    try:
        from minari import MinariDataset
    except ImportError:
        raise DemonstrationsError(
            f"demos.path {path} is a Minari dataset: pip install irlbench[minari] to read it"
        ) from None
    path = Path(path)
    data_path = path if (path / "metadata.json").is_file() else path / "data"
    try:
        episodes = list(MinariDataset(data_path).iterate_episodes())
    except (ValueError, KeyError, OSError) as exc:
        raise DemonstrationsError(f"demos.path {path}: not a readable Minari dataset ({type(exc).__name__}: {exc})")
    if not all(isinstance(e.observations, np.ndarray) for e in episodes):
        raise DemonstrationsError(f"demos.path {path}: dict observations are not supported: give Box observations")
    return _checked(
        Demonstrations.from_episodes(
            env.spec.id,
            [e.observations for e in episodes],
            [e.actions for e in episodes],
            [float(np.sum(e.rewards)) for e in episodes],
            [_success({key: values[-1] for key, values in e.infos.items()}) for e in episodes],
            terminated=[bool(e.terminations[-1]) for e in episodes],
            truncated=[bool(e.truncations[-1]) for e in episodes],
        ),
        env,
        f"demos.path {path}",
    )


def record_policy(policy: Policy, gym_id: str, n_trajectories: int, seed: int) -> Demonstrations:
    """``n_trajectories`` episodes of ``policy`` (deterministic actions), reset as ``record_expert`` resets the
    scripted expert's (seed ``seed * 100_003 + episode``), in the env's default options."""
    env = gym.make(gym_id)
    try:
        return record_episodes(env, lambda obs: policy(obs[None])[0], n_trajectories, seed)
    finally:
        env.close()


def _success(info: dict) -> bool:
    return any(bool(info.get(key, False)) for key in SUCCESS_KEYS)


def _checked(demos: Demonstrations, env: gym.Env, source: str) -> Demonstrations:
    demos.check_matches(env, source)
    return demos
