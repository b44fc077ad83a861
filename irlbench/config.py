"""Typed configuration: one dataclass schema per Hydra group, validated before training.

Values live in ``conf/``; these schemas give their types and the rules they must obey. Each value is
written once: a field is ``MISSING`` here and its value stands in the group's YAML files, except the
few fields listed in ``SCHEMA_DEFAULTS``, whose default stands here and in no YAML
(tests/test_config.py checks both, and that every YAML composes to a complete config).
``irlbench.registry.register_configs`` stores every schema in Hydra's ConfigStore as
``<group>/<name>_config`` (the YAML files start with ``defaults: [<name>_config, _self_]``).
Method schemas live with their method (``irlbench/algos/<name>.py``); this module imports no method.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from irlbench.errors import ConfigError

# Settings that cannot change a job's result. The one list behind the job's config hash (resume),
# Hydra's sweep folder names (conf/config.yaml reads it through the resolver below) and the
# report's variant labels.
RESULT_NEUTRAL_KEYS = (
    "progress_bar",
    "resume",
    "logger",
    "torch_threads",
    "sweep_name",
    "demos.cache_dir",
    "demos.archive",
    "overwrite",
    "dirty_tree",
)
if not OmegaConf.has_resolver("irlbench_result_neutral_keys"):
    OmegaConf.register_new_resolver("irlbench_result_neutral_keys", lambda: list(RESULT_NEUTRAL_KEYS))

# Fields added to the schemas after jobs were stored, each with the value that does what those jobs did. At that
# value a field is left out of the config hash, so a job stored before it existed keeps its identity: a sweep
# resumes across the addition instead of refusing its own finished jobs. Append here whenever a field is added.
LATER_FIELDS = {"demos.recording_seed": None, "method.gen_replay_buffer_capacity": None}

# The only fields with a default in a schema: a method's ``name`` (its registry key, needed before any
# YAML is read) and the demonstrations' machine-local settings, which no experiment sets.
SCHEMA_DEFAULTS = {
    "MethodConfig": ("name",),
    "DemosConfig": ("cache_dir", "archive", "path", "expert", "expert_algo", "recording_seed"),
}


def require(condition: bool, name: str, rule: str, value: Any) -> None:
    """Raise a one-line ConfigError naming the field, the rule and the value given."""
    if not condition:
        raise ConfigError(f"invalid config: {name} must be {rule} (got {value!r})")


@dataclass
class EnvConfig:
    """The task: a key of ``irlbench.envs.ENVS`` (which holds its gym id and horizon) and its options."""

    name: str = MISSING
    kwargs: dict[str, Any] = MISSING  # passed to gymnasium.make, checked by the env

    def __post_init__(self):
        from irlbench.envs import ENVS

        try:
            info = ENVS[self.name]  # a gym:<id> name refuses an unknown id in its own words
        except KeyError:
            require(False, "env.name", f"one of {sorted(ENVS)} or gym:<Gymnasium id> (env=gym)", self.name)
        info.check_options(dict(self.kwargs))


@dataclass
class GymEnvConfig(EnvConfig):
    """``env=gym``: any registered Gymnasium env (``irlbench.envs.gym_env``); ``name`` is derived from
    ``id`` and ``horizon`` (conf/env/gym.yaml), the env's key in ``ENVS`` and in summary.json."""

    id: str = MISSING  # a registered Gymnasium id, or module:id to import the module that registers it
    horizon: int | None = MISSING  # env steps per episode where the id has no max_episode_steps; else null


if not OmegaConf.has_resolver("irlbench_gym_env_name"):

    def _gym_env_name(gym_id: str, horizon: int | None) -> str:
        from irlbench.envs.gym_env import env_name

        return env_name(gym_id, horizon)

    OmegaConf.register_new_resolver("irlbench_gym_env_name", _gym_env_name)


@dataclass
class PPOConfig:
    """stable-baselines3 PPO arguments, shared by every method on one env."""

    policy: str = MISSING
    n_envs: int = MISSING
    n_steps: int = MISSING
    batch_size: int = MISSING
    gamma: float = MISSING
    gae_lambda: float = MISSING
    learning_rate: float = MISSING
    n_epochs: int = MISSING
    ent_coef: float = MISSING
    clip_range: float = MISSING
    vf_coef: float = MISSING
    max_grad_norm: float = MISSING
    use_sde: bool = MISSING
    sde_sample_freq: int = MISSING
    policy_kwargs: dict[str, Any] = MISSING
    # SB3's VecNormalize. Only the policy sees normalized observations; every method learns from and
    # pays rewards on raw ones. A reward normalization applies to whatever reward a method pays.
    normalize_observations: bool = MISSING
    normalize_rewards: bool = MISSING
    clip_observations: float = MISSING  # bound of normalized observations (VecNormalize's clip_obs)

    def __post_init__(self):
        for name in ("n_envs", "n_steps", "batch_size", "n_epochs"):
            require(getattr(self, name) >= 1, f"ppo.{name}", ">= 1", getattr(self, name))
        require(0 < self.gamma <= 1, "ppo.gamma", "in (0, 1]", self.gamma)
        require(0 <= self.gae_lambda <= 1, "ppo.gae_lambda", "in [0, 1]", self.gae_lambda)
        require(self.learning_rate > 0, "ppo.learning_rate", "> 0", self.learning_rate)
        require(self.clip_observations > 0, "ppo.clip_observations", "> 0", self.clip_observations)

    @property
    def rollout_size(self) -> int:
        return self.n_envs * self.n_steps

    def sb3_kwargs(self) -> dict:
        """Keyword arguments for ``stable_baselines3.PPO`` (everything but the policy and the env's settings)."""
        kwargs = OmegaConf.to_container(OmegaConf.structured(self), resolve=True)
        for key in ("policy", "n_envs", "normalize_observations", "normalize_rewards", "clip_observations"):
            kwargs.pop(key)
        return kwargs


@dataclass
class ExperimentConfig:
    """Budgets and evaluation (protocol 3, ``irlbench.evaluation``). ``smoke``: seconds (tests);
    ``quick``: minutes; ``paper``: the published runs; ``tiago``: the TIAGo reach budget."""

    name: str = MISSING
    total_timesteps: int = MISSING  # env steps; rounded up to whole PPO rollouts, the same for every method
    eval_every: int = MISSING  # env steps between periodic evaluations (rounded up to whole rollouts)
    n_eval_episodes: int = MISSING  # deterministic episodes per periodic evaluation: the seed's first ones
    n_final_eval_episodes: int = MISSING  # episodes of the final evaluation and the reference levels

    def __post_init__(self):
        from irlbench.evaluation import EVAL_SEED_STRIDE

        require(self.eval_every >= 1, "experiment.eval_every", ">= 1", self.eval_every)
        require(self.n_eval_episodes >= 1, "experiment.n_eval_episodes", ">= 1", self.n_eval_episodes)
        require(
            self.n_final_eval_episodes <= EVAL_SEED_STRIDE,
            "experiment.n_final_eval_episodes",
            f"<= {EVAL_SEED_STRIDE} (the evaluation episodes of one seed)",
            self.n_final_eval_episodes,
        )
        require(
            self.n_eval_episodes <= self.n_final_eval_episodes,
            "experiment.n_eval_episodes",
            f"<= experiment.n_final_eval_episodes ({self.n_final_eval_episodes})",
            self.n_eval_episodes,
        )


# Upper bound of demos.n_trajectories: 10x the most any report uses (TIAGo's 100). The scripted experts
# record about 1,000 TIAGo episodes in minutes; a count far beyond is a typo that would record for hours.
MAX_DEMO_TRAJECTORIES = 1000


@dataclass
class DemosConfig:
    """The expert demonstrations: the scripted expert's ``n_trajectories`` episodes, a user's file or directory
    (``path``), which must then hold exactly ``n_trajectories`` (all of them are used), or ``n_trajectories``
    episodes of a user's SB3 expert (``expert``); docs/demonstrations.md."""

    n_trajectories: int = MISSING  # expert trajectories given to every method
    cache_dir: str = "~/.cache/irlbench/demos"  # recorded once per (env, n_trajectories, seed)
    # An archive root (reports/data): a recording that its jobs trained on is reused rather than recorded again,
    # which on another CPU would differ (irlbench.demo_sources.archived_recording). Unused with ``path``.
    archive: str | None = None
    path: str | None = None  # an .npz, an imitation trajectories directory or a Minari dataset (irlbench.demo_sources)
    expert: str | None = None  # an SB3 model zip whose deterministic episodes are the demonstrations
    expert_algo: str | None = None  # its algorithm, ppo or sac; null: read from the zip (irlbench.expert)
    # The seed of the recording every job trains on (the scripted expert's or ``expert``'s); null: each job's own
    # seed. One fixed set for all seeds is imitation's benchmark protocol (conf/demos/halfcheetah.yaml).
    recording_seed: int | None = None

    def __post_init__(self):
        require(
            1 <= self.n_trajectories <= MAX_DEMO_TRAJECTORIES,
            "demos.n_trajectories",
            f"in [1, {MAX_DEMO_TRAJECTORIES}]",
            self.n_trajectories,
        )
        require(
            not (self.path and self.expert),
            "demos.path",
            f"null when demos.expert is set (one source of demonstrations; demos.expert={self.expert}: "
            "give demos.expert=null with demos.path)",
            self.path,
        )
        require(
            self.expert_algo in (None, "ppo", "sac"),
            "demos.expert_algo",
            "ppo, sac or null (read from the zip)",
            self.expert_algo,
        )
        require(
            self.recording_seed is None or self.recording_seed >= 0,
            "demos.recording_seed",
            "null (each job's own seed) or a seed >= 0",
            self.recording_seed,
        )
        require(
            self.archive is None or Path(self.archive).expanduser().is_dir(),
            "demos.archive",
            "null or an existing folder of archived sweeps (e.g. reports/data)",
            self.archive,
        )
        in_file = trajectories_in_file(self.path) if self.path else None
        require(
            in_file is None or in_file == self.n_trajectories,
            "demos.n_trajectories",
            f"the {in_file} trajectories of demos.path {self.path} (set demos.n_trajectories={in_file})",
            self.n_trajectories,
        )


def trajectories_in_file(path: str) -> int | None:
    """The trajectories a demonstrations .npz holds; None where it cannot be read (the job's setup then
    says why, in its summary.json: irlbench.demos.Demonstrations.load)."""
    import zipfile

    import numpy as np

    try:
        with np.load(Path(path).expanduser(), allow_pickle=False) as data:
            # format 2 has one length per episode; format 1 one row of observations per episode
            return int(len(data["lengths"]) if "lengths" in data.files else data["observations"].shape[0])
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):  # the loader reports why
        return None


@dataclass
class WandbConfig:
    project: str = MISSING
    entity: str | None = MISSING
    group: str | None = MISSING  # null: the sweep's folder name
    mode: str = MISSING  # "online" needs an account; offline runs sync later with `wandb sync`

    def __post_init__(self):
        require(
            self.mode in ("offline", "online", "disabled"),
            "logger.wandb.mode",
            "offline, online or disabled",
            self.mode,
        )


@dataclass
class LoggerConfig:
    name: str = MISSING  # metrics.csv is always written; "wandb" also logs to Weights & Biases
    wandb: WandbConfig | None = MISSING  # the Weights & Biases settings; null unless name is wandb

    def __post_init__(self):
        require(self.name in ("csv", "wandb"), "logger.name", "csv or wandb", self.name)
        if self.name == "wandb":
            require(self.wandb is not None, "logger.wandb", "the Weights & Biases settings", self.wandb)


@dataclass
class MethodConfig:
    """Base of every method's schema; ``name`` is its key in ``irlbench.algos.METHODS``."""

    name: str = MISSING

    def __post_init__(self):
        """Rules on the method's own fields; none by default (subclasses call ``super().__post_init__()``)."""

    def check_against(self, run: RunConfig) -> None:
        """Rules that involve other groups (budgets, demo counts); none by default."""


@dataclass
class PeriodicRewardConfig(MethodConfig):
    """Base of methods that update their reward every ``update_every`` env steps, checked at the end
    of each PPO rollout (so a value below the rollout size means every rollout)."""

    update_every: int = MISSING  # F: env steps between reward updates

    def __post_init__(self):
        super().__post_init__()
        require(self.update_every >= 1, "method.update_every", ">= 1", self.update_every)

    def check_against(self, run: RunConfig) -> None:
        require(
            self.update_every <= run.experiment.total_timesteps,
            "method.update_every",
            f"<= experiment.total_timesteps ({run.experiment.total_timesteps})",
            self.update_every,
        )


@dataclass
class RewardNetConfig(MethodConfig):
    """Base of methods whose reward is an MLP on states: its width and depth (ReLU)."""

    hidden_size: int = MISSING
    n_hidden: int = MISSING

    def __post_init__(self):
        super().__post_init__()
        require(self.hidden_size >= 1, "method.hidden_size", ">= 1", self.hidden_size)
        require(self.n_hidden >= 0, "method.n_hidden", ">= 0", self.n_hidden)


@dataclass
class TrainedRewardNetConfig(RewardNetConfig):
    """A reward MLP fitted by ``updates_per_round`` Adam steps of ``batch_size`` samples per update."""

    updates_per_round: int = MISSING
    batch_size: int = MISSING
    learning_rate: float = MISSING

    def __post_init__(self):
        super().__post_init__()
        require(self.updates_per_round >= 1, "method.updates_per_round", ">= 1", self.updates_per_round)
        require(self.batch_size >= 1, "method.batch_size", ">= 1", self.batch_size)
        require(self.learning_rate > 0, "method.learning_rate", "> 0", self.learning_rate)


@dataclass
class RunConfig:
    method: Any = MISSING
    env: EnvConfig = MISSING
    ppo: PPOConfig = MISSING
    experiment: ExperimentConfig = MISSING
    demos: DemosConfig = MISSING
    logger: LoggerConfig = MISSING
    seed: int = MISSING
    torch_threads: int = MISSING  # torch threads per job (see docs/design-notes.md)
    device: str = MISSING  # torch device of PPO and the reward
    progress_bar: bool = MISSING
    resume: bool = MISSING  # skip a job whose summary.json says ok for this same config
    sweep_name: str = MISSING  # a sweep's folder: multirun/<sweep_name>
    overwrite: bool = MISSING  # replace a finished job of another config in the output folder (else refused)
    dirty_tree: str = MISSING  # uncommitted changes: "record" (the job stores git.diff) or "refuse" (exit 2)

    def __post_init__(self):
        require(self.seed >= 0, "seed", ">= 0", self.seed)
        require(self.torch_threads >= 1, "torch_threads", ">= 1", self.torch_threads)
        check_device(self.device)
        require(self.dirty_tree in ("record", "refuse"), "dirty_tree", "record or refuse", self.dirty_tree)
        rollout = self.ppo.rollout_size
        require(
            self.experiment.total_timesteps >= rollout,
            "experiment.total_timesteps",
            f">= one PPO rollout (ppo.n_envs * ppo.n_steps = {rollout})",
            self.experiment.total_timesteps,
        )
        require(self.ppo.batch_size <= rollout, "ppo.batch_size", f"<= the rollout size {rollout}", self.ppo.batch_size)
        self.method.check_against(self)
        from irlbench.envs import ENVS

        ENVS[self.env.name].check_run(self.method.name, self.demos.path, self.demos.expert)


def check_device(device: str) -> None:
    """A torch device that exists here (or SB3's "auto"): torch would otherwise fail mid-setup, or SB3 fall
    back to the CPU without a word."""
    import torch

    n_cuda = torch.cuda.device_count() if torch.cuda.is_available() else 0
    here = ["auto", "cpu", *(["cuda", *(f"cuda:{i}" for i in range(n_cuda))] if n_cuda else [])]
    here += ["mps"] if torch.backends.mps.is_available() else []
    try:
        parsed = torch.device(device) if device != "auto" else None
    except RuntimeError:
        require(False, "device", f"a torch device available here ({', '.join(here)})", device)
    if parsed is not None:
        usable = {"cpu": True, "cuda": (parsed.index or 0) < n_cuda, "mps": "mps" in here}.get(parsed.type, False)
        require(usable, "device", f"a torch device available here ({', '.join(here)})", device)


def to_run_config(cfg: DictConfig) -> RunConfig:
    """Instantiate the schemas (running every ``__post_init__`` check) from a composed config."""
    cfg = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"]) if "hydra" in cfg else cfg
    try:
        return OmegaConf.to_object(cfg)
    except ConfigError:
        raise
    except OmegaConfBaseException as exc:  # OmegaConf's type errors: keep the first line, it names the key
        raise ConfigError(f"invalid config: {str(exc).splitlines()[0]}") from None
