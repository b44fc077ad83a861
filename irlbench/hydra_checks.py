"""Hydra's own errors and settings as one-line ``ConfigError`` messages, before anything runs.

- ``one_line``: a composition error (unknown key, wrong type, unknown group option, override syntax)
  as one line naming the key and what is accepted, closest first (``difflib``), without the
  ``<name>_config`` schemas that ``irlbench.registry`` stores in each group.
- ``check_choices``: a group option that is a schema (``method=texb_config``) is refused.
- ``CheckHydraSettings``: a Hydra callback (``hydra.callbacks`` in conf/config.yaml and conf/tune.yaml)
  that refuses an output folder that cannot be created and a joblib ``n_jobs`` of 0.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

from hydra import initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import CompactHydraException, MissingConfigException
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException, ValidationError

from irlbench.errors import ConfigError, fail

SCHEMA_SUFFIX = "_config"  # irlbench.registry stores each schema as <group>/<name>_config
TUNED_GROUP = "tuned"  # conf/method/tuned/<env>/<method>.yaml


def closest_first(word: str, choices: Iterable[str]) -> list[str]:
    """Every choice, the most similar to ``word`` first."""
    choices = sorted(set(choices))
    return difflib.get_close_matches(word, choices, n=len(choices), cutoff=0.0)


def group_options(group: str, config_dir: str | None = None) -> list[str]:
    """The options of ``group``, schemas left out: in the config being composed, or else (after Hydra
    gave up on a composition) in ``config_dir``."""
    hydra = GlobalHydra.instance()
    if hydra.is_initialized():
        options = hydra.config_loader().get_group_options(group)
    elif config_dir is not None:
        with initialize_config_dir(config_dir=config_dir, version_base="1.3"):
            options = GlobalHydra.instance().config_loader().get_group_options(group)
    else:
        return []
    schemas = schema_names(group)
    return [o for o in options if o not in schemas]


def schema_names(group: str) -> set[str]:
    """The schemas stored in the ConfigStore under ``group`` (none for a group it does not hold)."""
    try:
        entries = ConfigStore.instance().list(group)
    except OSError:
        return set()
    return {e.removesuffix(".yaml") for e in entries if e.endswith(f"{SCHEMA_SUFFIX}.yaml")}


def _first_line(text: str) -> str:
    return next((line.strip() for line in text.splitlines() if line.strip()), "")


def one_line(exc: CompactHydraException, config_dir: str | None = None) -> str:
    """Hydra's multi-line composition message as one line (``config_dir``: where to list a subgroup's options)."""
    cause = exc.__cause__
    if isinstance(exc, MissingConfigException) and exc.options is not None:
        found = re.search(r"Available options in '([^']+)'", str(exc))
        group = found.group(1) if found else str(Path(exc.missing_cfg_file).parent)
        wanted = exc.missing_cfg_file.removeprefix(f"{group}/")
        subgroup = str(Path(exc.missing_cfg_file).parent)  # method/tuned/pendulum for method=tuned/pendulum/x
        options = (
            [f"{subgroup.removeprefix(group + '/')}/{o}" for o in group_options(subgroup, config_dir)]
            if subgroup != group
            else []
        )
        options = options or [o for o in exc.options if o not in schema_names(group)]
        return f"invalid config: {group}={wanted} is no option of {group}; its options, closest first: " + ", ".join(
            closest_first(wanted, options)
        )
    if isinstance(cause, (ConfigKeyError, ConfigAttributeError)) and cause.key is not None:
        parent = cause.parent_node
        keys = [str(k) for k in parent if k != "hydra"] if isinstance(parent, DictConfig) else []
        where = cause.full_key.rpartition(".")[0] or "the config"
        listed = f"; its keys, closest first: {', '.join(closest_first(str(cause.key), keys))}" if keys else ""
        return f"invalid config: {cause.full_key}: no such key in {where}{listed}"
    if isinstance(cause, ValidationError) and cause.full_key:
        return f"invalid config: {cause.full_key}: {_first_line(str(cause))}"
    detail = _first_line(str(cause)) if isinstance(cause, OmegaConfBaseException) else ""
    return f"invalid config: {_first_line(str(exc))}" + (f" ({detail})" if detail else "")


def check_choices(choices: Mapping[str, str | None], env_name: str) -> None:
    """Refuse a group option that is a schema (it holds no values: every field ``MISSING``), and a tuned
    method config of another env: ``method=tuned/<env>/<method>`` records in its path the env it was
    tuned on (``irlbench.tune.export`` writes it there)."""
    method = choices.get("method") or ""
    if method.startswith(f"{TUNED_GROUP}/") and method.count("/") == 2:
        tuned_on = method.split("/")[1]
        if tuned_on != env_name:
            here = [f"{TUNED_GROUP}/{env_name}/{o}" for o in group_options(f"method/{TUNED_GROUP}/{env_name}")]
            raise ConfigError(
                f"invalid config: method={method} was tuned on env {tuned_on}, not on env={env_name}; use "
                f"env={tuned_on}" + (f", or one tuned on {env_name}: {', '.join(here)}" if here else "")
            )
    for group, choice in choices.items():
        if choice is not None and choice in schema_names(group):
            raise ConfigError(
                f"invalid config: {group}={choice} is a schema, not an option of {group}; its options, closest first: "
                + ", ".join(closest_first(choice, group_options(group)))
            )


def _creatable(folder: str, key: str) -> None:
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)  # Hydra creates it next anyway
    except OSError as exc:
        raise ConfigError(
            f"invalid config: {key} {folder} cannot be created ({exc.strerror}); give a writable folder"
        ) from None


class CheckHydraSettings(Callback):
    """Hydra turns a callback's exception into a warning, so this one exits itself (``irlbench.errors.fail``)."""

    def on_run_start(self, config: DictConfig, **kwargs) -> None:
        _exit_on_error(lambda: _creatable(str(config.hydra.run.dir), "hydra.run.dir"))

    def on_multirun_start(self, config: DictConfig, **kwargs) -> None:
        def check():
            n_jobs = OmegaConf.select(config, "hydra.launcher.n_jobs")
            if n_jobs == 0:
                raise ConfigError(
                    "invalid config: hydra.launcher.n_jobs must be >= 1, or negative (-1: one job per CPU) (got 0)"
                )
            _creatable(str(config.hydra.sweep.dir), "hydra.sweep.dir")

        _exit_on_error(check)


def _exit_on_error(check) -> None:
    try:
        check()
    except ConfigError as exc:
        fail(exc)
