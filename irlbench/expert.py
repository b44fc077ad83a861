"""Stable-Baselines3 experts: load one as a policy (``demos.expert``), or train one.

``python -m irlbench.expert train env=<irlbench env or gymnasium id> [algo=ppo|sac] [total_timesteps=N]
[seed=0] [out=DIR] [checkpoint_every=N]`` trains an SB3 expert with rl-zoo3's tuned hyperparameters where
``ZOO`` has an entry for the env (SB3's defaults otherwise, said on stdout), saves ``DIR/expert.zip`` (with
``DIR/vecnormalize.pkl`` where the hyperparameters normalize, as rl-zoo3's ``normalize: true``) and
``DIR/expert.json`` (what trained it), and prints its mean return over 10 deterministic episodes;
``checkpoint_every`` also keeps and scores a checkpoint every N env steps (``DIR/checkpoints/<steps>/``,
``DIR/checkpoints.csv``).

``python -m irlbench.expert pick DIR target=R out=DEST`` copies the checkpoint of ``DIR`` whose mean return is
closest to ``R`` (the earliest on a tie) into ``DEST`` as an expert folder: the policy that acts
(``irlbench.policy_files.acting_policy``: what a committed expert needs), its normalizer, ``checkpoints.csv`` and an
``expert.json`` saying which it is and by what rule: an expert of a chosen level (docs/halfcheetah.md).

A saved expert is read as a job folder's policy is: ``<zip>`` and, where the folder holding it has one,
``vecnormalize.pkl`` beside it (its frozen observation statistics). The algorithm is ``demos.expert_algo`` where
set, else read from the zip's ``data``: a SAC policy class is SAC; an actor-critic policy with PPO's ``clip_range``
is PPO; anything else asks for ``demos.expert_algo``.
"""

from __future__ import annotations

import difflib
import json
import shutil
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from irlbench.envs import ENVS, GymEnvInfo
from irlbench.errors import InputError, fail
from irlbench.evaluation import Evaluator, Policy, evaluation_seeds, sb3_policy
from irlbench.policy_files import acting_policy

ALGORITHMS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC}
MODEL_FILE = "expert.zip"
NORMALIZER_FILE = "vecnormalize.pkl"  # the name a job folder gives it too (irlbench.trainer)
RECORD_FILE = "expert.json"
EVAL_EPISODES = 10
CHECKPOINTS = "checkpoints"  # <out>/checkpoints/<timesteps>/ (each an expert folder) and <out>/checkpoints.csv


@dataclass(frozen=True)
class ZooEntry:
    """One entry of rl-zoo3's tuned hyperparameters (github.com/DLR-RM/rl-baselines3-zoo, ``hyperparams/<algo>.yml``),
    copied as SB3 keyword arguments; ``normalize`` is the zoo's ``normalize: true`` (VecNormalize of observations
    and rewards)."""

    source: str  # "<file> <key>", the citation
    n_timesteps: int
    n_envs: int
    normalize: bool
    kwargs: dict


_MOUNTAINCAR_PPO = ZooEntry(
    "hyperparams/ppo.yml MountainCarContinuous-v0",
    20_000,
    1,
    True,
    {
        "batch_size": 256,
        "n_steps": 8,
        "gamma": 0.9999,
        "learning_rate": 7.77e-05,
        "ent_coef": 0.00429,
        "clip_range": 0.1,
        "n_epochs": 10,
        "gae_lambda": 0.9,
        "max_grad_norm": 5,
        "vf_coef": 0.19,
        "use_sde": True,
        "policy_kwargs": {"log_std_init": -3.29, "ortho_init": False},
    },
)
_HALFCHEETAH_PPO = ZooEntry(
    "hyperparams/ppo.yml HalfCheetah-v4",
    1_000_000,
    1,
    True,
    {
        "batch_size": 64,
        "n_steps": 512,
        "gamma": 0.98,
        "learning_rate": 2.0633e-05,
        "ent_coef": 0.000401762,
        "clip_range": 0.1,
        "n_epochs": 20,
        "gae_lambda": 0.92,
        "max_grad_norm": 0.8,
        "vf_coef": 0.58096,
        "policy_kwargs": {
            "log_std_init": -2,
            "ortho_init": False,
            "activation_fn": torch.nn.ReLU,
            "net_arch": {"pi": [256, 256], "vf": [256, 256]},
        },
    },
)
_HALFCHEETAH_SAC = ZooEntry("hyperparams/sac.yml HalfCheetah-v3", 1_000_000, 1, False, {"learning_starts": 10_000})

# (gymnasium id, algo) -> its zoo entry. seals/HalfCheetah-v1 borrows HalfCheetah's: seals' variant adds the x
# position to the observation and has no early termination, so the tuning is the nearest there is, not its own.
ZOO: dict[tuple[str, str], ZooEntry] = {
    ("Pendulum-v1", "ppo"): ZooEntry(
        "hyperparams/ppo.yml Pendulum-v1",
        100_000,
        4,
        False,
        {
            "n_steps": 1024,
            "gae_lambda": 0.95,
            "gamma": 0.9,
            "n_epochs": 10,
            "ent_coef": 0.0,
            "learning_rate": 1e-3,
            "clip_range": 0.2,
            "use_sde": True,
            "sde_sample_freq": 4,
        },
    ),
    ("Pendulum-v1", "sac"): ZooEntry("hyperparams/sac.yml Pendulum-v1", 20_000, 1, False, {"learning_rate": 1e-3}),
    ("MountainCarContinuous-v0", "ppo"): _MOUNTAINCAR_PPO,
    ("MountainCarContinuous-v0", "sac"): ZooEntry(
        "hyperparams/sac.yml MountainCarContinuous-v0",
        50_000,
        1,
        False,
        {
            "learning_rate": 3e-4,
            "buffer_size": 50_000,
            "batch_size": 512,
            "ent_coef": 0.1,
            "train_freq": 32,
            "gradient_steps": 32,
            "gamma": 0.9999,
            "tau": 0.01,
            "learning_starts": 0,
            "use_sde": True,
            "policy_kwargs": {"log_std_init": -3.67, "net_arch": [64, 64]},
        },
    ),
    ("HalfCheetah-v4", "ppo"): _HALFCHEETAH_PPO,
    ("seals/HalfCheetah-v1", "ppo"): _HALFCHEETAH_PPO,
    ("HalfCheetah-v4", "sac"): _HALFCHEETAH_SAC,
    ("seals/HalfCheetah-v1", "sac"): _HALFCHEETAH_SAC,
}

# irlbench's pendulum is gymnasium's Pendulum-v1 with a success signal and options (at their defaults here).
ZOO_ALIASES = {"irlbench/Pendulum-v1": "Pendulum-v1"}


def detect_algorithm(path: Path, what: str = "demos.expert") -> str:
    """The algorithm that saved ``path`` (a key of ``ALGORITHMS``), read from the zip's ``data`` entry."""
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, OSError, ValueError) as exc:
        raise InputError(
            f"{what} {path} is not a Stable-Baselines3 model zip ({exc}): give a file written by PPO.save or SAC.save"
        ) from None
    policy_module = str(data.get("policy_class", {}).get("__module__", ""))
    if policy_module == "stable_baselines3.sac.policies":
        return "sac"
    if policy_module == "stable_baselines3.common.policies" and "clip_range" in data:
        return "ppo"
    raise InputError(
        f"{what} {path}: cannot tell its algorithm from its policy class {policy_module or 'unknown'}: "
        f"set demos.expert_algo to one of {sorted(ALGORITHMS)}"
    )


def load_policy(path: str | Path, algo: str | None, env: gym.Env, what: str = "demos.expert") -> Policy:
    """The expert at ``path`` as a deterministic batch policy on raw observations of ``env`` (normalized first
    by ``vecnormalize.pkl`` where one lies beside the zip). A missing file, a zip SB3 did not write, an unknown
    algorithm or spaces unlike ``env``'s are a one-line ``InputError``."""
    path = Path(path).expanduser()
    if not path.is_file():
        raise InputError(f"{what} {path} does not exist: give a Stable-Baselines3 model zip (PPO.save, SAC.save)")
    if algo is not None and algo not in ALGORITHMS:
        raise InputError(f"demos.expert_algo must be one of {sorted(ALGORITHMS)} or null (got {algo!r})")
    algo = algo or detect_algorithm(path, what)
    try:
        model = ALGORITHMS[algo].load(path, device="cpu")
    except (KeyError, ValueError, RuntimeError, TypeError) as exc:  # e.g. a SAC zip loaded as PPO
        raise InputError(f"{what} {path} does not load as {algo.upper()} ({type(exc).__name__}: {exc})") from None
    if model.observation_space.shape != env.observation_space.shape or (
        model.action_space.shape != env.action_space.shape
    ):
        raise InputError(
            f"{what} {path}: its observation {model.observation_space.shape} / action {model.action_space.shape} "
            f"shapes do not match env {env.spec.id if env.spec else env} "
            f"({env.observation_space.shape} / {env.action_space.shape})"
        )
    normalizer_file = path.parent / NORMALIZER_FILE
    if not normalizer_file.is_file():
        return sb3_policy(model)
    normalizer = VecNormalize.load(str(normalizer_file), DummyVecEnv([lambda: env]))
    normalizer.training = False
    return sb3_policy(model, normalizer)


def gym_id_of(env: str) -> str:
    """An irlbench env name's gymnasium id, or ``env`` itself where it is a registered gymnasium id."""
    if env in ENVS:
        return ENVS[env].gym_id
    if env in gym.registry:
        return env
    close = difflib.get_close_matches(env, [*ENVS, *gym.registry], n=1)
    raise InputError(
        f"env={env} is neither an irlbench env ({', '.join(sorted(ENVS))}) nor a registered gymnasium id"
        + (f" (did you mean {close[0]}?)" if close else "")
    )


def zoo_id(env: str, gym_id: str) -> str:
    """The gymnasium id rl-zoo3 knows ``env`` by: a generic env's own id (``halfcheetah``: seals/HalfCheetah-v1),
    not the id irlbench registers it under; irlbench's pendulum as Pendulum-v1."""
    info = ENVS.get(env)
    return info.source_id if isinstance(info, GymEnvInfo) else ZOO_ALIASES.get(gym_id, gym_id)


class CheckpointSaver(BaseCallback):
    """Saves the model (and the observation normalizer, where there is one) every ``every`` env steps into
    ``<folder>/<timesteps>/``, each a folder ``demos.expert`` reads as it reads the final expert's."""

    def __init__(self, folder: Path, every: int, normalizer: VecNormalize | None):
        super().__init__()
        self.folder, self.every, self.normalizer, self.saved = folder, every, normalizer, 0

    def _on_step(self) -> bool:
        if self.num_timesteps // self.every > self.saved:
            self.saved = self.num_timesteps // self.every
            target = self.folder / str(self.num_timesteps)
            target.mkdir(parents=True, exist_ok=True)
            self.model.save(target / MODEL_FILE)
            if self.normalizer is not None:
                self.normalizer.save(str(target / NORMALIZER_FILE))
        return True


def evaluate_expert(folder: Path, algo: str, gym_id: str, seed: int) -> dict[str, float]:
    """The expert in ``folder`` on ``EVAL_EPISODES`` deterministic episodes (protocol 3's evaluation seeds of
    ``seed``)."""
    probe = gym.make(gym_id)
    policy = load_policy(folder / MODEL_FILE, algo, probe)
    evaluator = Evaluator(gym_id, {}, evaluation_seeds(seed, EVAL_EPISODES))
    metrics = evaluator.evaluate(policy).metrics()
    evaluator.close()
    probe.close()
    return metrics


def train(
    env: str,
    algo: str = "ppo",
    total_timesteps: int | None = None,
    seed: int = 0,
    out: str | None = None,
    checkpoint_every: int | None = None,
):
    """Train, save and evaluate an expert; returns (its folder, its mean return over ``EVAL_EPISODES``). With
    ``checkpoint_every``, also every that many env steps a checkpoint, each evaluated on the same episodes
    (``<out>/checkpoints.csv``): an expert of a chosen level (docs/halfcheetah.md, "The expert")."""
    gym_id = gym_id_of(env)
    if algo not in ALGORITHMS:
        raise InputError(f"algo must be one of {sorted(ALGORITHMS)} (got {algo!r})")
    entry = ZOO.get((zoo_id(env, gym_id), algo))
    if entry is None and total_timesteps is None:
        raise InputError(f"rl-zoo3 has no tuned {algo} entry for {gym_id} here: give total_timesteps=N")
    steps = total_timesteps if total_timesteps is not None else entry.n_timesteps
    if steps < 1:
        raise InputError(f"total_timesteps must be >= 1 (got {steps})")
    if checkpoint_every is not None and not 1 <= checkpoint_every <= steps:
        raise InputError(f"checkpoint_every must be in [1, total_timesteps = {steps}] (got {checkpoint_every})")
    folder = Path(out or f"experts/{gym_id.replace('/', '_')}-{algo}-s{seed}")
    print(f"{algo} on {gym_id}: " + (f"rl-zoo3 {entry.source}" if entry else "SB3 defaults (no rl-zoo3 entry)"))
    torch.set_num_threads(1)  # faster than two here (docs/design-notes.md)
    venv = make_vec_env(gym_id, n_envs=entry.n_envs if entry else 1, seed=seed, vec_env_cls=DummyVecEnv)
    normalizer = None
    if entry and entry.normalize:
        venv = normalizer = VecNormalize(venv, gamma=entry.kwargs.get("gamma", 0.99))
    model = ALGORITHMS[algo]("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **(entry.kwargs if entry else {}))
    saver = None
    if checkpoint_every:
        shutil.rmtree(folder / CHECKPOINTS, ignore_errors=True)  # an earlier run's would be listed as this one's
        saver = CheckpointSaver(folder / CHECKPOINTS, checkpoint_every, normalizer)
    model.learn(steps, callback=saver)
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder / MODEL_FILE)
    if normalizer is not None:
        normalizer.save(str(folder / NORMALIZER_FILE))
    elif (folder / NORMALIZER_FILE).exists():
        (folder / NORMALIZER_FILE).unlink()  # an older expert's statistics would be read as this one's
    metrics = evaluate_expert(folder, algo, gym_id, seed)
    if saver:
        _evaluate_checkpoints(folder, algo, gym_id, seed)
    record = {
        "gym_id": gym_id,
        "algo": algo,
        "seed": seed,
        "total_timesteps": steps,
        "hyperparameters": f"rl-zoo3 {entry.source}" if entry else "SB3 defaults",
        "eval_episodes": EVAL_EPISODES,
        "eval_return_mean": metrics["eval_return_mean"],
        "eval_return_std": metrics["eval_return_std"],
    }
    (folder / RECORD_FILE).write_text(json.dumps(record, indent=1) + "\n")
    print(
        f"saved {folder / MODEL_FILE}; mean return over {EVAL_EPISODES} deterministic episodes: "
        f"{metrics['eval_return_mean']:.1f} +- {metrics['eval_return_std']:.1f} (std)"
    )
    return folder, metrics["eval_return_mean"]


def _evaluate_checkpoints(folder: Path, algo: str, gym_id: str, seed: int) -> None:
    rows = []
    for checkpoint in sorted((folder / CHECKPOINTS).iterdir(), key=lambda path: int(path.name)):
        metrics = evaluate_expert(checkpoint, algo, gym_id, seed)
        rows.append(f"{checkpoint.name},{metrics['eval_return_mean']},{metrics['eval_return_std']}")
        print(f"checkpoint {checkpoint}: mean return {metrics['eval_return_mean']:.1f}", flush=True)
    (folder / f"{CHECKPOINTS}.csv").write_text("\n".join(["timesteps,eval_return_mean,eval_return_std", *rows]) + "\n")


def pick(folder: str | Path, target: float, out: str | Path) -> Path:
    """Copies the checkpoint of ``folder`` (``train(..., checkpoint_every=N)``) whose mean return is closest to
    ``target``, the earliest on a tie, into ``out`` as an expert folder; returns ``out / MODEL_FILE``."""
    folder, out = Path(folder), Path(out)
    table_file = folder / f"{CHECKPOINTS}.csv"
    if not table_file.is_file():
        raise InputError(f"{table_file} does not exist: train with checkpoint_every=N first")
    rows = [line.split(",") for line in table_file.read_text().splitlines()[1:]]
    scored = [(int(steps), float(mean), float(std)) for steps, mean, std in rows]
    steps, mean, std = min(scored, key=lambda row: (abs(row[1] - target), row[0]))
    out.mkdir(parents=True, exist_ok=True)
    chosen = folder / CHECKPOINTS / str(steps)
    acting_policy(chosen / MODEL_FILE, out / MODEL_FILE)
    if (chosen / NORMALIZER_FILE).is_file():
        shutil.copy2(chosen / NORMALIZER_FILE, out / NORMALIZER_FILE)
    shutil.copy2(table_file, out / table_file.name)
    training = json.loads((folder / RECORD_FILE).read_text())
    record = {
        **{k: training[k] for k in ("gym_id", "algo", "seed", "hyperparameters", "eval_episodes")},
        "training_timesteps": training["total_timesteps"],
        "training_final_return_mean": training["eval_return_mean"],
        "checkpoint_timesteps": steps,
        "eval_return_mean": mean,
        "eval_return_std": std,
        "target_return": target,
        "rule": "of the checkpoints, the one whose mean return is closest to the target (the earliest on a tie)",
    }
    (out / RECORD_FILE).write_text(json.dumps(record, indent=1) + "\n")
    print(f"{out / MODEL_FILE}: the checkpoint at {steps} steps, mean return {mean:.1f} +- {std:.1f} (target {target})")
    return out / MODEL_FILE


_PICK_KEYS = {"target": float, "out": str}
_TRAIN_KEYS = {"env": str, "algo": str, "total_timesteps": int, "seed": int, "out": str, "checkpoint_every": int}


def parse_args(args: list[str], keys: dict[str, type], required: dict[str, str]) -> dict:
    """``key=value`` tokens into keyword arguments of the types ``keys`` gives; a bad token or a missing
    ``required`` key (key -> what it takes) is a one-line ``InputError``."""
    kwargs = {}
    for token in args:
        key, sep, value = token.partition("=")
        if not sep or key not in keys:
            close = difflib.get_close_matches(key, keys, n=1)
            raise InputError(
                f"unknown argument {token!r}: expected key=value with key in {', '.join(keys)}"
                + (f" (did you mean {close[0]}?)" if close else "")
            )
        try:
            kwargs[key] = keys[key](float(value) if keys[key] is int else value)
        except ValueError:
            kind = "an integer" if keys[key] is int else "a number"
            raise InputError(f"{key} must be {kind} (got {value!r})") from None
    for key, accepted in required.items():
        if key not in kwargs:
            raise InputError(f"{key}=... is required: {accepted}")
    return kwargs


def parse_train_args(args: list[str]) -> dict:
    """``train``'s keyword arguments from ``key=value`` tokens."""
    return parse_args(args, _TRAIN_KEYS, {"env": "an irlbench env or a registered gymnasium id"})


def parse_pick_args(args: list[str]) -> dict:
    """``pick``'s keyword arguments but the folder, from ``key=value`` tokens."""
    return parse_args(args, _PICK_KEYS, {"target": "the return to come closest to", "out": "the folder to write to"})


USAGE = (
    "usage: python -m irlbench.expert train env=ENV [algo=ppo|sac] [total_timesteps=N] [seed=S] [out=DIR] "
    "[checkpoint_every=N] | pick DIR target=RETURN out=DEST"
)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    try:
        if argv[:1] == ["train"]:
            train(**parse_train_args(argv[1:]))
        elif argv[:1] == ["pick"] and len(argv) >= 2:
            pick(argv[1], **parse_pick_args(argv[2:]))
        else:
            raise InputError(USAGE)
    except InputError as exc:
        fail(exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
